// The CGAL-backed kd-tree and AABB tree (core/spatial.h) against brute force and closed forms.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <utility>

#include "core/shape.h"
#include "core/spatial.h"
#include "generators.h"

namespace shapeblend {
namespace {

TEST(PointIndex, NearestMatchesBruteForceOnRandomPoints) {
    for (const int n : {500, 64, 65, 20}) {  // the kd-tree, and the scan of small sets (kLinearScan)
        const RowMatrixX3d P = test::random_points(n, 11);
        const RowMatrixX3d Q = test::random_points(300, 12, 1.5);
        const PointIndex index(P);
        EXPECT_EQ(index.size(), n);
        for (Eigen::Index q = 0; q < Q.rows(); ++q) {
            Eigen::Index best = 0;
            const double d2 = (P.rowwise() - Q.row(q)).rowwise().squaredNorm().minCoeff(&best);
            const PointIndex::Hit hit = index.nearest(Q.row(q));
            EXPECT_EQ(hit.index, best) << n << " points, query " << q;
            EXPECT_NEAR(hit.squared_distance, d2, 1e-12) << n << " points, query " << q;
        }
    }
}

TEST(PointIndex, QueryAtADataPointReturnsItWithZeroDistance) {
    const RowMatrixX3d P = test::random_points(64, 5);
    const PointIndex index(P);
    for (Eigen::Index i = 0; i < P.rows(); ++i) {
        const PointIndex::Hit hit = index.nearest(P.row(i));
        EXPECT_EQ(hit.index, i);
        EXPECT_EQ(hit.squared_distance, 0.0);
    }
}

TEST(PointIndex, EmptyIndexReturnsMinusOne) {
    const PointIndex index{RowMatrixX3d(0, 3)};
    EXPECT_EQ(index.size(), 0);
    EXPECT_EQ(index.nearest(Vector3(1, 2, 3)).index, -1);
}

TEST(PointIndex, SinglePointAndMoves) {
    RowMatrixX3d P(1, 3);
    P << 1, 2, 3;
    PointIndex a(P);
    PointIndex b(std::move(a));
    const PointIndex::Hit hit = b.nearest(Vector3(1, 2, 5));
    EXPECT_EQ(hit.index, 0);
    EXPECT_NEAR(hit.squared_distance, 4.0, 1e-15);
    PointIndex c{test::random_points(5, 1)};
    c = std::move(b);
    EXPECT_EQ(c.size(), 1);
}

/// Distance from p to the surface of the box [lo, hi].
double box_surface_distance(const Vector3& p, const Vector3& lo, const Vector3& hi) {
    const bool inside = (p.array() >= lo.array()).all() && (p.array() <= hi.array()).all();
    if (inside) return std::min((p - lo).minCoeff(), (hi - p).minCoeff());
    return (p - p.cwiseMax(lo).cwiseMin(hi)).norm();
}

TEST(SurfaceIndex, DistanceToABoxMatchesTheClosedForm) {
    const Vector3 lo(-1, -0.5, 0), hi(2, 0.5, 0.25);
    for (const int n : {1, 3}) {
        const Shape box = test::make_subdivided_box(n, lo, hi);
        const Triangulation t = triangulate(box);
        const SurfaceIndex index(box.vertices, t.triangles);
        const RowMatrixX3d Q = test::random_points(400, 21 + n, 2.5, (lo + hi) / 2);
        for (Eigen::Index q = 0; q < Q.rows(); ++q) {
            const Vector3 p = Q.row(q);
            const double expected = box_surface_distance(p, lo, hi);
            EXPECT_NEAR(std::sqrt(index.squared_distance(p)), expected, 1e-9) << p.transpose();
            const Vector3 c = index.closest_point(p);
            EXPECT_NEAR((c - p).norm(), expected, 1e-9);
            EXPECT_NEAR(box_surface_distance(c, lo, hi), 0.0, 1e-9);  // the closest point is on the surface
        }
    }
}

TEST(SurfaceIndex, HintedAndUnacceleratedQueriesAgreeWithTheAcceleratedOne) {
    const Vector3 lo(-1, -0.5, 0), hi(2, 0.5, 0.25);
    const Shape box = test::make_subdivided_box(3, lo, hi);
    const Triangulation t = triangulate(box);
    const SurfaceIndex fast(box.vertices, t.triangles), plain(box.vertices, t.triangles, /*accelerate=*/false);
    const RowMatrixX3d Q = test::random_points(200, 31, 2.5, (lo + hi) / 2);
    for (Eigen::Index q = 0; q < Q.rows(); ++q) {
        const Vector3 p = Q.row(q);
        const double expected = fast.squared_distance(p);
        EXPECT_NEAR(plain.squared_distance(p), expected, 1e-12);
        // any point of the surface is a valid hint; the answer must not depend on it
        for (const Vector3& hint : {Vector3(lo), Vector3(hi), Vector3(box.vertices.row(q % box.vertex_count()))})
            EXPECT_NEAR(plain.squared_distance(p, hint), expected, 1e-12);
    }
}

TEST(SurfaceIndex, AnyWithinAgreesWithTheDistanceOnEitherSideOfIt) {
    const Vector3 lo(-1, -0.5, 0), hi(2, 0.5, 0.25);
    const Shape box = test::make_subdivided_box(3, lo, hi);
    const Triangulation t = triangulate(box);
    const SurfaceIndex index(box.vertices, t.triangles, /*accelerate=*/false);
    const RowMatrixX3d Q = test::random_points(200, 37, 2.5, (lo + hi) / 2);
    for (Eigen::Index q = 0; q < Q.rows(); ++q) {
        const Vector3 p = Q.row(q);
        const double distance = std::sqrt(index.squared_distance(p));
        EXPECT_TRUE(index.any_within(p, distance * 1.001 + 1e-9)) << q;
        if (distance > 1e-6) {
            EXPECT_FALSE(index.any_within(p, distance * 0.999)) << q;
        }
    }
    EXPECT_FALSE(index.any_within(Vector3(0, 0, 0.125), 0.0)) << "no triangle is closer than 0";
    EXPECT_FALSE(SurfaceIndex(box.vertices, RowMatrixX3i(0, 3)).any_within(Vector3::Zero(), 10.0));
}

TEST(SquaredDistanceToTriangle, ClosedFormsIncludingDegenerateTriangles) {
    const Vector3 a(0, 0, 0), b(2, 0, 0), c(0, 2, 0);
    EXPECT_NEAR(squared_distance_to_triangle({0.5, 0.5, 3}, a, b, c), 9.0, 1e-15);     // above the interior
    EXPECT_NEAR(squared_distance_to_triangle({-1, -1, 0}, a, b, c), 2.0, 1e-15);       // nearest a corner
    EXPECT_NEAR(squared_distance_to_triangle({2, 2, 0}, a, b, c), 2.0, 1e-15);         // nearest the edge bc
    EXPECT_NEAR(squared_distance_to_triangle({1, 0.5, 0}, a, b, c), 0.0, 1e-15);       // inside
    // degenerate: collinear corners are the segment from (0,0,0) to (3,0,0); coincident ones a point
    const Vector3 d(1, 0, 0), e(3, 0, 0);
    EXPECT_NEAR(squared_distance_to_triangle({2, 1, 0}, a, d, e), 1.0, 1e-15);
    EXPECT_NEAR(squared_distance_to_triangle({4, 0, 0}, d, e, a), 1.0, 1e-15);
    EXPECT_NEAR(squared_distance_to_triangle({1, 2, 2}, d, d, d), 8.0, 1e-15);
}

TEST(SurfaceIndex, DegenerateTrianglesAreIgnoredAndNoTrianglesMeansInfinity) {
    RowMatrixX3d V(5, 3);
    V << 0, 0, 0, 1, 0, 0, 0, 1, 0, 2, 0, 0, 5, 5, 5;
    RowMatrixX3i T(2, 3);
    T << 0, 1, 2,  // the unit right triangle
        0, 1, 3;   // collinear
    const SurfaceIndex index(V, T);
    EXPECT_NEAR(index.squared_distance(Vector3(0.25, 0.25, 2)), 4.0, 1e-12);
    EXPECT_NEAR(index.squared_distance(Vector3(3, 0, 0)), 4.0, 1e-12);  // to (1,0,0), not the segment to (2,0,0)

    const SurfaceIndex only_degenerate(V, T.bottomRows(1));
    EXPECT_EQ(only_degenerate.squared_distance(Vector3(0, 0, 0)), std::numeric_limits<double>::infinity());
    EXPECT_EQ(only_degenerate.closest_point(Vector3(7, 8, 9)), Vector3(7, 8, 9));
    const SurfaceIndex empty(V, RowMatrixX3i(0, 3));
    EXPECT_EQ(empty.squared_distance(Vector3(0, 0, 0)), std::numeric_limits<double>::infinity());
}

}  // namespace
}  // namespace shapeblend
