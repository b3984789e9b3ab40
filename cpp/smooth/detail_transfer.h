#pragma once
/// Detail transfer, beyond seed 002 (whose §4 names over-smooth in-betweens as its main flaw and
/// proposes adding the source shapes' details back on top of the smooth blend): each key shape is
/// split into a smooth base, which the I-mesh interpolates, and its detail, the offset from that
/// base expressed in the base's local frames, interpolated along t and added back on the blend.
#include "core/types.h"
#include "smooth/interpolator.h"

namespace shapeblend {

/// Local frames of a surface: one orthonormal frame per vertex, columns (tangent, bitangent,
/// normal). Normal: area-weighted triangle normals; tangent: the direction to a fixed neighbour
/// (the first vertex after v in the first triangle holding v) projected off the normal.
class SurfaceFrames {
public:
    explicit SurfaceFrames(const RowMatrixX3i& triangles, int vertex_count);
    /// Frames of positions X (#V×3): #V 3×3 matrices, written into `frames`.
    void compute(const RowMatrixX3d& X, std::vector<Matrix3>& frames) const;

private:
    RowMatrixX3i triangles_;
    std::vector<int> neighbour_;
};

/// (I + μ UᵀU) S = X (#V×3) by conjugate gradients: the key's smooth base (μ: detail_smoothing).
RowMatrixX3d smooth_base(const SparseMatrix& U, const RowMatrixX3d& X, double mu, const InterpolatorOptions& options);

/// Detail of X over its base S in S's frames: row v = frame_vᵀ (X_v − S_v). #V×3.
RowMatrixX3d detail_coefficients(const SurfaceFrames& frames, const RowMatrixX3d& X, const RowMatrixX3d& S);

/// base + detail in the base's frames (the inverse of detail_coefficients). #V×3, written into out.
void add_detail(const SurfaceFrames& frames, const RowMatrixX3d& base, const RowMatrixX3d& detail, RowMatrixX3d& out);

}  // namespace shapeblend
