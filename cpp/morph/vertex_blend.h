#pragma once
/// The fast part-pair morph of seed 000: preprocessing (§3), Hausdorff part matching (§4),
/// vertex-correspondence blending (§5.1), re-linking (§6) and partial blends (§7).
#include <cstdint>
#include <string>
#include <vector>

#include "core/progress.h"
#include "core/shape.h"
#include "layout/relink.h"
#include "morph/key_placement.h"
#include "morph/pair_preparation.h"
#include "morph/morph_sequence.h"

namespace shapeblend {

struct VertexBlendOptions : PairOptions {
    std::vector<double> weights = {0.0, 0.2, 0.4, 0.6, 0.8, 1.0};  ///< the paper's k values (§7)
};

/// Per matched part: how close its w = 1 vertices come to the reference part.
struct PartDeviation {
    int source_part = -1;
    int group = -1;  ///< index into PairReport::matching.groups
    double max_distance = 0.0, mean_distance = 0.0;  ///< world units (target scale)
};

struct VertexBlendReport : PairReport {
    std::vector<PartDeviation> deviations;
    double ms_correspond = 0;
};

struct VertexBlendResult {
    MorphSequence sequence;
    VertexBlendReport report;
};

/// Morphs `source` towards `target`. Key k is the source's own mesh with every blended part at
/// v(w_k) = (1 − w_k) v + w_k v_ave (eq. 7), re-linked (§6), placed by key_placement. With
/// SizeMode::Shape (default) eq. 7 is taken at the retimed u(w) at which its normalized form has moved
/// the share w of the way (issue 12 item 3: the shape changes evenly), and the size follows the ends'
/// geometric track; World: at w itself, the size blended linearly.
/// A vertex shared by several parts takes the mean of their results. Key 0 (w = 0) is the
/// source exactly. Target-only parts do not appear (the method keeps the source's topology).
/// \throws InvalidInput for bad weights or part ids, Cancelled when `progress` says so.
VertexBlendResult morph_vertex_blend(const Shape& source, const Shape& target, const VertexBlendOptions& options = {},
                                     const Progress& progress = Progress());

/// The keys of a morph that keeps the source's mesh (the vertex blend, the spherical blend's source topology): key k
/// is eq. 7 per blended part at w_k (a vertex of several parts by the mean of their moves), re-linked (§6, the plan in
/// report.relinking) and placed (key_placement of report.alignment); key 0 and vertices no part uses are `world`.
/// world: #N×3 the source's vertices as they stand; Vs: #N×3 the same in the common normalized space; parts: the
/// source's parts over those N vertices; blended: per part its w = 1 positions (BlendedPart::average) or none;
/// triangles: #T×3 the source's triangles (their surface gives the size of SizeMode::Shape, over the first vertices).
/// size: SizeMode::Shape retimes eq. 7 so the normalized form moves evenly and the size follows s₀^(1−w) s₁^w.
void write_source_keys(const RowMatrixX3d& world, const RowMatrixX3d& Vs, const RowMatrixX3i& triangles,
                       const std::vector<Part>& parts, const PairReport& report, const std::vector<BlendedPart>& blended,
                       const std::vector<double>& weights, SizeMode size, MorphSequence& sequence, const Progress& progress);

/// The source's own polygons and vertices as the output topology (every element names itself in shape 0).
void copy_source_topology(const Shape& source, MorphSequence& sequence);

/// Validates blend weights: finite, within [0, 1], strictly ascending, at least one.
void check_weights(const std::vector<double>& weights);

}  // namespace shapeblend
