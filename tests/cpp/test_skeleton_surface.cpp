#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <numbers>
#include <utility>

#include "core/errors.h"
#include "quality/morph_quality.h"
#include "quality/skeleton_surface.h"

using namespace shapeblend;

namespace {

/// V − E + F of a triangle mesh and whether every edge has exactly two triangles (closed manifold).
std::pair<long, bool> euler_characteristic(const TriangleSurface& s) {
    std::map<std::pair<int, int>, int> edges;
    for (Eigen::Index t = 0; t < s.triangles.rows(); ++t)
        for (int k = 0; k < 3; ++k) {
            const int a = s.triangles(t, k), b = s.triangles(t, (k + 1) % 3);
            ++edges[{std::min(a, b), std::max(a, b)}];
        }
    bool closed = true;
    for (const auto& [edge, count] : edges) closed = closed && count == 2;
    return {static_cast<long>(s.vertices.rows()) - static_cast<long>(edges.size()) + static_cast<long>(s.triangles.rows()),
            closed};
}

double signed_volume(const TriangleSurface& s) {
    double volume = 0.0;
    for (Eigen::Index t = 0; t < s.triangles.rows(); ++t) {
        const Vector3 a = s.vertices.row(s.triangles(t, 0)), b = s.vertices.row(s.triangles(t, 1)),
                      c = s.vertices.row(s.triangles(t, 2));
        volume += a.dot(b.cross(c)) / 6.0;
    }
    return volume;
}

const Capsule kCapsule{{0, 0, 0}, {2, 0, 0}, 0.3, 0.3};

}  // namespace

TEST(SkeletonSurface, OneCapsuleIsAClosedOutwardSphereLikeSurfaceOfTheRightArea) {
    const TriangleSurface s = mesh_capsule_union(std::span(&kCapsule, 1), {.edge_length = 0.05, .blend = 0.0});
    const auto [chi, closed] = euler_characteristic(s);
    EXPECT_TRUE(closed);
    EXPECT_EQ(chi, 2);
    const double r = 0.3, length = 2.0;
    EXPECT_NEAR(signed_volume(s), std::numbers::pi * r * r * length + 4.0 / 3.0 * std::numbers::pi * r * r * r, 0.02);
    const double area = measure_state(s.vertices, s.triangles, {}).area;
    EXPECT_NEAR(area, 2.0 * std::numbers::pi * r * length + 4.0 * std::numbers::pi * r * r, 0.02 * area);
    for (Eigen::Index v = 0; v < s.vertices.rows(); ++v) {  // on the capsule within Mesh_3's approximation bound
        const Vector3 p = s.vertices.row(v);
        const double t = std::clamp(p.x() / length, 0.0, 1.0);
        EXPECT_NEAR((p - Vector3(t * length, 0, 0)).norm(), r, 1e-3);
    }
}

TEST(SkeletonSurface, ATreeOfCapsulesIsOneGenusZeroPieceAndDeterministic) {
    const std::vector<Capsule> bones{{{0, 0, 0}, {1, 0, 0}, 0.2, 0.2},
                                     {{1, 0, 0}, {1.5, 0.6, 0}, 0.1, 0.08},
                                     {{1, 0, 0}, {1.5, -0.6, 0}, 0.1, 0.08},
                                     {{0, 0, 0}, {-0.4, 0, 0.5}, 0.12, 0.05}};
    const CapsuleSurfaceOptions options{.edge_length = 0.04, .blend = 0.05, .seed = 3};
    const TriangleSurface s = mesh_capsule_union(bones, options);
    const auto [chi, closed] = euler_characteristic(s);
    EXPECT_TRUE(closed);
    EXPECT_EQ(chi, 2);
    EXPECT_GT(signed_volume(s), 0.0);
    const StateQuality q = measure_state(s.vertices, s.triangles, {});
    EXPECT_EQ(q.pieces, 1);
    EXPECT_EQ(q.intersecting_triangles, 0);
    const TriangleSurface again = mesh_capsule_union(bones, options);
    EXPECT_EQ(again.vertices, s.vertices);
    EXPECT_EQ(again.triangles, s.triangles);
}

TEST(SkeletonSurface, RemeshingKeepsTheSurfaceWithAnotherTriangulation) {
    const TriangleSurface s = mesh_capsule_union(std::span(&kCapsule, 1), {.edge_length = 0.06, .blend = 0.0});
    const TriangleSurface r = remesh_isotropic(s.vertices, s.triangles, 0.04);
    EXPECT_NE(r.vertices.rows(), s.vertices.rows());
    const auto [chi, closed] = euler_characteristic(r);
    EXPECT_TRUE(closed);
    EXPECT_EQ(chi, 2);
    const StateQuality a = measure_state(s.vertices, s.triangles, {}), b = measure_state(r.vertices, r.triangles, {});
    EXPECT_NEAR(b.area, a.area, 0.01 * a.area);
    EXPECT_LT(hausdorff_distance(s.vertices, s.triangles, r.vertices, r.triangles), 0.005 * a.diagonal);
}

TEST(SkeletonSurface, LocatesPointsOnTheirTriangles) {
    RowMatrixX3d V(4, 3);
    V << 0, 0, 0, 1, 0, 0, 0, 1, 0, 1, 1, 0;
    RowMatrixX3i T(2, 3);
    T << 0, 1, 2, 1, 3, 2;
    RowMatrixX3d points(2, 3);
    points << 1.0 / 3, 1.0 / 3, 0.5, 0.75, 0.75, -0.2;  // above triangle 0's centroid, below a point of triangle 1
    const SurfaceLocation l = locate_on_surface(V, T, points);
    EXPECT_EQ(l.triangle, (std::vector<int>{0, 1}));
    EXPECT_NEAR((l.barycentric.row(0) - Eigen::RowVector3d(1.0 / 3, 1.0 / 3, 1.0 / 3)).norm(), 0.0, 1e-12);
    EXPECT_NEAR(l.distance[0], 0.5, 1e-12);
    EXPECT_NEAR(l.distance[1], 0.2, 1e-12);
    const Vector3 back = l.barycentric(1, 0) * V.row(1) + l.barycentric(1, 1) * V.row(3) + l.barycentric(1, 2) * V.row(2);
    EXPECT_NEAR((back - Vector3(0.75, 0.75, 0)).norm(), 0.0, 1e-12);
}

TEST(SkeletonSurface, RejectsBadInput) {
    EXPECT_THROW(mesh_capsule_union({}, {}), InvalidInput);
    const Capsule flat{{0, 0, 0}, {1, 0, 0}, 0.0, 0.1};
    EXPECT_THROW(mesh_capsule_union(std::span(&flat, 1), {}), InvalidInput);
    EXPECT_THROW(mesh_capsule_union(std::span(&kCapsule, 1), {.edge_length = -1.0}), InvalidInput);
    RowMatrixX3d V(4, 3);
    V << 0, 0, 0, 1, 0, 0, 0, 1, 0, 0, 0, 1;
    RowMatrixX3i nonmanifold(3, 3);  // three triangles on one edge
    nonmanifold << 0, 1, 2, 1, 0, 3, 0, 1, 3;
    EXPECT_THROW(remesh_isotropic(V, nonmanifold, 0.1), InvalidInput);
}
