#pragma once
/// The geometry a matched part pair needs before and after its spherical parameterization
/// (seed 000 §5.2.1–§5.2.2): the pair's normalization, the centre of the centre projection, and
/// the rotation that puts an embedding where the centre projection would have put it.
#include <string>

#include "core/geometry.h"
#include "core/shape.h"
#include "core/types.h"
#include "spherical/hole_filling.h"
#include "spherical/spherical_parameterization.h"

namespace shapeblend {

/// One part as a mesh of its own: local vertices (Part::vertices order) and triangles.
struct PartMesh {
    RowMatrixX3d vertices;        ///< #v×3 (the coordinates of V)
    RowMatrixX3i triangles;       ///< #t×3 local ids (Part::triangles order)
};
/// V: #V×3 of the whole shape; triangulation: its triangles, which `part` indexes.
PartMesh part_mesh(const RowMatrixX3d& V, const Triangulation& triangulation, const Part& part);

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

/// The rotation Q maximizing trace(Qᵀ H) (orthogonal Procrustes by Eigen SVD, det fixed to +1):
/// for H = Σ w_i d_i s_iᵀ it turns the s_i onto the d_i best in least squares.
Matrix3 procrustes_rotation(const Matrix3& H);

/// How embed_part closes and parameterizes a part.
struct EmbeddingOptions {
    bool fill_holes = true;            ///< close open parts with CGAL hole filling first
    HoleFillingOptions hole_filling;
    SphericalOptions parameterization;
};

/// A part closed and embedded on the sphere, in the frame where it corresponds to its partner.
struct SphericalPart {
    ClosedMesh mesh;              ///< the part as given (same coordinates), holes closed
    RowMatrixX3d sphere;          ///< #v'×3 unit vectors, turned by sphere_rotation
    SphericalEmbedding embedding;
};

/// Closes (if open and fill_holes), checks, parameterizes (§5.2.2, about the projection centre of
/// the part in `frame`, `centroid` given in V's coordinates) and turns the sphere onto that centre
/// projection, so that two parts embedded in corresponding frames correspond by direction.
/// V: #v×3, T: #t×3 local ids. \throws Unsupported prefixed with `who` for parts that are not
/// closed genus-0 manifolds (after hole filling).
SphericalPart embed_part(const RowMatrixX3d& V, const RowMatrixX3i& T, const PartFrame& frame, const Vector3& centroid,
                         const EmbeddingOptions& options, const std::string& who);

}  // namespace shapeblend
