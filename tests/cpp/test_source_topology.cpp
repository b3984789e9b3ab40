// The spherical blend's source topology (spherical/source_topology.h): the source's own mesh, key 0 bit for bit, the
// last key on the target within the refinement's tolerance, and a refinement that keeps the mesh closed and
// conforming (every edge in exactly two triangles, no T-junction) with its new vertices on the source surface.
#include <gtest/gtest.h>

#include <map>
#include <utility>

#include "core/errors.h"
#include "core/geometry.h"
#include "core/shape.h"
#include "quality/morph_quality.h"
#include "spherical/source_topology.h"
#include "generators.h"

namespace shapeblend {
namespace {

using namespace test;

SphericalBlendOptions source_topology(std::vector<double> weights = {0.0, 0.5, 1.0}) {
    SphericalBlendOptions options;
    options.topology = OutputTopology::Source;
    options.weights = std::move(weights);
    options.alignment.mode = AlignmentMode::World;
    return options;
}

TEST(SourceTopology, KeepsTheSourceMeshAndCarriesTheTargetOntoIt) {
    const Shape source = make_ellipsoid(6, {1.0, 0.8, 0.6}, "source");
    const Shape target = make_ellipsoid(10, {1.0, 0.8, 0.6}, "target", 0.3);  // a bump the source must follow
    const SphericalBlendResult r = morph_spherical(source, target, source_topology());
    const MorphSequence& s = r.sequence;
    const int V = source.vertex_count();
    ASSERT_GE(s.vertex_count, V);
    const RowMatrixX3d key0 = key(s, 0), last = key(s, 2);
    for (int v = 0; v < V; ++v) {
        EXPECT_EQ(s.vertex_shape[v], 0);
        EXPECT_EQ(s.vertex_index[v], v);
        for (int k = 0; k < 3; ++k) EXPECT_EQ(static_cast<float>(key0(v, k)), static_cast<float>(source.vertices(v, k)));
    }
    ASSERT_EQ(r.report.correspondences.size(), 1u);
    EXPECT_EQ(r.report.topology, OutputTopology::Source);
    const Triangulation target_triangles = triangulate(target);
    const RowMatrixX3i T = output_triangles(s);
    const double diagonal = bounding_box_diagonal(target.vertices);
    const double measured = hausdorff_distance(last, T, target.vertices, target_triangles.triangles) / diagonal;
    EXPECT_LE(r.report.hausdorff, 0.005);
    EXPECT_LE(measured, 0.0075);  // an independent measurement (other samples), within sampling error
    // key 0 of the refined mesh is the source surface (new vertices lie in source faces)
    EXPECT_LE(hausdorff_distance(key0, T, source.vertices, triangulate(source).triangles), 1e-6 * diagonal);
    // the in-between is the blend of the ends (up to the placement's size curve: both ends have nearly one size)
    const RowMatrixX3d middle = key(s, 1);
    EXPECT_LE((middle - 0.5 * (key0 + last)).cwiseAbs().maxCoeff(), 1e-3 * diagonal);
}

TEST(SourceTopology, RefinementKeepsTheMeshClosedAndConforming) {
    const Shape source = make_ellipsoid(2, {1.0, 1.0, 1.0}, "coarse");  // 26 vertices, quads
    const Shape target = make_ellipsoid(12, {1.2, 0.7, 0.5}, "target", 0.4);
    SphericalBlendOptions options = source_topology({0.0, 1.0});
    const SphericalBlendResult r = morph_spherical(source, target, options);
    const MorphSequence& s = r.sequence;
    EXPECT_GT(r.report.correspondences[0].added_vertices, 0);
    EXPECT_EQ(s.vertex_count, source.vertex_count() + r.report.correspondences[0].added_vertices);
    std::map<std::pair<int, int>, int> directed;
    const RowMatrixX3i T = output_triangles(s);
    for (Eigen::Index t = 0; t < T.rows(); ++t)
        for (int k = 0; k < 3; ++k) ++directed[{T(t, k), T(t, (k + 1) % 3)}];
    for (const auto& [edge, count] : directed) {
        EXPECT_EQ(count, 1) << edge.first << "-" << edge.second;
        EXPECT_EQ(directed.count({edge.second, edge.first}), 1u) << "open or T-junction at " << edge.first << "-" << edge.second;
    }
    // Euler characteristic of a sphere: V − E + F = 2
    EXPECT_EQ(s.vertex_count - static_cast<int>(directed.size() / 2) + static_cast<int>(T.rows()), 2);
    // every corner of a refined face lies in its source polygon (corner map weights sum to 1)
    ASSERT_EQ(s.corner_maps.size(), 2u);
    const CornerMap& map = s.corner_maps[0];
    ASSERT_EQ(map.face.size(), s.face_indices.size());
    for (std::size_t c = 0; c < map.face.size(); ++c) {
        ASSERT_GE(map.face[c], 0);
        EXPECT_NEAR(map.weights[3 * c] + map.weights[3 * c + 1] + map.weights[3 * c + 2], 1.0f, 1e-6f);
    }
    // without refinement the same pair misses the target by more
    options.refinement_rounds = 0;
    const SphericalBlendResult plain = morph_spherical(source, target, options);
    EXPECT_EQ(plain.sequence.vertex_count, source.vertex_count());
    EXPECT_GT(plain.report.hausdorff, 2 * r.report.hausdorff);
    EXPECT_TRUE(plain.sequence.corner_maps.empty());
    EXPECT_EQ(plain.sequence.face_indices, source.face_indices);
}

TEST(SourceTopology, APartThatIsNotGenusZeroIsNamed) {
    MeshBuilder b;
    b.add_box({0, 0, 0}, {1, 1, 1}, 0);
    b.offsets.pop_back();  // drop the last quad: a boundary loop
    b.indices.resize(static_cast<std::size_t>(b.offsets.back()));
    b.parts.pop_back();
    const Shape open = b.build("open box");
    const Shape ball = make_ellipsoid(4, {1, 1, 1}, "ball");
    try {
        morph_spherical(open, ball, source_topology());
        FAIL() << "expected Unsupported";
    } catch (const Unsupported& e) {
        EXPECT_NE(std::string(e.what()).find("source part 0 of 'open box'"), std::string::npos) << e.what();
    }
    SphericalBlendOptions options = source_topology();
    options.vertex_blend_fallback = true;
    const SphericalBlendResult r = morph_spherical(open, ball, options);
    ASSERT_EQ(r.report.pairs.size(), 1u);
    EXPECT_TRUE(r.report.pairs[0].vertex_blend);
    EXPECT_TRUE(r.report.correspondences.empty());
}

}  // namespace
}  // namespace shapeblend
