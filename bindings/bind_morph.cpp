#include <pybind11/eigen.h>
#include <pybind11/functional.h>
#include <pybind11/stl.h>

#include <algorithm>
#include <numbers>

#include "arrays.h"
#include "bindings.h"
#include "morph/vertex_blend.h"
#include "shared.h"

namespace shapeblend::python {
namespace {

py::dict report_dict(const Shape& source, const Shape& target, const VertexBlendReport& r) {
    const auto label_s = [&](int id) { return source.part_labels[id]; };
    const auto label_t = [&](int id) { return target.part_labels[id]; };

    py::list deviations;
    for (const auto& d : r.deviations) {
        py::dict item;
        item["source_part"] = label_s(d.source_part);
        py::list targets;
        for (const int t : r.matching.groups[static_cast<std::size_t>(d.group)].target) targets.append(label_t(t));
        item["target_parts"] = targets;
        item["max_distance"] = d.max_distance;
        item["mean_distance"] = d.mean_distance;
        deviations.append(item);
    }

    py::dict report = pair_report_dict(source, target, r, "vertex_blend", {{"correspond", r.ms_correspond}});
    report["deviations"] = deviations;
    return report;
}

}  // namespace

void bind_morph(py::module_& m) {
    m.def(
        "morph_vertex_blend",
        [](const Shape& source, const Shape& target, std::vector<double> weights, const std::string& alignment,
           double max_rotation_degrees, const std::string& placement, const Vector3& up, const std::string& size,
           double similarity_threshold, int samples_per_part, std::optional<std::vector<std::int64_t>> blend_parts,
           bool relink, const std::string& basic_part, double set_tolerance, std::uint64_t seed,
           const std::string& matching, const std::optional<LabelPairs>& pairs, std::optional<py::function> progress) {
            VertexBlendOptions options;
            options.weights = std::move(weights);
            set_pair_options(options, source, alignment, max_rotation_degrees, placement, up, size, similarity_threshold,
                             samples_per_part, blend_parts, relink, basic_part, set_tolerance, seed);
            set_matching_options(options.matching, source, target, matching, pairs);
            ProgressCallback callback = progress_callback(progress);
            VertexBlendResult result;
            {
                py::gil_scoped_release release;
                result = morph_vertex_blend(source, target, options, Progress(std::move(callback)));
            }
            py::dict out = sequence_dict(std::move(result.sequence));
            out["report"] = report_dict(source, target, result.report);
            return out;
        },
        py::arg("source"), py::arg("target"), py::arg("weights"), py::kw_only(), py::arg("alignment") = "pca",
        py::arg("max_rotation") = AlignmentOptions{}.max_rotation * 180.0 / std::numbers::pi, SHAPEBLEND_PLACEMENT_ARGS,
        py::arg("similarity_threshold") = MatchingOptions{}.similarity_threshold,
        py::arg("samples_per_part") = VertexBlendOptions{}.samples_per_part, py::arg("blend_parts") = py::none(),
        py::arg("relink") = true, py::arg("basic_part") = "largest",
        py::arg("set_tolerance") = RelinkOptions{}.set_tolerance, py::arg("seed") = 0, SHAPEBLEND_MATCHING_ARGS,
        py::arg("progress") = py::none(),
        "Seed 000's vertex-correspondence morph (§3-§7). Returns a dict: weights (K,), keys (K, N, 3) float32,\n"
        "the source's polygons, vertex/face origins and the report. progress(fraction, stage) -> False cancels.");
}

}  // namespace shapeblend::python
