#pragma once
/// Tiny analytic meshes for the engine tests: bare triangle meshes (TriMesh), boxes (quads, outward), ellipsoids,
/// a table of five boxes, tetrahedra, subdivided boxes, and helpers to move them. Every Shape
/// generator builds through make_shape, so the tests also exercise the validation.
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <initializer_list>
#include <map>
#include <numbers>
#include <random>
#include <string>
#include <vector>

#include "core/shape.h"
#include "core/types.h"
#include "morph/morph_sequence.h"

namespace shapeblend::test {

/// A bare triangle mesh (V #V×3, T #T×3), the input of the spherical and hole-filling stages.
struct TriMesh {
    RowMatrixX3d V;
    RowMatrixX3i T;
};

/// A TriMesh from point and triangle lists.
inline TriMesh from_lists(const std::vector<Vector3>& pts, const std::vector<std::array<int, 3>>& tris) {
    TriMesh m;
    m.V.resize(static_cast<Eigen::Index>(pts.size()), 3);
    for (std::size_t i = 0; i < pts.size(); ++i) m.V.row(static_cast<Eigen::Index>(i)) = pts[i].transpose();
    m.T.resize(static_cast<Eigen::Index>(tris.size()), 3);
    for (std::size_t f = 0; f < tris.size(); ++f)
        m.T.row(static_cast<Eigen::Index>(f)) << tris[f][0], tris[f][1], tris[f][2];
    return m;
}

/// The unit cube [0,1]³ as 12 outward triangles; with open_top the two +z triangles are left out.
inline TriMesh cube_triangles(bool open_top = false) {
    std::vector<Vector3> pts;
    for (int i = 0; i < 8; ++i) pts.emplace_back(i & 1 ? 1.0 : 0.0, i & 2 ? 1.0 : 0.0, i & 4 ? 1.0 : 0.0);
    const std::vector<std::array<int, 4>> quads{{0, 4, 6, 2}, {1, 3, 7, 5}, {0, 1, 5, 4},
                                                {2, 6, 7, 3}, {0, 2, 3, 1}, {4, 5, 7, 6}};  // last: +z
    std::vector<std::array<int, 3>> tris;
    for (std::size_t q = 0; q < quads.size(); ++q) {
        if (open_top && q == 5) continue;
        tris.push_back({quads[q][0], quads[q][1], quads[q][2]});
        tris.push_back({quads[q][0], quads[q][2], quads[q][3]});
    }
    return from_lists(pts, tris);
}

/// Accumulates vertices, polygons and per-face part labels, then calls make_shape.
struct MeshBuilder {
    std::vector<double> xyz;
    std::vector<std::int64_t> indices, offsets{0}, parts;

    int vertex_count() const { return static_cast<int>(xyz.size() / 3); }
    int face_count() const { return static_cast<int>(offsets.size()) - 1; }

    int add_vertex(const Vector3& p) {
        xyz.insert(xyz.end(), {p.x(), p.y(), p.z()});
        return vertex_count() - 1;
    }
    void add_face(const std::vector<int>& ids, std::int64_t part) {
        for (const int i : ids) indices.push_back(i);
        offsets.push_back(static_cast<std::int64_t>(indices.size()));
        parts.push_back(part);
    }
    void add_face(std::initializer_list<int> ids, std::int64_t part) { add_face(std::vector<int>(ids), part); }

    /// Axis-aligned box [lo, hi]: 8 vertices (bit 0: x, bit 1: y, bit 2: z = hi), 6 outward quads.
    /// Returns the id of the first vertex.
    int add_box(const Vector3& lo, const Vector3& hi, std::int64_t part, bool open_top = false) {
        const int first = vertex_count();
        for (int i = 0; i < 8; ++i)
            add_vertex({i & 1 ? hi.x() : lo.x(), i & 2 ? hi.y() : lo.y(), i & 4 ? hi.z() : lo.z()});
        const int f = first;
        add_face({f + 0, f + 4, f + 6, f + 2}, part);  // -x
        add_face({f + 1, f + 3, f + 7, f + 5}, part);  // +x
        add_face({f + 0, f + 1, f + 5, f + 4}, part);  // -y
        add_face({f + 2, f + 6, f + 7, f + 3}, part);  // +y
        add_face({f + 0, f + 2, f + 3, f + 1}, part);  // -z
        if (!open_top) add_face({f + 4, f + 5, f + 7, f + 6}, part);  // +z
        return first;
    }

    /// Box [lo, hi] whose faces are n×n grids of quads sharing their vertices (6n²+2 vertices).
    void add_subdivided_box(const Vector3& lo, const Vector3& hi, int n, std::int64_t part) {
        std::map<std::array<int, 3>, int> id;
        const auto vertex = [&](std::array<int, 3> g) {
            const auto it = id.find(g);
            if (it != id.end()) return it->second;
            Vector3 p;
            for (int a = 0; a < 3; ++a) p(a) = lo(a) + (hi(a) - lo(a)) * g[static_cast<std::size_t>(a)] / n;
            return id[g] = add_vertex(p);
        };
        for (int a = 0; a < 3; ++a) {
            const int b = (a + 1) % 3, c = (a + 2) % 3;  // e_b × e_c = e_a
            for (const int side : {0, n})
                for (int i = 0; i < n; ++i)
                    for (int j = 0; j < n; ++j) {
                        std::array<std::array<int, 3>, 4> q{};
                        const int di[4] = {0, 1, 1, 0}, dj[4] = {0, 0, 1, 1};
                        for (int k = 0; k < 4; ++k) {
                            q[k][static_cast<std::size_t>(a)] = side;
                            q[k][static_cast<std::size_t>(b)] = i + di[k];
                            q[k][static_cast<std::size_t>(c)] = j + dj[k];
                        }
                        std::vector<int> ids;
                        for (const auto& g : q) ids.push_back(vertex(g));
                        if (side == 0) std::swap(ids[1], ids[3]);  // outward on the low side
                        add_face(ids, part);
                    }
        }
    }

    /// Tetrahedron a, b, c, d with outward triangles (d on the positive side of abc turns it around).
    void add_tetrahedron(const Vector3& a, const Vector3& b, const Vector3& c, const Vector3& d, std::int64_t part) {
        const bool flip = (b - a).cross(c - a).dot(d - a) > 0.0;
        const int ia = add_vertex(a), ib = add_vertex(b), ic = add_vertex(c), id = add_vertex(d);
        if (flip) {
            add_face({ia, ic, ib}, part), add_face({ia, ib, id}, part);
            add_face({ib, ic, id}, part), add_face({ic, ia, id}, part);
        } else {
            add_face({ia, ib, ic}, part), add_face({ia, id, ib}, part);
            add_face({ib, id, ic}, part), add_face({ic, id, ia}, part);
        }
    }

    RowMatrixX3d vertices() const {
        RowMatrixX3d V(vertex_count(), 3);
        for (int i = 0; i < vertex_count(); ++i)
            V.row(i) << xyz[3 * static_cast<std::size_t>(i)], xyz[3 * static_cast<std::size_t>(i) + 1],
                xyz[3 * static_cast<std::size_t>(i) + 2];
        return V;
    }
    Shape build(const std::string& name = "test", bool with_parts = true) const {
        const std::vector<std::int64_t> none;
        return make_shape(name, vertices(), indices, offsets, with_parts ? parts : none);
    }
};

inline Shape make_box(const Vector3& lo = Vector3::Zero(), const Vector3& hi = Vector3::Ones(),
                      const std::string& name = "box") {
    MeshBuilder b;
    b.add_box(lo, hi, 0);
    return b.build(name);
}

/// Box of extents (a, b, c) centred at the origin.
inline Shape make_centred_box(double a, double b, double c, const std::string& name = "box") {
    const Vector3 half(a / 2, b / 2, c / 2);
    return make_box(-half, half, name);
}

inline Shape make_subdivided_box(int n, const Vector3& lo = Vector3::Zero(), const Vector3& hi = Vector3::Ones(),
                                 const std::string& name = "subdivided box") {
    MeshBuilder b;
    b.add_subdivided_box(lo, hi, n, 0);
    return b.build(name);
}

inline Shape make_tetrahedron(const std::string& name = "tetrahedron") {
    MeshBuilder b;
    b.add_tetrahedron({0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, 0, 1}, 0);
    return b.build(name);
}

/// An ellipsoid with radii r: a subdivided box (n×n quads a side) blown onto the unit sphere and
/// scaled, optionally with a bump of relative height `bump` and angular width `width` (radians)
/// around +z (r_z · (1 + bump · exp(−(θ/width)²)) along each direction).
inline Shape make_ellipsoid(int n, const Vector3& r, const std::string& name = "ellipsoid", double bump = 0.0,
                            double width = 0.3) {
    MeshBuilder b;
    b.add_subdivided_box({-1, -1, -1}, {1, 1, 1}, n, 0);
    for (int v = 0; v < b.vertex_count(); ++v) {
        double* p = b.xyz.data() + 3 * static_cast<std::size_t>(v);
        const Vector3 d = Vector3(p[0], p[1], p[2]).normalized();
        const double theta = std::acos(std::clamp(d.z(), -1.0, 1.0));
        const Vector3 q = d.cwiseProduct(r) * (1.0 + bump * std::exp(-(theta / width) * (theta / width)));
        p[0] = q.x(), p[1] = q.y(), p[2] = q.z();
    }
    return b.build(name);
}

/// A dumbbell along x as one closed genus-0 surface of revolution (one piece, one part): two balls of
/// radius 1 centred at x = ±2.5, joined by a bar of radius 0.25 (creased where it meets the balls).
/// Quads between rings of `sides` vertices, triangles at the two poles. Coarse by default (190
/// polygons): CGAL's SDF takes ~2 s on it in the unoptimized sanitizer build (~30 ms optimized).
inline Shape make_dumbbell(int sides = 10, int arc_steps = 6, int bar_steps = 5, const std::string& name = "dumbbell") {
    constexpr double kBall = 1.0, kCentre = 2.5, kBar = 0.25;
    const double junction = std::asin(kBar / kBall);  // angle from the axis where the ball meets the bar
    std::vector<std::pair<double, double>> profile;   // (x, radius) from the left pole to the right one, poles excluded
    for (int i = 1; i <= arc_steps; ++i) {
        const double a = std::numbers::pi - (std::numbers::pi - junction) * i / arc_steps;
        profile.emplace_back(-kCentre + kBall * std::cos(a), kBall * std::sin(a));
    }
    const double bar_end = kCentre - kBall * std::cos(junction);
    for (int i = 1; i < bar_steps; ++i) profile.emplace_back(-bar_end + 2 * bar_end * i / bar_steps, kBar);
    for (int i = arc_steps; i >= 1; --i) {
        const auto [x, r] = profile[static_cast<std::size_t>(i - 1)];
        profile.emplace_back(-x, r);
    }
    MeshBuilder b;
    const int left = b.add_vertex({-kCentre - kBall, 0, 0});
    for (const auto& [x, r] : profile)
        for (int s = 0; s < sides; ++s) {
            const double a = 2 * std::numbers::pi * s / sides;
            b.add_vertex({x, r * std::cos(a), r * std::sin(a)});
        }
    const int right = b.add_vertex({kCentre + kBall, 0, 0});
    const auto ring = [&](int i, int s) { return 1 + i * sides + (s % sides); };
    const int rings = static_cast<int>(profile.size());
    for (int s = 0; s < sides; ++s) b.add_face({left, ring(0, s + 1), ring(0, s)}, 0);
    for (int i = 0; i + 1 < rings; ++i)
        for (int s = 0; s < sides; ++s) b.add_face({ring(i, s), ring(i, s + 1), ring(i + 1, s + 1), ring(i + 1, s)}, 0);
    for (int s = 0; s < sides; ++s) b.add_face({right, ring(rings - 1, s), ring(rings - 1, s + 1)}, 0);
    return b.build(name, false);
}

/// A table of five boxes: part 0 is the top [-1,1]×[-0.6,0.6]×[0.9,1], parts 1..4 the legs
/// (0.15×0.15×0.9, touching the top's underside at z = 0.9). No vertex is shared.
inline void add_table(MeshBuilder& b, double leg_length = 0.9, int legs = 4) {
    b.add_box({-1.0, -0.6, leg_length}, {1.0, 0.6, leg_length + 0.1}, 0);
    const double xs[4] = {-0.95, 0.8, -0.95, 0.8}, ys[4] = {-0.55, -0.55, 0.4, 0.4};
    for (int i = 0; i < legs; ++i) b.add_box({xs[i], ys[i], 0.0}, {xs[i] + 0.15, ys[i] + 0.15, leg_length}, i + 1);
}
inline Shape make_table(const std::string& name = "table", double leg_length = 0.9, int legs = 4) {
    MeshBuilder b;
    add_table(b, leg_length, legs);
    return b.build(name);
}

/// A copy of `shape` with every vertex moved to scale · R x + t (topology and parts kept).
inline Shape transformed(const Shape& shape, const Matrix3& R, const Vector3& t = Vector3::Zero(), double scale = 1.0) {
    Shape out = shape;
    out.vertices = ((shape.vertices * R.transpose()) * scale).rowwise() + t.transpose();
    return out;
}
inline Shape translated(const Shape& shape, const Vector3& t) { return transformed(shape, Matrix3::Identity(), t); }

inline Matrix3 rotation_deg(double degrees, const Vector3& axis) {
    return Eigen::AngleAxisd(degrees * std::numbers::pi / 180.0, axis.normalized()).toRotationMatrix();
}

/// #n×3 uniform points in [-1, 1]³ · extent + centre.
inline RowMatrixX3d random_points(int n, std::uint64_t seed, double extent = 1.0, const Vector3& centre = Vector3::Zero()) {
    std::mt19937_64 rng(seed);
    std::uniform_real_distribution<double> u(-1.0, 1.0);
    RowMatrixX3d P(n, 3);
    for (int i = 0; i < n; ++i) P.row(i) = (Vector3(u(rng), u(rng), u(rng)) * extent + centre).transpose();
    return P;
}

/// Key k of a sequence as #N×3 doubles.
inline RowMatrixX3d key(const MorphSequence& s, std::size_t k) {
    const Eigen::Map<const RowMatrixX3f> map(s.keys.data() + 3 * static_cast<std::size_t>(s.vertex_count) * k,
                                             s.vertex_count, 3);
    return map.cast<double>();
}

/// All triangle ids 0..T-1 (the subset argument of the geometry functions).
inline std::vector<int> all_ids(Eigen::Index count) {
    std::vector<int> ids(static_cast<std::size_t>(count));
    for (std::size_t i = 0; i < ids.size(); ++i) ids[i] = static_cast<int>(i);
    return ids;
}

}  // namespace shapeblend::test
