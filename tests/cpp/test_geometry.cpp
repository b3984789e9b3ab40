// Surface moments, PCA frames, surface sampling and frame diagonals (core/geometry.h).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <random>
#include <vector>

#include "core/geometry.h"
#include "core/shape.h"
#include "generators.h"

namespace shapeblend {
namespace {

using test::all_ids;

/// Closed-form moments of the surface of a box of extents e: area, variance along each axis.
struct BoxMoments {
    double area;
    Vector3 variance;
};
BoxMoments box_moments(const Vector3& e) {
    BoxMoments m{2.0 * (e.x() * e.y() + e.y() * e.z() + e.z() * e.x()), Vector3::Zero()};
    for (int a = 0; a < 3; ++a) {
        const int b = (a + 1) % 3, c = (a + 2) % 3;
        // the two faces normal to a sit at ±e_a/2; the four others spread uniformly along a
        const double caps = 2.0 * e(b) * e(c) * (e(a) / 2) * (e(a) / 2);
        const double sides = 2.0 * (e(a) * e(b) + e(a) * e(c)) * e(a) * e(a) / 12.0;
        m.variance(a) = (caps + sides) / m.area;
    }
    return m;
}

SurfaceMoments moments_of(const Shape& s) {
    const Triangulation t = triangulate(s);
    return surface_moments(s.vertices, t.triangles, all_ids(t.triangles.rows()));
}

TEST(SurfaceMoments, UnitBoxAreaCentroidCovariance) {
    const SurfaceMoments m = moments_of(test::make_box());
    EXPECT_NEAR(m.area, 6.0, 1e-12);
    EXPECT_NEAR((m.centroid - Vector3(0.5, 0.5, 0.5)).norm(), 0.0, 1e-12);
    EXPECT_NEAR((m.covariance - Matrix3::Identity() * (5.0 / 36.0)).cwiseAbs().maxCoeff(), 0.0, 1e-12);
}

TEST(SurfaceMoments, ElongatedBoxMatchesClosedForm) {
    const Vector3 lo(-1, 2, 0.5), e(4, 2, 1);
    const SurfaceMoments m = moments_of(test::make_box(lo, lo + e));
    const BoxMoments expected = box_moments(e);
    EXPECT_NEAR(m.area, expected.area, 1e-12);
    EXPECT_NEAR((m.centroid - (lo + e / 2)).norm(), 0.0, 1e-12);
    EXPECT_NEAR((m.covariance - Matrix3(expected.variance.asDiagonal())).cwiseAbs().maxCoeff(), 0.0, 1e-12);
    EXPECT_NEAR(expected.variance(0), 48.0 / 28.0, 1e-12);  // the numbers the alignment tests rely on
}

TEST(SurfaceMoments, RightTriangleClosedForm) {
    // T = (0,0,0), (1,0,0), (0,1,0): ∫x² = 1/12, ∫xy = 1/24 over area 1/2.
    RowMatrixX3d V(3, 3);
    V << 0, 0, 0, 1, 0, 0, 0, 1, 0;
    RowMatrixX3i T(1, 3);
    T << 0, 1, 2;
    const SurfaceMoments m = surface_moments(V, T, all_ids(1));
    EXPECT_NEAR(m.area, 0.5, 1e-15);
    EXPECT_NEAR((m.centroid - Vector3(1.0 / 3, 1.0 / 3, 0)).norm(), 0.0, 1e-15);
    Matrix3 expected = Matrix3::Zero();
    expected(0, 0) = expected(1, 1) = 1.0 / 6 - 1.0 / 9;
    expected(0, 1) = expected(1, 0) = 1.0 / 12 - 1.0 / 9;
    EXPECT_NEAR((m.covariance - expected).cwiseAbs().maxCoeff(), 0.0, 1e-15);
}

TEST(SurfaceMoments, GeneralTriangleAgainstMidpointQuadrature) {
    RowMatrixX3d V(3, 3);
    V << 0.3, -1.2, 2.0, 2.5, 0.4, 1.0, -0.7, 1.9, -0.5;
    RowMatrixX3i T(1, 3);
    T << 0, 1, 2;
    const SurfaceMoments m = surface_moments(V, T, all_ids(1));
    // Independent oracle: the centroid rule on the 4^6 sub-triangles of a regular refinement
    // (exact for the linear term, second moments to O(h²)).
    const Vector3 a = V.row(0), b = V.row(1), c = V.row(2);
    const int n = 64;
    double area = 0;
    Vector3 first = Vector3::Zero();
    Matrix3 second = Matrix3::Zero();
    const double sub = 0.5 * (b - a).cross(c - a).norm() / (n * n);
    for (int i = 0; i < n; ++i)
        for (int j = 0; i + j < n; ++j)
            for (int up = 0; up < 2; ++up) {
                if (up && i + j + 1 >= n) continue;
                const double u = up ? (i + 2.0 / 3) / n : (i + 1.0 / 3) / n;
                const double v = up ? (j + 2.0 / 3) / n : (j + 1.0 / 3) / n;
                const Vector3 x = a + u * (b - a) + v * (c - a);
                area += sub, first += sub * x, second += sub * x * x.transpose();
            }
    const Vector3 mu = first / area;
    const Matrix3 cov = second / area - mu * mu.transpose();
    EXPECT_NEAR(m.area, area, 1e-12);
    EXPECT_NEAR((m.centroid - mu).norm(), 0.0, 1e-12);
    EXPECT_NEAR((m.covariance - cov).cwiseAbs().maxCoeff(), 0.0, 1e-3);
    // and the exact identity cov = 1/12 Σ (v_i − μ)(v_i − μ)ᵀ
    Matrix3 exact = Matrix3::Zero();
    for (const Vector3& v : {a, b, c}) exact += (v - m.centroid) * (v - m.centroid).transpose() / 12.0;
    EXPECT_NEAR((m.covariance - exact).cwiseAbs().maxCoeff(), 0.0, 1e-12);
}

TEST(SurfaceMoments, IndependentOfMeshDensity) {
    const Vector3 lo(0.5, -1, 2), hi(2, 1, 2.5);
    const SurfaceMoments coarse = moments_of(test::make_box(lo, hi));
    const SurfaceMoments fine = moments_of(test::make_subdivided_box(5, lo, hi));
    EXPECT_NEAR(coarse.area, fine.area, 1e-12);
    EXPECT_NEAR((coarse.centroid - fine.centroid).norm(), 0.0, 1e-12);
    EXPECT_NEAR((coarse.covariance - fine.covariance).cwiseAbs().maxCoeff(), 0.0, 1e-12);
}

TEST(SurfaceMoments, SubsetOfTrianglesOnly) {
    const Shape box = test::make_box();
    const Triangulation t = triangulate(box);
    const std::vector<int> top = {10, 11};  // the +z quad (face 5)
    const SurfaceMoments m = surface_moments(box.vertices, t.triangles, top);
    EXPECT_NEAR(m.area, 1.0, 1e-15);
    EXPECT_NEAR((m.centroid - Vector3(0.5, 0.5, 1.0)).norm(), 0.0, 1e-15);
    EXPECT_NEAR(m.covariance(0, 0), 1.0 / 12, 1e-15);
    EXPECT_NEAR(m.covariance(2, 2), 0.0, 1e-15);
}

TEST(SurfaceMoments, ZeroAreaFallsBackToTheCorners) {
    RowMatrixX3d V(3, 3);
    V << 0, 0, 0, 1, 0, 0, 2, 0, 0;
    RowMatrixX3i T(1, 3);
    T << 0, 1, 2;
    const SurfaceMoments m = surface_moments(V, T, all_ids(1));
    EXPECT_EQ(m.area, 0.0);
    EXPECT_NEAR((m.centroid - Vector3(1, 0, 0)).norm(), 0.0, 1e-15);
    EXPECT_NEAR(m.covariance(0, 0), 2.0 / 3, 1e-15);
    EXPECT_NEAR(m.covariance.norm() - m.covariance(0, 0), 0.0, 1e-15);
}

TEST(PrincipalAxes, ElongatedRotatedBoxRecoversAxesAndVariances) {
    const Vector3 e(4, 2, 1);
    const Matrix3 R = test::rotation_deg(37, Vector3(1, 2, 3));
    const Shape box = test::transformed(test::make_centred_box(e.x(), e.y(), e.z()), R, Vector3(3, -1, 2));
    const PrincipalAxes pa = principal_axes(moments_of(box).covariance);
    const BoxMoments expected = box_moments(e);
    for (int i = 0; i < 3; ++i) {
        EXPECT_NEAR(pa.variances(i), expected.variance(i), 1e-10) << i;
        EXPECT_NEAR(std::abs(pa.axes.col(i).dot(R.col(i))), 1.0, 1e-10) << i;  // up to sign
    }
    EXPECT_NEAR(pa.axes.determinant(), 1.0, 1e-12);
    EXPECT_NEAR((pa.axes.transpose() * pa.axes - Matrix3::Identity()).norm(), 0.0, 1e-12);
}

TEST(PrincipalAxes, RandomCovariancesAreDiagonalizedRightHanded) {
    std::mt19937_64 rng(7);
    std::normal_distribution<double> g;
    for (int trial = 0; trial < 50; ++trial) {
        Matrix3 A;
        for (int i = 0; i < 9; ++i) A(i / 3, i % 3) = g(rng);
        const Matrix3 C = A * A.transpose();
        const PrincipalAxes pa = principal_axes(C);
        EXPECT_NEAR(pa.axes.determinant(), 1.0, 1e-9);
        EXPECT_GE(pa.variances(0), pa.variances(1));
        EXPECT_GE(pa.variances(1), pa.variances(2));
        EXPECT_GE(pa.variances(2), 0.0);
        EXPECT_NEAR((pa.axes * pa.variances.asDiagonal() * pa.axes.transpose() - C).norm(), 0.0, 1e-8 * C.norm());
    }
}

TEST(PrincipalAxes, NearlyRepeatedVariancesAreResolvedToRounding) {
    // Variances 1, 1 + 1e-8 and 3 about turned axes: Eigen's closed-form 3×3 solver (computeDirect)
    // reconstructs this covariance only to ≈ 7e-9 and its axes are orthogonal only to ≈ 7e-9; the
    // iterative solver to rounding. Frames are compared exactly where extents nearly coincide.
    const Matrix3 Q = Eigen::AngleAxisd(0.7, Vector3(1, 2, 3).normalized()).toRotationMatrix();
    const Matrix3 C = Q * Vector3(1.0, 1.0 + 1e-8, 3.0).asDiagonal() * Q.transpose();
    const PrincipalAxes pa = principal_axes(C);
    EXPECT_LT((pa.axes * pa.variances.asDiagonal() * pa.axes.transpose() - C).norm(), 1e-13);
    EXPECT_LT((pa.axes.transpose() * pa.axes - Matrix3::Identity()).norm(), 1e-13);
    EXPECT_NEAR(std::abs(pa.axes.col(0).dot(Q.col(2))), 1.0, 1e-14);  // the distinct axis
    EXPECT_NEAR(pa.axes.determinant(), 1.0, 1e-13);
}

TEST(PrincipalAxes, DiagonalCovarianceGivesSortedCoordinateAxes) {
    const PrincipalAxes pa = principal_axes(Vector3(1.0, 9.0, 4.0).asDiagonal());
    EXPECT_NEAR((pa.variances - Vector3(9, 4, 1)).norm(), 0.0, 1e-12);
    EXPECT_NEAR(std::abs(pa.axes(1, 0)), 1.0, 1e-12);
    EXPECT_NEAR(std::abs(pa.axes(2, 1)), 1.0, 1e-12);
    EXPECT_NEAR(std::abs(pa.axes(0, 2)), 1.0, 1e-12);
    EXPECT_NEAR(pa.axes.determinant(), 1.0, 1e-12);
}

/// Three separate triangles of areas 1, 2 and 5 at heights z = 0, 10, 20.
struct ThreeTriangles {
    RowMatrixX3d V{9, 3};
    RowMatrixX3i T{3, 3};
    double areas[3] = {1, 2, 5};
    ThreeTriangles() {
        for (int t = 0; t < 3; ++t) {
            const double s = std::sqrt(2.0 * areas[t]);  // right triangle with legs s: area s²/2
            V.row(3 * t + 0) << 0, 0, 10.0 * t;
            V.row(3 * t + 1) << s, 0, 10.0 * t;
            V.row(3 * t + 2) << 0, s, 10.0 * t;
            T.row(t) << 3 * t, 3 * t + 1, 3 * t + 2;
        }
    }
};

TEST(SampleSurface, CountsPerTriangleFollowTheAreaShares) {
    const ThreeTriangles tri;
    for (const std::uint64_t seed : {0u, 1u, 99u}) {
        const int count = 800;
        const RowMatrixX3d S = sample_surface(tri.V, tri.T, all_ids(3), count, seed);
        ASSERT_EQ(S.rows(), count);
        int counts[3] = {0, 0, 0};
        for (Eigen::Index i = 0; i < S.rows(); ++i) {
            const int t = static_cast<int>(std::lround(S(i, 2) / 10.0));
            ASSERT_GE(t, 0);
            ASSERT_LT(t, 3);
            ++counts[t];
            // inside the right triangle of its plane
            const double s = std::sqrt(2.0 * tri.areas[t]);
            EXPECT_NEAR(S(i, 2), 10.0 * t, 1e-12);
            EXPECT_GE(S(i, 0), -1e-12);
            EXPECT_GE(S(i, 1), -1e-12);
            EXPECT_LE(S(i, 0) + S(i, 1), s + 1e-12);
        }
        for (int t = 0; t < 3; ++t)  // systematic sampling: within one of the exact share
            EXPECT_LE(std::abs(counts[t] - count * tri.areas[t] / 8.0), 1.0) << "triangle " << t << " seed " << seed;
    }
}

TEST(SampleSurface, DeterministicPerSeed) {
    const Shape box = test::make_subdivided_box(3);
    const Triangulation t = triangulate(box);
    const auto ids = all_ids(t.triangles.rows());
    const RowMatrixX3d a = sample_surface(box.vertices, t.triangles, ids, 300, 42);
    const RowMatrixX3d b = sample_surface(box.vertices, t.triangles, ids, 300, 42);
    const RowMatrixX3d c = sample_surface(box.vertices, t.triangles, ids, 300, 43);
    EXPECT_EQ(a, b);
    EXPECT_GT((a - c).norm(), 1e-3);
}

TEST(SampleSurface, UniformRealsComeFromTheRawEngineOutputOnEveryStandardLibrary) {
    // One sample on one triangle: the offset, then u and v, each (x >> 11) · 2⁻⁵³ of a draw of
    // std::mt19937_64 (whose output the standard fixes), so the point is the same with every standard
    // library (std::uniform_real_distribution is not: libstdc++ and libc++ round differently).
    RowMatrixX3d V(3, 3);
    V << 0, 0, 0, 2, 0, 0, 0, 3, 0;
    RowMatrixX3i T(1, 3);
    T << 0, 1, 2;
    for (const std::uint64_t seed : {0ull, 7ull, 123456789ull}) {
        std::mt19937_64 engine(seed);
        engine();  // the systematic offset
        double u = static_cast<double>(engine() >> 11) * 0x1.0p-53, v = static_cast<double>(engine() >> 11) * 0x1.0p-53;
        if (u + v > 1.0) u = 1.0 - u, v = 1.0 - v;
        const Vector3 expected = u * Vector3(2, 0, 0) + v * Vector3(0, 3, 0);
        const RowMatrixX3d S = sample_surface(V, T, std::vector<int>{0}, 1, seed);
        EXPECT_EQ(Vector3(S.row(0).transpose()), expected) << "seed " << seed;  // bit for bit
    }
}

TEST(SampleSurface, SamplesLieOnTheBoxSurface) {
    const Vector3 lo(-1, 0, 2), hi(3, 1, 2.5);
    const Shape box = test::make_box(lo, hi);
    const Triangulation t = triangulate(box);
    const RowMatrixX3d S = sample_surface(box.vertices, t.triangles, all_ids(12), 500, 3);
    Vector3 mean = Vector3::Zero();
    for (Eigen::Index i = 0; i < S.rows(); ++i) {
        const Vector3 p = S.row(i);
        // on the surface: inside the box and on one of its faces
        EXPECT_TRUE((p.array() >= lo.array() - 1e-12).all() && (p.array() <= hi.array() + 1e-12).all());
        const double face = std::min((p - lo).minCoeff(), (hi - p).minCoeff());
        EXPECT_NEAR(face, 0.0, 1e-12);
        mean += p / static_cast<double>(S.rows());
    }
    EXPECT_NEAR((mean - (lo + hi) / 2).norm(), 0.0, 0.1);  // area-weighted: centred on the box
}

TEST(SampleSurface, SubsetRestrictsTheSamples) {
    const Shape box = test::make_box();
    const Triangulation t = triangulate(box);
    const std::vector<int> top = {10, 11};
    const RowMatrixX3d S = sample_surface(box.vertices, t.triangles, top, 64, 5);
    ASSERT_EQ(S.rows(), 64);
    EXPECT_NEAR((S.col(2).array() - 1.0).abs().maxCoeff(), 0.0, 1e-15);
}

TEST(SampleSurface, ZeroAreaSubsetYieldsItsCorners) {
    RowMatrixX3d V(3, 3);
    V << 0, 0, 0, 1, 1, 1, 2, 2, 2;
    RowMatrixX3i T(1, 3);
    T << 0, 1, 2;
    const RowMatrixX3d S = sample_surface(V, T, all_ids(1), 10, 0);
    EXPECT_EQ(S, V);
}

}  // namespace
}  // namespace shapeblend
