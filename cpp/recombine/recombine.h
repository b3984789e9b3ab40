#pragma once
/// The part-recombination morph of Jain et al. 2012 (§3.2 shape synthesis, §4 object brush and
/// incremental multi-shape blends) on top of the cached analysis of §3.1, written as a
/// MorphSequence (DESIGN.md "recombine": union of all parts of both shapes; an absent part is
/// collapsed to its attachment point, so it grows from / shrinks to that point between two keys).
///
/// Split for interactivity: plan_recombination does the expensive, weight-independent work once
/// (placement, Algorithm 1, node contacts, switch order, the output vertex layout); an in-between
/// at any weight is then node selection + the mass-spring solve (node-level) + one pass over the
/// output vertices (evaluate).
#include <array>
#include <mutex>
#include <optional>
#include <span>
#include <vector>

#include "analysis/shape_analysis.h"
#include "core/progress.h"
#include "core/shape.h"
#include "matching/alignment.h"
#include "morph/key_placement.h"
#include "morph/morph_sequence.h"
#include "recombine/contact_enforcement.h"
#include "recombine/hierarchy_matching.h"
#include "recombine/switch_order.h"

namespace shapeblend {

struct RecombineOptions {
    std::vector<double> weights = {0.0, 0.2, 0.4, 0.6, 0.8, 1.0};  ///< key weights (check_weights rules)
    /// DESIGN.md Placement, as in the vertex blend: the target aligned to the source (centres
    /// matched, PCA orientation within 45° by default, its own size kept); World keeps it in place.
    AlignmentOptions alignment;
    SizeMode size = SizeMode::Shape;  ///< issue 12 item 3: the in-betweens at the size s(w) (World: at their own)
    /// A placement computed before (RecombinePlan::alignment): skips align_pair. Only the target's
    /// placement (centre, rotation) and the source's centre are used.
    std::optional<PairAlignment> placement;
    HierarchyMatchingOptions matching;  ///< §3.2.1
    SwitchOrder order = SwitchOrder::CentredBySize;  ///< §3.2.2 sort criterion
    bool symmetric_switch = true;  ///< §3.2.2: symmetric nodes (of either shape) switch together
    /// §4 object brush: source part ids (ShapeAnalysis part ids) whose matched nodes — and the nodes
    /// symmetric to them when symmetric_switch — come from the target at every weight (w = 0
    /// included); the other nodes share the blend.
    std::vector<int> brush;
    double contact_distance = 1e-3;  ///< × the source's bounding-box diagonal (§3.1: 0.1 %)
    NodeContactOptions node_contacts;
    ContactEnforcementOptions enforcement;  ///< §3.2.3
};

/// x ↦ rotation·x + translation: where a shape stands in the output.
struct RigidPlacement {
    Matrix3 rotation = Matrix3::Identity();
    Vector3 translation = Vector3::Zero();
    Vector3 apply(const Vector3& x) const { return rotation * x + translation; }
};

/// Faces grouped by part: faces[begin[p] .. begin[p+1]) are part p's, ascending (a counting sort).
struct PartFaces {
    std::vector<int> begin;  ///< #P+1
    std::vector<int> faces;  ///< the faces with a part, grouped by part
};

/// face_part: #F labels in 0..part_count-1, or -1 for a face left out.
PartFaces faces_by_part(std::span<const int> face_part, int part_count);

/// The output vertices of one shape: one copy per (part, vertex) — a vertex shared by faces of two
/// parts is split, so that each part moves and collapses on its own — grouped by part. Vertices no
/// polygon uses are left out (vertex_index maps the output back to the input).
struct ShapeLayout {
    std::vector<int> part_begin;  ///< #P+1: part p owns output vertices [part_begin[p], part_begin[p+1]) of this shape
    std::vector<int> vertex;      ///< #N_s: the input vertex each comes from
    std::vector<float> rest;      ///< #N_s×3: its position in the rest configuration (placed), float32
    std::vector<int> corner;      ///< #corners of the input's polygons: the output vertex of each corner
    RigidPlacement placement;
    std::vector<double> part_area;      ///< #P: each part's surface area
    std::vector<Vector3> part_centre;   ///< #P: its area centroid at rest (placed)
    SurfaceExtent extent;               ///< the whole shape's at rest (surface_extent)
    int vertex_count() const { return static_cast<int>(vertex.size()); }
};

/// The last contact solution of a plan, with the slot choice and options it was solved for:
/// enforce_contacts depends on w only through that choice (reschedule changes which choice a w makes,
/// not the solution of a choice), so a slider moving between two swaps re-uses it instead of relaxing
/// the springs again (at 1 M vertices most of an in-between's time). A copied plan starts empty (its
/// options may be changed); the contact graph is fixed by planning. Locked: evaluations may run in
/// parallel.
class LayoutMemo {
public:
    LayoutMemo() = default;
    LayoutMemo(const LayoutMemo&) {}
    LayoutMemo& operator=(const LayoutMemo&) { return forget(); }
    LayoutMemo(LayoutMemo&&) noexcept {}
    LayoutMemo& operator=(LayoutMemo&&) noexcept { return forget(); }

    /// solve(from_target, options) unless the last call was for the same choice and options.
    template <class Solve>
    ContactSolution get(const std::vector<char>& from_target, const ContactEnforcementOptions& options, Solve&& solve) const {
        const std::lock_guard<std::mutex> lock(mutex_);
        if (!last_ || last_->from_target != from_target || !(options_ == options)) {
            last_ = solve();
            options_ = options;
        }
        return *last_;
    }

private:
    LayoutMemo& forget() noexcept {
        const std::lock_guard<std::mutex> lock(mutex_);
        last_.reset();
        return *this;
    }
    mutable std::mutex mutex_;
    mutable std::optional<ContactSolution> last_;
    mutable ContactEnforcementOptions options_;
};

struct RecombinePlan {
    PairAlignment alignment;  ///< the placement used (DESIGN.md: reported)
    /// Algorithm 1's hierarchies; the finest level's node j of both is slot j.
    HierarchyMatch match;
    std::array<std::vector<int>, 2> part_slot;   ///< per shape (0 source, 1 target), #P: the slot of each part
    std::array<ShapeLayout, 2> layout;           ///< per shape; output vertices: the source's, then the target's
    ContactGraph contacts;                       ///< §3.2.3 node contacts, rest configuration
    std::vector<std::pair<int, int>> symmetric;  ///< symmetric slot pairs (both shapes)
    SwitchInput switch_input;
    SwitchSchedule schedule;                     ///< §3.2.2 (with the brush)
    ContactEnforcementOptions enforcement;
    /// SizeMode::Shape: every in-between scaled as a whole about its centroid to the size s(w) =
    /// s₀^(1−w) s₁^w of the two shapes' extents, its centroid moved to the linear path between theirs.
    bool renormalize = true;
    double ms_align = 0, ms_match = 0, ms_contacts = 0, ms_layout = 0, ms_total = 0;
    LayoutMemo memo;  ///< solve_layout's last solution

    int slot_count() const { return static_cast<int>(match.source_finest().size()); }
    int vertex_count() const { return layout[0].vertex_count() + layout[1].vertex_count(); }
};

/// The weight-independent part of the blend of `source` into `target` (§3.2.1 + preparation).
/// The analyses must be those of the shapes (analyze, or from_bytes, which checks the mesh hash):
/// their part ids (ShapeAnalysis::face_parts), samples, contacts and hierarchies are used as they
/// are; only their sizes are checked here (hashing 2.5 M polygons would cost more than matching).
/// \throws InvalidInput for an analysis that does not fit its shape, bad options or brush part ids;
/// Cancelled through `progress`.
RecombinePlan plan_recombination(const Shape& source, const ShapeAnalysis& source_analysis, const Shape& target,
                                 const ShapeAnalysis& target_analysis, const RecombineOptions& options = {},
                                 const Progress& progress = Progress());

/// Re-does §3.2.2's schedule with another order, symmetry setting or object brush (§4) without
/// re-matching. brush: source part ids, as RecombineOptions::brush.
void reschedule(RecombinePlan& plan, SwitchOrder order, bool symmetric_switch, const std::vector<int>& brush);

/// #slots: 1 where slot j comes from the target at weight w (§3.2.2).
std::vector<char> slots_from_target(const RecombinePlan& plan, double w);

/// Node selection and contact enforcement at weight w (node-level work only; the springs are relaxed
/// only when the slot choice differs from the previous call's, see LayoutMemo).
ContactSolution solve_layout(const RecombinePlan& plan, double w);

/// Writes every output vertex for `solution`: a present node's vertices at rest + its translation,
/// an absent node's at its collapse point. source_out: #N_source×3, target_out: #N_target×3 float32
/// (either may be null: that shape is not written).
void write_positions(const RecombinePlan& plan, const ContactSolution& solution, float* source_out, float* target_out);

/// Issue 12 item 3: the scale evaluate gives the in-between at w written by write_positions into
/// `out` (#N×3): the size s(w) over the size of its present parts (1 if nothing is present). Only
/// meaningful where plan.renormalize and 0 < w < 1 (evaluate scales there).
double track_scale(const RecombinePlan& plan, const ContactSolution& solution, double w, const float* out);

/// The in-between at w: out #N×3 float32 (N = plan.vertex_count(), the source's vertices first), at the
/// size track when plan.renormalize. w = 0 gives the source's vertices exactly (as float32), w = 1 the
/// placed target's.
void evaluate(const RecombinePlan& plan, double w, float* out);

/// The morph sequence of a plan: keys at `weights` (check_weights), topology = all polygons of both
/// shapes (the source's first, in their order), vertex_shape/vertex_index/face_shape/face_index
/// pointing back into them. The shapes must be those the plan was made for.
MorphSequence recombination_sequence(const RecombinePlan& plan, const Shape& source, const Shape& target,
                                     const std::vector<double>& weights, const Progress& progress = Progress());

struct RecombineResult {
    MorphSequence sequence;
    RecombinePlan plan;
};

/// plan_recombination + recombination_sequence at options.weights.
RecombineResult recombine(const Shape& source, const ShapeAnalysis& source_analysis, const Shape& target,
                          const ShapeAnalysis& target_analysis, const RecombineOptions& options = {},
                          const Progress& progress = Progress());

/// Incremental multi-shape blend S_0 → S_1 → … → S_{m−1} (§3.2.2 "Incremental interpolation"): m − 1
/// consecutive blends, S_{i+1} placed against the placed S_i. One weight spans the chain: w in
/// [i/(m−1), (i+1)/(m−1)] is blend i at local weight w·(m−1) − i, so w = i/(m−1) reproduces S_i
/// (placed). Shapes outside the current blend stay collapsed where their last (or first) blend
/// left them. options.brush applies to the first blend (its part ids are S_0's).
struct ChainPlan {
    std::vector<RecombinePlan> blends;  ///< m − 1 plans; blend i's target layout equals blend i+1's source layout
    std::vector<int> vertex_offset;     ///< m+1: shape i owns output vertices [offset[i], offset[i+1])
    int vertex_count() const { return vertex_offset.empty() ? 0 : vertex_offset.back(); }
};
/// \throws InvalidInput for fewer than two shapes or mismatched lists, as plan_recombination otherwise.
ChainPlan plan_chain(const std::vector<const Shape*>& shapes, const std::vector<const ShapeAnalysis*>& analyses,
                     const RecombineOptions& options = {}, const Progress& progress = Progress());
/// out: #N×3 float32, N = chain.vertex_count().
void evaluate_chain(const ChainPlan& chain, double w, float* out);
/// The chain's sequence at `weights` (check_weights): topology = the union of all shapes' polygons (in
/// chain order); vertex_shape/face_shape hold the shape's position in the chain. The shapes must be
/// those the chain was planned for.
MorphSequence chain_sequence(const ChainPlan& chain, const std::vector<const Shape*>& shapes,
                             const std::vector<double>& weights, const Progress& progress = Progress());
/// A two-shape plan as a chain of one blend (evaluate_chain then equals evaluate).
ChainPlan single_blend(RecombinePlan plan);
/// plan_chain + chain_sequence at options.weights.
MorphSequence recombine_chain(const std::vector<const Shape*>& shapes, const std::vector<const ShapeAnalysis*>& analyses,
                              const RecombineOptions& options = {}, const Progress& progress = Progress());

}  // namespace shapeblend
