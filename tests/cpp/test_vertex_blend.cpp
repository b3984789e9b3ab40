// The fast part-pair morph of seed 000 (morph/vertex_blend.h): key 0 is the source, the last
// key reaches a same-topology target placed per DESIGN.md, linear keys, partial blends (§7),
// unmatched parts kept, weights validated, progress and cancellation, robustness.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <string>
#include <vector>

#include "analysis/normalization.h"
#include "core/errors.h"
#include "morph/vertex_blend.h"
#include "generators.h"

namespace shapeblend {
namespace {

using test::key;

std::size_t key_count(const MorphSequence& s) { return s.keys.size() / (3 * static_cast<std::size_t>(s.vertex_count)); }

VertexBlendOptions with_weights(std::vector<double> weights) {
    VertexBlendOptions o;
    o.weights = std::move(weights);
    return o;
}

/// with_weights in world size (before issue 12 item 3): eq. 7 at w itself, the size blended linearly.
VertexBlendOptions world_sized(std::vector<double> weights) {
    VertexBlendOptions o = with_weights(std::move(weights));
    o.size = SizeMode::World;
    return o;
}

Vector3 centroid_of(const Shape& s) { return shape_frame(s, triangulate(s)).centroid; }

double max_abs(const RowMatrixX3d& m) { return m.cwiseAbs().maxCoeff(); }

/// The vertices of part p in key k minus its first vertex, and the same in the source, × factor.
double rigid_scaled_error(const RowMatrixX3d& k, const Shape& source, const Part& part, double factor) {
    double worst = 0;
    const int v0 = part.vertices.front();
    for (const int v : part.vertices) {
        const Eigen::RowVector3d expected = factor * (source.vertices.row(v) - source.vertices.row(v0));
        worst = std::max(worst, (k.row(v) - k.row(v0) - expected).cwiseAbs().maxCoeff());
    }
    return worst;
}

TEST(VertexBlend, FirstKeyIsTheSourceExactlyAndTopologyIsTheSources) {
    const Shape source = test::make_table("source"), target = test::make_table("target", 1.4);
    const VertexBlendResult r = morph_vertex_blend(source, target, with_weights({0.0, 0.5, 1.0}));
    const MorphSequence& s = r.sequence;
    ASSERT_EQ(s.vertex_count, source.vertex_count());
    ASSERT_EQ(key_count(s), 3u);
    EXPECT_EQ(s.weights, (std::vector<double>{0.0, 0.5, 1.0}));
    const Eigen::Map<const RowMatrixX3f> k0(s.keys.data(), s.vertex_count, 3);
    EXPECT_EQ(RowMatrixX3f(k0), RowMatrixX3f(source.vertices.cast<float>()));
    EXPECT_EQ(s.face_indices, source.face_indices);
    EXPECT_EQ(s.face_offsets, source.face_offsets);
    EXPECT_EQ(s.vertex_shape, std::vector<int>(static_cast<std::size_t>(s.vertex_count), 0));
    for (int v = 0; v < s.vertex_count; ++v) EXPECT_EQ(s.vertex_index[static_cast<std::size_t>(v)], v);
    EXPECT_EQ(s.face_shape, std::vector<int>(static_cast<std::size_t>(source.face_count()), 0));
    for (int f = 0; f < source.face_count(); ++f) EXPECT_EQ(s.face_index[static_cast<std::size_t>(f)], f);
}

TEST(VertexBlend, MovedAndScaledCopyEndsAtTheSourceCentreWithTheTargetSize) {
    // target = 1.5 · source + d (same topology): every key is the source scaled by (1 − w) + 1.5 w
    // about the source's centre, so the last key is the target placed at the source's centre.
    const Shape source = test::make_table("source");
    const Shape target = test::transformed(source, Matrix3::Identity(), Vector3(3, -2, 1), 1.5);
    const std::vector<double> weights = {0.0, 0.25, 0.5, 1.0};
    const VertexBlendResult r = morph_vertex_blend(source, target, world_sized(weights));
    EXPECT_EQ(r.report.alignment.candidate, "identity");
    EXPECT_EQ(r.report.matching.target_of_source, (std::vector<int>{0, 1, 2, 3, 4}));
    EXPECT_EQ(r.report.blended_parts, (std::vector<int>{0, 1, 2, 3, 4}));
    for (const PartDeviation& d : r.report.deviations) EXPECT_LT(d.max_distance, 1e-9);
    const Vector3 c = centroid_of(source);
    for (std::size_t k = 0; k < weights.size(); ++k) {
        const double factor = 1.0 + 0.5 * weights[k];
        const RowMatrixX3d expected = ((source.vertices.rowwise() - c.transpose()) * factor).rowwise() + c.transpose();
        EXPECT_LT(max_abs(key(r.sequence, k) - expected), 1e-5) << "key " << k;
    }
    // the last key is the target moved so that its centre is the source's
    const RowMatrixX3d placed_target = target.vertices.rowwise() + (c - centroid_of(target)).transpose();
    EXPECT_LT(max_abs(key(r.sequence, 3) - placed_target), 1e-5);
}

TEST(VertexBlend, CubeMovedAndScaledEndsAtTheSourceCentreWithTheTargetSize) {
    // the same property for a shape whose covariance is isotropic (a cube split 2×2 per face)
    const Shape source = test::make_subdivided_box(2, Vector3::Zero(), Vector3::Ones(), "cube");
    const Shape target = test::transformed(source, Matrix3::Identity(), Vector3(3, -2, 1), 1.5);
    const VertexBlendResult r = morph_vertex_blend(source, target, with_weights({0.0, 1.0}));
    const Vector3 c = centroid_of(source);
    const RowMatrixX3d expected = ((source.vertices.rowwise() - c.transpose()) * 1.5).rowwise() + c.transpose();
    // passes because source and target coincide exactly once normalized, so PCA returns the same
    // (arbitrary) frame for both; compare CubeToANearlyIdenticalCubeEndsOnTheTarget
    EXPECT_LT(max_abs(key(r.sequence, 1) - expected), 1e-5);
}

TEST(VertexBlend, CubeToANearlyIdenticalCubeEndsOnTheTarget) {
    // the target is the source cube with one vertex nudged by 1e-6: the last key must be the target
    // (to float precision), whatever frame PCA picks for an isotropic covariance
    const Shape source = test::make_subdivided_box(2, Vector3::Zero(), Vector3::Ones(), "cube");
    Shape target = source;
    target.vertices(13, 0) += 1e-6;
    const VertexBlendResult r = morph_vertex_blend(source, target, with_weights({0.0, 1.0}));
    const RowMatrixX3d expected = target.vertices.rowwise() + (centroid_of(source) - centroid_of(target)).transpose();
    const double error = max_abs(key(r.sequence, 1) - expected);
    EXPECT_LT(error, 1e-4);
}

/// Three boxes in a row along x; the middle one (part 1) is centred at x = middle_x.
Shape three_in_a_row(double middle_x, const std::string& name) {
    test::MeshBuilder b;
    b.add_box({-3, -0.5, -0.5}, {-1.2, 0.5, 0.5}, 0);
    b.add_box({middle_x - 0.4, -0.3, -0.3}, {middle_x + 0.4, 0.3, 0.3}, 1);
    b.add_box({1.2, -0.5, -0.5}, {3, 0.5, 0.5}, 2);
    return b.build(name);
}

TEST(VertexBlend, KeysInterpolateLinearlyForASingleTranslatedPart) {
    // Only the middle box differs. Every part's correspondence is exact, so in the normalized space
    // key k is (1 - w) Vs + w Vt (eq. 7), and the world key is that times the interpolated size
    // plus the source's centre (DESIGN.md placement).
    const Shape source = three_in_a_row(-0.1, "source"), target = three_in_a_row(0.15, "target");
    const std::vector<double> weights = {0.0, 0.2, 0.5, 0.7, 1.0};
    for (const bool relink : {false, true}) {
        VertexBlendOptions options = world_sized(weights);
        options.relink = relink;
        const VertexBlendResult r = morph_vertex_blend(source, target, options);
        SCOPED_TRACE(relink ? "relinked" : "not relinked");
        ASSERT_EQ(r.report.blended_parts, (std::vector<int>{0, 1, 2}));
        ASSERT_EQ(r.report.alignment.candidate, "identity");
        const Placement& ps = r.report.alignment.source;
        const Placement& pt = r.report.alignment.target;
        const RowMatrixX3d Vs = ps.apply(source.vertices), Vt = pt.apply(target.vertices);
        for (std::size_t k = 0; k < weights.size(); ++k) {
            const double w = weights[k], size = (1 - w) * ps.scale + w * pt.scale;
            const RowMatrixX3d normalized = ((key(r.sequence, k).rowwise() - ps.centre.transpose()) / size).eval();
            EXPECT_LT(max_abs(normalized - ((1 - w) * Vs + w * Vt)), 1e-6) << "key " << k;
        }
        // the last key: the target with its centre moved onto the source's
        const RowMatrixX3d expected_last = target.vertices.rowwise() + (centroid_of(source) - centroid_of(target)).transpose();
        EXPECT_LT(max_abs(key(r.sequence, 4) - expected_last), 1e-5);
    }
}

TEST(VertexBlend, WorldModeEndsOnTheTargetWhereItStands) {
    const Shape source = test::make_table("source");
    const Shape target = test::translated(source, Vector3(0.1, 0.0, 0.05));
    VertexBlendOptions options = with_weights({0.0, 1.0});
    options.alignment.mode = AlignmentMode::World;
    const VertexBlendResult r = morph_vertex_blend(source, target, options);
    EXPECT_EQ(r.report.alignment.candidate, "world");
    ASSERT_EQ(r.report.blended_parts.size(), 5u);
    EXPECT_LT(max_abs(key(r.sequence, 1) - target.vertices), 1e-5);
}

TEST(VertexBlend, WorldModeCentreTravelsFromSourceToTarget) {
    // far apart in the world, yet matched part by part (World normalizes like Centres): the
    // morph's centre travels, so the last key is the target where it stands and the middle key
    // is the same shape half-way
    const Shape source = test::make_table("source");
    const Shape target = test::translated(source, Vector3(10, -4, 2));
    VertexBlendOptions options = with_weights({0.0, 0.5, 1.0});
    options.alignment.mode = AlignmentMode::World;
    const VertexBlendResult r = morph_vertex_blend(source, target, options);
    ASSERT_EQ(r.report.blended_parts.size(), 5u);
    EXPECT_LT(max_abs(key(r.sequence, 1) - test::translated(source, Vector3(5, -2, 1)).vertices), 1e-5);
    EXPECT_LT(max_abs(key(r.sequence, 2) - target.vertices), 1e-5);
}

TEST(VertexBlend, LooseVerticesStayWhereTheyAre) {
    test::MeshBuilder b;
    test::add_table(b);
    const int loose = b.add_vertex({3, 3, 3});  // no face uses it
    const Shape source = b.build("loose"), target = test::make_table("target", 1.3);
    const VertexBlendResult r = morph_vertex_blend(source, target);
    for (std::size_t k = 0; k < key_count(r.sequence); ++k)
        EXPECT_EQ(Eigen::RowVector3d(key(r.sequence, k).row(loose)), Eigen::RowVector3d(3, 3, 3)) << "key " << k;
}

TEST(VertexBlend, PartialBlendKeepsUnselectedPartsAsInTheSource) {
    const Shape source = test::make_table("source"), target = test::make_table("target", 1.3);
    const std::vector<Part> parts = split_parts(source, triangulate(source));
    const std::vector<double> weights = {0.0, 0.5, 1.0};
    for (const bool relink : {true, false}) {
        VertexBlendOptions options = world_sized(weights);
        options.blend_parts = {1};
        options.relink = relink;
        const VertexBlendResult r = morph_vertex_blend(source, target, options);
        SCOPED_TRACE(relink ? "relinked" : "not relinked");
        ASSERT_EQ(r.report.blended_parts, (std::vector<int>{1}));
        ASSERT_EQ(r.report.matching.target_of_source[1], 1);
        const double ss = r.report.alignment.source_size, st = r.report.alignment.target_size;
        for (std::size_t k = 0; k < weights.size(); ++k) {
            const RowMatrixX3d kk = key(r.sequence, k);
            const double factor = ((1 - weights[k]) * ss + weights[k] * st) / ss;  // the overall size interpolates
            for (const int p : {0, 2, 3, 4}) EXPECT_LT(rigid_scaled_error(kk, source, parts[static_cast<std::size_t>(p)], factor), 1e-5) << "key " << k << " part " << p;
        }
        // the selected leg does change: it ends as long as the target's (1.3) in the target's scale
        const RowMatrixX3d last = key(r.sequence, 2);
        double lo = 1e9, hi = -1e9;
        for (const int v : parts[1].vertices) lo = std::min(lo, last(v, 2)), hi = std::max(hi, last(v, 2));
        EXPECT_NEAR(hi - lo, 1.3, 1e-4);
    }
}

/// A 2×1×0.8 box (part 0) and a box of length `right` (part 1) built on its +x face: the four
/// vertices of that face (ids 1, 3, 5, 7) belong to both parts.
Shape shared_face_bar(double right, const std::string& name) {
    test::MeshBuilder b;
    b.add_box({-2, -0.5, -0.4}, {0, 0.5, 0.4}, 0);
    const int f = b.add_vertex({right, -0.5, -0.4});  // 8..11: the far corners, bit 0 → y, bit 1 → z
    b.add_vertex({right, 0.5, -0.4}), b.add_vertex({right, -0.5, 0.4}), b.add_vertex({right, 0.5, 0.4});
    b.add_face({f + 0, f + 1, f + 3, f + 2}, 1);  // +x
    b.add_face({1, f + 0, f + 2, 5}, 1);          // -y
    b.add_face({3, 7, f + 3, f + 1}, 1);          // +y
    b.add_face({1, 3, f + 1, f + 0}, 1);          // -z
    b.add_face({5, f + 2, f + 3, 7}, 1);          // +z
    return b.build(name);
}

TEST(VertexBlend, SharedVertexTakesTheMeanOfItsParts) {
    // only part 1 blends: its own vertices reach the target, part 0's stay, and the four shared
    // vertices end half-way (the mean of "blended" and "kept"); no re-linking so that the
    // positions are eq. 7's alone
    const Shape source = shared_face_bar(1.5, "source"), target = shared_face_bar(1.6, "target");
    VertexBlendOptions options = with_weights({0.0, 1.0});
    options.blend_parts = {1};
    options.relink = false;
    const VertexBlendResult r = morph_vertex_blend(source, target, options);
    ASSERT_EQ(r.report.blended_parts, (std::vector<int>{1}));
    const Placement& ps = r.report.alignment.source;
    const Placement& pt = r.report.alignment.target;
    const RowMatrixX3d Vs = ps.apply(source.vertices), Vt = pt.apply(target.vertices);
    const RowMatrixX3d last = key(r.sequence, 1);
    for (int v = 0; v < source.vertex_count(); ++v) {
        const bool shared = v == 1 || v == 3 || v == 5 || v == 7, blended = v >= 8;
        const Eigen::RowVector3d normalized = shared ? Eigen::RowVector3d((Vs.row(v) + Vt.row(v)) / 2)
                                                     : blended ? Eigen::RowVector3d(Vt.row(v)) : Eigen::RowVector3d(Vs.row(v));
        const Eigen::RowVector3d expected = normalized * pt.scale + ps.centre.transpose();
        EXPECT_LT((last.row(v) - expected).cwiseAbs().maxCoeff(), 1e-5) << "vertex " << v;
    }
}

TEST(VertexBlend, KeysAreContinuousAtBothEnds) {
    const Shape source = test::make_table("source"), target = test::make_table("target", 1.3);
    const VertexBlendResult r = morph_vertex_blend(source, target, with_weights({0.0, 1e-6, 1.0 - 1e-6, 1.0}));
    EXPECT_LT(max_abs(key(r.sequence, 1) - key(r.sequence, 0)), 1e-4);
    EXPECT_LT(max_abs(key(r.sequence, 2) - key(r.sequence, 3)), 1e-4);
    EXPECT_GT(max_abs(key(r.sequence, 3) - key(r.sequence, 0)), 0.1);  // and the morph does move
}

TEST(VertexBlend, OnePartShapesAlwaysBlend) {
    // a box and a tetrahedron are far apart in dH, but two one-part shapes always match; at w = 1
    // every vertex is a mean of (placed) target vertices, inside the target's bounding box
    const Shape source = test::make_centred_box(2, 1, 0.5), target = test::make_tetrahedron();
    VertexBlendOptions options = with_weights({0.0, 1.0});
    options.alignment.mode = AlignmentMode::Centres;
    const VertexBlendResult r = morph_vertex_blend(source, target, options);
    ASSERT_EQ(r.report.matching.pairs.size(), 1u);
    EXPECT_GT(r.report.matching.pairs[0].distance, options.matching.similarity_threshold);
    EXPECT_EQ(r.report.blended_parts, (std::vector<int>{0}));
    const RowMatrixX3d placed = target.vertices.rowwise() + (centroid_of(source) - centroid_of(target)).transpose();
    const Eigen::RowVector3d lo = placed.colwise().minCoeff(), hi = placed.colwise().maxCoeff();
    const RowMatrixX3d last = key(r.sequence, 1);
    for (Eigen::Index v = 0; v < last.rows(); ++v) {
        EXPECT_TRUE((last.row(v).array() >= lo.array() - 1e-5).all()) << v;
        EXPECT_TRUE((last.row(v).array() <= hi.array() + 1e-5).all()) << v;
    }
}

TEST(VertexBlend, BlendPartsOutOfRangeThrow) {
    const Shape table = test::make_table();
    for (const int bad : {-1, 5}) {
        VertexBlendOptions options;
        options.blend_parts = {0, bad};
        EXPECT_THROW(morph_vertex_blend(table, table, options), InvalidInput) << bad;
    }
}

TEST(VertexBlend, UnmatchedPartsAreKept) {
    // the target has only the two legs at y = -0.55: source legs 3 and 4 have no counterpart
    const Shape source = test::make_table("source"), target = test::make_table("target", 0.9, 2);
    const std::vector<Part> parts = split_parts(source, triangulate(source));
    const std::vector<double> weights = {0.0, 0.5, 1.0};
    const VertexBlendResult r = morph_vertex_blend(source, target, with_weights(weights));
    EXPECT_EQ(r.report.matching.target_of_source, (std::vector<int>{0, 1, 2, -1, -1}));
    EXPECT_EQ(r.report.blended_parts, (std::vector<int>{0, 1, 2}));
    EXPECT_EQ(r.sequence.vertex_count, source.vertex_count());  // target-only parts never appear
    const double ss = r.report.alignment.source_size, st = r.report.alignment.target_size;
    for (std::size_t k = 0; k < weights.size(); ++k) {
        const double factor = ((1 - weights[k]) * ss + weights[k] * st) / ss;
        for (const int p : {3, 4}) EXPECT_LT(rigid_scaled_error(key(r.sequence, k), source, parts[static_cast<std::size_t>(p)], factor), 1e-5);
    }
}

TEST(VertexBlend, BadWeightsThrowInvalidInput) {
    const Shape table = test::make_table();
    const double nan = std::numeric_limits<double>::quiet_NaN(), inf = std::numeric_limits<double>::infinity();
    const std::vector<std::vector<double>> bad = {
        {}, {nan}, {0.0, nan}, {inf}, {-0.1, 0.5}, {0.5, 1.1}, {0.5, 0.5}, {0.6, 0.4}, {0.0, 1.0, 1.0}};
    for (const auto& w : bad) {
        EXPECT_THROW(check_weights(w), InvalidInput) << ::testing::PrintToString(w);
        EXPECT_THROW(morph_vertex_blend(table, table, with_weights(w)), InvalidInput) << ::testing::PrintToString(w);
    }
    for (const auto& w : std::vector<std::vector<double>>{{0.0}, {1.0}, {0.3}, {0.0, 1e-9, 1.0}}) EXPECT_NO_THROW(check_weights(w));
}

TEST(VertexBlend, OtherBadOptionsThrowInvalidInput) {
    const Shape table = test::make_table();
    VertexBlendOptions o;
    o.samples_per_part = 0;
    EXPECT_THROW(morph_vertex_blend(table, table, o), InvalidInput);
    o = {};
    o.sample_spacing = 0;
    EXPECT_THROW(morph_vertex_blend(table, table, o), InvalidInput);
    o = {};
    o.matching.similarity_threshold = -1;
    EXPECT_THROW(morph_vertex_blend(table, table, o), InvalidInput);
}

TEST(VertexBlend, ProgressIsReportedInOrderAndCanCancel) {
    const Shape source = test::make_table("source"), target = test::make_table("target", 1.2);
    std::vector<double> fractions;
    std::vector<std::string> stages;
    morph_vertex_blend(source, target, {}, Progress([&](double f, const std::string& stage) {
                           fractions.push_back(f), stages.push_back(stage);
                           return true;
                       }));
    ASSERT_FALSE(fractions.empty());
    for (std::size_t i = 0; i < fractions.size(); ++i) {
        EXPECT_GE(fractions[i], 0.0);
        EXPECT_LE(fractions[i], 1.0);
        if (i > 0) {
            EXPECT_GE(fractions[i], fractions[i - 1]) << stages[i];
        }
    }
    EXPECT_NEAR(fractions.back(), 1.0, 1e-12);
    for (const char* stage : {"preprocess", "match parts", "correspond vertices", "write keys"})
        EXPECT_NE(std::find(stages.begin(), stages.end(), stage), stages.end()) << stage;

    for (const char* stop_at : {"preprocess", "correspond vertices", "write keys"}) {
        const Progress cancel([&](double, const std::string& stage) { return stage != stop_at; });
        EXPECT_THROW(morph_vertex_blend(source, target, {}, cancel), Cancelled) << stop_at;
    }
}

TEST(VertexBlend, DeterministicForTheSameInputs) {
    const Shape source = test::make_table("source"), target = test::make_subdivided_box(2, {-1, -0.5, 0}, {1, 0.5, 1});
    const VertexBlendResult a = morph_vertex_blend(source, target), b = morph_vertex_blend(source, target);
    EXPECT_EQ(a.sequence.keys, b.sequence.keys);
}

// ---- robustness: what real models contain (DESIGN.md "Robustness by method") -----------

bool all_finite(const MorphSequence& s) {
    return std::all_of(s.keys.begin(), s.keys.end(), [](float x) { return std::isfinite(x); });
}

void expect_finite_morph(const Shape& source, const Shape& target) {
    const VertexBlendResult r = morph_vertex_blend(source, target);
    EXPECT_TRUE(all_finite(r.sequence));
    EXPECT_EQ(key_count(r.sequence), 6u);
    const Eigen::Map<const RowMatrixX3f> k0(r.sequence.keys.data(), r.sequence.vertex_count, 3);
    EXPECT_EQ(RowMatrixX3f(k0), RowMatrixX3f(source.vertices.cast<float>()));
    const VertexBlendResult back = morph_vertex_blend(target, source);
    EXPECT_TRUE(all_finite(back.sequence));
}

TEST(VertexBlendRobustness, DegenerateFacesGiveFiniteKeys) {
    test::MeshBuilder b;
    test::add_table(b);
    b.add_face({0, 1, 1}, 0);  // a repeated corner, in the top
    const int a = b.add_vertex({0, 0, 2}), c = b.add_vertex({1, 0, 2}), d = b.add_vertex({2, 0, 2});
    b.add_face({a, c, d}, 0);  // collinear corners
    expect_finite_morph(b.build("degenerate"), test::make_table("target", 1.2));
}

TEST(VertexBlendRobustness, PartMadeOfOneZeroAreaTriangleGivesFiniteKeys) {
    test::MeshBuilder b;
    test::add_table(b);
    const int a = b.add_vertex({0, 0, 1.5}), c = b.add_vertex({0.2, 0, 1.5}), d = b.add_vertex({0.4, 0, 1.5});
    b.add_face({a, c, d}, 9);  // a whole part of zero area
    const Shape source = b.build("sliver");
    expect_finite_morph(source, test::make_table("target", 1.2));
    expect_finite_morph(source, source);
}

TEST(VertexBlendRobustness, NonManifoldEdgeGivesFiniteKeys) {
    // three quads sharing the edge (0,0,1)-(0,0,2) as one part, beside a table
    test::MeshBuilder b;
    test::add_table(b);
    const int p = b.add_vertex({0, 0, 1.2}), q = b.add_vertex({0, 0, 1.8});
    for (int i = 0; i < 3; ++i) {
        const double angle = 2.0 * std::numbers::pi * i / 3;
        const Vector3 out(0.5 * std::cos(angle), 0.5 * std::sin(angle), 0);
        const int r = b.add_vertex(Vector3(0, 0, 1.8) + out), s = b.add_vertex(Vector3(0, 0, 1.2) + out);
        b.add_face({p, q, r, s}, 5);
    }
    const Shape source = b.build("book");
    expect_finite_morph(source, test::make_table("target", 1.2));
    expect_finite_morph(source, source);
}

TEST(VertexBlendRobustness, OpenPartsGiveFiniteKeys) {
    test::MeshBuilder b, t;
    b.add_box({-1, -0.6, 0.9}, {1, 0.6, 1.0}, 0);
    t.add_box({-1, -0.6, 1.1}, {1, 0.6, 1.2}, 0);
    for (int i = 0; i < 4; ++i) {
        const double x = i % 2 ? 0.8 : -0.95, y = i / 2 ? 0.4 : -0.55;
        b.add_box({x, y, 0}, {x + 0.15, y + 0.15, 0.9}, i + 1, /*open_top=*/true);
        t.add_box({x, y, 0}, {x + 0.15, y + 0.15, 1.1}, i + 1, /*open_top=*/true);
    }
    expect_finite_morph(b.build("open"), t.build("open target"));
}

TEST(VertexBlendRobustness, InterpenetratingAndSharedVertexPartsGiveFiniteKeys) {
    // two parts crossing each other, and a third sharing a vertex with the first
    test::MeshBuilder b;
    b.add_box({-1, -0.2, -0.2}, {1, 0.2, 0.2}, 0);
    b.add_box({-0.2, -1, -0.2}, {0.2, 1, 0.2}, 1);
    const int v = b.add_vertex({1, 1, 1});
    b.add_face({7, v, 3}, 2);  // vertex 7 and 3 belong to part 0 too
    const Shape source = b.build("cross");
    expect_finite_morph(source, test::make_table("target"));
    expect_finite_morph(source, test::transformed(source, Matrix3::Identity(), Vector3(0.1, 0, 0), 1.2));
}

}  // namespace
}  // namespace shapeblend
