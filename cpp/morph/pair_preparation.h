#pragma once
/// What every part-pair morph of seed 000 does first: §3 preprocessing (size unitization,
/// orientation normalization) and §4 Hausdorff part matching, with the §7 selection of the
/// pairs that blend.
#include <cstdint>
#include <vector>

#include "core/geometry.h"
#include "core/progress.h"
#include "core/shape.h"
#include "layout/relink.h"
#include "matching/alignment.h"
#include "matching/part_matching.h"
#include "morph/key_placement.h"

namespace shapeblend {

/// Options shared by the part-pair morphs (vertex blend, spherical blend): §3, §4, §6, §7.
struct PairOptions {
    AlignmentOptions alignment;  ///< §3 preprocessing and DESIGN.md placement
    MatchingOptions matching;    ///< θ of §4
    /// Surface samples for the Hausdorff distances: one per sample_spacing² of a part's area
    /// (normalized units), at least 16 and at most samples_per_part, so that every part is
    /// resolved to about the same spacing and tiny parts cost little.
    double sample_spacing = 0.01;
    int samples_per_part = 400;
    /// §7 partial blends: source part ids (0-based, as in Shape::part_labels order) that blend;
    /// empty = every matched part. Other parts are kept as they are (and re-linked).
    std::vector<int> blend_parts;
    bool relink = true;          ///< §6
    RelinkOptions relinking;
    std::uint64_t seed = 0;      ///< for the surface samples
    SizeMode size = SizeMode::Shape;  ///< key_placement's size track (issue 12 item 3)
};

/// What every part-pair morph reports of the stages they share (each method's report extends it).
struct PairReport {
    PairAlignment alignment;
    PartMatching matching;
    std::vector<int> blended_parts;  ///< matched source part ids selected by blend_parts (ascending)
    RelinkPlan relinking;            ///< §6, planned by the morph
    double ms_preprocess = 0, ms_match = 0, ms_relink = 0, ms_keys = 0, ms_total = 0;
};

/// A source/target pair in the common normalized space, split into parts (the alignment and the
/// matching are in the PairReport).
struct PreparedPair {
    Triangulation source_triangles, target_triangles;
    RowMatrixX3d source_vertices, target_vertices;  ///< #V×3 of each, normalized (alignment applied)
    std::vector<Part> source_parts, target_parts;
    std::vector<SurfaceMoments> source_moments, target_moments;  ///< per part, normalized coordinates
};

/// Validates `options` (InvalidInput naming the bad value), then aligns, splits and matches,
/// writing alignment, matching, blended_parts, ms_preprocess and ms_match of `report` and
/// reporting the stages "preprocess" and "match parts" at the given fractions. `single_parts`: the
/// method blends one closed surface per side (spherical, smooth), so the automatic rule keeps to the
/// one-to-one pairs and an explicit group of several parts is an Unsupported error naming it.
PreparedPair prepare_pair(const Shape& source, const Shape& target, const PairOptions& options, PairReport& report,
                          const Progress& progress, double preprocess_at = 0.0, double match_at = 0.1,
                          bool single_parts = false);

}  // namespace shapeblend
