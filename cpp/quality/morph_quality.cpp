#include "quality/morph_quality.h"

#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/box_intersection_d.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>
#include <random>
#include <string>

#include "core/disjoint_sets.h"
#include "core/errors.h"
#include "core/geometry.h"
#include "core/random.h"
#include "core/spatial.h"

namespace shapeblend {
namespace {

using Kernel = CGAL::Exact_predicates_inexact_constructions_kernel;
using Point = Kernel::Point_3;
using Segment = Kernel::Segment_3;
using Triangle = Kernel::Triangle_3;

/// A triangle's bounding box; its id is the triangle's row (unique, unlike CGAL's global counter of
/// ID_EXPLICIT, which is not thread-safe).
struct TriangleBox : CGAL::Box_intersection_d::Box_d<double, 3, CGAL::Box_intersection_d::ID_NONE> {
    using Base = CGAL::Box_intersection_d::Box_d<double, 3, CGAL::Box_intersection_d::ID_NONE>;
    int triangle = -1;
    TriangleBox(const CGAL::Bbox_3& box, int t) : Base(box), triangle(t) {}
    std::size_t id() const { return static_cast<std::size_t>(triangle); }
};

/// Boxes below which box_intersection_d scans instead of splitting further (CGAL's default is 10;
/// PMP::self_intersections uses 2000, which measured 2x faster here on a 1 M-triangle mesh).
constexpr std::ptrdiff_t kBoxCutoff = 2000;

/// Per vertex the smallest vertex index at exactly the same position: triangles of one piece that meet at
/// such copies (a seam) share them, and a triangle through two of them is collapsed.
std::vector<int> weld_equal_positions(const RowMatrixX3d& V) {
    std::vector<int> order(static_cast<std::size_t>(V.rows()));
    std::iota(order.begin(), order.end(), 0);
    const auto less = [&V](int a, int b) {
        for (int k = 0; k < 3; ++k)
            if (V(a, k) != V(b, k)) return V(a, k) < V(b, k);
        return a < b;
    };
    std::sort(order.begin(), order.end(), less);
    std::vector<int> representative(order.size());
    for (std::size_t i = 0; i < order.size(); ++i) {
        const bool same = i > 0 && V.row(order[i]) == V.row(order[i - 1]);
        representative[order[i]] = same ? representative[order[i - 1]] : order[i];
    }
    return representative;
}

/// The welded corners of every triangle and whether it is visible (distinct corners, not collinear).
struct WeldedTriangles {
    RowMatrixX3i corners;          ///< #T×3 welded vertex ids
    std::vector<char> visible;     ///< #T
    std::vector<int> visible_ids;  ///< rows of the visible triangles, ascending
};

Point point(const RowMatrixX3d& V, int v) { return {V(v, 0), V(v, 1), V(v, 2)}; }

WeldedTriangles weld(const RowMatrixX3d& V, const RowMatrixX3i& T) {
    const std::vector<int> representative = weld_equal_positions(V);
    WeldedTriangles w;
    w.corners.resize(T.rows(), 3);
    w.visible.assign(static_cast<std::size_t>(T.rows()), 0);
    for (Eigen::Index t = 0; t < T.rows(); ++t) {
        for (int k = 0; k < 3; ++k) w.corners(t, k) = representative[T(t, k)];
        const int a = w.corners(t, 0), b = w.corners(t, 1), c = w.corners(t, 2);
        if (a == b || b == c || a == c || CGAL::collinear(point(V, a), point(V, b), point(V, c))) continue;
        w.visible[t] = 1;
        w.visible_ids.push_back(static_cast<int>(t));
    }
    return w;
}

/// Connected pieces of the visible triangles: triangles sharing a vertex (by index: parts that merely touch
/// stay apart) and a label are joined. Returns #T piece ids (−1 for invisible triangles) and the count.
std::vector<int> connected_pieces(const RowMatrixX3i& T, const WeldedTriangles& w, int vertex_count,
                                  std::span<const int> labels, int& count) {
    // incident visible triangles per vertex (counting sort)
    std::vector<int> start(static_cast<std::size_t>(vertex_count) + 1, 0);
    for (const int t : w.visible_ids)
        for (int k = 0; k < 3; ++k) ++start[T(t, k) + 1];
    std::partial_sum(start.begin(), start.end(), start.begin());
    std::vector<int> incident(static_cast<std::size_t>(start.back())), fill(start.begin(), start.end() - 1);
    for (const int t : w.visible_ids)
        for (int k = 0; k < 3; ++k) incident[fill[T(t, k)]++] = t;
    DisjointSets sets(static_cast<std::size_t>(w.corners.rows()));
    const auto label = [&](int t) { return labels.empty() ? 0 : labels[t]; };
    for (int v = 0; v < vertex_count; ++v)
        for (int i = start[v]; i < start[v + 1]; ++i)
            for (int j = start[v]; j < i; ++j)  // join with the first earlier one of the same label
                if (label(incident[j]) == label(incident[i])) {
                    sets.unite(incident[i], incident[j]);
                    break;
                }
    std::vector<int> piece(static_cast<std::size_t>(w.corners.rows()), -1), id_of_root(piece.size(), -1);
    count = 0;
    for (const int t : w.visible_ids) {
        int& id = id_of_root[sets.find(t)];
        if (id < 0) id = count++;
        piece[t] = id;
    }
    return piece;
}

/// Whether triangles s and t (welded corners, visible) cut each other beyond what they share.
bool triangles_cut(const RowMatrixX3d& V, const WeldedTriangles& w, int s, int t) {
    const int a[3] = {w.corners(s, 0), w.corners(s, 1), w.corners(s, 2)};
    const int b[3] = {w.corners(t, 0), w.corners(t, 1), w.corners(t, 2)};
    int shared = 0, ia = -1, ib = -1;  // the number of shared vertices and the position of one in each
    int unshared_a = -1, unshared_b = -1;
    for (int i = 0; i < 3; ++i) {
        bool found = false;
        for (int j = 0; j < 3; ++j)
            if (a[i] == b[j]) {
                found = true;
                ++shared, ia = i, ib = j;
            }
        if (!found) unshared_a = i;
    }
    for (int j = 0; j < 3; ++j)
        if (b[j] != a[0] && b[j] != a[1] && b[j] != a[2]) unshared_b = j;
    const Triangle ta(point(V, a[0]), point(V, a[1]), point(V, a[2]));
    const Triangle tb(point(V, b[0]), point(V, b[1]), point(V, b[2]));
    if (shared == 0) return CGAL::do_intersect(ta, tb);
    if (shared == 3) return false;  // the same triangle twice: coincident, not cutting
    if (shared == 2) {
        // a shared edge (p, q): they overlap when the four points are coplanar and the two free corners lie
        // on the same side of the edge (CGAL's self_intersections rule)
        const Point p = point(V, a[(unshared_a + 1) % 3]), q = point(V, a[(unshared_a + 2) % 3]);
        const Point r = point(V, a[unshared_a]), u = point(V, b[unshared_b]);
        return CGAL::coplanar(p, q, r, u) && CGAL::coplanar_orientation(p, q, r, u) == CGAL::POSITIVE;
    }
    // one shared vertex: the edge opposite it in one triangle meets the other triangle
    const Segment opposite_a(point(V, a[(ia + 1) % 3]), point(V, a[(ia + 2) % 3]));
    const Segment opposite_b(point(V, b[(ib + 1) % 3]), point(V, b[(ib + 2) % 3]));
    return CGAL::do_intersect(ta, opposite_b) || CGAL::do_intersect(tb, opposite_a);
}

CGAL::Bbox_3 triangle_box(const RowMatrixX3d& V, const RowMatrixX3i& T, int t, double inflate = 0.0) {
    double lo[3], hi[3];
    for (int k = 0; k < 3; ++k) {
        lo[k] = std::min({V(T(t, 0), k), V(T(t, 1), k), V(T(t, 2), k)}) - inflate;
        hi[k] = std::max({V(T(t, 0), k), V(T(t, 1), k), V(T(t, 2), k)}) + inflate;
    }
    return {lo[0], lo[1], lo[2], hi[0], hi[1], hi[2]};
}

/// Triangles of each piece (CSR over the visible triangles).
struct PieceTriangles {
    std::vector<int> start, triangles;
    std::span<const int> of(int p) const { return {triangles.data() + start[p], triangles.data() + start[p + 1]}; }
};

PieceTriangles group_by_piece(const std::vector<int>& piece, const std::vector<int>& visible_ids, int count) {
    PieceTriangles g;
    g.start.assign(static_cast<std::size_t>(count) + 1, 0);
    for (const int t : visible_ids) ++g.start[piece[t] + 1];
    std::partial_sum(g.start.begin(), g.start.end(), g.start.begin());
    g.triangles.resize(visible_ids.size());
    std::vector<int> fill(g.start.begin(), g.start.end() - 1);
    for (const int t : visible_ids) g.triangles[fill[piece[t]]++] = t;
    return g;
}

/// Marks the visible triangles that cut another triangle of their own piece.
void find_self_intersections(const RowMatrixX3d& V, const WeldedTriangles& w, const PieceTriangles& pieces,
                             std::vector<std::uint8_t>& intersecting) {
    std::vector<TriangleBox> boxes;
    for (std::size_t p = 0; p + 1 < pieces.start.size(); ++p) {
        const auto triangles = pieces.of(static_cast<int>(p));
        if (triangles.size() < 2) continue;
        boxes.clear();
        for (const int t : triangles) boxes.emplace_back(triangle_box(V, w.corners, t), t);
        CGAL::box_self_intersection_d(boxes.begin(), boxes.end(), [&](const TriangleBox& a, const TriangleBox& b) {
            std::uint8_t& fa = intersecting[a.triangle];
            std::uint8_t& fb = intersecting[b.triangle];
            if (fa && fb) return;  // both counted already
            if (triangles_cut(V, w, a.triangle, b.triangle)) fa = fb = 1;
        }, kBoxCutoff);
    }
}

struct Found {};  ///< thrown out of box_intersection_d once two pieces are known to be close

/// Whether two pieces come within `distance` of each other (exact triangle-triangle distances of the
/// triangles near the other piece's box).
bool pieces_within(const RowMatrixX3d& V, const RowMatrixX3i& T, std::span<const int> p, const CGAL::Bbox_3& box_p,
                   std::span<const int> q, const CGAL::Bbox_3& box_q, double distance) {
    const auto near = [&](std::span<const int> triangles, const CGAL::Bbox_3& other, double inflate) {
        std::vector<TriangleBox> boxes;
        for (const int t : triangles) {
            const CGAL::Bbox_3 b = triangle_box(V, T, t, inflate);
            if (CGAL::do_overlap(b, other)) boxes.emplace_back(b, t);
        }
        return boxes;
    };
    const CGAL::Bbox_3 grown_p(box_p.xmin() - distance, box_p.ymin() - distance, box_p.zmin() - distance,
                               box_p.xmax() + distance, box_p.ymax() + distance, box_p.zmax() + distance);
    std::vector<TriangleBox> near_p = near(p, box_q, distance), near_q = near(q, grown_p, 0.0);
    if (near_p.empty() || near_q.empty()) return false;
    const double squared = distance * distance;
    const auto triangle = [&](int t) { return Triangle(point(V, T(t, 0)), point(V, T(t, 1)), point(V, T(t, 2))); };
    try {
        CGAL::box_intersection_d(near_p.begin(), near_p.end(), near_q.begin(), near_q.end(),
                                 [&](const TriangleBox& a, const TriangleBox& b) {
                                     if (CGAL::squared_distance(triangle(a.triangle), triangle(b.triangle)) <= squared)
                                         throw Found{};
                                 });
    } catch (const Found&) {
        return true;
    }
    return false;
}

/// Clusters: pieces united when within `distance`; returns #pieces cluster ids and sets `count`.
std::vector<int> cluster_pieces(const RowMatrixX3d& V, const WeldedTriangles& w, const PieceTriangles& pieces,
                                double distance, int& count) {
    const int P = static_cast<int>(pieces.start.size()) - 1;
    std::vector<CGAL::Bbox_3> box(static_cast<std::size_t>(P));
    std::vector<TriangleBox> grown;
    for (int p = 0; p < P; ++p) {
        for (const int t : pieces.of(p)) box[p] += triangle_box(V, w.corners, t);
        const CGAL::Bbox_3& b = box[p];
        grown.emplace_back(CGAL::Bbox_3(b.xmin() - distance, b.ymin() - distance, b.zmin() - distance,
                                        b.xmax() + distance, b.ymax() + distance, b.zmax() + distance), p);
    }
    std::vector<std::pair<int, int>> candidates;  // pieces whose grown boxes overlap
    CGAL::box_self_intersection_d(grown.begin(), grown.end(), [&](const TriangleBox& a, const TriangleBox& b) {
        candidates.emplace_back(std::min(a.triangle, b.triangle), std::max(a.triangle, b.triangle));
    });
    std::sort(candidates.begin(), candidates.end());  // deterministic order
    DisjointSets sets(static_cast<std::size_t>(P));
    for (const auto& [p, q] : candidates)
        if (sets.find(p) != sets.find(q) && pieces_within(V, w.corners, pieces.of(p), box[p], pieces.of(q), box[q], distance))
            sets.unite(p, q);
    std::vector<int> cluster(static_cast<std::size_t>(P)), id_of_root(static_cast<std::size_t>(P), -1);
    count = 0;
    for (int p = 0; p < P; ++p) {
        int& id = id_of_root[sets.find(p)];
        if (id < 0) id = count++;
        cluster[p] = id;
    }
    return cluster;
}

void check_state(const RowMatrixX3d& V, const RowMatrixX3i& T, std::span<const int> labels, const char* what) {
    for (Eigen::Index v = 0; v < V.rows(); ++v)
        if (!V.row(v).allFinite())
            throw InvalidInput(std::string(what) + ": vertex " + std::to_string(v) +
                               " is not finite; measure states with finite positions only");
    for (Eigen::Index t = 0; t < T.rows(); ++t)
        for (int k = 0; k < 3; ++k)
            if (T(t, k) < 0 || T(t, k) >= V.rows())
                throw InvalidInput(std::string(what) + ": triangle " + std::to_string(t) + " uses vertex " +
                                   std::to_string(T(t, k)) + ", outside [0, " + std::to_string(V.rows()) + ")");
    if (!labels.empty() && static_cast<Eigen::Index>(labels.size()) != T.rows())
        throw InvalidInput(std::string(what) + ": got " + std::to_string(labels.size()) + " labels for " +
                           std::to_string(T.rows()) + " triangles; give one per triangle or none");
}

}  // namespace

StateQuality measure_state(const RowMatrixX3d& V, const RowMatrixX3i& T, std::span<const int> labels,
                           const StateQualityOptions& options) {
    check_state(V, T, labels, "measure_state");
    if (!(options.cluster_distance >= 0.0) || !std::isfinite(options.cluster_distance))
        throw InvalidInput("cluster_distance must be a finite fraction >= 0 of the diagonal, got " +
                           std::to_string(options.cluster_distance));
    StateQuality q;
    q.triangles = static_cast<int>(T.rows());
    q.intersecting.assign(static_cast<std::size_t>(T.rows()), 0);
    q.cluster.assign(static_cast<std::size_t>(T.rows()), -1);
    const WeldedTriangles w = weld(V, T);
    q.visible_triangles = static_cast<int>(w.visible_ids.size());
    if (w.visible_ids.empty()) return q;

    const SurfaceExtent extent = surface_extent(V, w.corners, w.visible_ids);  // the engine's size (core/geometry.h)
    q.area = extent.area;
    q.centre = extent.centre;
    q.size = extent.size;
    Vector3 lo = Vector3::Constant(std::numeric_limits<double>::infinity()), hi = -lo;
    for (const int t : w.visible_ids)
        for (int k = 0; k < 3; ++k) lo = lo.cwiseMin(V.row(w.corners(t, k)).transpose()), hi = hi.cwiseMax(V.row(w.corners(t, k)).transpose());
    q.diagonal = (hi - lo).norm();

    const std::vector<int> piece = connected_pieces(T, w, static_cast<int>(V.rows()), labels, q.pieces);
    const PieceTriangles by_piece = group_by_piece(piece, w.visible_ids, q.pieces);
    find_self_intersections(V, w, by_piece, q.intersecting);
    q.intersecting_triangles = static_cast<int>(std::count(q.intersecting.begin(), q.intersecting.end(), 1));
    q.self_intersection = static_cast<double>(q.intersecting_triangles) / q.visible_triangles;

    const std::vector<int> cluster_of_piece = cluster_pieces(V, w, by_piece, options.cluster_distance * q.diagonal, q.clusters);
    for (const int t : w.visible_ids) q.cluster[t] = cluster_of_piece[piece[t]];
    return q;
}

namespace {

/// The corners of the visible triangles (subsampled to at most max_corners) and `samples` area-weighted
/// points on them: the points whose distances to the other side make the one-sided Hausdorff distance.
RowMatrixX3d probe_points(const RowMatrixX3d& V, const WeldedTriangles& w, const HausdorffOptions& options) {
    std::vector<int> corners;
    std::vector<char> seen(static_cast<std::size_t>(V.rows()), 0);
    for (const int t : w.visible_ids)
        for (int k = 0; k < 3; ++k)
            if (!seen[w.corners(t, k)]) seen[w.corners(t, k)] = 1, corners.push_back(w.corners(t, k));
    if (static_cast<int>(corners.size()) > options.max_corners) {
        std::mt19937_64 rng(options.seed);  // a Fisher-Yates shuffle by core/random.h: the same corners everywhere
        for (std::size_t i = corners.size() - 1; i > 0; --i) std::swap(corners[i], corners[static_cast<std::size_t>(uniform_index(rng, i + 1))]);
        corners.resize(static_cast<std::size_t>(options.max_corners));
    }
    const RowMatrixX3d samples = options.samples > 0
                                     ? sample_surface(V, w.corners, w.visible_ids, options.samples, options.seed)
                                     : RowMatrixX3d(0, 3);
    RowMatrixX3d points(static_cast<Eigen::Index>(corners.size()) + samples.rows(), 3);
    for (std::size_t i = 0; i < corners.size(); ++i) points.row(static_cast<Eigen::Index>(i)) = V.row(corners[i]);
    points.bottomRows(samples.rows()) = samples;
    return points;
}

RowMatrixX3i visible_rows(const WeldedTriangles& w) {
    RowMatrixX3i rows(static_cast<Eigen::Index>(w.visible_ids.size()), 3);
    for (std::size_t i = 0; i < w.visible_ids.size(); ++i) rows.row(static_cast<Eigen::Index>(i)) = w.corners.row(w.visible_ids[i]);
    return rows;
}

double one_sided(const RowMatrixX3d& points, const SurfaceIndex& surface) {
    double largest = 0.0;
    for (Eigen::Index i = 0; i < points.rows(); ++i) largest = std::max(largest, surface.squared_distance(points.row(i)));
    return std::sqrt(largest);
}

}  // namespace

double hausdorff_distance(const RowMatrixX3d& Va, const RowMatrixX3i& Ta, const RowMatrixX3d& Vb, const RowMatrixX3i& Tb,
                          const HausdorffOptions& options) {
    check_state(Va, Ta, {}, "hausdorff_distance (first state)");
    check_state(Vb, Tb, {}, "hausdorff_distance (second state)");
    if (options.samples < 0 || options.max_corners < 1)
        throw InvalidInput("hausdorff_distance: samples must be >= 0 and max_corners >= 1, got " +
                           std::to_string(options.samples) + " and " + std::to_string(options.max_corners));
    const WeldedTriangles a = weld(Va, Ta), b = weld(Vb, Tb);
    if (a.visible_ids.empty() || b.visible_ids.empty())
        return a.visible_ids.empty() && b.visible_ids.empty() ? 0.0 : std::numeric_limits<double>::infinity();
    const SurfaceIndex surface_a(Va, visible_rows(a)), surface_b(Vb, visible_rows(b));
    return std::max(one_sided(probe_points(Va, a, options), surface_b), one_sided(probe_points(Vb, b, options), surface_a));
}

}  // namespace shapeblend
