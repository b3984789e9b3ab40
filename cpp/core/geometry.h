#pragma once
/// Surface integrals, PCA frames and surface sampling of triangle sets.
#include <cstdint>
#include <span>

#include "core/types.h"

namespace shapeblend {

/// Area of the triangle (a, b, c): |(b − a) × (c − a)| / 2.
inline double triangle_area(const Vector3& a, const Vector3& b, const Vector3& c) {
    return 0.5 * (b - a).cross(c - a).norm();
}
/// Area of triangle t of the mesh (V: #V×3, T: #T×3).
inline double triangle_area(const RowMatrixX3d& V, const RowMatrixX3i& T, Eigen::Index t) {
    return triangle_area(V.row(T(t, 0)).transpose(), V.row(T(t, 1)).transpose(), V.row(T(t, 2)).transpose());
}

/// Length of the diagonal of the axis-aligned bounding box of #N×3 points (0 for none).
double bounding_box_diagonal(const RowMatrixX3d& points);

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

/// Where a surface stands and how large it is — the one definition of a shape's "size" (README
/// "Size"; ShapeFrame, the even change of issue 12 item 3 and shapeblend.quality use it): the
/// area-weighted centroid of its triangles of positive area, and 2 × the largest distance of a corner
/// of one of them from that centroid (the diameter of the smallest sphere about the centroid holding
/// the surface; a box's diagonal). Triangles of zero area — collapsed parts — are left out; with none
/// left (a degenerate shape), area is 0 and centre and size are those of subset's corners.
struct SurfaceExtent {
    Vector3 centre = Vector3::Zero();
    double size = 0.0;
    double area = 0.0;
};
SurfaceExtent surface_extent(const RowMatrixX3d& vertices, const RowMatrixX3i& triangles, std::span<const int> subset);
/// surface_extent of every triangle.
SurfaceExtent surface_extent(const RowMatrixX3d& vertices, const RowMatrixX3i& triangles);

/// Principal axes of a covariance (PCA, seed 000 §5.1.1, Jain et al. 2012 §3.1): axes.col(i) is
/// the i-th principal component, variances descending (negative round-off clamped to 0); a
/// right-handed frame (det = +1: the third axis is the cross product of the first two). Eigen's
/// closed-form solver (computeDirect) where its axes reproduce the covariance to 1e-12 of its largest
/// entry, else, near repeated variances where the closed form loses accuracy, the iterative solver
/// (compute): accurate to rounding either way.
/// The one PCA of the engine: eigen_transform, frame_from_moments, shape frames and part normalization.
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
