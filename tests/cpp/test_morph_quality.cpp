#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Polygon_mesh_processing/polygon_soup_to_polygon_mesh.h>
#include <CGAL/Polygon_mesh_processing/self_intersections.h>
#include <CGAL/Surface_mesh.h>
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <numbers>
#include <set>

#include "core/errors.h"
#include "generators.h"
#include "quality/morph_quality.h"

using namespace shapeblend;
using test::from_lists;

namespace {

StateQuality measure(const test::TriMesh& m, std::span<const int> labels = {}, double cluster_distance = 0.01) {
    return measure_state(m.V, m.T, labels, {.cluster_distance = cluster_distance});
}

/// Triangles of a Shape (fan triangulation) as a TriMesh.
test::TriMesh triangles_of(const Shape& shape) { return {shape.vertices, triangulate(shape).triangles}; }

/// Two unit cubes along x, `gap` apart (12 triangles each, no shared vertex).
test::TriMesh two_cubes(double gap) {
    test::MeshBuilder b;
    b.add_box({0, 0, 0}, {1, 1, 1}, 0);
    b.add_box({1 + gap, 0, 0}, {2 + gap, 1, 1}, 1);
    return triangles_of(b.build("two cubes"));
}

/// The faces CGAL's PMP::self_intersections reports on a closed manifold mesh (the oracle).
int cgal_self_intersecting_faces(const test::TriMesh& m) {
    using Point = CGAL::Exact_predicates_inexact_constructions_kernel::Point_3;
    using Mesh = CGAL::Surface_mesh<Point>;
    std::vector<Point> points;
    for (Eigen::Index v = 0; v < m.V.rows(); ++v) points.emplace_back(m.V(v, 0), m.V(v, 1), m.V(v, 2));
    std::vector<std::array<std::size_t, 3>> faces;
    for (Eigen::Index t = 0; t < m.T.rows(); ++t)
        faces.push_back({static_cast<std::size_t>(m.T(t, 0)), static_cast<std::size_t>(m.T(t, 1)),
                         static_cast<std::size_t>(m.T(t, 2))});
    Mesh mesh;
    CGAL::Polygon_mesh_processing::polygon_soup_to_polygon_mesh(points, faces, mesh);
    std::vector<std::pair<Mesh::Face_index, Mesh::Face_index>> pairs;
    CGAL::Polygon_mesh_processing::self_intersections(mesh, std::back_inserter(pairs));
    std::set<Mesh::Face_index> involved;
    for (const auto& [a, b] : pairs) involved.insert(a), involved.insert(b);
    return static_cast<int>(involved.size());
}

}  // namespace

TEST(MorphQuality, TrianglesSharingAVertexCountOnlyWhenTheyCrossBeyondIt) {
    // both share vertex 0; the second one's far edge (3, 4) passes through the first one's interior
    const auto crossing = from_lists({{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0.3, 0.3, -0.5}, {0.3, 0.3, 0.5}},
                                     {{0, 1, 2}, {0, 3, 4}});
    const StateQuality q = measure(crossing);
    EXPECT_EQ(q.pieces, 1);
    EXPECT_EQ(q.intersecting_triangles, 2);
    EXPECT_DOUBLE_EQ(q.self_intersection, 1.0);
    // turned about the shared vertex so that it only touches there: not counted
    const auto touching = from_lists({{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {-0.3, -0.3, -0.5}, {-0.3, -0.3, 0.5}},
                                     {{0, 1, 2}, {0, 3, 4}});
    EXPECT_EQ(measure(touching).intersecting_triangles, 0);
}

TEST(MorphQuality, NonAdjacentTrianglesOfOnePieceCountWhenTheyMeet) {
    // triangle 1 links triangles 0 and 2 into one piece; triangle 2 pierces triangle 0 without sharing a vertex
    const auto pierced = from_lists({{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {2, 2, 0}, {0.3, 0.3, -0.5}, {0.3, 0.3, 0.5}},
                                    {{0, 1, 2}, {1, 3, 4}, {4, 5, 3}});
    const StateQuality q = measure(pierced);
    EXPECT_EQ(q.pieces, 1);
    EXPECT_EQ(q.intersecting, (std::vector<std::uint8_t>{1, 0, 1}));
    EXPECT_NEAR(q.self_intersection, 2.0 / 3.0, 1e-15);
    // the same two triangles as separate pieces (no link): a cut between pieces is not a self-intersection
    const auto apart = from_lists({{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0.3, 0.3, -0.5}, {0.3, 0.3, 0.5}, {2, 2, 0}},
                                  {{0, 1, 2}, {3, 4, 5}});
    EXPECT_EQ(measure(apart).pieces, 2);
    EXPECT_EQ(measure(apart).intersecting_triangles, 0);
}

TEST(MorphQuality, TrianglesSharingAnEdgeCountOnlyWhenTheyFoldOntoEachOther) {
    const auto folded = from_lists({{0, 0, 0}, {1, 0, 0}, {0.2, 1, 0}, {0.6, 0.5, 0}}, {{0, 1, 2}, {1, 0, 3}});
    EXPECT_EQ(measure(folded).intersecting_triangles, 2);
    const auto flat = from_lists({{0, 0, 0}, {1, 0, 0}, {0.2, 1, 0}, {0.6, -0.5, 0}}, {{0, 1, 2}, {1, 0, 3}});
    EXPECT_EQ(measure(flat).intersecting_triangles, 0);
    const auto bent = from_lists({{0, 0, 0}, {1, 0, 0}, {0.2, 1, 0}, {0.6, 0.5, 0.1}}, {{0, 1, 2}, {1, 0, 3}});
    EXPECT_EQ(measure(bent).intersecting_triangles, 0);
}

TEST(MorphQuality, CopiedVerticesOfAPieceAreSharedAndRepeatedTrianglesDoNotCut) {
    // a seam: triangle 1 uses copies of vertices 0 and 1, so it meets triangle 0 along their edge and does
    // not cut it; triangle 2 links them into one piece
    const auto seam = from_lists({{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, 0, 0}, {1, 0, 0}, {0.5, -1, 0.2}, {-1, 0, 1}},
                                 {{0, 1, 2}, {4, 3, 5}, {2, 5, 6}});
    EXPECT_EQ(measure(seam).pieces, 1);
    EXPECT_EQ(measure(seam).intersecting_triangles, 0);
    // parts that only touch (copies, no shared index) are pieces of their own
    const auto touching = from_lists({{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, 0, 0}, {1, 0, 0}, {0.5, -1, 0.2}},
                                     {{0, 1, 2}, {4, 3, 5}});
    EXPECT_EQ(measure(touching).pieces, 2);
    const auto doubled = from_lists({{0, 0, 0}, {1, 0, 0}, {0, 1, 0}}, {{0, 1, 2}, {0, 2, 1}});
    EXPECT_EQ(measure(doubled).intersecting_triangles, 0);
}

TEST(MorphQuality, LabelsSplitPieces) {
    const auto crossing = from_lists({{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0.3, 0.3, -0.5}, {0.3, 0.3, 0.5}},
                                     {{0, 1, 2}, {0, 3, 4}});
    const std::vector<int> labels{0, 1};
    EXPECT_EQ(measure(crossing, labels).pieces, 2);
    EXPECT_EQ(measure(crossing, labels).intersecting_triangles, 0);
    const std::vector<int> too_few{0};
    EXPECT_THROW(measure(crossing, too_few), InvalidInput);
}

TEST(MorphQuality, AgreesWithCgalSelfIntersectionsOnADentedSphere) {
    // an ellipsoid whose bump at +z is pushed down through the opposite side: many crossings
    Shape dented = test::make_ellipsoid(24, {1, 1, 1}, "dented", -2.6, 0.35);
    const test::TriMesh m = triangles_of(dented);
    const int oracle = cgal_self_intersecting_faces(m);
    ASSERT_GT(oracle, 50);
    const StateQuality q = measure(m);
    EXPECT_EQ(q.intersecting_triangles, oracle);
    EXPECT_EQ(measure(triangles_of(test::make_ellipsoid(24, {1, 1, 1}))).intersecting_triangles, 0);
}

TEST(MorphQuality, TouchingCubesAreOneClusterWithinOnePercentOfTheDiagonal) {
    const double diagonal = std::sqrt(2.0 * 2.0 + 2.0);  // of the two cubes side by side (gaps ≪ 1)
    const StateQuality close = measure(two_cubes(0.005 * diagonal));
    EXPECT_EQ(close.pieces, 2);
    EXPECT_EQ(close.clusters, 1);
    const StateQuality far = measure(two_cubes(0.02 * diagonal));
    EXPECT_EQ(far.pieces, 2);
    EXPECT_EQ(far.clusters, 2);
    EXPECT_EQ(far.cluster[0], 0);
    EXPECT_EQ(far.cluster[12], 1);
    EXPECT_EQ(measure(two_cubes(0.02 * diagonal), {}, 0.03).clusters, 1);  // a coarser threshold unites them
}

TEST(MorphQuality, ClustersUseTriangleDistancesNotVertexDistances) {
    // a small cube hovering 0.005 d above the middle of a large square plate of two triangles: every
    // vertex pair is far apart, the surfaces are close
    test::MeshBuilder b;
    const int p0 = b.add_vertex({-5, -5, 0}), p1 = b.add_vertex({5, -5, 0}), p2 = b.add_vertex({5, 5, 0}),
              p3 = b.add_vertex({-5, 5, 0});
    b.add_face({p0, p1, p2}, 0), b.add_face({p0, p2, p3}, 0);
    const double diagonal = std::sqrt(10.0 * 10.0 * 2.0 + 1.1 * 1.1);  // ≈ 14.18 (the cube reaches z ≈ 1.07)
    const double gap = 0.005 * diagonal;
    b.add_box({-0.5, -0.5, gap}, {0.5, 0.5, gap + 1.0}, 1);
    EXPECT_EQ(measure(triangles_of(b.build("plate and cube"))).clusters, 1);
}

TEST(MorphQuality, SphereAreaDiagonalCentreAndSize) {
    const StateQuality q = measure(triangles_of(test::make_ellipsoid(40, {1, 1, 1})));
    EXPECT_NEAR(q.area, 4.0 * std::numbers::pi, 4.0 * std::numbers::pi * 2e-3);
    EXPECT_LT(q.area, 4.0 * std::numbers::pi);  // inscribed triangles
    EXPECT_NEAR(q.diagonal, 2.0 * std::sqrt(3.0), 1e-12);
    EXPECT_NEAR(q.size, 2.0, 1e-12);
    EXPECT_LT(q.centre.norm(), 1e-12);
    EXPECT_EQ(q.pieces, 1);
    EXPECT_EQ(q.clusters, 1);
}

TEST(MorphQuality, CollapsedPartsAreLeftOut) {
    test::MeshBuilder b;
    b.add_box({0, 0, 0}, {1, 1, 1}, 0);
    const int first = b.vertex_count();
    b.add_box({5, 5, 5}, {6, 6, 6}, 1);
    for (int v = first; v < b.vertex_count(); ++v)  // the second cube collapsed to one point far away
        for (int k = 0; k < 3; ++k) b.xyz[3 * static_cast<std::size_t>(v) + k] = 9.0;
    const int line = b.add_vertex({-3, 0, 0}), line2 = b.add_vertex({-2, 0, 0}), line3 = b.add_vertex({-1, 0, 0});
    b.add_face({line, line2, line3}, 2);  // a triangle collapsed onto a line
    const StateQuality q = measure(triangles_of(b.build("cube and collapsed parts")));
    EXPECT_EQ(q.triangles, 25);
    EXPECT_EQ(q.visible_triangles, 12);
    EXPECT_NEAR(q.area, 6.0, 1e-12);
    EXPECT_NEAR(q.diagonal, std::sqrt(3.0), 1e-12);
    EXPECT_EQ(q.pieces, 1);
    EXPECT_EQ(q.clusters, 1);
    EXPECT_EQ(q.cluster[12], -1);
}

TEST(MorphQuality, NothingVisibleMeasuresZero) {
    const auto collapsed = from_lists({{1, 1, 1}, {1, 1, 1}, {1, 1, 1}}, {{0, 1, 2}});
    const StateQuality q = measure(collapsed);
    EXPECT_EQ(q.visible_triangles, 0);
    EXPECT_EQ(q.clusters, 0);
    EXPECT_EQ(q.self_intersection, 0.0);
    EXPECT_EQ(q.diagonal, 0.0);
}

TEST(MorphQuality, RejectsBadInput) {
    auto m = from_lists({{0, 0, 0}, {1, 0, 0}, {0, 1, 0}}, {{0, 1, 2}});
    m.V(1, 2) = std::numeric_limits<double>::quiet_NaN();
    EXPECT_THROW(measure(m), InvalidInput);
    auto out_of_range = from_lists({{0, 0, 0}, {1, 0, 0}, {0, 1, 0}}, {{0, 1, 3}});
    EXPECT_THROW(measure(out_of_range), InvalidInput);
    EXPECT_THROW(measure(from_lists({{0, 0, 0}, {1, 0, 0}, {0, 1, 0}}, {{0, 1, 2}}), {}, -1.0), InvalidInput);
}

TEST(MorphQuality, HausdorffOfAShiftedCubeIsTheShift) {
    const test::TriMesh cube = triangles_of(test::make_box());
    test::TriMesh shifted = cube;
    shifted.V.col(0).array() += 0.1;
    EXPECT_NEAR(hausdorff_distance(cube.V, cube.T, shifted.V, shifted.T), 0.1, 1e-12);
    EXPECT_NEAR(hausdorff_distance(cube.V, cube.T, cube.V, cube.T), 0.0, 1e-15);
    // a cube against the same cube scaled by 2 about its corner 0: the far corner (2,2,2) is √3 from (1,1,1)
    test::TriMesh doubled = cube;
    doubled.V *= 2.0;
    EXPECT_NEAR(hausdorff_distance(cube.V, cube.T, doubled.V, doubled.T), std::sqrt(3.0), 1e-12);
    const auto collapsed = from_lists({{1, 1, 1}, {1, 1, 1}, {1, 1, 1}}, {{0, 1, 2}});
    EXPECT_EQ(hausdorff_distance(cube.V, cube.T, collapsed.V, collapsed.T), std::numeric_limits<double>::infinity());
}

TEST(MorphQuality, HausdorffOfASquareAndThePyramidOnIt) {
    // the pyramid's apex, 0.3 above the square's centre, is the farthest point of either side
    const auto square = from_lists({{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}}, {{0, 1, 2}, {0, 2, 3}});
    const auto spiked = from_lists({{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}, {0.5, 0.5, 0.3}},
                                   {{0, 1, 4}, {1, 2, 4}, {2, 3, 4}, {3, 0, 4}});
    EXPECT_NEAR(hausdorff_distance(square.V, square.T, spiked.V, spiked.T), 0.3, 1e-12);
}
