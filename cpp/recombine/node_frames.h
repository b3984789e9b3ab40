#pragma once
/// Eigen-transformations of hierarchy nodes (Jain et al. 2012 §3.1 "Segmentation", used by §3.2.1)
/// computed from per-part sample moments, so that a node made of any set of parts gets its frame
/// in O(#parts) instead of O(#samples).
#include <vector>

#include "analysis/eigen_transform.h"
#include "core/types.h"

namespace shapeblend {

/// Zeroth, first and second moments of a point set about a fixed origin o:
/// count = N, sum = Σ (p − o), outer = Σ (p − o)(p − o)ᵀ. Moments about one origin add.
struct PointMoments {
    double count = 0.0;
    Vector3 sum = Vector3::Zero();
    Matrix3 outer = Matrix3::Zero();

    PointMoments& operator+=(const PointMoments& other) {
        count += other.count, sum += other.sum, outer += other.outer;
        return *this;
    }
    /// The moments of the points moved by x ↦ R x + t, about the moved origin R o + t.
    PointMoments rotated(const Matrix3& R) const { return {count, R * sum, R * outer * R.transpose()}; }
};

/// points: #N×3 world positions; origin: the common origin o (a point near the shape keeps the
/// second moments well conditioned).
PointMoments point_moments(const RowMatrixX3d& points, const Vector3& origin);

/// How the principal axes of a node frame are ordered and signed. PCA fixes them only up to sign
/// and, for similar extents, order; Algorithm 1 compares local coordinates of two different shapes,
/// which needs the same convention on both sides.
enum class FrameAxes {
    /// Each principal axis is assigned to the world axis it is most aligned with (rows x, y, z of
    /// the rotation follow world x, y, z) and signed to point along it. Relies on the paper's
    /// prerequisite of consistently aligned inputs (§3.1: "a consistent upright orientation"), and
    /// keeps the comparison stable when two extents are nearly equal. Should the signs make a
    /// reflection, the row least aligned with its world axis is turned round. Default.
    World,
    /// Descending extent (as in the analysis's EigenTransform), the first two axes signed so that
    /// their largest-magnitude world coordinate is positive, the third their cross product.
    Extent,
};

/// T = S R (p − c) of the points whose moments about `origin` are `moments` (count ≥ 1): c their
/// mean, R the principal directions as rows (principal_axes; ordered and signed by `axes`, always
/// right-handed, det R = +1), s the standard
/// deviations along them, floored like eigen_transform (EigenTransform::kSingularValueFloor).
EigenTransform frame_from_moments(const PointMoments& moments, const Vector3& origin, FrameAxes axes = FrameAxes::World);

}  // namespace shapeblend
