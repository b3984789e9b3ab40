// Symmetry detection of Jain et al. 2012 §3.1 (analysis/symmetry.h) on analytic part sets: mirrored
// pairs, a table, rings, rows, pinwheels and rows of chiral parts, random boxes.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <limits>
#include <numbers>
#include <random>
#include <vector>

#include "analysis/components.h"
#include "analysis/eigen_transform.h"
#include "analysis/sampling.h"
#include "analysis/symmetry.h"
#include "core/errors.h"
#include "core/geometry.h"
#include "core/mesh_file.h"
#include "core/shape.h"
#include "generators.h"

namespace shapeblend {
namespace {

constexpr double kPi = std::numbers::pi;

/// Cell centres of an h-spaced grid on the six faces of the box [lo, hi]: #S×3. Symmetric about the
/// box's mid-planes, so the centre is exact and a mirrored or rotated copy has the same samples.
RowMatrixX3d box_samples(const Vector3& lo, const Vector3& hi, double h = 0.05) {
    std::vector<Vector3> pts;
    const Vector3 e = hi - lo;
    for (int a = 0; a < 3; ++a) {
        const int b = (a + 1) % 3, c = (a + 2) % 3;
        const int nb = std::max(1, static_cast<int>(std::ceil(e(b) / h)));
        const int nc = std::max(1, static_cast<int>(std::ceil(e(c) / h)));
        for (const double side : {lo(a), hi(a)})
            for (int i = 0; i < nb; ++i)
                for (int j = 0; j < nc; ++j) {
                    Vector3 p;
                    p(a) = side;
                    p(b) = lo(b) + e(b) * (i + 0.5) / nb;
                    p(c) = lo(c) + e(c) * (j + 0.5) / nc;
                    pts.push_back(p);
                }
    }
    RowMatrixX3d P(static_cast<Eigen::Index>(pts.size()), 3);
    for (std::size_t i = 0; i < pts.size(); ++i) P.row(static_cast<Eigen::Index>(i)) = pts[i].transpose();
    return P;
}

/// Rows of P moved to R p + t.
RowMatrixX3d moved(const RowMatrixX3d& P, const Matrix3& R, const Vector3& t = Vector3::Zero()) {
    return (P * R.transpose()).rowwise() + t.transpose();
}
/// Rows of P rotated by `angle` about the line c + s·axis.
RowMatrixX3d rotated_about(const RowMatrixX3d& P, const Vector3& axis, const Vector3& c, double angle) {
    const Matrix3 R = Eigen::AngleAxisd(angle, axis.normalized()).toRotationMatrix();
    return moved(P, R, c - R * c);
}

/// A chiral part: a bent chain of three perpendicular boxes (along x, then y, then z, like one turn
/// of a helix), as one sample set. Its mirror image differs from every rotated copy by ≈ 0.36 on
/// average (≈ 2.5 % of the diagonals below), well beyond the shape tolerance. (A corner of three
/// arms of lengths 2, 1.2, 0.8 is chiral too, but its mirror image lies within ≈ 0.12 on average:
/// too close to tell at the default tolerance of 1 % of a ≈ 12 diagonal.)
RowMatrixX3d chain_samples() {
    const double t = 0.4;
    const double h = 0.1;  // coarser than the boxes' default: the copies are exact, the mirror far off
    const RowMatrixX3d a = box_samples({0, 0, 0}, {2.0, t, t}, h), b = box_samples({2.0 - t, 0, 0}, {2.0, 1.5, t}, h),
                       c = box_samples({2.0 - t, 1.5 - t, 0}, {2.0, 1.5, 1.2}, h);
    RowMatrixX3d P(a.rows() + b.rows() + c.rows(), 3);
    P << a, b, c;
    return P;
}

/// A part set ready for the detectors: frames from eigen_transform, the diagonal of all samples.
struct PartSet {
    std::vector<PartSamples> samples;
    std::vector<EigenTransform> frames;
    double diagonal = 1.0;

    Vector3 lo = Vector3::Constant(std::numeric_limits<double>::infinity()), hi = -lo;

    void add(RowMatrixX3d points) {  // by value: callers may pass one of our own sample sets
        frames.push_back(points.rows() > 0 ? eigen_transform(points) : EigenTransform{});
        if (points.rows() > 0) {
            lo = lo.cwiseMin(points.colwise().minCoeff().transpose());
            hi = hi.cwiseMax(points.colwise().maxCoeff().transpose());
            diagonal = (hi - lo).norm();
        }
        samples.push_back({std::move(points), {}});
    }
    SymmetryInput input() const { return input(all()); }
    SymmetryInput input(std::vector<int> parts) const { return {frames, samples, std::move(parts), diagonal}; }
    std::vector<int> all() const { return test::all_ids(static_cast<Eigen::Index>(samples.size())); }
};

/// Every part of a Shape sampled at random (sample_surface, ≈ `density` points per unit area, seed
/// seed + part), the way sampling.h's sample_parts does it, but independent of it.
PartSet sample_shape(const Shape& shape, double density, std::uint64_t seed) {
    const Triangulation tri = triangulate(shape);
    PartSet set;
    const std::vector<Part> parts = split_parts(shape, tri);
    for (std::size_t p = 0; p < parts.size(); ++p) {
        const double area = surface_moments(shape.vertices, tri.triangles, parts[p].triangles).area;
        set.add(sample_surface(shape.vertices, tri.triangles, parts[p].triangles,
                               std::max(8, static_cast<int>(area * density)), seed + p));
    }
    return set;
}

/// The table of generators.h with grid samples on each part's box (all its parts are axis-aligned boxes).
PartSet grid_sampled_table() {
    const Shape table = test::make_table();
    const std::vector<Part> parts = split_parts(table, triangulate(table));
    PartSet set;
    for (const Part& part : parts) {
        Vector3 lo = table.vertices.row(part.vertices.front()).transpose(), hi = lo;
        for (const int v : part.vertices)
            lo = lo.cwiseMin(table.vertices.row(v).transpose()), hi = hi.cwiseMax(table.vertices.row(v).transpose());
        set.add(box_samples(lo, hi));
    }
    return set;
}

/// n copies of `part` rotated by 2πi/n about the line c + s·axis.
PartSet ring(const RowMatrixX3d& part, int n, const Vector3& axis, const Vector3& c) {
    PartSet set;
    for (int i = 0; i < n; ++i) set.add(rotated_about(part, axis, c, 2.0 * kPi * i / n));
    return set;
}

/// n copies of `part` at part + i·step.
PartSet row(const RowMatrixX3d& part, int n, const Vector3& step) {
    PartSet set;
    for (int i = 0; i < n; ++i) set.add(part.rowwise() + (i * step).transpose());
    return set;
}

/// Two boxes of extents (1, 0.6, 0.4) mirrored about the plane x = mid.x (their centres at mid ± 2x).
PartSet mirrored_pair(const Vector3& mid = Vector3(5.0, -2.0, 1.0)) {
    const Vector3 half(0.5, 0.3, 0.2), d(2.0, 0.0, 0.0);
    PartSet set;
    set.add(box_samples(mid - d - half, mid - d + half));
    set.add(box_samples(mid + d - half, mid + d + half));
    return set;
}

/// The equivalent rotation angle in [0, π] (a rotation by θ about a equals one by 2π − θ about −a).
double smallest_equivalent(double angle) {
    const double a = std::fmod(std::abs(angle), 2.0 * kPi);
    return std::min(a, 2.0 * kPi - a);
}

/// Distance of point p from the line c + s·axis.
double distance_to_line(const Vector3& p, const Vector3& c, const Vector3& axis) {
    return (p - c).cross(axis.normalized()).norm();
}

// ---- reflection -------------------------------------------------------------------------

TEST(SymmetryReflection, MirroredPairOfBoxesGivesThePlaneThroughTheMiddle) {
    const Vector3 mid(5.0, -2.0, 1.0);
    const PartSet set = mirrored_pair(mid);
    const Symmetry s = detect_reflection(set.input());
    ASSERT_EQ(s.kind, SymmetryKind::Reflection);
    EXPECT_EQ(s.support, 1.0);
    EXPECT_NEAR(std::abs(s.normal.x()), 1.0, 1e-6);
    EXPECT_NEAR(s.normal.norm(), 1.0, 1e-12);
    EXPECT_NEAR(s.normal.dot(mid - s.point), 0.0, 1e-6);  // the plane x = 5
    EXPECT_EQ(s.partner, (std::vector<int>{1, 0}));
}

TEST(SymmetryReflection, TableOfFiveBoxesIsMirroredThroughItsMiddle) {
    const PartSet set = grid_sampled_table();
    ASSERT_EQ(set.samples.size(), 5u);
    const Symmetry s = detect_reflection(set.input());
    ASSERT_EQ(s.kind, SymmetryKind::Reflection);
    EXPECT_EQ(s.support, 1.0);
    // The table is symmetric about x = 0 and y = 0 (legs at x = ±0.875, y = ±0.475): either plane.
    const bool x_plane = std::abs(std::abs(s.normal.x()) - 1.0) < 1e-6;
    const bool y_plane = std::abs(std::abs(s.normal.y()) - 1.0) < 1e-6;
    ASSERT_TRUE(x_plane || y_plane) << s.normal.transpose();
    EXPECT_NEAR(s.normal.dot(s.point), 0.0, 1e-6);
    // The top (part 0) lies on the plane and is its own partner; the legs pair up across it.
    const std::vector<int> expected = x_plane ? std::vector<int>{0, 2, 1, 4, 3} : std::vector<int>{0, 3, 4, 1, 2};
    EXPECT_EQ(s.partner, expected);
}

TEST(SymmetryReflection, RandomlySampledTableStillMirrors) {
    // Independent random samples per part (like the real sampler): centres and sample sets only
    // agree up to sampling noise, well inside the default tolerances.
    const PartSet set = sample_shape(test::make_table(), 3000.0, 7);
    const Symmetry s = detect_reflection(set.input());
    ASSERT_EQ(s.kind, SymmetryKind::Reflection);
    EXPECT_EQ(s.support, 1.0);
    EXPECT_GT(std::max(std::abs(s.normal.x()), std::abs(s.normal.y())), 0.999) << s.normal.transpose();
    EXPECT_NEAR(s.normal.dot(s.point), 0.0, 0.01);
}

TEST(SymmetryReflection, PartnersAreShapePartIdsOfTheSubset) {
    const PartSet set = grid_sampled_table();
    // Two legs mirrored about x = 0; the ids in `partner` are the shape's part ids, not positions.
    const Symmetry s = detect_reflection(set.input({3, 4}));
    ASSERT_EQ(s.kind, SymmetryKind::Reflection);
    EXPECT_EQ(s.support, 1.0);
    EXPECT_NEAR(std::abs(s.normal.x()), 1.0, 1e-6);
    EXPECT_EQ(s.partner, (std::vector<int>{4, 3}));
}

// ---- rotation ---------------------------------------------------------------------------

class SymmetryRing : public ::testing::TestWithParam<int> {};

TEST_P(SymmetryRing, RingOfEqualBoxesRotatesByTwoPiOverN) {
    const int n = GetParam();
    const Vector3 axis = Vector3(1.0, 1.0, 2.0).normalized(), c(1.0, 2.0, -1.0);
    // One box of extents (1, 0.5, 0.3) at radius 3 from the axis, tilted, then n copies around it.
    const Vector3 radial = axis.cross(Vector3::UnitX()).normalized();
    const RowMatrixX3d box = moved(box_samples({-0.5, -0.25, -0.15}, {0.5, 0.25, 0.15}),
                                   test::rotation_deg(25.0, Vector3(1, 2, 3)), c + 3.0 * radial);
    const PartSet set = ring(box, n, axis, c);
    const Symmetry s = detect_rotation(set.input());
    ASSERT_EQ(s.kind, SymmetryKind::Rotation);
    EXPECT_EQ(s.support, 1.0);
    EXPECT_NEAR(smallest_equivalent(s.angle), 2.0 * kPi / n, 1e-6);
    EXPECT_NEAR(s.angle, 2.0 * kPi / n, 1e-6);  // the generator, not a multiple
    EXPECT_NEAR(std::abs(s.axis.dot(axis)), 1.0, 1e-6);
    EXPECT_NEAR(distance_to_line(s.centre, c, axis), 0.0, 1e-6);
    // Each box maps onto its neighbour in the direction of the found axis.
    const int step = s.axis.dot(axis) > 0.0 ? 1 : n - 1;
    for (int i = 0; i < n; ++i) EXPECT_EQ(s.partner[static_cast<std::size_t>(i)], (i + step) % n) << "part " << i;
}

INSTANTIATE_TEST_SUITE_P(N, SymmetryRing, ::testing::Values(5, 6, 8));

TEST(SymmetryRotation, RandomlySampledRingStillRotates) {
    // Six boxes sampled independently (sample_surface, different seeds), about the z axis.
    PartSet set;
    for (int i = 0; i < 6; ++i) {
        const Shape box = test::transformed(test::make_box({2.5, -0.25, 0.0}, {3.5, 0.25, 0.3}),
                                            test::rotation_deg(60.0 * i, Vector3::UnitZ()));
        const Triangulation tri = triangulate(box);
        set.add(sample_surface(box.vertices, tri.triangles, test::all_ids(tri.triangles.rows()), 5000,
                               3 + static_cast<std::uint64_t>(i)));
    }
    const Symmetry s = detect_rotation(set.input());
    ASSERT_EQ(s.kind, SymmetryKind::Rotation);
    EXPECT_EQ(s.support, 1.0);
    EXPECT_NEAR(s.angle, kPi / 3.0, 0.01);
    EXPECT_GT(std::abs(s.axis.z()), 0.999);
    EXPECT_LT(distance_to_line(s.centre, Vector3::Zero(), Vector3::UnitZ()), 0.02);
}

TEST(SymmetryRotation, FewerThanThreePartsOrCollinearCentresGiveNoCandidate) {
    const PartSet pair = mirrored_pair();
    EXPECT_EQ(detect_rotation(pair.input()).kind, SymmetryKind::None);
    const PartSet line = row(box_samples({0, 0, 0}, {1, 0.5, 0.3}), 4, {2.0, 0.0, 0.0});
    const Symmetry s = detect_rotation(line.input());
    EXPECT_EQ(s.kind, SymmetryKind::None);
    EXPECT_EQ(s.support, 0.0);
    EXPECT_EQ(s.partner, (std::vector<int>(4, -1)));
}

// ---- translation ------------------------------------------------------------------------

TEST(SymmetryTranslation, RowOfFiveBoxesGivesTheStep) {
    const Vector3 step = 2.0 * Vector3(1.0, 0.5, 0.0).normalized();
    const RowMatrixX3d box = moved(box_samples({0, 0, 0}, {1, 0.5, 0.3}), test::rotation_deg(40.0, Vector3(0, 1, 1)));
    const PartSet set = row(box, 5, step);
    const Symmetry s = detect_translation(set.input());
    ASSERT_EQ(s.kind, SymmetryKind::Translation);
    EXPECT_EQ(s.support, 1.0);  // the last box is supported through K⁻¹
    const bool forward = s.offset.dot(step) > 0.0;
    EXPECT_NEAR((s.offset - (forward ? step : Vector3(-step))).norm(), 0.0, 1e-6) << s.offset.transpose();
    EXPECT_EQ(s.partner, forward ? (std::vector<int>{1, 2, 3, 4, -1}) : (std::vector<int>{-1, 0, 1, 2, 3}));
}

TEST(SymmetryTranslation, LongRowFoundBySamplingPrefersTheStepOverItsMultiples) {
    // 30 boxes: 435 similar pairs > 400 trials, so candidates are drawn at random; offsets of 1..15
    // steps all have support 1, and the single step must win.
    const Vector3 step(1.5, 0.0, 0.0);
    const PartSet set = row(box_samples({0, 0, 0}, {1, 0.5, 0.3}, 0.1), 30, step);
    for (const std::uint64_t seed : {0u, 1u}) {
        const Symmetry s = detect_translation(set.input(), {.seed = seed});
        ASSERT_EQ(s.kind, SymmetryKind::Translation) << "seed " << seed;
        EXPECT_EQ(s.support, 1.0) << "seed " << seed;
        EXPECT_NEAR((s.offset - step).norm(), 0.0, 1e-9) << "seed " << seed << ": " << s.offset.transpose();
    }
}

// ---- dominant symmetry: the paper's order, and chirality ---------------------------------

TEST(SymmetryDominant, MirroredPairIsAReflectionThoughATranslationMapsItToo) {
    const PartSet set = mirrored_pair();
    EXPECT_EQ(detect_translation(set.input()).support, 1.0);
    const Symmetry s = dominant_symmetry(set.input());
    EXPECT_EQ(s.kind, SymmetryKind::Reflection);
    EXPECT_EQ(s.support, 1.0);
}

TEST(SymmetryDominant, TableIsAReflection) {
    const Symmetry s = dominant_symmetry(grid_sampled_table().input());
    EXPECT_EQ(s.kind, SymmetryKind::Reflection);
    EXPECT_EQ(s.support, 1.0);
}

class SymmetryPinwheel : public ::testing::TestWithParam<int> {};

TEST_P(SymmetryPinwheel, ChiralPartsAroundAnAxisGiveARotationNotAMirror) {
    const int n = GetParam();
    const RowMatrixX3d part = moved(chain_samples(), test::rotation_deg(30.0, Vector3(1, 2, 3)), {4.0, 0.0, 0.0});
    const PartSet set = ring(part, n, Vector3::UnitZ(), Vector3::Zero());
    // The centres form a regular n-gon with mirror lines and mirror images have the same singular
    // values, so only the shape check can reject the reflections.
    const Symmetry mirror = detect_reflection(set.input());
    EXPECT_LT(mirror.support, 0.8);
    EXPECT_EQ(mirror.support, 0.0);
    const Symmetry s = dominant_symmetry(set.input());
    ASSERT_EQ(s.kind, SymmetryKind::Rotation);
    EXPECT_EQ(s.support, 1.0);
    EXPECT_NEAR(s.angle, 2.0 * kPi / n, 1e-6);
    EXPECT_NEAR(std::abs(s.axis.z()), 1.0, 1e-6);
    EXPECT_NEAR(distance_to_line(s.centre, Vector3::Zero(), Vector3::UnitZ()), 0.0, 1e-6);
}

INSTANTIATE_TEST_SUITE_P(N, SymmetryPinwheel, ::testing::Values(5, 6, 8));

TEST(SymmetryDominant, RowOfChiralPartsIsATranslationNotAMirror) {
    const Vector3 step(3.0, 0.5, 0.0);
    const PartSet set = row(moved(chain_samples(), test::rotation_deg(20.0, Vector3(0, 1, 1))), 5, step);
    EXPECT_EQ(detect_reflection(set.input()).support, 0.0);
    const Symmetry s = dominant_symmetry(set.input());
    ASSERT_EQ(s.kind, SymmetryKind::Translation);
    EXPECT_EQ(s.support, 1.0);
    EXPECT_NEAR((s.offset - step).norm(), 0.0, 1e-6);
}

TEST(SymmetryDominant, WithoutTheShapeCheckChiralRowsAndPinwheelsWouldBeFalseMirrors) {
    // The paper's eigenvalue-only test (shape check disabled) accepts the mirror between chiral
    // parts: this is what the shape check of the header protects against.
    const SymmetryOptions eigenvalues_only{.shape_tolerance = 1e9};
    const PartSet line = row(chain_samples(), 5, {3.0, 0.5, 0.0});
    EXPECT_EQ(dominant_symmetry(line.input(), eigenvalues_only).kind, SymmetryKind::Reflection);
    const RowMatrixX3d part = moved(chain_samples(), Matrix3::Identity(), {4, 0, 0});
    const PartSet wheel = ring(part, 6, Vector3::UnitZ(), Vector3::Zero());
    EXPECT_EQ(dominant_symmetry(wheel.input(), eigenvalues_only).kind, SymmetryKind::Reflection);
}

TEST(SymmetryDominant, RandomBoxesOfDifferentSizesHaveNoSymmetry) {
    std::mt19937_64 rng(5);
    std::uniform_real_distribution<double> u(-4.0, 4.0), aspect(0.6, 1.0);
    PartSet set;
    for (int i = 0; i < 6; ++i) {
        const double size = std::pow(1.35, i) * 0.5;  // every singular value differs by > 10 % between boxes
        const Vector3 half = 0.5 * size * Vector3(1.0, aspect(rng), aspect(rng) * 0.5);
        const Matrix3 R = test::rotation_deg(u(rng) * 20.0, Vector3(u(rng), u(rng), u(rng)));
        set.add(moved(box_samples(-half, half), R, Vector3(u(rng), u(rng), u(rng))));
    }
    for (const auto detect : {&detect_reflection, &detect_translation, &detect_rotation})
        EXPECT_LT(detect(set.input(), {}).support, 0.8);
    const Symmetry s = dominant_symmetry(set.input());
    EXPECT_EQ(s.kind, SymmetryKind::None);
    EXPECT_EQ(s.support, 0.0);
    EXPECT_EQ(s.partner, (std::vector<int>(6, -1)));
}

TEST(SymmetryDominant, PlanesOfTheSharedDataAreMirrorSymmetric) {
    // Real models (../shared/data/planes, skipped when absent): loose parts sampled by sample_parts
    // with its defaults. The planes are mirror-symmetric and axis-aligned: the plane must be a
    // coordinate plane through the middle of the bounding box. Two small models keep the sanitized
    // suite fast (all six pass: supports 0.82–1); with a purely relative eigenvalue test T38 and c182
    // fell to 0.55 and 0.61 (thin parts with few samples).
    const std::filesystem::path folder = SHAPEBLEND_TEST_DATA_DIR "/../../../../shared/data/planes";
    if (!std::filesystem::is_directory(folder)) GTEST_SKIP() << folder << " not found";
    std::vector<std::filesystem::path> files;
    for (const char* name : {"T38.obj", "c182.obj"})
        if (std::filesystem::exists(folder / name)) files.push_back(folder / name);
    if (files.empty()) GTEST_SKIP() << "T38.obj and c182.obj not in " << folder;
    for (const auto& file : files) {
        const MeshFile mesh = read_mesh_file(file.string());
        Shape shape = make_shape(file.stem().string(), mesh.vertices, mesh.indices, mesh.offsets, {});
        set_face_parts(shape, connected_components(shape));
        const Triangulation tri = triangulate(shape);
        const std::vector<PartSamples> samples = sample_parts(shape, tri, split_parts(shape, tri));
        std::vector<EigenTransform> frames;
        for (const PartSamples& s : samples) frames.push_back(eigen_transform(s.points));
        const Vector3 lo = shape.vertices.colwise().minCoeff(), hi = shape.vertices.colwise().maxCoeff();
        const SymmetryInput input{frames, samples, test::all_ids(static_cast<Eigen::Index>(samples.size())),
                                  (hi - lo).norm()};
        const Symmetry s = dominant_symmetry(input);
        ASSERT_EQ(s.kind, SymmetryKind::Reflection) << file.stem() << ": support " << detect_reflection(input).support;
        EXPECT_GE(s.support, 0.8) << file.stem();
        Eigen::Index axis = 0;
        EXPECT_GT(s.normal.cwiseAbs().maxCoeff(&axis), 0.999) << file.stem() << ": " << s.normal.transpose();
        EXPECT_NEAR(s.point(axis), 0.5 * (lo(axis) + hi(axis)), 0.01 * input.diagonal) << file.stem();
    }
}

// ---- Symmetry::apply / inverse ------------------------------------------------------------

TEST(SymmetryTransform, ApplyMatchesClosedFormsAndInverseUndoesIt) {
    Symmetry reflection;
    reflection.kind = SymmetryKind::Reflection;
    reflection.normal = Vector3(0, 0, 1);
    reflection.point = Vector3(0, 0, 2);
    EXPECT_NEAR((reflection.apply({1, 2, 3}) - Vector3(1, 2, 1)).norm(), 0.0, 1e-12);

    Symmetry translation;
    translation.kind = SymmetryKind::Translation;
    translation.offset = Vector3(1, -2, 0.5);
    EXPECT_NEAR((translation.apply({1, 2, 3}) - Vector3(2, 0, 3.5)).norm(), 0.0, 1e-12);

    Symmetry rotation;
    rotation.kind = SymmetryKind::Rotation;
    rotation.axis = Vector3::UnitZ();
    rotation.centre = Vector3(1, 0, 0);
    rotation.angle = kPi / 2;  // right-handed about +z: (2, 0, 5) → (1, 1, 5)
    EXPECT_NEAR((rotation.apply({2, 0, 5}) - Vector3(1, 1, 5)).norm(), 0.0, 1e-12);
    Symmetry tilted = rotation;
    tilted.axis = Vector3(1, -1, 2).normalized();
    tilted.angle = 2.0 * kPi / 7;
    Vector3 p(0.3, -1.2, 4.0), q = p;
    for (int i = 0; i < 7; ++i) q = tilted.apply(q);
    EXPECT_NEAR((q - p).norm(), 0.0, 1e-12);  // seven steps of 2π/7: the identity

    const Symmetry none;
    EXPECT_EQ(none.apply(p), p);
    EXPECT_EQ(none.inverse(p), p);
    const RowMatrixX3d points = test::random_points(50, 2, 3.0);
    for (const Symmetry* K : {&reflection, &translation, &rotation, &tilted}) {
        for (Eigen::Index i = 0; i < points.rows(); ++i) {
            const Vector3 x = points.row(i).transpose();
            EXPECT_NEAR((K->inverse(K->apply(x)) - x).norm(), 0.0, 1e-12);
            EXPECT_NEAR((K->apply(K->inverse(x)) - x).norm(), 0.0, 1e-12);
        }
        EXPECT_GT((K->apply(points.row(0).transpose()) - points.row(0).transpose()).norm(), 0.1);
    }
}

// ---- determinism --------------------------------------------------------------------------

void expect_identical(const Symmetry& a, const Symmetry& b) {
    EXPECT_EQ(a.kind, b.kind);
    EXPECT_EQ(a.normal, b.normal);
    EXPECT_EQ(a.point, b.point);
    EXPECT_EQ(a.offset, b.offset);
    EXPECT_EQ(a.axis, b.axis);
    EXPECT_EQ(a.centre, b.centre);
    EXPECT_EQ(a.angle, b.angle);
    EXPECT_EQ(a.support, b.support);
    EXPECT_EQ(a.partner, b.partner);
}

TEST(SymmetryDeterminism, SameSeedSameResultOtherSeedsSameSymmetry) {
    // A ring of 8 with 10 trials: the triples are drawn at random (56 > 10).
    const RowMatrixX3d box = box_samples({2.5, -0.25, 0.0}, {3.5, 0.25, 0.3});
    const PartSet set = ring(box, 8, Vector3::UnitZ(), Vector3::Zero());
    const SymmetryOptions options{.trials = 10, .seed = 42};
    const Symmetry a = detect_rotation(set.input(), options), b = detect_rotation(set.input(), options);
    expect_identical(a, b);
    expect_identical(dominant_symmetry(set.input(), options), dominant_symmetry(set.input(), options));
    for (const std::uint64_t seed : {1u, 2u, 3u, 4u}) {
        const Symmetry s = detect_rotation(set.input(), {.trials = 10, .seed = seed});
        ASSERT_EQ(s.kind, SymmetryKind::Rotation) << "seed " << seed;
        EXPECT_EQ(s.support, 1.0) << "seed " << seed;
        EXPECT_NEAR(s.angle, kPi / 4, 1e-6) << "seed " << seed;
    }
}

// ---- bad input ---------------------------------------------------------------------------

TEST(SymmetryBadInput, EmptyAndSinglePartSubsetsHaveNoSymmetry) {
    const PartSet set = mirrored_pair();
    const Symmetry empty = dominant_symmetry(set.input({}));
    EXPECT_EQ(empty.kind, SymmetryKind::None);
    EXPECT_TRUE(empty.partner.empty());
    const Symmetry one = dominant_symmetry(set.input({1}));
    EXPECT_EQ(one.kind, SymmetryKind::None);
    EXPECT_EQ(one.partner, (std::vector<int>{-1}));
    EXPECT_EQ(detect_reflection(set.input({1})).kind, SymmetryKind::None);
}

TEST(SymmetryBadInput, MalformedInputThrowsInvalidInput) {
    PartSet set = mirrored_pair();
    SymmetryInput bad = set.input();
    bad.frames = {};  // no frames for the parts
    EXPECT_THROW(dominant_symmetry(bad), InvalidInput);
    EXPECT_THROW(dominant_symmetry(set.input({0, 2})), InvalidInput);   // no part 2
    EXPECT_THROW(dominant_symmetry(set.input({0, -1})), InvalidInput);  // negative id
    EXPECT_THROW(dominant_symmetry(set.input({0, 0})), InvalidInput);   // listed twice
    bad = set.input();
    bad.diagonal = std::numeric_limits<double>::quiet_NaN();
    EXPECT_THROW(dominant_symmetry(bad), InvalidInput);
    bad.diagonal = 0.0;
    EXPECT_THROW(dominant_symmetry(bad), InvalidInput);
    EXPECT_THROW(dominant_symmetry(set.input(), {.trials = 0}), InvalidInput);
    EXPECT_THROW(dominant_symmetry(set.input(), {.position_tolerance = -1.0}), InvalidInput);
    EXPECT_THROW(dominant_symmetry(set.input(), {.shape_tolerance = std::nan("")}), InvalidInput);

    PartSet nan_samples = set;
    nan_samples.samples[1].points(3, 1) = std::numeric_limits<double>::quiet_NaN();
    EXPECT_THROW(detect_reflection(nan_samples.input()), InvalidInput);
    PartSet nan_frame = set;
    nan_frame.frames[0].centre.x() = std::numeric_limits<double>::infinity();
    EXPECT_THROW(detect_translation(nan_frame.input()), InvalidInput);
    PartSet mismatched = set;
    mismatched.frames.pop_back();
    EXPECT_THROW(detect_rotation(mismatched.input({0})), InvalidInput);
}

TEST(SymmetryBadInput, PartsWithoutSamplesNeverMatchButCount) {
    PartSet set = mirrored_pair();
    set.add(RowMatrixX3d(0, 3));  // a part with no samples (default frame at the origin)
    const Symmetry s = dominant_symmetry(set.input());
    EXPECT_EQ(s.kind, SymmetryKind::None);  // 2 of 3 < 80 %
    const Symmetry mirror = detect_reflection(set.input());
    ASSERT_EQ(mirror.kind, SymmetryKind::Reflection);
    EXPECT_NEAR(mirror.support, 2.0 / 3.0, 1e-12);
    EXPECT_EQ(mirror.partner, (std::vector<int>{1, 0, -1}));
}

TEST(SymmetryBadInput, CoincidentDuplicatePartsShareTheirPartner) {
    PartSet set = mirrored_pair();
    set.add(set.samples[0].points);  // an exact duplicate of part 0, in the same place
    const Symmetry s = dominant_symmetry(set.input());
    ASSERT_EQ(s.kind, SymmetryKind::Reflection);
    EXPECT_EQ(s.support, 1.0);
    EXPECT_EQ(s.partner[0], 1);
    EXPECT_EQ(s.partner[2], 1);
    EXPECT_TRUE(s.partner[1] == 0 || s.partner[1] == 2);
    // Only the duplicates: no candidate (a zero offset or normal is not a symmetry).
    EXPECT_EQ(dominant_symmetry(set.input({0, 2})).kind, SymmetryKind::None);
    EXPECT_EQ(detect_translation(set.input({0, 2})).kind, SymmetryKind::None);
}

TEST(SymmetryBadInput, HugeCoordinatesScaleWithTheDiagonal) {
    // The mirrored pair scaled by 1e12 and moved to 1e15: the same symmetry, relative tolerances.
    const PartSet small = mirrored_pair();
    PartSet huge;
    for (const PartSamples& s : small.samples) huge.add((s.points * 1e12).array() + 1e15);
    const Symmetry s = dominant_symmetry(huge.input());
    ASSERT_EQ(s.kind, SymmetryKind::Reflection);
    EXPECT_EQ(s.support, 1.0);
    EXPECT_NEAR(std::abs(s.normal.x()), 1.0, 1e-6);
}

}  // namespace
}  // namespace shapeblend
