#include "core/spatial.h"

#include "core/cgal_compat.h"

#include <CGAL/AABB_tree.h>
#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Fuzzy_sphere.h>
#include <CGAL/Orthogonal_k_neighbor_search.h>
#include <CGAL/Search_traits_3.h>
#include <CGAL/Search_traits_adapter.h>
#include <CGAL/property_map.h>
#include <CGAL/squared_distance_3.h>

#include <algorithm>
#include <cmath>
#include <iterator>
#include <limits>
#include <utility>
#include <vector>

namespace shapeblend {
namespace {

using Kernel = CGAL::Exact_predicates_inexact_constructions_kernel;
using Point = Kernel::Point_3;
using Triangle = Kernel::Triangle_3;

Point to_point(const Vector3& v) { return {v.x(), v.y(), v.z()}; }

/// The squared distance from q to the triangle (pa, pb, pc); see squared_distance_to_triangle.
double point_triangle_squared_distance(const Point& q, const Point& pa, const Point& pb, const Point& pc) {
    if (!CGAL::collinear(pa, pb, pc)) {
        const double d2 = CGAL::to_double(CGAL::squared_distance(q, Triangle(pa, pb, pc)));
        if (std::isfinite(d2)) return d2;  // a sliver can make the inexact construction fail: use the edges
    }
    double best = std::numeric_limits<double>::infinity();
    for (const Kernel::Segment_3& edge : {Kernel::Segment_3(pa, pb), Kernel::Segment_3(pb, pc), Kernel::Segment_3(pc, pa)})
        best = std::min(best, CGAL::to_double(CGAL::squared_distance(q, edge)));
    return best;
}
}  // namespace

double squared_distance_to_triangle(const Vector3& p, const Vector3& a, const Vector3& b, const Vector3& c) {
    return point_triangle_squared_distance(to_point(p), to_point(a), to_point(b), to_point(c));
}

double squared_distance_between_triangles(const std::array<Vector3, 3>& a, const std::array<Vector3, 3>& b) {
    const Point a0 = to_point(a[0]), a1 = to_point(a[1]), a2 = to_point(a[2]);
    const Point b0 = to_point(b[0]), b1 = to_point(b[1]), b2 = to_point(b[2]);
    if (CGAL::collinear(a0, a1, a2) || CGAL::collinear(b0, b1, b2)) return std::numeric_limits<double>::infinity();
    const double d2 = CGAL::to_double(CGAL::squared_distance(Triangle(a0, a1, a2), Triangle(b0, b1, b2)));
    return std::isfinite(d2) ? d2 : std::numeric_limits<double>::infinity();
}

// ---- PointIndex: kd-tree over indices into a point vector ---------------------------------
struct PointIndex::Impl {
    using PointMap = CGAL::Pointer_property_map<Point>::const_type;
    using Traits = CGAL::Search_traits_adapter<std::size_t, PointMap, CGAL::Search_traits_3<Kernel>>;
    using Search = CGAL::Orthogonal_k_neighbor_search<Traits>;
    using Tree = Search::Tree;
    static constexpr unsigned kBucketSize = 20;  ///< points per leaf (CGAL: 10): cheaper builds, ~10 % faster here
    /// Up to this many points, `nearest` scans them: the part samples of models of many small parts
    /// (32 each) made setting up CGAL's search (≈1 µs, an allocation) most of the symmetry stage's time.
    static constexpr std::size_t kLinearScan = 64;

    std::vector<Point> points;
    std::unique_ptr<Tree> tree;

    explicit Impl(const RowMatrixX3d& P) {
        points.reserve(static_cast<std::size_t>(P.rows()));
        for (Eigen::Index i = 0; i < P.rows(); ++i) points.emplace_back(P(i, 0), P(i, 1), P(i, 2));
        if (points.empty()) return;  // no tree: every query answers index -1
        const PointMap map = CGAL::make_property_map(std::as_const(points));
        std::vector<std::size_t> ids(points.size());
        for (std::size_t i = 0; i < ids.size(); ++i) ids[i] = i;
        tree = std::make_unique<Tree>(ids.begin(), ids.end(), Tree::Splitter(kBucketSize), Traits(map));
        tree->build();
    }
};

PointIndex::PointIndex(const RowMatrixX3d& points) : impl_(std::make_unique<Impl>(points)) {}
PointIndex::~PointIndex() = default;
PointIndex::PointIndex(PointIndex&&) noexcept = default;
PointIndex& PointIndex::operator=(PointIndex&&) noexcept = default;

int PointIndex::size() const { return static_cast<int>(impl_->points.size()); }

PointIndex::Hit PointIndex::nearest(const Vector3& query) const {
    if (impl_->points.empty()) return {};
    if (impl_->points.size() <= Impl::kLinearScan) {  // a scan: no search object to set up (lowest row on ties)
        Hit best{-1, std::numeric_limits<double>::infinity()};
        for (std::size_t i = 0; i < impl_->points.size(); ++i) {
            const Point& p = impl_->points[i];
            const double dx = p.x() - query.x(), dy = p.y() - query.y(), dz = p.z() - query.z();
            const double d2 = dx * dx + dy * dy + dz * dz;
            if (d2 < best.squared_distance) best = {static_cast<int>(i), d2};
        }
        if (best.index >= 0) return best;  // (NaN queries go to the tree)
    }
    const Impl::Search search(*impl_->tree, to_point(query), 1, 0.0, true,
                              Impl::Search::Distance(CGAL::make_property_map(std::as_const(impl_->points))));
    const auto& best = *search.begin();
    return {static_cast<int>(best.first), best.second};
}

bool PointIndex::any_within(const Vector3& query, double radius) const {
    if (impl_->points.empty()) return false;
    const CGAL::Fuzzy_sphere<Impl::Traits> sphere(to_point(query), radius, 0.0,
                                                  Impl::Traits(CGAL::make_property_map(std::as_const(impl_->points))));
    return static_cast<bool>(impl_->tree->search_any_point(sphere));
}

void PointIndex::within(const Vector3& query, double radius, std::vector<int>& out) const {
    if (impl_->points.empty()) return;
    const CGAL::Fuzzy_sphere<Impl::Traits> sphere(to_point(query), radius, 0.0,
                                                  Impl::Traits(CGAL::make_property_map(std::as_const(impl_->points))));
    std::vector<std::size_t> found;
    impl_->tree->search(std::back_inserter(found), sphere);
    for (const std::size_t i : found) out.push_back(static_cast<int>(i));
}

// ---- SurfaceIndex: AABB tree over triangles ----------------------------------------------
struct SurfaceIndex::Impl {
    using Primitive = cgal::AABBTrianglePrimitive<Kernel, std::vector<Triangle>::const_iterator>;
    using Tree = CGAL::AABB_tree<cgal::AABBTraits<Kernel, Primitive>>;

    std::vector<Triangle> triangles;
    std::vector<int> row;  ///< #triangles: the row of T each came from
    std::unique_ptr<Tree> tree;

    Impl(const RowMatrixX3d& V, const RowMatrixX3i& T, bool accelerate) {
        triangles.reserve(static_cast<std::size_t>(T.rows()));
        row.reserve(static_cast<std::size_t>(T.rows()));
        for (Eigen::Index t = 0; t < T.rows(); ++t) {
            const Point a = to_point(V.row(T(t, 0))), b = to_point(V.row(T(t, 1))), c = to_point(V.row(T(t, 2)));
            if (CGAL::collinear(a, b, c)) continue;  // AABB distance needs non-degenerate
            triangles.emplace_back(a, b, c);
            row.push_back(static_cast<int>(t));
        }
        tree = std::make_unique<Tree>(triangles.cbegin(), triangles.cend());
        if (accelerate && !triangles.empty()) tree->accelerate_distance_queries();
    }
};

SurfaceIndex::SurfaceIndex(const RowMatrixX3d& vertices, const RowMatrixX3i& triangles, bool accelerate)
    : impl_(std::make_unique<Impl>(vertices, triangles, accelerate)) {}
SurfaceIndex::~SurfaceIndex() = default;
SurfaceIndex::SurfaceIndex(SurfaceIndex&&) noexcept = default;
SurfaceIndex& SurfaceIndex::operator=(SurfaceIndex&&) noexcept = default;

double SurfaceIndex::squared_distance(const Vector3& query) const {
    if (impl_->triangles.empty()) return std::numeric_limits<double>::infinity();
    return CGAL::to_double(impl_->tree->squared_distance(to_point(query)));
}

double SurfaceIndex::squared_distance(const Vector3& query, const Vector3& hint) const {
    if (impl_->triangles.empty()) return std::numeric_limits<double>::infinity();
    return CGAL::to_double(impl_->tree->squared_distance(to_point(query), to_point(hint)));
}

Vector3 SurfaceIndex::closest_point(const Vector3& query) const {
    if (impl_->triangles.empty()) return query;
    const Point p = impl_->tree->closest_point(to_point(query));
    return {p.x(), p.y(), p.z()};
}

namespace {
/// CGAL AABB-tree traversal traits of SurfaceIndex::any_within: descend into the boxes closer than
/// the radius, stop at the first triangle closer than it.
struct WithinTraversal {
    Point centre;
    double squared_radius = 0.0, prune = 0.0;  ///< prune: the squared radius with a margin for the rounding of box distances
    bool found = false;
    bool go_further() const { return !found; }
    template <class Query, class Primitive>
    void intersection(const Query&, const Primitive& primitive) {
        const Triangle& t = primitive.datum();
        if (point_triangle_squared_distance(centre, t.vertex(0), t.vertex(1), t.vertex(2)) < squared_radius) found = true;
    }
    template <class Query, class Node>
    bool do_intersect(const Query&, const Node& node) const {
        const CGAL::Bbox_3& b = node.bbox();
        double d2 = 0.0;
        for (int a = 0; a < 3; ++a) {
            const double gap = std::max({b.min(a) - centre[a], centre[a] - b.max(a), 0.0});
            d2 += gap * gap;
        }
        return d2 < prune;
    }
};
}  // namespace

bool SurfaceIndex::any_within(const Vector3& query, double radius) const {
    if (impl_->triangles.empty() || !(radius > 0.0)) return false;
    WithinTraversal traversal{to_point(query), radius * radius, radius * radius * (1.0 + 1e-9)};
    impl_->tree->traversal(traversal.centre, traversal);
    return traversal.found;
}

void SurfaceIndex::triangles_in_box(const Vector3& lo, const Vector3& hi, std::vector<int>& out) const {
    if (impl_->triangles.empty()) return;
    const CGAL::Bbox_3 box(lo.x(), lo.y(), lo.z(), hi.x(), hi.y(), hi.z());
    std::vector<Impl::Primitive::Id> found;
    impl_->tree->all_intersected_primitives(box, std::back_inserter(found));
    for (const auto& id : found) out.push_back(impl_->row[static_cast<std::size_t>(id - impl_->triangles.cbegin())]);
}

double SurfaceIndex::ray_distance(const Vector3& origin, const Vector3& direction) const {
    const double length = direction.norm();
    if (impl_->triangles.empty() || !(length > 0.0)) return std::numeric_limits<double>::infinity();
    const Kernel::Ray_3 ray(to_point(origin), Kernel::Vector_3(direction.x(), direction.y(), direction.z()));
    const auto hit = impl_->tree->first_intersection(ray);
    if (!hit) return std::numeric_limits<double>::infinity();
    if (const Point* p = cgal::get_if<Point>(hit->first))
        return (Vector3(p->x(), p->y(), p->z()) - origin).norm() / length;
    const Kernel::Segment_3* s = cgal::get_if<Kernel::Segment_3>(hit->first);  // the ray runs in the triangle's plane
    const auto along = [&](const Point& q) { return (Vector3(q.x(), q.y(), q.z()) - origin).norm() / length; };
    return std::min(along(s->source()), along(s->target()));
}

}  // namespace shapeblend
