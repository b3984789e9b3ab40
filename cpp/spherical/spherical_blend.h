#pragma once
/// The elaborate part blend of seed 000 §5.2: each matched part pair normalized (§5.2.1),
/// parameterized on the sphere without foldovers and combined into M_c (§5.2.2), its in-betweens
/// interpolated on M_c (§5.2.3, eq. 10), one-to-null parts kept as §7 shows, re-linked (§6).
#include <string>
#include <utility>
#include <vector>

#include "core/progress.h"
#include "core/shape.h"
#include "correspondence/cross_parameterization.h"
#include "layout/relink.h"
#include "morph/morph_sequence.h"
#include "morph/pair_preparation.h"
#include "spherical/hole_filling.h"
#include "spherical/spherical_overlay.h"
#include "spherical/spherical_parameterization.h"

namespace shapeblend {

/// The output mesh of the spherical blend.
enum class OutputTopology {
    Combined,  ///< seed 000 §5.2.2: per pair the combined mesh M_c of both parts' spherical embeddings
    Source,    ///< issue 13 item 2: the source's own mesh, the target sampled onto it by the cross-parameterization
};

struct SphericalBlendOptions : PairOptions {
    std::vector<double> weights = {0.0, 0.2, 0.4, 0.6, 0.8, 1.0};  ///< the paper's k values (Fig. 8)
    bool normalize_parts = true;       ///< §5.2.1 (off: the pair is parameterized as it stands in the common space)
    bool fill_holes = true;            ///< close open parts with CGAL hole filling before parameterizing
    /// A pair whose parts are not closed genus-0 meshes (after hole filling) blends by the vertex
    /// blend of §5.1 instead; off: such a pair is an Unsupported error naming the part.
    bool vertex_blend_fallback = false;
    SphericalOptions parameterization;
    OverlayOptions overlay;
    HoleFillingOptions hole_filling;
    OutputTopology topology = OutputTopology::Combined;
    /// Source topology: (source vertex, target vertex) pairs that must correspond (whole-shape ids; a pair is used
    /// by the part pair holding both vertices).
    std::vector<std::pair<int, int>> landmarks;
    CrossParameterizationOptions correspondence;  ///< source topology: the cross-parameterization of each pair
    /// Source topology: source edges are split (new vertices appended) until the last key lies within this fraction
    /// of the target's bounding-box diagonal of the target (symmetric Hausdorff), or after refinement_rounds rounds.
    double refinement_tolerance = 0.005;
    int refinement_rounds = 10;
    double refinement_growth = 4.0;  ///< a refined part has at most this many times the pair's vertices together
};

/// One matched pair of the spherical blend.
struct SphericalPairReport {
    int source_part = -1, target_part = -1;
    bool vertex_blend = false;          ///< fell back to §5.1 (see `reason`)
    std::string reason;                 ///< why it fell back
    int source_vertices = 0, target_vertices = 0;
    int source_holes = 0, target_holes = 0;                   ///< boundary loops closed before parameterizing
    int combined_vertices = 0, combined_triangles = 0;        ///< M_c
    int crossings = 0;                                        ///< M_c vertices where an edge of each part crosses
    int source_inverted = 0, target_inverted = 0, combined_inverted = 0;  ///< 0 expected (exact checks)
    bool source_paper_method = false, target_paper_method = false;  ///< the paper's relaxation alone was fold-free
    bool overlay_rotated = false;       ///< a coincidence was escaped by a tiny rotation of the target's sphere
    double normalization_degrees = 0.0; ///< the §5.2.1 PCA rotation M
    double ms_parameterize = 0.0, ms_overlay = 0.0;
};

/// One part pair of the source topology: its cross-parameterization and how closely the last key carries the target.
struct SourceTopologyPair {
    int source_part = -1, target_part = -1;
    CrossParameterization correspondence;  ///< of the pair's part meshes (local vertex and triangle ids)
    int added_vertices = 0;                ///< refinement: new vertices appended after the source's
    int refinement_rounds = 0;
    bool budget_reached = false;           ///< refinement_growth stopped the refinement
    double hausdorff = 0.0;                ///< symmetric Hausdorff between the pair's last key and the target part,
                                           ///< a fraction of the target's bounding-box diagonal
    double ms_correspond = 0.0, ms_refine = 0.0;
};

struct SphericalBlendReport : PairReport {
    std::vector<SphericalPairReport> pairs;
    std::vector<int> source_only, target_only;  ///< one-to-null parts (unmatched), shown for w ≤ 0.5 / w > 0.5
    double ms_parameterize = 0, ms_overlay = 0;
    OutputTopology topology = OutputTopology::Combined;
    std::vector<SourceTopologyPair> correspondences;  ///< source topology: per pair not on the vertex-blend fallback
    double hausdorff = 0.0;                           ///< source topology: the largest SourceTopologyPair::hausdorff
    double ms_correspond = 0, ms_refine = 0;
};

struct SphericalBlendResult {
    MorphSequence sequence;
    SphericalBlendReport report;
};

/// Morphs `source` towards `target` over one fixed topology made of, per source part in order: M_c
/// of a blending pair (its vertices: the source part's, the target part's, then the crossings), or
/// the source part's own faces (a pair on the vertex-blend fallback, a part kept by §7, a
/// source-only part); then the target-only parts' faces.
/// Key k at w = w_k: M_c vertex positions (1 − w) V_c-o + w V_c-r (eq. 10 written with w = 0 the
/// source, DESIGN.md), V_c-o / V_c-r the barycentric reconstruction of each M_c vertex on the
/// source / target part; then re-linked (§6, with the pair's V_c-r of the source vertices as
/// their w = 1 positions) and placed as the vertex blend places them. One-to-null parts: source-only
/// parts as they are for w ≤ 0.5 and collapsed to the point where they attach for w > 0.5, target-only
/// parts the other way round (§7), so they shrink and grow between the two keys around 0.5.
/// Key 0 is the source's surface (every source vertex exactly), the last key at w = 1 the target's
/// (in the placement of the alignment).
/// sequence.vertex_shape/vertex_index: 0/1 and the input vertex for M_c vertices that are input
/// vertices, -1/-1 for crossings and hole-filling vertices; face_shape/face_index: the source face
/// containing each output face (the target face for target-only parts; -1 on a hole's fill);
/// corner_maps: both shapes' faces and barycentric weights of every output corner (UVs of both).
/// With options.topology == Source the output is the source's own mesh instead (morph_source_topology).
/// With options.topology == Source the output is the source's own mesh instead (morph_source_topology).
/// \throws InvalidInput for bad options, Unsupported naming the part for a pair that is not closed
/// genus 0 (unless vertex_blend_fallback), Cancelled when `progress` says so.
SphericalBlendResult morph_spherical(const Shape& source, const Shape& target, const SphericalBlendOptions& options = {},
                                     const Progress& progress = Progress());

}  // namespace shapeblend
