#pragma once
/// 2D shape blending of seed 002 §2.1 (Fig. 1): closed contours per key, possibly of different
/// topology, interpolated by a triangular I-mesh in (x, y, t) that is built between consecutive
/// keys (initial_imesh.h), subdivided (imesh_subdivision.h), variationally optimized
/// (imesh_optimization.h) and sliced at t = const or along a warped surface (imesh_slice.h).
/// The output is not one mesh's shape keys: the slices may differ in loop count.
#include <optional>
#include <vector>

#include "contour/contour_imesh.h"
#include "contour/contour_set.h"
#include "contour/imesh_optimization.h"
#include "contour/loop_pairing.h"
#include "smooth/interpolator.h"

namespace shapeblend {

struct ContourBlendOptions {
    /// Levels of 1-to-4 subdivision (§2.1 step 2; Figs. 1 and 11–14 show the I-mesh after 2–3).
    int subdivision = 2;
    /// The variational optimization (§2.1 step 3); false keeps the subdivided initial I-mesh
    /// (straight rungs: the slices then blend linearly along them).
    bool optimize = true;
    /// Per span (#keys − 1 lists) the related loops (lower key's loop, upper key's loop); empty =
    /// pair_loops' automatic relation.
    std::optional<std::vector<std::vector<LoopPair>>> loop_pairs;
    /// The spatially non-uniform transition of §2.4.4 (eq. 9, the 3D interpolator's Warp on the
    /// normalized (x̂, ŷ, 0)); empty = slices at t = const.
    Warp warp;
    /// Transiently exaggerated shapes (§2.4.3, Figs. 12–13): point constraints of the optimization.
    std::vector<ContourPull> pulls;
};

struct ContourBlendReport {
    std::vector<std::vector<LoopPair>> loop_pairs;  ///< per span, as used
    int initial_vertices = 0, initial_triangles = 0;
    ContourOptimizationReport optimization;
    double ms_initial = 0, ms_subdivide = 0, ms_total = 0;
};

struct ContourBlend {
    ContourIMesh mesh;          ///< the optimized I-mesh (Fig. 1c)
    Warp warp;
    RowMatrixX3d normalized;    ///< #N×3: (x̂, ŷ, 0) in the I-mesh's bounding box, the warp's argument
    ContourBlendReport report;

    /// The blended contours at w ∈ [0, 1] (w = t, the key times' axis): closed #n×2 loops, outer
    /// boundaries counter-clockwise and holes clockwise. \throws InvalidInput for w outside [0, 1].
    std::vector<Contour> slice(double w) const;
};

/// keys: ≥ 2 key shapes (check_contour_key); key_times: one per key, strictly ascending from 0 to 1.
/// \throws InvalidInput for bad keys, times, pairs or options; Unsupported for a span whose loops
/// both split and join (insert a topological key-shape).
ContourBlend blend_contours(std::vector<ContourKey> keys, const std::vector<double>& key_times,
                            const ContourBlendOptions& options = {});

/// A stored I-mesh made sliceable again (a host that saved `mesh.vertices`, `mesh.triangles`, the key
/// times and the warp, e.g. the Blender add-on's I-mesh object): slice() then gives what the blend that
/// made it gave, bit for bit (the warp's normalized argument is recomputed the same way); diagonal:
/// `mesh.diagonal` (per triangle its quad diagonal edge or −1; empty: none). key_of, t_fixed and
/// sharp edges are not restored (slicing does not read them).
/// \throws InvalidInput for triangle indices outside the vertices, t outside [0, 1], bad key times
/// or diagonals.
ContourBlend sliceable_imesh(RowMatrixX3d vertices, RowMatrixX3i triangles, std::vector<double> key_times,
                             Warp warp = {}, std::vector<std::int8_t> diagonal = {});

}  // namespace shapeblend
