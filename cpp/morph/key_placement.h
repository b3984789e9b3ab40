#pragma once
/// What the part-pair morphs of seed 000 (vertex blend, spherical blend) share when they write a
/// key: how many parts use a source vertex, eq. 7 over the source's blended parts, and where a key
/// stands in the world (DESIGN.md "Placement").
#include <vector>

#include "core/geometry.h"
#include "core/shape.h"
#include "layout/relink.h"
#include "matching/alignment.h"
#include "morph/morph_sequence.h"

namespace shapeblend {

/// How many parts use each of #V vertices (0 for a vertex no face uses): a vertex shared by several
/// parts moves by the mean of their moves.
std::vector<int> part_uses(const std::vector<Part>& parts, int vertex_count);

/// Eq. 7 on the source's vertices: every vertex of a blended part goes from v towards its v_ave,
/// v(w) = v + w (v_ave − v), a vertex of several parts by the mean of their moves; others stay.
/// source: #V×3 (normalized space); blended: per source part (BlendedPart::average #vertices×3, or
/// no part); uses: part_uses of the source's parts. out: #V×3.
void blend_vertices(const RowMatrixX3d& source, const std::vector<BlendedPart>& blended, const std::vector<int>& uses,
                    double w, RowMatrixX3d& out);

/// How the size of the in-betweens changes (issue 12 item 3).
enum class SizeMode {
    Shape,  ///< shape and size apart: the shape (centred, unit size) evenly in w, the size s(w) = s₀^(1−w) s₁^w (default)
    World,  ///< positions blended in world units (before issue 12: the larger model's shape dominates)
};

/// Where the key at w stands in the world (DESIGN.md "Placement"), for every method that places a
/// target: its normalized positions p (the common space of seed 000 §3, the target turned by the
/// matching rotation) go to turn · p′ · scale + centre, where
/// - turn goes from the identity (w = 0) to placement_rotation · matching rotationᵀ (w = 1) at a
///   constant angular speed, so the last key shows the target as the placement turns it;
/// - SizeMode::Shape: scale = s₀^(1−w) s₁^w (each shape's surface_extent size) and p′ is p re-centred on
///   its own surface centroid and scaled to unit size (normalized_positions), so the key's size is
///   s(w) and its centroid `centre` at every w; SizeMode::World: scale = (1−w) s₀ + w s₁ and p′ = p.
/// The centre stays the source's unless the target keeps its place in the world (AlignmentMode::World),
/// then it moves linearly from the source's to the target's. At w = 0 and w = 1, p′ = p: the ends are
/// those of the world blend, bit for bit.
struct KeyPlacement {
    Matrix3 turn = Matrix3::Identity();
    bool turned = false;  ///< turn is not the identity
    double scale = 1.0;
    Vector3 centre = Vector3::Zero();
    bool renormalize = false;  ///< SizeMode::Shape and 0 < w < 1
    /// The normalized size p′ takes (1): a method whose ends are not exactly unit size in the normalized
    /// space (the vertex blend's last key only approximates the target) sets u₀^(1−w) u₁^w of its ends'
    /// sizes, so that the size stays geometric up to the ends.
    double unit = 1.0;
};
KeyPlacement key_placement(const PairAlignment& alignment, SizeMode size, double w);

/// The rotation by `u` ∈ [0, 1] of the way from the identity to R (the same axis, u × its angle).
Matrix3 partial_turn(const Matrix3& R, double u);

/// p′ of key_placement: p (#N×3) re-centred on the extent's centre and divided by its size when
/// at.renormalize (extent: surface_extent of p's triangles), times at.unit, else p; then placed. out: #N×3.
void place_positions(const KeyPlacement& at, const SurfaceExtent& extent, const RowMatrixX3d& p, RowMatrixX3d& out);

/// The output polygons of `sequence`, fan-triangulated: #T×3 output vertex ids.
RowMatrixX3i output_triangles(const MorphSequence& sequence);

}  // namespace shapeblend
