#pragma once
/// The geometry a matched part pair needs before and after its spherical parameterization
/// (seed 000 §5.2.1–§5.2.2): the pair's normalization, the centre of the centre projection, and
/// the rotation that puts an embedding where the centre projection would have put it.
#include "core/geometry.h"
#include "core/types.h"

namespace shapeblend {

/// An affine map p' = linear · (p − origin) (row vectors: P' = (P − originᵀ) linearᵀ).
struct PartFrame {
    Vector3 origin = Vector3::Zero();
    Matrix3 linear = Matrix3::Identity();
    RowMatrixX3d apply(const RowMatrixX3d& points) const;
};

/// §5.2.1 for one matched pair (original o, reference r): both expressed in o's principal-axis
/// frame, r first turned onto o by its PCA rotation M (V_o' = V_o M of the paper, here on r, since
/// the pair is already in the common space of §3), then scaled by S = diag(s_x, s_y, s_z) so that
/// both bounding boxes are equal, centred at the origin.
struct PartPairNormalization {
    PartFrame original, reference;
    Matrix3 rotation = Matrix3::Identity();  ///< M (column vectors): turns r's principal axes onto o's
    Vector3 scaling = Vector3::Ones();       ///< s_x, s_y, s_z: o's box edge over r's, in o's axes
    double rotation_degrees = 0.0;           ///< angle of M (0 when M is the identity)
};

/// Vo, Vr: #v×3 vertices of each part (only their ranges matter for the boxes), with their surface
/// moments (centroid and covariance, the same coordinates). M is the smallest of the signed axis
/// permutations A_o P A_rᵀ turning r by at most `max_rotation` radians (PCA fixes axes only up to
/// sign and order), or the identity when none does. An axis along which a box is flat (edge below
/// 1e-9 of the larger box) keeps s = 1.
PartPairNormalization normalize_part_pair(const RowMatrixX3d& Vo, const SurfaceMoments& mo, const RowMatrixX3d& Vr,
                                          const SurfaceMoments& mr, double max_rotation);

/// Winding number of point c about the closed triangle mesh (V #V×3, T #T×3): 1 inside
/// (counter-clockwise seen from outside), 0 outside, −1 inside a mesh oriented inwards.
double winding_number(const RowMatrixX3d& V, const RowMatrixX3i& T, const Vector3& c);

/// Centre of the centre projection of §5.2.2: c itself when it lies inside the closed mesh, else
/// "a local center which is closest to the part centroid": the midpoint of the first chord a
/// ray from c through its closest surface point cuts through the mesh (CGAL AABB tree), which is
/// inside and as near to c as the local thickness allows. `inside` tells whether c was inside.
Vector3 projection_centre(const RowMatrixX3d& V, const RowMatrixX3i& T, const Vector3& c, bool* inside = nullptr);

/// The rotation Q of the sphere that brings the embedding S (#V×3 unit vectors) closest to the
/// centre projection of V about `centre`: argmin Σ_i a_i |Q s_i − (v_i − centre)/|v_i − centre||²
/// (a_i: a third of the area of the triangles T around v_i) by orthogonal Procrustes (Eigen SVD,
/// det fixed to +1). Two parts projected this way correspond by direction from their centres,
/// which is the correspondence the paper's centre projection gives (§5.2.2).
Matrix3 sphere_rotation(const RowMatrixX3d& S, const RowMatrixX3d& V, const RowMatrixX3i& T, const Vector3& centre);

}  // namespace shapeblend
