#include <pybind11/eigen.h>
#include <pybind11/functional.h>
#include <pybind11/stl.h>

#include <chrono>
#include <cmath>
#include <numbers>
#include <optional>

#include "bindings.h"
#include "bound_analysis.h"
#include "recombine/contact_gaps.h"
#include "recombine/recombine.h"
#include "shared.h"

#include <memory>

namespace shapeblend::python {
namespace {

constexpr const char* kOrders[] = {"centred_by_size", "largest_first", "smallest_first", "matching", "bottom_up"};

SwitchOrder parse_order(const std::string& name) {
    for (int i = 0; i < 5; ++i)
        if (name == kOrders[i]) return static_cast<SwitchOrder>(i);
    throw InvalidInput("order '" + name +
                       "' is not known; use 'centred_by_size' (the paper's), 'largest_first', 'smallest_first', "
                       "'matching' or 'bottom_up'");
}

/// The report of a two-shape blend: placement, Algorithm 1's outcome, the slots (matched finest
/// nodes) with their part labels (the analyses') and switching weights, symmetric groups, node contacts, timings.
py::dict plan_report(const RecombinePlan& plan, const ShapeAnalysis& source, const ShapeAnalysis& target) {
    const auto labels = [](const ShapeAnalysis& a, const std::vector<int>& parts) {
        py::list out;
        for (const int p : parts) out.append(a.part_labels[static_cast<std::size_t>(p)]);
        return out;
    };
    const auto& s_nodes = plan.match.source_finest();
    const auto& t_nodes = plan.match.target_finest();
    py::list slots, pairs;
    for (int j = 0; j < plan.slot_count(); ++j) {
        py::dict slot;
        const MatchedNode &s_node = s_nodes[static_cast<std::size_t>(j)], &t_node = t_nodes[static_cast<std::size_t>(j)];
        slot["source_parts"] = labels(source, s_node.parts);
        slot["target_parts"] = labels(target, t_node.parts);
        // The common form of report["matching"]["pairs"]: the slot's part groups and the distance of their
        // centres in the matching frame (Algorithm 1 assigns parts by it).
        pairs.append(py::make_tuple(slot["source_parts"], slot["target_parts"], (s_node.frame.centre - t_node.frame.centre).norm()));
        const double threshold = plan.schedule.threshold[static_cast<std::size_t>(j)];
        slot["switch_weight"] = std::isfinite(threshold) ? threshold : 0.0;  // −∞: forced by the brush
        slot["brushed"] = !std::isfinite(threshold);
        slots.append(slot);
    }
    py::list groups;
    for (const auto& group : plan.schedule.groups)
        if (group.size() > 1) groups.append(group);
    py::dict matching;
    matching["pairs"] = pairs;
    matching["levels"] = plan.match.source.size();
    matching["source_merges"] = plan.match.source_merges;
    matching["target_regrouped"] = plan.match.target_regrouped;
    matching["target_disconnected"] = plan.match.target_disconnected;
    py::dict timings;
    timings["align"] = plan.ms_align;
    timings["match"] = plan.ms_match;
    timings["contacts"] = plan.ms_contacts;
    timings["layout"] = plan.ms_layout;
    timings["plan"] = plan.ms_total;
    py::dict report;
    report["alignment"] = alignment_dict(plan.alignment);
    report["matching"] = matching;
    report["slots"] = slots;
    report["symmetric_groups"] = groups;
    report["node_contacts"] = plan.contacts.contacts[0].size() + plan.contacts.contacts[1].size();
    report["timings_ms"] = timings;
    return report;
}

/// Issue 12 item 2: the largest gap of the enforced contacts per key, in the key's world units and as a
/// fraction of the source's bounding-box diagonal at the key's scale (what the contact distance refers to).
void add_contact_gaps(py::dict& report, const std::vector<KeyContactGaps>& gaps, double source_diagonal) {
    py::list world, relative;
    for (const KeyContactGaps& key : gaps) {
        world.append(key.scale * key.largest);
        relative.append(source_diagonal > 0.0 ? key.largest / source_diagonal : 0.0);
    }
    report["contact_gaps"] = world;
    report["contact_gaps_relative"] = relative;
}

}  // namespace

void bind_recombine(py::module_& m) {
    py::class_<ChainPlan, std::shared_ptr<ChainPlan>>(
        m, "RecombinePlan",
        "A planned recombination (Jain et al. 2012 §3.2): Algorithm 1's matching, the switch schedule, the node\n"
        "contacts and the output layout, kept so that the in-between at any weight (the node swaps of §3.2.2 and\n"
        "the contact enforcement of §3.2.3 at w) takes milliseconds. Made by morph_recombine.")
        .def_property_readonly("vertex_count", [](const ChainPlan& plan) { return plan.vertex_count(); },
                               "N, the output vertices (every part of every shape)")
        .def_property_readonly("blend_count", [](const ChainPlan& plan) { return static_cast<int>(plan.blends.size()); },
                               "consecutive blends of the chain (1 for two shapes)")
        .def(
            "evaluate",
            [](const ChainPlan& plan, double w, std::optional<py::array_t<float, py::array::c_style>> out,
               std::optional<Eigen::Matrix4d> matrix) {
                return evaluate_into(plan.vertex_count(), out, matrix, [&](float* data) { evaluate_chain(plan, w, data); });
            },
            py::arg("w"), py::arg("out").noconvert() = py::none(), py::arg("matrix") = py::none(),
            "(N, 3) float32 positions at weight w in [0, 1] (w spans the whole chain), as the keys are computed;\n"
            "out: an (N, 3) C-contiguous float32 array to write into instead of a new one; matrix: a 4x4 transform\n"
            "applied to them (e.g. world -> an object's local frame). Releases the GIL.");
    m.def(
        "morph_recombine",
        [](const std::vector<const Shape*>& shapes, const std::vector<const BoundAnalysis*>& analyses,
           std::vector<double> weights, const std::string& alignment, double max_rotation_degrees,
           const std::string& placement, const Vector3& up, const std::string& size, const std::string& order,
           bool symmetric_switch, std::vector<int> brush, bool enforce_contacts, std::uint64_t seed, std::optional<py::function> progress) {
            if (shapes.size() != analyses.size())
                throw InvalidInput("got " + std::to_string(shapes.size()) + " shapes but " + std::to_string(analyses.size()) +
                                   " analyses; give one analysis per shape, in the same order");
            for (std::size_t i = 0; i < shapes.size(); ++i)
                if (shapes[i] == nullptr || analyses[i] == nullptr)
                    throw InvalidInput("shape or analysis " + std::to_string(i) + " is None");
            RecombineOptions options;
            options.weights = std::move(weights);
            options.alignment = alignment_options(alignment, max_rotation_degrees, seed, placement, up);
            options.size = parse_size(size);
            options.order = parse_order(order);
            options.symmetric_switch = symmetric_switch;
            options.brush = std::move(brush);  // the engine checks the part ids
            options.enforcement.enabled = enforce_contacts;
            if (!analyses.empty()) options.contact_distance = analyses[0]->options.contacts.relative_distance;
            std::vector<const ShapeAnalysis*> engine_analyses;
            for (const BoundAnalysis* a : analyses) engine_analyses.push_back(a ? &a->analysis : nullptr);
            ProgressCallback callback = progress_callback(progress);
            const auto start = std::chrono::steady_clock::now();
            py::dict out;
            auto plan = std::make_shared<ChainPlan>();
            if (shapes.size() == 2) {
                RecombineResult result;
                std::vector<KeyContactGaps> gaps;
                double gaps_ms = 0.0;
                {
                    py::gil_scoped_release release;
                    result = recombine(*shapes[0], *engine_analyses[0], *shapes[1], *engine_analyses[1], options,
                                       Progress(std::move(callback)));
                    const auto gaps_start = std::chrono::steady_clock::now();
                    gaps = contact_gaps(result.plan, *shapes[0], *shapes[1], options.weights);
                    gaps_ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - gaps_start).count();
                }
                out = sequence_dict(std::move(result.sequence));
                py::dict report = plan_report(result.plan, *engine_analyses[0], *engine_analyses[1]);
                add_contact_gaps(report, gaps, engine_analyses[0]->diagonal);
                py::dict plan_timings = report["timings_ms"];
                plan_timings["contact_gaps"] = gaps_ms;
                out["report"] = report;
                *plan = single_blend(std::move(result.plan));
            } else {
                MorphSequence sequence;
                {
                    py::gil_scoped_release release;
                    *plan = plan_chain(shapes, engine_analyses, options, Progress(callback));
                    sequence = chain_sequence(*plan, shapes, options.weights, Progress(std::move(callback)));
                }
                out = sequence_dict(std::move(sequence));
                out["report"] = py::dict();
            }
            out["plan"] = plan;
            const double ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
            py::dict report = out["report"];
            if (!report.contains("timings_ms")) report["timings_ms"] = py::dict();
            py::dict timings = report["timings_ms"];
            timings["total"] = ms;
            report["method"] = "recombine";
            return out;
        },
        py::arg("shapes"), py::arg("analyses"), py::arg("weights"), py::kw_only(), py::arg("alignment") = "pca",
        py::arg("max_rotation") = AlignmentOptions{}.max_rotation * 180.0 / std::numbers::pi, SHAPEBLEND_PLACEMENT_ARGS,
        py::arg("order") = "centred_by_size", py::arg("symmetric_switch") = true, py::arg("brush") = std::vector<int>{},
        py::arg("enforce_contacts") = true, py::arg("seed") = 0, py::arg("progress") = py::none(),
        "Jain et al. 2012 §3.2 part recombination of shapes[0] into shapes[1] (→ shapes[2] …: one chain)\n"
        "with their analyses; brush: part ids (0..P-1) of shapes[0]'s analysis. Returns a dict: weights (K,), keys (K, N, 3) float32, the polygons of all\n"
        "shapes, vertex/face origins (vertex_shape = position in the chain), the report and plan (a RecombinePlan).\n"
        "For two shapes report['contact_gaps'] is, per key, the largest gap of the enforced contacts (all but the\n"
        "conflicting ones) measured on the surfaces, in the key's world units, and report['contact_gaps_relative']\n"
        "the same as a fraction of the source's bounding-box diagonal at the key's scale (compare with the\n"
        "analysis's contact_distance, 0.001 by default).");
}

}  // namespace shapeblend::python
