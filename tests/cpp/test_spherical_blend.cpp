// The spherical part blend of seed 000 §5.2 (spherical/spherical_blend.h) and its geometry
// (spherical/part_normalization.h): §5.2.1's equal boxes, the projection centre inside the part,
// the sphere's Procrustes rotation, and the morph's end keys, topology and errors.
#include <gtest/gtest.h>

#include <algorithm>
#include <map>
#include <set>
#include <string>
#include <utility>
#include <vector>

#include "core/errors.h"
#include "core/shape.h"
#include "spherical/part_normalization.h"
#include "spherical/spherical_blend.h"
#include "generators.h"

namespace shapeblend {
namespace {

using namespace test;

SurfaceMoments moments_of(const Shape& shape) {
    const Triangulation t = triangulate(shape);
    return surface_moments(shape.vertices, t.triangles, all_ids(t.triangles.rows()));
}

TEST(PartNormalization, GivesBothPartsTheSameBoxInTheOriginalsAxes) {
    const Shape o = make_centred_box(1, 2, 3, "o");
    // r: another box, turned 20° about z, elsewhere
    const Shape r = transformed(make_centred_box(2, 3, 1.5, "r"), rotation_deg(20, {0, 0, 1}), {4, -1, 2});
    const PartPairNormalization n = normalize_part_pair(o.vertices, moments_of(o), r.vertices, moments_of(r), 0.785);
    EXPECT_NEAR(n.rotation_degrees, 20.0, 1e-6);
    const RowMatrixX3d a = n.original.apply(o.vertices), b = n.reference.apply(r.vertices);
    for (int k = 0; k < 3; ++k) {
        EXPECT_NEAR(a.col(k).minCoeff(), b.col(k).minCoeff(), 1e-9) << "axis " << k;
        EXPECT_NEAR(a.col(k).maxCoeff(), b.col(k).maxCoeff(), 1e-9) << "axis " << k;
        EXPECT_NEAR(a.col(k).minCoeff(), -a.col(k).maxCoeff(), 1e-9) << "centred";
    }
    // the PCA order: o's longest axis (3, along z) is its first
    EXPECT_NEAR(a.col(0).maxCoeff() - a.col(0).minCoeff(), 3.0, 1e-9);
    // beyond max_rotation the pair keeps its orientation
    EXPECT_EQ(normalize_part_pair(o.vertices, moments_of(o), r.vertices, moments_of(r), 0.1).rotation_degrees, 0.0);
}

TEST(PartNormalization, ProjectionCentreIsInsideWhenTheCentroidIsNot) {
    MeshBuilder b;  // two boxes side by side: the centroid lies in the gap between them
    b.add_box({0, 0, 0}, {1, 1, 1}, 0);
    b.add_box({1.5, 0, 0}, {2.5, 1, 1}, 0);
    const Shape s = b.build("pair");
    const Triangulation t = triangulate(s);
    const Vector3 c(1.25, 0.5, 0.5);
    bool inside = true;
    const Vector3 centre = projection_centre(s.vertices, t.triangles, c, &inside);
    EXPECT_FALSE(inside);
    EXPECT_NEAR(winding_number(s.vertices, t.triangles, centre), 1.0, 1e-9);
    // the nearest box's middle along the ray through the closest surface point
    EXPECT_NEAR(centre.y(), 0.5, 1e-6);
    EXPECT_NEAR(std::abs(centre.x() - 1.25), 0.75, 1e-6);
    const Shape box = make_box();
    const Triangulation tb = triangulate(box);
    EXPECT_EQ(projection_centre(box.vertices, tb.triangles, Vector3(0.3, 0.4, 0.5), &inside), Vector3(0.3, 0.4, 0.5));
    EXPECT_TRUE(inside);
}

TEST(PartNormalization, SphereRotationUndoesARotatedEmbedding) {
    const Shape box = make_subdivided_box(4, Vector3(-1, -1, -1), Vector3(1, 1, 1));
    const Triangulation t = triangulate(box);
    const Matrix3 R = rotation_deg(37, {1, 2, 3});
    RowMatrixX3d S = box.vertices.rowwise().normalized();
    S = S * R;  // rows Rᵀ d: the centre projection turned by Rᵀ
    const Matrix3 Q = sphere_rotation(S, box.vertices, t.triangles, Vector3::Zero());
    EXPECT_LT((Q - R).norm(), 1e-9);
}

/// How often each (shape, vertex) appears in the sequence.
std::map<std::pair<int, int>, int> origins(const MorphSequence& s) {
    std::map<std::pair<int, int>, int> count;
    for (int v = 0; v < s.vertex_count; ++v) ++count[{s.vertex_shape[v], s.vertex_index[v]}];
    return count;
}

int euler(const MorphSequence& s) {
    std::set<std::pair<int, int>> edges;
    std::set<int> used;
    for (std::size_t f = 0; f + 1 < s.face_offsets.size(); ++f)
        for (int c = s.face_offsets[f]; c < s.face_offsets[f + 1]; ++c) {
            const int a = s.face_indices[c], n = c + 1 < s.face_offsets[f + 1] ? c + 1 : s.face_offsets[f];
            edges.emplace(std::min(a, s.face_indices[n]), std::max(a, s.face_indices[n]));
            used.insert(a);
        }
    return static_cast<int>(used.size() - edges.size() + s.face_offsets.size() - 1);
}

TEST(SphericalBlend, EndKeysAreTheTwoSurfacesOnOneClosedCombinedMesh) {
    const Shape source = make_subdivided_box(4, Vector3(0, 0, 0), Vector3(1, 1, 2), "box");
    const Shape target = transformed(make_subdivided_box(3, Vector3(-1, -1, -1), Vector3(1, 1, 1), "cube"),
                                     rotation_deg(10, {0, 0, 1}), {5, 0, 0}, 0.8);
    SphericalBlendOptions options;
    options.weights = {0.0, 0.5, 1.0};
    options.alignment.mode = AlignmentMode::World;
    const SphericalBlendResult r = morph_spherical(source, target, options);
    const MorphSequence& s = r.sequence;
    ASSERT_EQ(r.report.pairs.size(), 1u);
    const SphericalPairReport& p = r.report.pairs[0];
    EXPECT_FALSE(p.vertex_blend);
    EXPECT_EQ(p.source_inverted + p.target_inverted + p.combined_inverted, 0);
    EXPECT_EQ(s.vertex_count, source.vertex_count() + target.vertex_count() + p.crossings);
    EXPECT_EQ(euler(s), 2);
    const auto count = origins(s);
    for (int v = 0; v < source.vertex_count(); ++v) EXPECT_EQ(count.at({0, v}), 1) << "source vertex " << v;
    for (int v = 0; v < target.vertex_count(); ++v) EXPECT_EQ(count.at({1, v}), 1) << "target vertex " << v;
    const RowMatrixX3d first = key(s, 0), last = key(s, 2);
    for (int v = 0; v < s.vertex_count; ++v) {
        if (s.vertex_shape[v] == 0) {
            EXPECT_EQ(first.row(v), source.vertices.row(s.vertex_index[v]).cast<float>().cast<double>());
        } else if (s.vertex_shape[v] == 1) {
            EXPECT_LT((last.row(v) - target.vertices.row(s.vertex_index[v])).norm(), 1e-5);
        }
    }
    // the corner maps: one row per output corner in each shape, weights summing to 1
    ASSERT_EQ(s.corner_maps.size(), 2u);
    for (const CornerMap& m : s.corner_maps) {
        ASSERT_EQ(m.face.size(), s.face_indices.size());
        for (std::size_t c = 0; c < m.face.size(); ++c)
            EXPECT_NEAR(m.weights[3 * c] + m.weights[3 * c + 1] + m.weights[3 * c + 2], 1.0, 1e-6);
    }
}

TEST(SphericalBlend, PartsThatAreNotOnePieceGetTheirNameOrTheFallback) {
    MeshBuilder b;  // one part made of two separate boxes
    b.add_box({0, 0, 0}, {1, 1, 1}, 7);
    b.add_box({2, 0, 0}, {3, 1, 1}, 7);
    const Shape source = b.build("twins");
    const Shape target = make_subdivided_box(2, Vector3(0, 0, 0), Vector3(3, 1, 1), "bar");
    try {
        morph_spherical(source, target);
        FAIL() << "expected Unsupported";
    } catch (const Unsupported& e) {
        EXPECT_NE(std::string(e.what()).find("source part 7 of 'twins'"), std::string::npos) << e.what();
        EXPECT_NE(std::string(e.what()).find("connected pieces"), std::string::npos) << e.what();
    }
    SphericalBlendOptions options;
    options.vertex_blend_fallback = true;
    const SphericalBlendResult r = morph_spherical(source, target, options);
    ASSERT_EQ(r.report.pairs.size(), 1u);
    EXPECT_TRUE(r.report.pairs[0].vertex_blend);
    EXPECT_EQ(r.sequence.vertex_count, source.vertex_count());
    EXPECT_EQ(key(r.sequence, 0), source.vertices.cast<float>().cast<double>());
}

}  // namespace
}  // namespace shapeblend
