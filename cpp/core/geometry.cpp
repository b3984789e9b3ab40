#include "core/geometry.h"

#include "core/random.h"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>
#include <vector>

namespace shapeblend {

double bounding_box_diagonal(const RowMatrixX3d& points) {
    if (points.rows() == 0) return 0.0;
    return (points.colwise().maxCoeff() - points.colwise().minCoeff()).norm();
}

SurfaceExtent surface_extent(const RowMatrixX3d& V, const RowMatrixX3i& T, std::span<const int> subset) {
    std::vector<int> visible;
    visible.reserve(subset.size());
    for (const int t : subset)
        if (triangle_area(V, T, t) > 0.0) visible.push_back(t);
    const SurfaceMoments moments = surface_moments(V, T, visible.empty() ? subset : std::span<const int>(visible));
    SurfaceExtent e;
    e.centre = moments.centroid;
    e.area = visible.empty() ? 0.0 : moments.area;
    double farthest = 0.0;  // (no triangle of positive area: over every corner, as surface_moments falls back)
    for (const int t : visible.empty() ? subset : std::span<const int>(visible))
        for (int k = 0; k < 3; ++k) farthest = std::max(farthest, (V.row(T(t, k)).transpose() - e.centre).squaredNorm());
    e.size = 2.0 * std::sqrt(farthest);
    return e;
}

SurfaceExtent surface_extent(const RowMatrixX3d& V, const RowMatrixX3i& T) {
    std::vector<int> all(static_cast<std::size_t>(T.rows()));
    std::iota(all.begin(), all.end(), 0);
    return surface_extent(V, T, all);
}

SurfaceMoments surface_moments(const RowMatrixX3d& V, const RowMatrixX3i& T, std::span<const int> subset) {
    SurfaceMoments m;
    Vector3 first = Vector3::Zero();
    Matrix3 second = Matrix3::Zero();
    for (const int t : subset) {
        const Vector3 a = V.row(T(t, 0)), b = V.row(T(t, 1)), c = V.row(T(t, 2));
        const double area = triangle_area(a, b, c);
        const Vector3 s = a + b + c;
        m.area += area;
        first += area / 3.0 * s;
        second += area / 12.0 * (a * a.transpose() + b * b.transpose() + c * c.transpose() + s * s.transpose());
    }
    if (m.area > 0.0) {
        m.centroid = first / m.area;
        m.covariance = second / m.area - m.centroid * m.centroid.transpose();
        return m;
    }
    // Zero area: moments of the (repeated) corner positions.
    int n = 0;
    for (const int t : subset)
        for (int k = 0; k < 3; ++k) {
            const Vector3 v = V.row(T(t, k));
            first += v;
            second += v * v.transpose();
            ++n;
        }
    if (n > 0) {
        m.centroid = first / n;
        m.covariance = second / n - m.centroid * m.centroid.transpose();
    }
    return m;
}

namespace {

/// The closed-form eigenvectors are kept while they reproduce the covariance to this (relative to
/// its largest entry); Eigen's computeDirect loses about 1e-16 / (relative gap of two variances),
/// i.e. more than this for gaps below ~1e-4 (measured on 10⁵ random covariances: 1.6e-13 at most
/// for unrelated variances, 2e-12 for a gap of 1e-4, 2e-10 for 1e-6).
constexpr double kDirectAccuracy = 1e-12;

}  // namespace

PrincipalAxes principal_axes(const Matrix3& covariance) {
    // Eigen's closed form first (fast, and where variances tie exactly its basis is deterministic);
    // where it loses accuracy, near repeated variances (1, 1 + 1e-8, 3: ‖A Λ Aᵀ − C‖ ≈ 7e-9), the
    // iterative solver (Householder tridiagonalization and QR iterations), accurate to rounding.
    Eigen::SelfAdjointEigenSolver<Matrix3> solver;
    solver.computeDirect(covariance);  // eigenvalues ascending
    const double scale = std::max(covariance.cwiseAbs().maxCoeff(), std::numeric_limits<double>::min());
    const Matrix3& E = solver.eigenvectors();
    const double error = std::max((covariance * E - E * solver.eigenvalues().asDiagonal()).norm(),
                                  (E.transpose() * E - Matrix3::Identity()).norm() * scale);
    if (!(error <= kDirectAccuracy * scale)) solver.compute(covariance);
    PrincipalAxes result;
    for (int i = 0; i < 3; ++i) {
        result.axes.col(i) = solver.eigenvectors().col(2 - i);
        result.variances(i) = std::max(0.0, solver.eigenvalues()(2 - i));
    }
    if (result.axes.determinant() < 0.0) result.axes.col(2) *= -1.0;
    return result;
}

RowMatrixX3d sample_surface(const RowMatrixX3d& V, const RowMatrixX3i& T, std::span<const int> subset, int count,
                            std::uint64_t seed) {
    std::vector<double> cumulative;
    cumulative.reserve(subset.size());
    double total = 0.0;
    for (const int t : subset) cumulative.push_back(total += triangle_area(V, T, t));
    std::mt19937_64 rng(seed);
    const auto uniform = [&rng] { return uniform_real(rng); };  // the same on every standard library
    if (!(total > 0.0) || count <= 0) {  // degenerate: the corners themselves
        RowMatrixX3d corners(static_cast<Eigen::Index>(subset.size()) * 3, 3);
        Eigen::Index r = 0;
        for (const int t : subset)
            for (int k = 0; k < 3; ++k) corners.row(r++) = V.row(T(t, k));
        return corners;
    }
    RowMatrixX3d samples(count, 3);
    const double step = total / count, offset = uniform() * step;
    std::size_t i = 0;
    for (int s = 0; s < count; ++s) {
        const double target = offset + step * s;
        while (i + 1 < cumulative.size() && cumulative[i] < target) ++i;
        const int t = subset[i];
        double u = uniform(), v = uniform();
        if (u + v > 1.0) u = 1.0 - u, v = 1.0 - v;
        const Vector3 a = V.row(T(t, 0)), b = V.row(T(t, 1)), c = V.row(T(t, 2));
        samples.row(s) = a + u * (b - a) + v * (c - a);
    }
    return samples;
}

}  // namespace shapeblend
