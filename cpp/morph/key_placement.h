#pragma once
/// What the part-pair morphs of seed 000 (vertex blend, spherical blend) share when they write a
/// key: how many parts use a source vertex, eq. 7 over the source's blended parts, and where a key
/// stands in the world (DESIGN.md "Placement").
#include <vector>

#include "core/shape.h"
#include "layout/relink.h"
#include "matching/alignment.h"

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

/// Normalized positions p of the key at w stand at p · scale + centre in the world: the size
/// interpolates from the source's to the target's; the centre stays the source's unless the target
/// keeps its place in the world (AlignmentMode::World), then it travels to the target's.
struct KeyPlacement {
    double scale = 1.0;
    Vector3 centre = Vector3::Zero();
};
KeyPlacement key_placement(const PairAlignment& alignment, double w);

}  // namespace shapeblend
