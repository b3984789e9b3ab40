#pragma once
/// Spatial indices wrapping CGAL: a kd-tree over points and an AABB tree over triangles.
/// CGAL's headers stay inside spatial.cpp.
#include <array>
#include <memory>
#include <vector>

#include "core/types.h"

namespace shapeblend {

/// Squared distance from p to the triangle (a, b, c) (CGAL, exact predicates); degenerate and
/// sliver triangles give the distance to their nearest edge.
double squared_distance_to_triangle(const Vector3& p, const Vector3& a, const Vector3& b, const Vector3& c);

/// Squared distance between the triangles a and b (CGAL's Triangle_3–Triangle_3 distance, 0 where
/// they intersect); +infinity when either is degenerate (collinear corners: it has no area).
double squared_distance_between_triangles(const std::array<Vector3, 3>& a, const std::array<Vector3, 3>& b);

/// Nearest-neighbour queries on a fixed point set (CGAL `Kd_tree`, `Orthogonal_k_neighbor_search`;
/// `nearest` scans sets of up to 64 points, which is cheaper than setting up the search).
class PointIndex {
public:
    /// points: #P×3 (copied; may be empty, then every query returns index -1).
    explicit PointIndex(const RowMatrixX3d& points);
    ~PointIndex();
    PointIndex(PointIndex&&) noexcept;
    PointIndex& operator=(PointIndex&&) noexcept;

    struct Hit {
        int index = -1;                 ///< row of the nearest point
        double squared_distance = 0.0;  ///< to the query
    };
    Hit nearest(const Vector3& query) const;
    /// Whether some point lies within `radius` of the query (stops at the first one found, so it
    /// is cheaper than `nearest` whenever only the yes/no matters).
    bool any_within(const Vector3& query, double radius) const;
    /// Rows of all points within `radius` of the query (in no particular order), appended to `out`.
    void within(const Vector3& query, double radius, std::vector<int>& out) const;
    int size() const;

private:
    struct Impl;
    std::unique_ptr<Impl> impl_;
};

/// Closest points on a triangle set (CGAL `AABB_tree` with accelerated distance queries).
class SurfaceIndex {
public:
    /// vertices: #V×3, triangles: #T×3 rows into vertices (both copied). #T may be 0.
    /// `accelerate`: build CGAL's internal kd-tree for queries without hints.
    SurfaceIndex(const RowMatrixX3d& vertices, const RowMatrixX3i& triangles, bool accelerate = true);
    ~SurfaceIndex();
    SurfaceIndex(SurfaceIndex&&) noexcept;
    SurfaceIndex& operator=(SurfaceIndex&&) noexcept;

    double squared_distance(const Vector3& query) const;
    /// The same with `hint`, a point on the surface near the query, as the first candidate
    /// (much faster than an unaccelerated query, and than building the acceleration).
    double squared_distance(const Vector3& query, const Vector3& hint) const;
    Vector3 closest_point(const Vector3& query) const;
    /// Whether some triangle comes closer than `radius` to the query (the same distances as
    /// `squared_distance_to_triangle`): a traversal that visits only the boxes within `radius` and stops
    /// at the first such triangle, so much cheaper than the closest point when only the yes/no matters.
    bool any_within(const Vector3& query, double radius) const;
    /// Rows of `triangles` (as given to the constructor) whose bounding boxes meet the box [lo, hi],
    /// appended to `out` in no particular order (CGAL `all_intersected_primitives`; degenerate
    /// triangles, which the tree leaves out, are never reported).
    void triangles_in_box(const Vector3& lo, const Vector3& hi, std::vector<int>& out) const;
    /// Distance along the ray origin + t·direction (direction need not be unit; t in its units) to
    /// the first triangle it meets; +infinity when it meets none.
    double ray_distance(const Vector3& origin, const Vector3& direction) const;

private:
    struct Impl;
    std::unique_ptr<Impl> impl_;
};

}  // namespace shapeblend
