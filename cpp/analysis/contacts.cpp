#include "analysis/contacts.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <memory>
#include <string>

#include "core/errors.h"
#include "core/spatial.h"

namespace shapeblend {
namespace {

/// An axis-aligned box.
struct Box {
    Vector3 lo = Vector3::Constant(std::numeric_limits<double>::infinity());
    Vector3 hi = Vector3::Constant(-std::numeric_limits<double>::infinity());
    void add(const Vector3& p) { lo = lo.cwiseMin(p), hi = hi.cwiseMax(p); }
    Box inflated(double r) const { return {(lo.array() - r).matrix(), (hi.array() + r).matrix()}; }
    bool meets(const Box& o) const { return (lo.array() <= o.hi.array()).all() && (o.lo.array() <= hi.array()).all(); }
};

using Corners = std::array<Vector3, 3>;
Corners corners_of(const RowMatrixX3d& V, const RowMatrixX3i& T, int t) {
    return {V.row(T(t, 0)).transpose(), V.row(T(t, 1)).transpose(), V.row(T(t, 2)).transpose()};
}
Box box_of(const Corners& c) {
    Box b;
    for (const Vector3& p : c) b.add(p);
    return b;
}

/// The triangles of the parts that can touch another part, in one AABB tree: part p's triangles
/// whose boxes, grown by the contact distance, meet the grown box of a part p's box meets (#P lists
/// `near`, the parts each part may touch). Only there can two parts come within that distance.
struct NearSurface {
    std::vector<std::vector<int>> near;  ///< #P: the parts whose grown boxes meet p's, ascending
    std::vector<Box> grown;              ///< #P: each part's box grown by the contact distance
    std::vector<int> begin;              ///< #P+1: part p owns rows [begin[p], begin[p+1]) of `triangles`
    RowMatrixX3i triangles;              ///< #T'×3: the kept triangles
    std::vector<int> part;               ///< #T': the part of each kept triangle
    std::unique_ptr<SurfaceIndex> index;
};

NearSurface near_surface(const std::vector<Part>& parts, const RowMatrixX3d& V, const RowMatrixX3i& T, double distance) {
    const std::size_t P = parts.size();
    NearSurface s;
    s.near.resize(P);
    s.grown.resize(P);
    for (std::size_t p = 0; p < P; ++p) {
        Box b;
        for (const int t : parts[p].triangles)
            for (int k = 0; k < 3; ++k) b.add(V.row(T(t, k)).transpose());
        s.grown[p] = b.inflated(distance);
    }
    for (std::size_t a = 0; a < P; ++a)  // O(P²) box tests: a few ms for thousands of parts
        for (std::size_t b = a + 1; b < P; ++b)
            if (s.grown[a].meets(s.grown[b])) s.near[a].push_back(static_cast<int>(b)), s.near[b].push_back(static_cast<int>(a));
    std::vector<int> rows;
    s.begin.assign(P + 1, 0);
    for (std::size_t p = 0; p < P; ++p) {
        if (!s.near[p].empty())
            for (const int t : parts[p].triangles) {
                const Box box = box_of(corners_of(V, T, t)).inflated(distance);
                if (std::any_of(s.near[p].begin(), s.near[p].end(), [&](int q) { return box.meets(s.grown[q]); }))
                    rows.push_back(t), s.part.push_back(static_cast<int>(p));
            }
        s.begin[p + 1] = static_cast<int>(rows.size());
    }
    s.triangles.resize(static_cast<Eigen::Index>(rows.size()), 3);
    for (std::size_t i = 0; i < rows.size(); ++i) s.triangles.row(static_cast<Eigen::Index>(i)) = T.row(rows[i]);
    s.index = std::make_unique<SurfaceIndex>(V, s.triangles, false);
    return s;
}

using Found = std::map<std::pair<int, int>, std::vector<int>>;

/// The paper's point test against the surfaces themselves: sample x of part a is in contact with
/// part b when one of b's triangles comes within `distance` of x (whatever samples b has there).
void sample_contacts(const std::vector<PartSamples>& samples, const RowMatrixX3d& V, const NearSurface& s,
                     double distance, Found& found) {
    std::vector<int> box, touched;
    for (std::size_t a = 0; a < samples.size(); ++a) {
        if (s.near[a].empty()) continue;
        const RowMatrixX3d& points = samples[a].points;
        for (Eigen::Index i = 0; i < points.rows(); ++i) {
            const Vector3 x = points.row(i).transpose();
            Box query;
            query.add(x);
            query = query.inflated(distance);
            if (std::none_of(s.near[a].begin(), s.near[a].end(), [&](int q) { return query.meets(s.grown[q]); })) continue;
            box.clear(), touched.clear();
            s.index->triangles_in_box(query.lo, query.hi, box);
            for (const int k : box) {
                const int b = s.part[static_cast<std::size_t>(k)];
                if (b == static_cast<int>(a) || std::find(touched.begin(), touched.end(), b) != touched.end()) continue;
                const Corners c = corners_of(V, s.triangles, k);
                if (squared_distance_to_triangle(x, c[0], c[1], c[2]) < distance * distance) touched.push_back(b);
            }
            for (const int b : touched) found[{static_cast<int>(a), b}].push_back(static_cast<int>(i));
        }
    }
}

/// The sample of `part` nearest to x.
int nearest_sample(const PartSamples& part, const Vector3& x) {
    Eigen::Index best = 0;
    (part.points.rowwise() - x.transpose()).rowwise().squaredNorm().minCoeff(&best);
    return static_cast<int>(best);
}

/// Beyond the paper's point test: parts whose triangles come within `distance` of each other where
/// no sample of either does (a finely tessellated part on a coarse one, a tangent sphere, an edge on a
/// face). Every pair of parts that may touch and has no contact yet is tested triangle against
/// triangle (CGAL's exact distance, the fewer triangles queried against the tree); a touching pair
/// gets, on each side, the sample nearest to the smaller of the two touching triangles' centroids.
void surface_contacts(const std::vector<PartSamples>& samples, const RowMatrixX3d& V, const NearSurface& s,
                      double distance, Found& found) {
    std::vector<int> box;
    for (std::size_t a0 = 0; a0 < s.near.size(); ++a0)
        for (const int b0 : s.near[a0]) {
            if (b0 < static_cast<int>(a0) || found.count({static_cast<int>(a0), b0}) || found.count({b0, static_cast<int>(a0)})) continue;
            const bool swap = s.begin[a0 + 1] - s.begin[a0] > s.begin[b0 + 1] - s.begin[b0];
            const int a = swap ? b0 : static_cast<int>(a0), b = swap ? static_cast<int>(a0) : b0;
            bool touching = false;
            for (int k = s.begin[a]; k < s.begin[a + 1] && !touching; ++k) {
                const Corners ca = corners_of(V, s.triangles, k);
                const Box query = box_of(ca).inflated(distance);
                if (!query.meets(s.grown[b])) continue;
                box.clear();
                s.index->triangles_in_box(query.lo, query.hi, box);
                for (const int m : box) {
                    if (s.part[static_cast<std::size_t>(m)] != b) continue;
                    const Corners cb = corners_of(V, s.triangles, m);
                    if (squared_distance_between_triangles(ca, cb) >= distance * distance) continue;
                    const auto area = [](const Corners& c) { return (c[1] - c[0]).cross(c[2] - c[0]).squaredNorm(); };
                    const Corners& small = area(ca) < area(cb) ? ca : cb;
                    const Vector3 where = (small[0] + small[1] + small[2]) / 3.0;
                    found[{a, b}].push_back(nearest_sample(samples[static_cast<std::size_t>(a)], where));
                    found[{b, a}].push_back(nearest_sample(samples[static_cast<std::size_t>(b)], where));
                    touching = true;
                    break;
                }
            }
        }
}

}  // namespace

std::vector<Contact> find_contacts(const std::vector<Part>& parts, const std::vector<PartSamples>& samples,
                                   const RowMatrixX3d& vertices, const RowMatrixX3i& triangles, double diagonal,
                                   const ContactOptions& options) {
    if (!(options.relative_distance > 0.0) || !std::isfinite(options.relative_distance))
        throw InvalidInput("the contact distance must be a positive fraction of the diagonal, e.g. 0.001");
    if (parts.size() != samples.size())
        throw InvalidInput("find_contacts: " + std::to_string(parts.size()) + " parts but " + std::to_string(samples.size()) +
                           " sampled parts");
    const double distance = options.relative_distance * diagonal;
    const NearSurface near = near_surface(parts, vertices, triangles, distance);
    Found found;
    sample_contacts(samples, vertices, near, distance, found);
    surface_contacts(samples, vertices, near, distance, found);
    std::vector<Contact> contacts;
    for (auto& [key, list] : found) contacts.push_back({key.first, key.second, std::move(list)});
    return contacts;
}

std::vector<std::vector<int>> contact_adjacency(const std::vector<Contact>& contacts, int part_count) {
    std::vector<std::vector<int>> adjacency(static_cast<std::size_t>(part_count));
    for (const Contact& c : contacts) {
        adjacency[c.part_a].push_back(c.part_b);
        adjacency[c.part_b].push_back(c.part_a);
    }
    for (auto& list : adjacency) {
        std::sort(list.begin(), list.end());
        list.erase(std::unique(list.begin(), list.end()), list.end());
    }
    return adjacency;
}

}  // namespace shapeblend
