#pragma once
/// The fast part-pair morph of seed 000: preprocessing (§3), Hausdorff part matching (§4),
/// vertex-correspondence blending (§5.1), re-linking (§6) and partial blends (§7).
#include <cstdint>
#include <string>
#include <vector>

#include "core/progress.h"
#include "core/shape.h"
#include "layout/relink.h"
#include "morph/pair_preparation.h"
#include "morph/morph_sequence.h"

namespace shapeblend {

struct VertexBlendOptions : PairOptions {
    std::vector<double> weights = {0.0, 0.2, 0.4, 0.6, 0.8, 1.0};  ///< the paper's k values (§7)
};

/// Per matched part: how close its w = 1 vertices come to the reference part.
struct PartDeviation {
    int source_part = -1, target_part = -1;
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

/// Validates blend weights: finite, within [0, 1], strictly ascending, at least one.
void check_weights(const std::vector<double>& weights);

}  // namespace shapeblend
