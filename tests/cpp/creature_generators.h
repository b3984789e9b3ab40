#pragma once
/// Closed genus-0 test creatures for the correspondence tests: a star-shaped body with limbs (an ellipsoid whose
/// radius grows by a Gaussian bump along each limb's direction), remeshed by CGAL's isotropic remeshing into
/// triangulations of different density, and re-posed by bending limbs about a knee. The ground truth of a re-posed,
/// remeshed copy is exact: a vertex's position before the bend lies on the original surface (remeshing projects
/// onto it) and its bent position is where that point went.
#include <CGAL/Polygon_mesh_processing/remesh.h>
#include <CGAL/Simple_cartesian.h>
#include <CGAL/Surface_mesh.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <map>
#include <utility>
#include <vector>

#include "generators.h"

namespace shapeblend::test {

/// The icosahedron subdivided `levels` times (20·4^levels triangles, outward), vertices on the unit sphere.
inline TriMesh icosphere(int levels) {
    const double g = (1.0 + std::sqrt(5.0)) / 2.0;
    std::vector<Vector3> p{{-1, g, 0}, {1, g, 0}, {-1, -g, 0}, {1, -g, 0}, {0, -1, g}, {0, 1, g},
                           {0, -1, -g}, {0, 1, -g}, {g, 0, -1}, {g, 0, 1}, {-g, 0, -1}, {-g, 0, 1}};
    for (Vector3& q : p) q.normalize();
    std::vector<std::array<int, 3>> t{{0, 11, 5}, {0, 5, 1},  {0, 1, 7},   {0, 7, 10}, {0, 10, 11}, {1, 5, 9}, {5, 11, 4},
                                      {11, 10, 2}, {10, 7, 6}, {7, 1, 8},  {3, 9, 4},  {3, 4, 2},   {3, 2, 6}, {3, 6, 8},
                                      {3, 8, 9},  {4, 9, 5},  {2, 4, 11}, {6, 2, 10}, {8, 6, 7},   {9, 8, 1}};
    for (int level = 0; level < levels; ++level) {
        std::map<std::pair<int, int>, int> middle;
        const auto mid = [&](int a, int b) {
            const auto key = std::minmax(a, b);
            const auto it = middle.find(key);
            if (it != middle.end()) return it->second;
            p.push_back((p[static_cast<std::size_t>(a)] + p[static_cast<std::size_t>(b)]).normalized());
            return middle[key] = static_cast<int>(p.size()) - 1;
        };
        std::vector<std::array<int, 3>> next;
        for (const auto& [a, b, c] : t) {
            const int ab = mid(a, b), bc = mid(b, c), ca = mid(c, a);
            next.push_back({a, ab, ca}), next.push_back({b, bc, ab}), next.push_back({c, ca, bc}), next.push_back({ab, bc, ca});
        }
        t.swap(next);
    }
    return from_lists(p, t);
}

/// One limb: a Gaussian bump of the radius along `direction` (unit), `length` high and `width` radians wide; it
/// bends about `axis` at its knee, `knee` of the way out.
struct Limb {
    Vector3 direction;
    double length = 0.8;
    double width = 0.22;
    Vector3 axis = Vector3::UnitY();
    double knee = 0.35;
};

/// A four-legged creature with a head and a tail, body along x, up +z.
inline std::vector<Limb> quadruped() {
    const auto limb = [](Vector3 d, double length, double width, Vector3 axis) {
        return Limb{d.normalized(), length, width, axis.normalized(), 0.35};
    };
    return {limb({0.6, 0.5, -0.62}, 0.9, 0.2, {0, 1, 0}),   limb({0.6, -0.5, -0.62}, 0.9, 0.2, {0, 1, 0}),
            limb({-0.6, 0.5, -0.62}, 0.9, 0.2, {0, 1, 0}),  limb({-0.6, -0.5, -0.62}, 0.9, 0.2, {0, 1, 0}),
            limb({0.8, 0.0, 0.6}, 0.7, 0.3, {0, 1, 0}),     limb({-0.9, 0.0, 0.3}, 1.0, 0.14, {0, 1, 0})};
}

/// The body's radius along unit direction u: an ellipsoid (1.2, 0.7, 0.6) plus the limbs' bumps.
inline double creature_radius(const Vector3& u, const std::vector<Limb>& limbs) {
    const Vector3 r(1.2, 0.7, 0.6);
    double rho = 1.0 / std::sqrt((u.array() / r.array()).square().sum());
    for (const Limb& l : limbs) {
        const double theta = std::acos(std::clamp(u.dot(l.direction), -1.0, 1.0));
        rho += l.length * std::exp(-(theta / l.width) * (theta / l.width));
    }
    return rho;
}

/// The creature on an icosphere of `levels` subdivisions turned by `turn` (each vertex pushed out to
/// creature_radius), so two calls with different levels or turns sample the surface at different points.
inline TriMesh creature(const std::vector<Limb>& limbs, int levels, const Matrix3& turn = Matrix3::Identity()) {
    TriMesh m = icosphere(levels);
    for (Eigen::Index v = 0; v < m.V.rows(); ++v) {
        const Vector3 u = turn * m.V.row(v).transpose();
        m.V.row(v) = (u * creature_radius(u, limbs)).transpose();
    }
    return m;
}

/// CGAL::Polygon_mesh_processing::isotropic_remeshing towards `edge_length` (`iterations` rounds; vertices are
/// projected back onto the input surface): the same surface, another triangulation.
inline TriMesh isotropic_remesh(const TriMesh& in, double edge_length, int iterations = 3) {
    using K = CGAL::Simple_cartesian<double>;
    using Mesh = CGAL::Surface_mesh<K::Point_3>;
    Mesh mesh;
    std::vector<Mesh::Vertex_index> ids;
    for (Eigen::Index v = 0; v < in.V.rows(); ++v) ids.push_back(mesh.add_vertex(K::Point_3(in.V(v, 0), in.V(v, 1), in.V(v, 2))));
    for (Eigen::Index t = 0; t < in.T.rows(); ++t)
        mesh.add_face(ids[static_cast<std::size_t>(in.T(t, 0))], ids[static_cast<std::size_t>(in.T(t, 1))],
                      ids[static_cast<std::size_t>(in.T(t, 2))]);
    CGAL::Polygon_mesh_processing::isotropic_remeshing(faces(mesh), edge_length, mesh,
                                                       CGAL::parameters::number_of_iterations(iterations));
    mesh.collect_garbage();
    TriMesh out;
    out.V.resize(static_cast<Eigen::Index>(mesh.number_of_vertices()), 3);
    for (const auto v : mesh.vertices()) {
        const K::Point_3& q = mesh.point(v);
        out.V.row(static_cast<Eigen::Index>(v.idx())) << q.x(), q.y(), q.z();
    }
    out.T.resize(static_cast<Eigen::Index>(mesh.number_of_faces()), 3);
    for (const auto f : mesh.faces()) {
        int k = 0;
        for (const auto v : vertices_around_face(mesh.halfedge(f), mesh)) out.T(static_cast<Eigen::Index>(f.idx()), k++) = static_cast<int>(v.idx());
    }
    return out;
}

/// Re-posed positions: every limb bent by `degrees` about its axis through its knee, the rotation growing smoothly
/// (smoothstep) over 0.3 of the limb's length past the knee, so the body and the other limbs stay put.
inline RowMatrixX3d bend_limbs(const RowMatrixX3d& V, const std::vector<Limb>& limbs, double degrees) {
    RowMatrixX3d out = V;
    for (const Limb& l : limbs) {
        const Vector3 knee = l.direction * (creature_radius(l.direction, {}) + l.knee * l.length);
        for (Eigen::Index v = 0; v < out.rows(); ++v) {
            const Vector3 x = out.row(v).transpose();
            const double t = std::clamp((x - knee).dot(l.direction) / (0.3 * l.length), 0.0, 1.0);
            if (t <= 0.0) continue;
            const double s = t * t * (3.0 - 2.0 * t);
            out.row(v) = (knee + rotation_deg(degrees * s, l.axis) * (x - knee)).transpose();
        }
    }
    return out;
}

}  // namespace shapeblend::test
