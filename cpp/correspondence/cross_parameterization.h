#pragma once
/// Feature-aligned, fold-free cross-parameterization of two closed genus-0 surfaces A and B (issue 13 item 1):
/// 1. features: the user's landmarks and each surface's extremities (extremities.h), matched by position
///    (feature_matching.h), then the features left over by their geodesic distances to the pairs so far;
/// 2. both surfaces embedded on the (2,2,2,2) Euclidean orbifold with four of the pairs as cones at the same
///    points (Aigerman & Lipman 2015, orbifold_tutte.h): one canonical, near-conformal construction applied to both,
///    so the two layouts agree at the cones and are bijective (0 inverted triangles, area 2, exact predicates);
/// 3. A's layout moved by the equivariant flow (orbifold_flow.h) until its other features lie on B's;
/// 4. the maps A → B and B → A by walks in the other layout (cross_map.h).
/// The map A → B is x ↦ B's point at A's layout position: a bijection of the surfaces (both layouts cover the
/// orbifold once), piecewise linear on the common refinement of the two layouts.
#include <array>
#include <utility>
#include <vector>

#include "core/progress.h"
#include "correspondence/cross_map.h"
#include "correspondence/extremities.h"
#include "correspondence/feature_matching.h"
#include "correspondence/orbifold_flow.h"

namespace shapeblend {

struct CrossParameterizationOptions {
    ExtremityOptions features;
    FeatureMatchingOptions matching;
    OrbifoldOptions orbifold;
    FlowOptions flow;
    bool second_pass = true;             ///< match the features left over by their geodesic distances to the pairs
                                         ///< matched so far (pose invariant), then align them too
    double second_pass_threshold = 0.08; ///< ... when those distances differ by less than this (RMS, in units of the
                                         ///< geodesic diameter 2·max AGD; the same creature re-posed: about 0.01)
    int cone_candidates = 1;             ///< cone sets tried (ranked by tetrahedron volume); the one whose smaller
                                         ///< smallest layout area is largest wins
    int threads = 2;                     ///< 2: the two surfaces' features, embeddings and maps on two threads
};

/// A matched feature pair with where the final maps put it.
struct MatchedFeature {
    FeaturePair pair;
    int pass = 1;                 ///< 0: landmark, 1: matched by position, 2: matched by geodesic signature
    bool cone = false;            ///< one of the four cones
    double residual_ab = 0.0;     ///< |map_AB(a) − b| / B's diagonal
    double residual_ba = 0.0;     ///< |map_BA(b) − a| / A's diagonal
};

struct CrossParameterizationDiagnostics {
    LayoutCheck layout_a, layout_b;  ///< inverted triangles (0), smallest and total (2) area of each layout
    FlowReport flow;                 ///< of the last flow (progress 1: every feature reached)
    int flow_features = 0;           ///< features moved by the flow (pairs that are not cones)
    int cone_sets_tried = 0;
    int fallbacks = 0;               ///< point locations answered by the exhaustive search (both maps)
    double mean_walk_steps = 0.0;    ///< mean walk length per mapped vertex (both maps)
    double max_residual = 0.0;       ///< largest residual_ab / residual_ba over the pairs
};

/// Wall-clock stage times, milliseconds.
struct CrossParameterizationTimings {
    double validate_ms = 0, features_ms = 0, matching_ms = 0, embed_ms = 0, flow_ms = 0, map_ms = 0, total_ms = 0;
};

struct CrossParameterization {
    Extremities features_a, features_b;
    std::vector<MatchedFeature> pairs;  ///< landmarks first, then pass 1 by cost, then pass 2
    std::array<int, 4> cones{};         ///< indices into pairs of the cones c1..c4
    OrbifoldEmbedding layout_a, layout_b;
    VertexMap a_to_b, b_to_a;           ///< per vertex of A: B's triangle + barycentric; and the other way
    CrossParameterizationDiagnostics diagnostics;
    CrossParameterizationTimings timings;
};

/// The cross-parameterization of A (VA #VA×3, TA #TA×3) and B (VB, TB), closed genus-0 triangle meshes in a common
/// frame (upright, as the morph aligns them: the automatic features are matched by position). `landmarks`: pairs
/// (vertex of A, vertex of B) that must correspond; they are kept first and always aligned.
/// \throws Unsupported for a surface that is not closed genus 0, or when fewer than 4 pairs are found (give
/// landmarks); InvalidInput for bad landmarks (out of range, a vertex used twice); Cancelled through `progress`.
CrossParameterization cross_parameterize(const RowMatrixX3d& VA, const RowMatrixX3i& TA, const RowMatrixX3d& VB,
                                         const RowMatrixX3i& TB, const std::vector<std::pair<int, int>>& landmarks = {},
                                         const CrossParameterizationOptions& options = {}, const Progress& progress = Progress());

/// Maps surface points of A to B (a_to_b) or of B to A: triangles and barycentric weights in the input corner order.
std::vector<SurfacePoint> map_points(const CrossParameterization& result, bool a_to_b, const std::vector<SurfacePoint>& points);

}  // namespace shapeblend
