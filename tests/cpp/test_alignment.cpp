// Placing the target against the source: PCA candidates within max_rotation, the identity
// preference, World/Centres modes and the normalized placement (matching/alignment.h).
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <string>

#include "analysis/normalization.h"
#include "core/errors.h"
#include "matching/alignment.h"
#include "morph/key_placement.h"
#include "generators.h"

namespace shapeblend {
namespace {

/// A 4×2×1 slab with a 1×1×0.5 bump on top: mirror-symmetric in x and y only, so its PCA axes
/// are the coordinate axes with distinct variances and it has one non-trivial rotation symmetry
/// (180° about z).
Shape bump_box() {
    test::MeshBuilder b;
    b.add_box({-2, -1, 0}, {2, 1, 1}, 0);
    b.add_box({-0.5, -0.5, 1}, {0.5, 0.5, 1.5}, 1);
    return b.build("bump");
}

struct Prepared {
    Shape shape;
    Triangulation triangles;
    ShapeFrame frame;
    explicit Prepared(Shape s) : shape(std::move(s)), triangles(triangulate(shape)), frame(shape_frame(shape, triangles)) {}
};

PairAlignment align(const Prepared& s, const Prepared& t, const AlignmentOptions& options = {}) {
    return align_pair(s.shape, s.triangles, s.frame, t.shape, t.triangles, t.frame, options);
}

double angle_of(const Matrix3& R) { return Eigen::AngleAxisd(R).angle(); }

/// Largest distance from a placed target vertex to the nearest placed source vertex.
double vertex_set_gap(const RowMatrixX3d& a, const RowMatrixX3d& b) {
    double worst = 0;
    for (Eigen::Index i = 0; i < a.rows(); ++i)
        worst = std::max(worst, std::sqrt((b.rowwise() - a.row(i)).rowwise().squaredNorm().minCoeff()));
    return worst;
}

TEST(AlignPair, TargetRotatedBy30DegreesIsRotatedBack) {
    const Prepared source(bump_box());
    for (const Vector3& axis : {Vector3(0, 0, 1), Vector3(1, 1, 0), Vector3(0.2, -0.5, 1)}) {
        const Matrix3 R = test::rotation_deg(30, axis);
        const Prepared target(test::transformed(source.shape, R, Vector3(3, 1, -2), 1.7));
        const PairAlignment a = align(source, target, {.max_rotation = std::numbers::pi / 4});
        SCOPED_TRACE(a.candidate);
        EXPECT_EQ(a.candidate, "pca 30°");
        EXPECT_NEAR((a.target.rotation - R.transpose()).norm(), 0.0, 1e-6);
        // vertex by vertex, the placed target is the placed source
        EXPECT_NEAR((a.target.apply(target.shape.vertices) - a.source.apply(source.shape.vertices)).cwiseAbs().maxCoeff(), 0.0, 1e-6);
        EXPECT_LT(a.residual, 0.05);
        EXPECT_NEAR(a.source_size, source.frame.size, 1e-12);
        EXPECT_NEAR(a.target_size, 1.7 * source.frame.size, 1e-9);
    }
}

TEST(AlignPair, QuarterTurnAboutUpIsKeptWithTheDefaultLimit) {
    const Prepared source(bump_box());
    const Prepared target(test::transformed(source.shape, test::rotation_deg(90, Vector3::UnitZ()), Vector3(0, 0, 1)));
    const PairAlignment a = align(source, target);
    EXPECT_EQ(a.candidate, "identity");
    EXPECT_EQ(a.target.rotation, Matrix3::Identity());
    EXPECT_GT(vertex_set_gap(a.target.apply(target.shape.vertices), a.source.apply(source.shape.vertices)), 0.1);
}

TEST(AlignPair, QuarterTurnAboutUpIsUndoneWithMaxRotationPi) {
    const Prepared source(bump_box());
    const Prepared target(test::transformed(source.shape, test::rotation_deg(90, Vector3::UnitZ()), Vector3(0, 0, 1)));
    const PairAlignment a = align(source, target, {.max_rotation = std::numbers::pi});
    SCOPED_TRACE(a.candidate);
    EXPECT_NEAR(angle_of(a.target.rotation), std::numbers::pi / 2, 1e-6);  // -90° about z, or +90° (the 180° symmetry)
    EXPECT_NEAR(std::abs(Eigen::AngleAxisd(a.target.rotation).axis().z()), 1.0, 1e-6);
    EXPECT_LT(vertex_set_gap(a.target.apply(target.shape.vertices), a.source.apply(source.shape.vertices)), 1e-6);
}

TEST(AlignPair, UpsideDownTargetIsTurnedOverOnlyWithMaxRotationPi) {
    const Prepared source(bump_box());
    const Prepared target(test::transformed(source.shape, test::rotation_deg(180, Vector3::UnitX())));
    EXPECT_EQ(align(source, target).target.rotation, Matrix3::Identity());
    const PairAlignment a = align(source, target, {.max_rotation = std::numbers::pi});
    EXPECT_LT(vertex_set_gap(a.target.apply(target.shape.vertices), a.source.apply(source.shape.vertices)), 1e-6);
}

TEST(AlignPair, IdentityIsPreferredForTheSameOrientation) {
    // the 180° turn about z fits as well as the identity (the bump box's symmetry); the identity wins
    const Prepared source(bump_box());
    const Prepared target(test::transformed(source.shape, Matrix3::Identity(), Vector3(-4, 2, 7), 0.5));
    const PairAlignment a = align(source, target, {.max_rotation = std::numbers::pi});
    EXPECT_EQ(a.candidate, "identity");
    EXPECT_EQ(a.target.rotation, Matrix3::Identity());
    EXPECT_LT(a.residual, 0.05);

    const Prepared table(test::make_table());
    const PairAlignment same = align(table, table, {.max_rotation = std::numbers::pi});
    EXPECT_EQ(same.candidate, "identity");
    EXPECT_EQ(same.target.rotation, Matrix3::Identity());
}

TEST(AlignPair, WorldModeNormalizesLikeCentresButKeepsNoRotation) {
    // World: the target keeps its place in the world (the morph's centre travels, see
    // VertexBlend.WorldModeEndsOnTheTargetWhereItStands); matching uses the Centres placement
    const Prepared source(bump_box());
    const Prepared target(test::transformed(source.shape, test::rotation_deg(30, Vector3::UnitZ()), Vector3(5, 0, 0), 2));
    const PairAlignment a = align(source, target, {.mode = AlignmentMode::World, .max_rotation = std::numbers::pi});
    EXPECT_EQ(a.candidate, "world");
    EXPECT_EQ(a.mode, AlignmentMode::World);
    EXPECT_EQ(a.target.rotation, Matrix3::Identity());
    EXPECT_NEAR((a.source.centre - source.frame.centroid).norm(), 0.0, 1e-12);
    EXPECT_NEAR((a.target.centre - target.frame.centroid).norm(), 0.0, 1e-12);
    EXPECT_NEAR(a.source.scale, source.frame.size, 1e-12);
    EXPECT_NEAR(a.target.scale, target.frame.size, 1e-12);
    EXPECT_NEAR(a.target_size, 2 * a.source_size, 1e-9);
}

TEST(AlignPair, CentresModeKeepsTheWorldOrientation) {
    const Prepared source(bump_box());
    const Matrix3 R = test::rotation_deg(30, Vector3::UnitZ());
    const Prepared target(test::transformed(source.shape, R, Vector3(5, 0, 0), 2));
    const PairAlignment a = align(source, target, {.mode = AlignmentMode::Centres});
    EXPECT_EQ(a.candidate, "identity");
    EXPECT_EQ(a.target.rotation, Matrix3::Identity());
    EXPECT_NEAR((a.target.centre - target.frame.centroid).norm(), 0.0, 1e-12);
    EXPECT_NEAR(a.target.scale, target.frame.size, 1e-12);
    // placed target = R · placed source
    const RowMatrixX3d s = a.source.apply(source.shape.vertices), t = a.target.apply(target.shape.vertices);
    EXPECT_NEAR((t - s * R.transpose()).cwiseAbs().maxCoeff(), 0.0, 1e-9);
}

TEST(AlignPair, PlacementMapsCentresToZeroAndSizesToOne) {
    const Prepared source(test::transformed(bump_box(), Matrix3::Identity(), Vector3(1, 2, 3), 3));
    const Prepared target(test::transformed(test::make_table(), test::rotation_deg(20, Vector3(1, 0, 1)), Vector3(-5, 0, 1), 0.25));
    for (const AlignmentMode mode : {AlignmentMode::Pca, AlignmentMode::Centres}) {
        const PairAlignment a = align(source, target, {.mode = mode});
        for (const auto& [placement, prepared] : {std::pair{a.source, &source}, std::pair{a.target, &target}}) {
            Shape placed = prepared->shape;
            placed.vertices = placement.apply(prepared->shape.vertices);
            const ShapeFrame f = shape_frame(placed, prepared->triangles);
            EXPECT_NEAR(f.centroid.norm(), 0.0, 1e-12);
            EXPECT_NEAR(f.size, 1.0, 1e-9);
        }
        EXPECT_EQ(a.source.rotation, Matrix3::Identity());
        EXPECT_NEAR((a.target.rotation.transpose() * a.target.rotation - Matrix3::Identity()).norm(), 0.0, 1e-9);
        EXPECT_NEAR(a.target.rotation.determinant(), 1.0, 1e-9);
    }
}

TEST(Placement, ApplyIsRotationOfTheOffsetOverScale) {
    const Placement p{Vector3(1, 2, 3), test::rotation_deg(90, Vector3::UnitZ()), 2.0};
    RowMatrixX3d x(2, 3);
    x << 3, 2, 3, 1, 2, 3;
    RowMatrixX3d expected(2, 3);
    expected << 0, 1, 0, 0, 0, 0;  // (2,0,0) turned to (0,2,0), halved
    EXPECT_NEAR((p.apply(x) - expected).cwiseAbs().maxCoeff(), 0.0, 1e-15);
}

TEST(AlignPair, DeterministicForASeed) {
    const Prepared source(bump_box());
    const Prepared target(test::transformed(source.shape, test::rotation_deg(20, Vector3(1, 2, 0)), Vector3(1, 1, 1)));
    const PairAlignment a = align(source, target, {.seed = 5}), b = align(source, target, {.seed = 5});
    EXPECT_EQ(a.residual, b.residual);
    EXPECT_EQ(a.target.rotation, b.target.rotation);
}

// ---- issue 12 item 4: upright by default; item 3: the size track of key_placement ----

TEST(TurnAbout, KeepsTheTurnAboutUpAndDropsTheTilt) {
    const Matrix3 R = test::rotation_deg(30, Vector3(0, 0, 1)) * test::rotation_deg(40, Vector3(1, 0, 0));
    EXPECT_NEAR((turn_about(R, Vector3::UnitZ()) - test::rotation_deg(30, Vector3(0, 0, 1))).norm(), 0.0, 1e-12);
    const Matrix3 Z = test::rotation_deg(-75, Vector3(0, 0, 1));  // a turn about up only: itself
    EXPECT_NEAR((turn_about(Z, Vector3::UnitZ()) - Z).norm(), 0.0, 1e-12);
    EXPECT_NEAR((turn_about(test::rotation_deg(40, Vector3(0, 1, 0)), Vector3::UnitZ()) - Matrix3::Identity()).norm(), 0.0, 1e-12);
    // about another up axis (+Y): the same, in that axis
    const Matrix3 Y = test::rotation_deg(50, Vector3(0, 1, 0)) * test::rotation_deg(20, Vector3(0, 0, 1));
    EXPECT_NEAR((turn_about(Y, Vector3::UnitY()) - test::rotation_deg(50, Vector3(0, 1, 0))).norm(), 0.0, 1e-12);
}

TEST(AlignPair, TheUprightPlacementKeepsAHorizontalTiltWhileTheMatchingUndoesIt) {
    const Prepared source(bump_box());
    const Matrix3 tilt = test::rotation_deg(20, Vector3(0, 0, 1)) * test::rotation_deg(30, Vector3(1, 0, 0));
    const Prepared target(test::transformed(source.shape, tilt, Vector3(3, 1, -2), 1.5));
    const PairAlignment upright = align(source, target);
    EXPECT_NEAR((upright.target.rotation - tilt.transpose()).norm(), 0.0, 1e-6);  // matching: the whole turn back
    EXPECT_EQ(upright.placement, PlacementMode::Upright);
    EXPECT_NEAR((upright.placement_rotation - turn_about(upright.target.rotation, Vector3::UnitZ())).norm(), 0.0, 1e-12);
    EXPECT_NEAR((upright.placement_rotation * Vector3::UnitZ() - Vector3::UnitZ()).norm(), 0.0, 1e-12);  // up stays up
    const PairAlignment pca = align(source, target, {.placement = PlacementMode::Pca});
    EXPECT_EQ(pca.placement_rotation, pca.target.rotation);
    EXPECT_THROW(align(source, target, {.up = Vector3::Zero()}), InvalidInput);
}

TEST(KeyPlacement, TheSizeIsGeometricTheEndsAreTheWorldBlendsAndTheTurnReachesThePlacement) {
    PairAlignment a;
    a.source = {Vector3(1, 2, 3), Matrix3::Identity(), 2.0};
    a.target = {Vector3(-4, 0, 1), test::rotation_deg(30, Vector3(1, 0, 0)), 50.0};
    a.placement_rotation = Matrix3::Identity();
    const RowMatrixX3d unit = test::transformed(bump_box(), Matrix3::Identity(), Vector3::Zero(), 1.0).vertices;
    const Triangulation T = triangulate(bump_box());
    const SurfaceExtent e = surface_extent(unit, T.triangles);
    for (const double w : {0.0, 0.25, 0.5, 1.0}) {
        const KeyPlacement shape = key_placement(a, SizeMode::Shape, w), world = key_placement(a, SizeMode::World, w);
        EXPECT_DOUBLE_EQ(shape.scale, std::pow(2.0, 1.0 - w) * std::pow(50.0, w));
        EXPECT_DOUBLE_EQ(world.scale, (1.0 - w) * 2.0 + w * 50.0);
        EXPECT_EQ(shape.renormalize, w > 0.0 && w < 1.0);
        RowMatrixX3d placed, old;
        place_positions(shape, e, unit, placed);
        place_positions(world, e, unit, old);
        const SurfaceExtent p = surface_extent(placed, T.triangles);
        if (w > 0.0 && w < 1.0) {  // the key's own extent: size s(w), centre the source's
            EXPECT_NEAR(p.size, shape.scale, 1e-9 * shape.scale);
            EXPECT_NEAR((p.centre - a.source.centre).norm(), 0.0, 1e-9 * shape.scale);
        } else {
            EXPECT_EQ(shape.scale, world.scale);  // the ends: bit for bit the same placement
        }
        // the turn goes from none to placement · matchingᵀ = the inverse of the target's matching turn
        const Matrix3 expected = Eigen::AngleAxisd(-w * 30.0 * std::numbers::pi / 180.0, Vector3::UnitX()).toRotationMatrix();
        EXPECT_NEAR((shape.turn - expected).norm(), 0.0, 1e-12);
        EXPECT_EQ(shape.turned, w > 0.0);
    }
}

}  // namespace
}  // namespace shapeblend
