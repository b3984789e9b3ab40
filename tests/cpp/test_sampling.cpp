// Blue-noise part sampling (Jain et al. 2012 §3.1) and eigen-transformations.
#include <gtest/gtest.h>

#include <algorithm>
#include <random>
#include <vector>

#include "analysis/eigen_transform.h"
#include "analysis/sampling.h"
#include "core/errors.h"
#include "generators.h"

namespace shapeblend {
namespace {

/// The smallest distance between two points of a set.
double min_spacing(const RowMatrixX3d& P) {
    double best = std::numeric_limits<double>::infinity();
    for (Eigen::Index i = 0; i < P.rows(); ++i)
        for (Eigen::Index j = i + 1; j < P.rows(); ++j) best = std::min(best, (P.row(i) - P.row(j)).norm());
    return best;
}

struct Sampled {
    Shape shape;
    Triangulation triangulation;
    std::vector<Part> parts;
    explicit Sampled(Shape s) : shape(std::move(s)), triangulation(triangulate(shape)), parts(split_parts(shape, triangulation)) {}
};

TEST(BlueNoise, GivesTheCountOnTheSurfaceDeterministically) {
    const Sampled box(test::make_box({0, 0, 0}, {2, 1, 1}));
    const PartSamples a = blue_noise_samples(box.shape.vertices, box.triangulation.triangles, box.parts[0], 300, 7);
    const PartSamples b = blue_noise_samples(box.shape.vertices, box.triangulation.triangles, box.parts[0], 300, 7);
    const PartSamples c = blue_noise_samples(box.shape.vertices, box.triangulation.triangles, box.parts[0], 300, 8);
    ASSERT_EQ(a.points.rows(), 300);
    ASSERT_EQ(a.triangles.size(), 300u);
    EXPECT_EQ(a.points, b.points);
    EXPECT_NE(a.points, c.points);
    for (Eigen::Index i = 0; i < a.points.rows(); ++i) {  // on the box's surface: one coordinate at a face
        const Vector3 p = a.points.row(i);
        const double to_face = std::min({std::abs(p.x()), std::abs(p.x() - 2), std::abs(p.y()), std::abs(p.y() - 1),
                                         std::abs(p.z()), std::abs(p.z() - 1)});
        EXPECT_LT(to_face, 1e-12);
        EXPECT_TRUE((p.array() >= -1e-12).all() && (p.array() <= Vector3(2, 1, 1).array() + 1e-12).all());
    }
    EXPECT_DOUBLE_EQ(a.spacing, std::sqrt(10.0 / 300));  // area 2·(2 + 2 + 1) = 10
}

TEST(BlueNoise, IsFarMoreEvenlySpacedThanRandomSampling) {
    // A unit square (two triangles): the blue-noise samples keep a minimum distance near the disk
    // packing radius r = sqrt(A / (2√3 N)); independent random points come much closer.
    test::MeshBuilder b;
    b.add_vertex({0, 0, 0}), b.add_vertex({1, 0, 0}), b.add_vertex({1, 1, 0}), b.add_vertex({0, 1, 0});
    b.add_face({0, 1, 2, 3}, 0);
    const Sampled square(b.build());
    const int n = 200;
    const PartSamples blue = blue_noise_samples(square.shape.vertices, square.triangulation.triangles, square.parts[0], n, 1);
    const double r = std::sqrt(1.0 / (2.0 * std::sqrt(3.0) * n));
    RowMatrixX3d random(n, 3);
    std::mt19937_64 rng(1);
    std::uniform_real_distribution<double> u(0, 1);
    for (int i = 0; i < n; ++i) random.row(i) << u(rng), u(rng), 0.0;
    EXPECT_GT(min_spacing(blue.points), 0.75 * r);
    EXPECT_GT(min_spacing(blue.points), 5.0 * min_spacing(random));
}

TEST(SampleParts, CountsFollowTheAreaAndTheLimits) {
    test::MeshBuilder b;
    b.add_box({0, 0, 0}, {1, 1, 1}, 0);          // area 6
    b.add_box({3, 0, 0}, {5, 1, 1}, 1);          // area 10
    b.add_box({7, 0, 0}, {7.01, 0.01, 0.01}, 2);  // tiny: the minimum
    const Sampled shape(b.build());
    const SamplingOptions options{.relative_spacing = 0.02, .min_samples = 8, .max_samples = 4096, .seed = 3};
    const std::vector<PartSamples> s = sample_parts(shape.shape, shape.triangulation, shape.parts, options);
    ASSERT_EQ(s.size(), 3u);
    const double diagonal = Vector3(7.01, 1, 1).norm(), spacing = 0.02 * diagonal;
    EXPECT_EQ(s[0].points.rows(), std::lround(6 / (spacing * spacing)));
    EXPECT_EQ(s[1].points.rows(), std::lround(10 / (spacing * spacing)));
    EXPECT_EQ(s[2].points.rows(), 8);
    const SamplingOptions capped{.relative_spacing = 0.02, .min_samples = 8, .max_samples = 100, .seed = 3};
    EXPECT_EQ(sample_parts(shape.shape, shape.triangulation, shape.parts, capped)[1].points.rows(), 100);
    EXPECT_THROW(sample_parts(shape.shape, shape.triangulation, shape.parts, {.relative_spacing = 0.0}), InvalidInput);
    EXPECT_THROW(sample_parts(shape.shape, shape.triangulation, shape.parts, {.min_samples = 10, .max_samples = 5}),
                 InvalidInput);
}

TEST(SampleParts, APartOfNoAreaYieldsItsCorners) {
    test::MeshBuilder b;
    b.add_box({0, 0, 0}, {1, 1, 1}, 0);
    const int a = b.add_vertex({5, 5, 5}), c = b.add_vertex({6, 5, 5}), d = b.add_vertex({7, 5, 5});
    b.add_face({a, c, d}, 1);  // collinear: zero area
    const Sampled shape(b.build());
    const std::vector<PartSamples> s = sample_parts(shape.shape, shape.triangulation, shape.parts);
    ASSERT_EQ(s[1].points.rows(), 3);
    EXPECT_EQ(s[1].spacing, 0.0);
    EXPECT_EQ(Vector3(s[1].points.row(2)), Vector3(7, 5, 5));
}

TEST(BlueNoise, CandidatesComeFromTheRawEngineOutputOnEveryStandardLibrary) {
    // The samples are a subset of the area-weighted candidates: per candidate a triangle at
    // (x >> 11) · 2⁻⁵³ of the area, then barycentric u and v the same way, from std::mt19937_64 (whose
    // output the standard fixes), so the samples are the same with every standard library.
    const Sampled box(test::make_box({0, 0, 0}, {2, 1, 1}));
    const RowMatrixX3d& V = box.shape.vertices;
    const RowMatrixX3i& T = box.triangulation.triangles;
    const Part& part = box.parts[0];
    constexpr int kCount = 40;
    std::vector<double> cumulative;
    double area = 0.0;
    for (const int t : part.triangles) {
        const Vector3 a = V.row(T(t, 0)), b = V.row(T(t, 1)), c = V.row(T(t, 2));
        cumulative.push_back(area += 0.5 * (b - a).cross(c - a).norm());
    }
    std::mt19937_64 engine(11);
    const auto uniform = [&] { return static_cast<double>(engine() >> 11) * 0x1.0p-53; };
    std::vector<Vector3> candidates;
    for (int i = 0; i < 5 * kCount; ++i) {
        const auto at = std::lower_bound(cumulative.begin(), cumulative.end(), uniform() * area) - cumulative.begin();
        const int t = part.triangles[static_cast<std::size_t>(std::min<std::ptrdiff_t>(at, std::ssize(cumulative) - 1))];
        double u = uniform(), v = uniform();
        if (u + v > 1.0) u = 1.0 - u, v = 1.0 - v;
        const Vector3 a = V.row(T(t, 0)), b = V.row(T(t, 1)), c = V.row(T(t, 2));
        candidates.push_back(a + u * (b - a) + v * (c - a));
    }
    const PartSamples s = blue_noise_samples(V, T, part, kCount, 11);
    ASSERT_EQ(s.points.rows(), kCount);
    for (Eigen::Index i = 0; i < s.points.rows(); ++i)
        EXPECT_NE(std::find(candidates.begin(), candidates.end(), Vector3(s.points.row(i).transpose())), candidates.end())
            << "sample " << i << " is none of the candidates (bit for bit)";
}

TEST(EigenTransform, NearlyRepeatedExtentsAreResolvedToRounding) {
    // Six points ±sqrt(3 λ) q about the centre for variances λ = 1, 1 + 1e-8, 3 along turned axes q:
    // the transform's rows and singular values give back their covariance to rounding (Eigen's
    // closed-form 3×3 solver only to ≈ 7e-9).
    const Matrix3 Q = Eigen::AngleAxisd(0.7, Vector3(1, 2, 3).normalized()).toRotationMatrix();
    const Vector3 variance(1.0, 1.0 + 1e-8, 3.0);
    RowMatrixX3d P(6, 3);
    for (int i = 0; i < 3; ++i) {
        P.row(2 * i) = (std::sqrt(3.0 * variance(i)) * Q.col(i)).transpose();
        P.row(2 * i + 1) = -P.row(2 * i);
    }
    const EigenTransform t = eigen_transform(P);
    const Matrix3 C = Q * variance.asDiagonal() * Q.transpose();
    const Matrix3 back = t.rotation.transpose() * t.singular_values.cwiseAbs2().asDiagonal() * t.rotation;
    EXPECT_LT((back - C).norm(), 1e-13);
    EXPECT_LT((t.rotation * t.rotation.transpose() - Matrix3::Identity()).norm(), 1e-13);
    EXPECT_NEAR(t.rotation.determinant(), 1.0, 1e-13);
}

TEST(EigenTransform, GridRecoversAxesAndStandardDeviations) {
    // A regular grid of 11×6×3 points with spacing h has variance h²(n² − 1)/12 along each axis.
    const Matrix3 R = test::rotation_deg(30, Vector3(1, 2, 3));
    RowMatrixX3d P(11 * 6 * 3, 3);
    int r = 0;
    for (int i = 0; i < 11; ++i)
        for (int j = 0; j < 6; ++j)
            for (int k = 0; k < 3; ++k) P.row(r++) = (R * Vector3(0.4 * i, 0.3 * j, 0.2 * k) + Vector3(5, -1, 2)).transpose();
    const EigenTransform t = eigen_transform(P);
    const Vector3 expected(0.4 * std::sqrt(120.0 / 12), 0.3 * std::sqrt(35.0 / 12), 0.2 * std::sqrt(8.0 / 12));
    EXPECT_LT((t.singular_values - expected).norm(), 1e-12);
    for (int i = 0; i < 3; ++i) EXPECT_NEAR(std::abs(t.rotation.row(i).dot(R.col(i))), 1.0, 1e-12);
    EXPECT_NEAR(t.rotation.determinant(), 1.0, 1e-12);
    EXPECT_LT((t.centre - (R * Vector3(2.0, 0.75, 0.2) + Vector3(5, -1, 2))).norm(), 1e-12);
    EXPECT_LT(t.apply(t.centre).norm(), 1e-12);
    const Vector3 q(0.3, -2, 7);
    EXPECT_LT((t.apply(t.inverse(q)) - q).norm(), 1e-12);
    // p' = S R (p − c): a point one standard deviation along the first axis maps to (±1, 0, 0)
    const Vector3 one = t.centre + expected(0) * R.col(0);
    EXPECT_NEAR(std::abs(t.apply(one).x()), 1.0, 1e-12);
}

TEST(EigenTransform, FlatAndDegenerateSetsAreFloored) {
    RowMatrixX3d flat(4, 3);
    flat << 0, 0, 0, 2, 0, 0, 0, 1, 0, 2, 1, 0;
    const EigenTransform t = eigen_transform(flat);
    EXPECT_DOUBLE_EQ(t.singular_values(2), EigenTransform::kSingularValueFloor * t.singular_values(0));
    EXPECT_TRUE(t.apply(Vector3(0.5, 0.5, 0.1)).allFinite());
    const RowMatrixX3d point = RowMatrixX3d::Constant(3, 3, 2.0);
    EXPECT_TRUE(eigen_transform(point).singular_values.isApprox(Vector3::Constant(1e-12)));
    EXPECT_THROW(eigen_transform(RowMatrixX3d(0, 3)), InvalidInput);
}

}  // namespace
}  // namespace shapeblend
