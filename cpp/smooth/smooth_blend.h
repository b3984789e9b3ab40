#pragma once
/// The smooth interpolator of seed 002 (Ohbuchi, Kokojima & Takahashi 2001): n ≥ 2 closed genus-0
/// key shapes placed along the blending axis t, interpolated by one variationally optimized
/// I-mesh (§2.2–§2.3), with feature correspondence, sharpness, exaggeration and non-uniform
/// transitions as constraints and warps (§2.4), and the keys' details added back (beyond the paper).
///
/// What replaces the paper's machinery: MAPS reparameterization, the base tetrahedral I-mesh
/// search (§2.2.1) and Moore's 1-to-8 refinement give way to one shared connectivity, the chained
/// overlay of every key's foldover-free spherical parameterization (smooth/shared_surface.h), on
/// which every key lies exactly; the I-mesh is that surface × L layers along t, so a slice at
/// t = const (§2.2 step 4) is the shared surface with new positions and all keys share one
/// topology. The multiresolution levels of §2.3.2 become the support of a constraint's basis
/// function (a point's barycentric weights at the finest level, a kernel of radius
/// 1.107 · 2^-level radians on the sphere — the angle of an icosahedron edge, halved per 1-to-4
/// subdivision — at coarser ones), and Appendix A's local filtering a direct solve (interpolator.h).
#include <string>
#include <vector>

#include "core/progress.h"
#include "core/shape.h"
#include "matching/alignment.h"
#include "matching/part_matching.h"
#include "morph/key_placement.h"
#include "morph/morph_sequence.h"
#include "smooth/interpolator.h"
#include "smooth/smooth_plan.h"
#include "spherical/hole_filling.h"
#include "spherical/spherical_blend.h"
#include "spherical/spherical_overlay.h"
#include "spherical/spherical_parameterization.h"

namespace shapeblend {

/// The level of a constraint meaning "the finest level": the point's own barycentric basis.
inline constexpr int kFinestLevel = -1;

/// A feature present in key shapes: one vertex per key (−1 where a key lacks it). Between two
/// consecutive keys that have it, its trajectory is constrained to the line (eq. 6–7, sampled at
/// the layers) from one vertex to the other, bent by `bulge` at the middle (a curved line, Fig. 9).
struct SmoothLandmark {
    std::vector<int> vertices;      ///< n: vertex index in each key shape, or −1
    std::vector<Vector3> bulge;     ///< empty or n − 1: offset of each segment's middle (world units)
    int level = kFinestLevel;       ///< §2.3.2: 0 global … finer levels more local
};

/// An exaggeration (§2.4.3): the surface around a key vertex pulled by `offset` at blend value t.
struct SmoothPull {
    int key = 0, vertex = -1;       ///< the key shape and its vertex
    double t = 0.5;                 ///< on the blending axis (the nearest layer between keys)
    Vector3 offset = Vector3::Zero();
    int level = 2;                  ///< §2.3.2: lower = broader
};

struct SmoothBlendOptions {
    std::vector<double> weights = {0.0, 0.2, 0.4, 0.6, 0.8, 1.0};  ///< slices to write as keys
    std::vector<double> key_times;  ///< t of each key shape, ascending from 0 to 1; empty = evenly spaced
    /// Placement of key k against key 0 (DESIGN.md "Placement"; the pair alignment of seed 000 §3).
    AlignmentOptions alignment;
    /// SizeMode::Shape: the I-mesh is solved in the keys' normalized forms and every slice placed at the
    /// size s(T), geometric between keys, and the centre, linear (issue 12 item 3); World: the old blend.
    SizeMode size = SizeMode::Shape;
    /// Two keys of several parts each blend part pair by part pair: seed 000 §4's matching (θ).
    MatchingOptions matching;
    int layers = 41;                ///< t-layers of the I-mesh (≥ 3 and ≥ n)
    InterpolatorOptions interpolation;
    bool detail_transfer = true;    ///< add each key's detail back on the smooth blend (off: the paper's I-mesh)
    /// μ of the smooth base (I + μ UᵀU) S = X; negative = 2λ/π⁴, twice the smoothing the I-mesh
    /// applies between two keys (its slowest t-mode has Λ₁ ≈ π⁴), so the I-mesh barely changes the bases.
    double detail_smoothing = -1.0;
    std::vector<SmoothLandmark> landmarks;
    bool align_landmarks = true;    ///< turn each key's sphere to bring its landmarks onto the previous key's
    int landmark_samples = 8;       ///< line-constraint samples per key interval (at most one per layer)
    std::vector<SmoothPull> pulls;
    /// Per key (empty, or one list per key): sharp edges as vertex pairs (§2.4.2 sharpness flags).
    std::vector<std::vector<std::array<int, 2>>> sharp_edges;
    Warp warp;                      ///< §2.4.4; empty = uniform
    bool fill_holes = true;         ///< close open key shapes with CGAL hole filling first
    HoleFillingOptions hole_filling;
    SphericalOptions parameterization;
    OverlayOptions overlay;
    /// Combined: the shared surface is the overlay of the keys' spheres (shared_surface.h). Source (issue 13 item 2;
    /// two one-piece keys): the source's own mesh, each vertex carried onto the target by the feature-aligned orbifold
    /// cross-parameterization (correspondence), refined by appended vertices (refine_part) until the last key lies
    /// within refinement_tolerance of the target's diagonal; the landmarks are also the correspondence's.
    OutputTopology topology = OutputTopology::Combined;
    CrossParameterizationOptions correspondence;
    double refinement_tolerance = 0.005;
    int refinement_rounds = 10;
    double refinement_growth = 4.0;  ///< the refined surface has at most this many times both keys' vertices
};

struct SmoothKeyReport {
    int vertices = 0, triangles = 0, holes = 0;  ///< triangles and holes of its blended surfaces
    int inverted = 0;                    ///< of its spherical embeddings (0 expected)
    bool paper_method = false;           ///< seed 000's relaxation alone was fold-free (for one of them)
    PairAlignment alignment;             ///< against key 0 (key 0: the identity)
    double landmark_rotation_degrees = 0;
    double ms_parameterize = 0;
};

struct SmoothBlendReport {
    std::vector<SmoothKeyReport> keys;
    /// Two keys of several parts: the matching (seed 000 §4), the pairs that blend (source part,
    /// target part), and the parts kept as §7 shows (source-only for w ≤ 0.5, target-only after).
    bool by_parts = false;
    PartMatching matching;
    std::vector<std::array<int, 2>> part_pairs;
    std::vector<int> source_only, target_only;
    std::vector<double> key_times, layer_times;
    int shared_vertices = 0, shared_triangles = 0, crossings = 0, shared_inverted = 0;
    bool overlay_rotated = false;
    int sharp_edges = 0;                 ///< shared edges on a key's sharp edge
    int landmark_constraints = 0, pull_constraints = 0;
    InterpolatorReport interpolation;    ///< of the shape's I-mesh
    double detail_smoothing = 0;         ///< μ used (0 without detail transfer)
    /// Largest distance of the I-mesh's own slice at a key's t from that key's positions on the shared
    /// surface (world units): whether the solve kept its key layers (by construction near rounding; that
    /// a key slice lies on its key shape is what the overlay's locations give, see the tests).
    double max_key_error = 0;
    /// Source topology: the cross-parameterization with key 0 (source_part/target_part 0) and how closely the last
    /// key carries the target (hausdorff: symmetric, a fraction of the target's bounding-box diagonal).
    OutputTopology topology = OutputTopology::Combined;
    std::vector<SourceTopologyPair> correspondences;
    double hausdorff = 0;
    double ms_correspond = 0, ms_refine = 0;
    double ms_preprocess = 0, ms_parameterize = 0, ms_overlay = 0, ms_detail = 0, ms_solve = 0, ms_keys = 0,
           ms_total = 0;
};

struct SmoothBlendResult {
    MorphSequence sequence;   ///< weights = the slices' t; vertex/face origins name the key (0 … n−1)
    SmoothBlendReport report;
    /// Per written key, per vertex: the t its slice took (the §2.4.4 progress); #K × #V.
    std::vector<std::vector<float>> progress;
    /// The I-meshes and the rest of what the slices need: the slice at any weight (the keys are its
    /// slices at options.weights); plan.warp_coordinates is each vertex's argument of the warp (#V×3, its
    /// mean I-mesh position in the I-mesh's box, [0, 1]³; zeros without a warp).
    SmoothPlan plan;
};

/// The smooth blend through `keys`: n ≥ 2 shapes of one part each, every one a closed genus-0
/// surface after hole filling; or two shapes of several parts, whose matched part pairs (seed 000
/// §4, each a closed genus-0 surface) blend one by one while unmatched parts are kept as §7 shows.
/// Every key is placed against key 0, parameterized on the sphere (seed 000 §5.2.1–§5.2.2 frames),
/// the spheres turned to bring landmarks together, overlaid into the shared surface, the I-mesh
/// solved and sliced at each weight (warped, §2.4.4). A slice at a key's t is that key's surface
/// exactly (its positions on the shared surface; bit for bit without a warp). The output: each
/// blended surface, then the unmatched parts' own polygons; corner_maps: one per key.
/// \throws InvalidInput for bad options, Unsupported naming the key for a shape that is not a
/// closed genus-0 surface, Cancelled when `progress` says so.
SmoothBlendResult morph_smooth(const std::vector<const Shape*>& keys, const SmoothBlendOptions& options = {},
                               const Progress& progress = Progress());

}  // namespace shapeblend
