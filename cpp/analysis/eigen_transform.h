#pragma once
/// Eigen-transformations of Jain et al. 2012 §3.1: T = S R (p − c) from the PCA of a point cloud.
#include "core/types.h"

namespace shapeblend {

/// p' = S R (p − c): c the centre of the points, R the rotation whose rows are the principal
/// directions (descending extent, right-handed), S = diag(1/s_x, 1/s_y, 1/s_z) with s the singular
/// values of the centred points divided by sqrt(#points) — i.e. the standard deviations along the
/// principal directions, so they measure extent, not sample density. Each s is floored at
/// `kSingularValueFloor` × the largest (and at an absolute 1e-12), so flat or degenerate parts
/// (a plate, a rod, a point) still get an invertible transform.
struct EigenTransform {
    static constexpr double kSingularValueFloor = 1e-3;

    Vector3 centre = Vector3::Zero();
    Matrix3 rotation = Matrix3::Identity();  ///< rows: principal directions
    Vector3 singular_values = Vector3::Ones();  ///< s_x ≥ s_y ≥ s_z (floored)

    Vector3 apply(const Vector3& p) const { return (rotation * (p - centre)).cwiseQuotient(singular_values); }
    Vector3 inverse(const Vector3& q) const { return rotation.transpose() * q.cwiseProduct(singular_values) + centre; }
};

/// The eigen-transformation of #N×3 points (N ≥ 1).
EigenTransform eigen_transform(const RowMatrixX3d& points);

}  // namespace shapeblend
