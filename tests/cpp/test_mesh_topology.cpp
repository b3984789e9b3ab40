// The engine's shared combinatorial primitives: union-find (core/disjoint_sets.h), directed edges,
// manifold defects and pieces (core/mesh_topology.h), the orientation predicate on the sphere
// (core/sphere_predicates.h).
#include <gtest/gtest.h>

#include <array>
#include <vector>

#include "core/disjoint_sets.h"
#include "core/mesh_topology.h"
#include "core/sphere_predicates.h"
#include "generators.h"

namespace shapeblend {
namespace {

using Kind = ManifoldDefect::Kind;

TEST(DisjointSets, RepresentativeIsTheSmallestElementWhateverTheOrderOfUnions) {
    DisjointSets a(6), b(6);
    EXPECT_TRUE(a.unite(4, 5));
    EXPECT_TRUE(a.unite(5, 2));
    EXPECT_FALSE(a.unite(2, 4));  // one set already
    EXPECT_TRUE(b.unite(2, 5));
    EXPECT_TRUE(b.unite(4, 2));
    for (int x : {2, 4, 5}) {
        EXPECT_EQ(a.find(x), 2);
        EXPECT_EQ(b.find(x), 2);
    }
    for (int x : {0, 1, 3}) EXPECT_EQ(a.find(x), x);
}

TEST(DirectedEdges, CornersAndCountsOfEveryEdge) {
    const test::TriMesh m = test::cube_triangles();
    const DirectedEdges edges(m.T, 8);
    for (Eigen::Index f = 0; f < m.T.rows(); ++f)
        for (int k = 0; k < 3; ++k) {
            const int a = m.T(f, k), b = m.T(f, (k + 1) % 3);
            EXPECT_EQ(edges.corner(a, b), 3 * f + k);
            EXPECT_EQ(edges.count(a, b), 1);
            EXPECT_EQ(edges.count(b, a), 1);  // closed and oriented: every edge once each way
        }
    EXPECT_EQ(edges.corner(0, 7), -1);  // a diagonal through the cube is no edge
    for (int v = 0; v < 8; ++v)
        for (int i = edges.begin(v) + 1; i < edges.begin(v + 1); ++i)
            EXPECT_LT(edges.destination(i - 1), edges.destination(i));
}

TEST(ManifoldDefect, ClosedCubeHasNoneAndOpenCubeOnlyABoundary) {
    EXPECT_EQ(find_manifold_defect(test::cube_triangles().T, 8, true).kind, Kind::None);
    const test::TriMesh open = test::cube_triangles(true);
    EXPECT_EQ(find_manifold_defect(open.T, 8, false).kind, Kind::None);
    const ManifoldDefect d = find_manifold_defect(open.T, 8, true);
    EXPECT_EQ(d.kind, Kind::Boundary);
    EXPECT_EQ(d.count, 4);  // the four edges of the missing top
}

TEST(ManifoldDefect, FlippedTriangleIsMisoriented) {
    test::TriMesh m = test::cube_triangles();
    std::swap(m.T(3, 1), m.T(3, 2));
    const ManifoldDefect d = find_manifold_defect(m.T, 8, true);
    EXPECT_EQ(d.kind, Kind::Misoriented);
    EXPECT_GE(d.count, 1);
    EXPECT_EQ(DirectedEdges(m.T, 8).count(d.a, d.b), 2);
}

TEST(ManifoldDefect, ThreeTrianglesOnAnEdgeAndTwoFansAtAVertex) {
    const test::TriMesh fin = test::from_lists({{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, -1, 0}, {0, 0, 1}},
                                               {{0, 1, 2}, {1, 0, 3}, {0, 1, 4}});
    const ManifoldDefect e = find_manifold_defect(fin.T, 5, false);
    EXPECT_EQ(e.kind, Kind::NonManifoldEdge);
    EXPECT_EQ(e.a, 0);
    EXPECT_EQ(e.b, 1);
    EXPECT_EQ(e.uses, 3);
    EXPECT_EQ(e.triangle, 0);
    const test::TriMesh bowtie = test::from_lists({{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {-1, 0, 0}, {-1, -1, 0}},
                                                  {{0, 1, 2}, {0, 3, 4}});
    const ManifoldDefect v = find_manifold_defect(bowtie.T, 5, false);
    EXPECT_EQ(v.kind, Kind::NonManifoldVertex);
    EXPECT_EQ(v.a, 0);
    EXPECT_EQ(v.uses, 2);
    EXPECT_EQ(v.count, 1);
}

TEST(ConnectedPieces, TwoCubesAndAnUnusedVertex) {
    const test::TriMesh one = test::cube_triangles();
    RowMatrixX3i two(2 * one.T.rows(), 3);
    two << one.T, (one.T.array() + 8).matrix();
    EXPECT_EQ(connected_pieces(one.T, 8), 1);
    EXPECT_EQ(connected_pieces(two, 16), 2);
    EXPECT_EQ(connected_pieces(two, 17), 3);
}

TEST(SphereOrientation, SignsOfClearAndOfExactlyDegenerateTriples) {
    const Vector3 x = Vector3::UnitX(), y = Vector3::UnitY(), z = Vector3::UnitZ();
    EXPECT_EQ(sphere_orientation(x, y, z), 1);
    EXPECT_EQ(sphere_orientation(y, x, z), -1);
    EXPECT_TRUE(positively_oriented(x, y, z));
    // Three points on the great circle z = 0: det is exactly 0, which no double filter can decide.
    EXPECT_EQ(sphere_orientation(x, y, Vector3(0.6, 0.8, 0.0)), 0);
    // The same circle with c lifted by one unit in the last place of 1e-300: exactly positive, although
    // det in double arithmetic is far below the filter's threshold.
    EXPECT_EQ(sphere_orientation(x, y, Vector3(0.6, 0.8, 1e-300)), 1);
    EXPECT_EQ(sphere_orientation(x, y, Vector3(0.6, 0.8, -1e-300)), -1);
    // Beyond the unit ball the filter does not apply: the exact predicate still answers.
    EXPECT_EQ(sphere_orientation(3.0 * x, 2.0 * y, Vector3(1.0, 1.0, 1e-20)), 1);
}

}  // namespace
}  // namespace shapeblend
