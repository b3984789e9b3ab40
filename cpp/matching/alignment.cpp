#include "matching/alignment.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <numbers>
#include <numeric>

#include "core/errors.h"
#include "core/geometry.h"
#include "core/spatial.h"

namespace shapeblend {
namespace {

RowMatrixX3d all_samples(const Shape& shape, const Triangulation& triangulation, int count, std::uint64_t seed) {
    std::vector<int> all(static_cast<std::size_t>(triangulation.triangles.rows()));
    std::iota(all.begin(), all.end(), 0);
    return sample_surface(shape.vertices, triangulation.triangles, all, count, seed);
}

double mean_closest_distance(const RowMatrixX3d& points, const PointIndex& other) {
    double sum = 0.0;
    for (Eigen::Index i = 0; i < points.rows(); ++i) sum += std::sqrt(other.nearest(points.row(i)).squared_distance);
    return points.rows() ? sum / static_cast<double>(points.rows()) : 0.0;
}

}  // namespace

std::vector<Matrix3> cube_rotations() {
    std::vector<Matrix3> result;
    std::array<int, 3> order = {0, 1, 2};
    do {
        for (int signs = 0; signs < 8; ++signs) {
            Matrix3 P = Matrix3::Zero();
            for (int row = 0; row < 3; ++row) P(row, order[row]) = (signs >> row) & 1 ? -1.0 : 1.0;
            if (P.determinant() > 0.0) result.push_back(P);
        }
    } while (std::next_permutation(order.begin(), order.end()));
    return result;
}

Matrix3 turn_about(const Matrix3& R, const Vector3& up) {
    const Vector3 axial(R(2, 1) - R(1, 2), R(0, 2) - R(2, 0), R(1, 0) - R(0, 1));
    const double angle = std::atan2(up.dot(axial), R.trace() - up.dot(R * up));
    return Eigen::AngleAxisd(angle, up).toRotationMatrix();
}

RowMatrixX3d Placement::apply(const RowMatrixX3d& world) const {
    return ((world.rowwise() - centre.transpose()) * rotation.transpose()) / scale;
}

PairAlignment align_pair(const Shape& source, const Triangulation& source_triangles, const ShapeFrame& source_frame,
                         const Shape& target, const Triangulation& target_triangles, const ShapeFrame& target_frame,
                         const AlignmentOptions& options) {
    if (!options.up.allFinite() || !(options.up.norm() > 0.0))
        throw InvalidInput("the up axis must be a non-zero vector, e.g. (0, 0, 1) for +Z");
    PairAlignment result;
    result.mode = options.mode;
    result.placement = options.placement;
    result.up = options.up.normalized();
    result.source_size = source_frame.size;
    result.target_size = target_frame.size;
    result.source = {source_frame.centroid, Matrix3::Identity(), source_frame.size};
    result.target = {target_frame.centroid, Matrix3::Identity(), target_frame.size};
    result.candidate = options.mode == AlignmentMode::World ? "world" : "identity";
    if (options.mode != AlignmentMode::Pca) return result;

    // Both sample sets normalized but unrotated, each indexed once: rotating the query points by R
    // (or Rᵀ) is the same as rotating the other set, since the rotation keeps distances. The same
    // seed for both: two copies of one mesh get the same samples, so the identity fits exactly.
    const RowMatrixX3d source_points = result.source.apply(all_samples(source, source_triangles, options.samples, options.seed));
    const RowMatrixX3d target_points = result.target.apply(all_samples(target, target_triangles, options.samples, options.seed));
    const PointIndex source_index(source_points), target_index(target_points);
    const auto residual_of = [&](const Matrix3& rotation) {
        return 0.5 * (mean_closest_distance(target_points * rotation.transpose(), source_index) +
                      mean_closest_distance(source_points * rotation, target_index));
    };
    const double identity_residual = residual_of(Matrix3::Identity());
    result.residual = identity_residual;

    double best = identity_residual;
    for (const Matrix3& P : cube_rotations()) {
        const Matrix3 rotation = source_frame.axes.axes * P * target_frame.axes.axes.transpose();
        const double angle = Eigen::AngleAxisd(rotation).angle();
        if (angle > options.max_rotation) continue;
        const double r = residual_of(rotation);
        if (r < best) {
            best = r, result.target.rotation = rotation, result.residual = r;
            result.candidate = "pca " + std::to_string(static_cast<int>(std::lround(angle * 180.0 / std::numbers::pi))) + "°";
        }
    }
    if (result.candidate != "identity" && best > (1.0 - options.identity_preference) * identity_residual) {
        result.target.rotation = Matrix3::Identity();
        result.residual = identity_residual;
        result.candidate = "identity";
    }
    result.placement_rotation = options.placement == PlacementMode::Pca ? result.target.rotation
                                                                        : turn_about(result.target.rotation, result.up);
    return result;
}

}  // namespace shapeblend
