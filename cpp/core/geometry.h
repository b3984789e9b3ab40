#pragma once
/// Surface integrals, PCA frames and surface sampling of triangle sets.
#include <cstdint>
#include <span>

#include "core/types.h"

namespace shapeblend {

/// Area-weighted moments of a triangle set: ∫ dA, ∫ x dA / A and the covariance
/// ∫ (x-μ)(x-μ)^T dA / A, in closed form per triangle (∫_T x x^T dA = A/12 (Σ v_i v_iᵀ + s sᵀ),
/// s = v_0+v_1+v_2). Mesh-density independent. A set of zero area falls back to the
/// moments of its vertices (so degenerate parts still get a centre and axes).
struct SurfaceMoments {
    double area = 0.0;
    Vector3 centroid = Vector3::Zero();
    Matrix3 covariance = Matrix3::Zero();
};
SurfaceMoments surface_moments(const RowMatrixX3d& vertices, const RowMatrixX3i& triangles,
                               std::span<const int> subset);

/// Principal axes of a covariance (PCA, seed 000 §5.1.1): axes.col(i) is the i-th principal
/// component, variances descending; a right-handed frame (det = +1).
struct PrincipalAxes {
    Matrix3 axes = Matrix3::Identity();
    Vector3 variances = Vector3::Zero();
};
PrincipalAxes principal_axes(const Matrix3& covariance);

/// `count` points on the triangles of `subset`, area-weighted by systematic sampling of the
/// area distribution (one random offset, then evenly spaced), barycentric positions random.
/// Deterministic for a seed. #count×3. A zero-area subset yields its vertices' positions.
RowMatrixX3d sample_surface(const RowMatrixX3d& vertices, const RowMatrixX3i& triangles,
                            std::span<const int> subset, int count, std::uint64_t seed);

}  // namespace shapeblend
