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

/// Squared distance from x to the box (0 inside it): a lower bound of the distance to anything in it.
double squared_distance_to_box(const Vector3& x, const Box& box) {
    return (box.lo - x).cwiseMax(x - box.hi).cwiseMax(0.0).squaredNorm();
}
/// Squared distance between two boxes (0 where they meet).
double squared_distance_between_boxes(const Box& a, const Box& b) {
    return (a.lo - b.hi).cwiseMax(b.lo - a.hi).cwiseMax(0.0).squaredNorm();
}

/// The triangles of the parts that can touch another part: part p's triangles whose boxes, grown by
/// the contact distance, meet the grown box of a part p's box meets (#P lists `near`, the parts each
/// part may touch). Only there can two parts come within that distance. One AABB tree per part over
/// those triangles and one kd-tree over its samples, so that a query meets only the part it asks about
/// (one tree over every part's triangles made each query wade through the triangles of all the parts
/// there: at a contact distance that is large against the parts, hundreds per query).
struct NearSurface {
    std::vector<std::vector<int>> near;                  ///< #P: the parts whose grown boxes meet p's, ascending
    std::vector<Box> grown;                              ///< #P: each part's box grown by the contact distance
    std::vector<Box> tight;                              ///< #P: the box of each part's kept triangles
    std::vector<std::vector<int>> rows;                  ///< #P: the kept triangles of each part, ascending
    std::vector<std::unique_ptr<SurfaceIndex>> surface;  ///< #P: AABB tree over `rows[p]` (null: none kept)
    std::vector<std::unique_ptr<PointIndex>> sample_index;  ///< #P: kd-tree over p's samples
};

NearSurface near_surface(const std::vector<Part>& parts, const std::vector<PartSamples>& samples, const RowMatrixX3d& V,
                         const RowMatrixX3i& T, double distance) {
    const std::size_t P = parts.size();
    NearSurface s;
    s.near.resize(P), s.grown.resize(P), s.tight.resize(P), s.rows.resize(P), s.surface.resize(P), s.sample_index.resize(P);
    for (std::size_t p = 0; p < P; ++p) {
        Box b;
        for (const int t : parts[p].triangles)
            for (int k = 0; k < 3; ++k) b.add(V.row(T(t, k)).transpose());
        s.grown[p] = b.inflated(distance);
    }
    for (std::size_t a = 0; a < P; ++a)  // O(P²) box tests: a few ms for thousands of parts
        for (std::size_t b = a + 1; b < P; ++b)
            if (s.grown[a].meets(s.grown[b])) s.near[a].push_back(static_cast<int>(b)), s.near[b].push_back(static_cast<int>(a));
    for (std::size_t p = 0; p < P; ++p) {
        if (s.near[p].empty()) continue;
        for (const int t : parts[p].triangles) {
            const Box box = box_of(corners_of(V, T, t));
            const Box query = box.inflated(distance);
            if (std::any_of(s.near[p].begin(), s.near[p].end(), [&](int q) { return query.meets(s.grown[q]); }))
                s.rows[p].push_back(t), s.tight[p].add(box.lo), s.tight[p].add(box.hi);
        }
        std::sort(s.rows[p].begin(), s.rows[p].end());
        RowMatrixX3i kept(static_cast<Eigen::Index>(s.rows[p].size()), 3);
        for (std::size_t i = 0; i < s.rows[p].size(); ++i) kept.row(static_cast<Eigen::Index>(i)) = T.row(s.rows[p][i]);
        if (!s.rows[p].empty()) s.surface[p] = std::make_unique<SurfaceIndex>(V, kept, false);
        s.sample_index[p] = std::make_unique<PointIndex>(samples[p].points);
    }
    return s;
}

using Found = std::map<std::pair<int, int>, std::vector<int>>;

/// The paper's point test against the surfaces themselves: sample x of part a is in contact with
/// part b when one of b's triangles comes within `distance` of x (whatever samples b has there).
/// First the triangle of b's sample nearest to x (one exact test decides most contacts), else b's
/// tree: is any of its triangles that close (a traversal that stops at the first).
void sample_contacts(const std::vector<PartSamples>& samples, const RowMatrixX3d& V, const RowMatrixX3i& T,
                     const NearSurface& s, double distance, Found& found) {
    const double d2 = distance * distance, margin = d2 * (1.0 + 1e-9);  // the box bound only skips, never decides
    for (std::size_t a = 0; a < samples.size(); ++a) {
        const RowMatrixX3d& points = samples[a].points;
        for (Eigen::Index i = 0; i < points.rows(); ++i) {
            const Vector3 x = points.row(i).transpose();
            for (const int b : s.near[a]) {
                if (!s.surface[b] || squared_distance_to_box(x, s.tight[b]) >= margin) continue;
                const PointIndex::Hit hit = s.sample_index[b]->nearest(x);
                if (hit.index < 0) continue;
                const Corners c = corners_of(V, T, samples[b].triangles[static_cast<std::size_t>(hit.index)]);
                if ((hit.squared_distance < margin && squared_distance_to_triangle(x, c[0], c[1], c[2]) < d2) ||
                    s.surface[b]->any_within(x, distance))
                    found[{static_cast<int>(a), b}].push_back(static_cast<int>(i));
            }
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
/// triangle (CGAL's exact distance): the triangles of the part with fewer, in runs of 32, ask the
/// other part's tree for its triangles in the run's grown box (most runs get none), and each
/// triangle of a run that got some is tested against those. A touching pair gets, on each side, the
/// sample nearest to the smaller triangle's centroid of its first touching pair (the lowest triangle
/// of the part with fewer, then the lowest of the other).
void surface_contacts(const std::vector<PartSamples>& samples, const RowMatrixX3d& V, const RowMatrixX3i& T,
                      const NearSurface& s, double distance, Found& found) {
    constexpr std::size_t kRun = 32;
    const double d2 = distance * distance, margin = d2 * (1.0 + 1e-9);
    std::vector<int> run, hits;
    std::vector<Box> boxes;
    for (std::size_t a0 = 0; a0 < s.near.size(); ++a0)
        for (const int b0 : s.near[a0]) {
            if (b0 < static_cast<int>(a0) || found.count({static_cast<int>(a0), b0}) || found.count({b0, static_cast<int>(a0)})) continue;
            const bool swap = s.rows[a0].size() > s.rows[static_cast<std::size_t>(b0)].size();
            const int a = swap ? b0 : static_cast<int>(a0), b = swap ? static_cast<int>(a0) : b0;
            if (!s.surface[b]) continue;
            const std::vector<int>& rows_a = s.rows[static_cast<std::size_t>(a)];
            const std::vector<int>& rows_b = s.rows[static_cast<std::size_t>(b)];
            bool touching = false;
            for (std::size_t first = 0; first < rows_a.size() && !touching; first += kRun) {
                run.clear(), boxes.clear();
                Box run_box;
                for (std::size_t k = first; k < std::min(first + kRun, rows_a.size()); ++k) {
                    const Box box = box_of(corners_of(V, T, rows_a[k]));
                    if (squared_distance_between_boxes(box, s.tight[b]) >= margin) continue;
                    run.push_back(rows_a[k]), boxes.push_back(box.inflated(distance));
                    run_box.add(box.lo), run_box.add(box.hi);
                }
                if (run.empty()) continue;
                const Box query = run_box.inflated(distance);
                hits.clear();
                s.surface[b]->triangles_in_box(query.lo, query.hi, hits);
                if (hits.empty()) continue;
                std::sort(hits.begin(), hits.end());
                for (std::size_t k = 0; k < run.size() && !touching; ++k) {
                    const Corners ca = corners_of(V, T, run[k]);
                    for (const int h : hits) {
                        const Corners cb = corners_of(V, T, rows_b[static_cast<std::size_t>(h)]);
                        if (!boxes[k].meets(box_of(cb)) || squared_distance_between_triangles(ca, cb) >= d2) continue;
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
    const NearSurface near = near_surface(parts, samples, vertices, triangles, distance);
    Found found;
    sample_contacts(samples, vertices, triangles, near, distance, found);
    surface_contacts(samples, vertices, triangles, near, distance, found);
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
