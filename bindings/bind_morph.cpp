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

BasicPart parse_basic_part(const std::string& name) {
    if (name == "largest") return BasicPart::Largest;
    if (name == "central") return BasicPart::Central;
    throw InvalidInput("basic_part '" + name + "' is not known; use 'largest' or 'central'");
}

/// Part ids (0..P-1) of the caller's labels; \throws InvalidInput for a label the shape lacks.
std::vector<int> ids_of_labels(const Shape& shape, const std::vector<std::int64_t>& labels) {
    std::vector<int> ids;
    for (const std::int64_t label : labels) {
        const auto it = std::lower_bound(shape.part_labels.begin(), shape.part_labels.end(), label);
        if (it == shape.part_labels.end() || *it != label)
            throw InvalidInput("blend_parts names part " + std::to_string(label) + ", which the source does not have");
        ids.push_back(static_cast<int>(it - shape.part_labels.begin()));
    }
    return ids;
}

py::list labels_of(const Shape& shape, const std::vector<int>& ids) {
    py::list out;
    for (const int id : ids) out.append(shape.part_labels[id]);
    return out;
}

py::dict report_dict(const Shape& source, const Shape& target, const VertexBlendReport& r) {
    const auto label_s = [&](int id) { return source.part_labels[id]; };
    const auto label_t = [&](int id) { return target.part_labels[id]; };

    py::list pairs, deviations, connections;
    std::vector<int> unmatched_source, unmatched_target;
    for (const auto& p : r.matching.pairs) pairs.append(py::make_tuple(label_s(p.source_part), label_t(p.target_part), p.distance));
    for (std::size_t s = 0; s < r.matching.target_of_source.size(); ++s)
        if (r.matching.target_of_source[s] < 0) unmatched_source.push_back(static_cast<int>(s));
    for (std::size_t t = 0; t < r.matching.source_of_target.size(); ++t)
        if (r.matching.source_of_target[t] < 0) unmatched_target.push_back(static_cast<int>(t));
    py::dict matching;
    matching["pairs"] = pairs;
    matching["unmatched_source"] = labels_of(source, unmatched_source);
    matching["unmatched_target"] = labels_of(target, unmatched_target);

    for (const auto& d : r.deviations) {
        py::dict item;
        item["source_part"] = label_s(d.source_part);
        item["target_part"] = label_t(d.target_part);
        item["max_distance"] = d.max_distance;
        item["mean_distance"] = d.mean_distance;
        deviations.append(item);
    }
    for (const auto& c : r.relinking.connections) connections.append(py::make_tuple(label_s(c.parent), label_s(c.child), c.gap));
    py::dict relinking;
    relinking["basic_part"] = r.relinking.connections.empty() ? py::object(py::none()) : py::int_(label_s(r.relinking.basic_part));
    relinking["connections"] = connections;

    py::dict timings;
    timings["preprocess"] = r.ms_preprocess;
    timings["match"] = r.ms_match;
    timings["correspond"] = r.ms_correspond;
    timings["relink"] = r.ms_relink;
    timings["keys"] = r.ms_keys;
    timings["total"] = r.ms_total;

    py::dict report;
    report["method"] = "vertex_blend";
    report["alignment"] = alignment_dict(r.alignment);
    report["matching"] = matching;
    report["blended_parts"] = labels_of(source, r.blended_parts);
    report["deviations"] = deviations;
    report["relinking"] = relinking;
    report["timings_ms"] = timings;
    return report;
}


}  // namespace

void bind_morph(py::module_& m) {
    m.def(
        "morph_vertex_blend",
        [](const Shape& source, const Shape& target, std::vector<double> weights, const std::string& alignment,
           double max_rotation_degrees, double similarity_threshold, int samples_per_part, std::optional<std::vector<std::int64_t>> blend_parts,
           bool relink, const std::string& basic_part, double set_tolerance, std::uint64_t seed,
           std::optional<py::function> progress) {
            VertexBlendOptions options;
            options.weights = std::move(weights);
            options.alignment = alignment_options(alignment, max_rotation_degrees, seed);
            options.matching.similarity_threshold = similarity_threshold;
            options.samples_per_part = samples_per_part;
            if (blend_parts) options.blend_parts = ids_of_labels(source, *blend_parts);
            options.relink = relink;
            options.relinking.basic_part = parse_basic_part(basic_part);
            options.relinking.set_tolerance = set_tolerance;
            options.seed = seed;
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
        py::arg("max_rotation") = AlignmentOptions{}.max_rotation * 180.0 / std::numbers::pi,
        py::arg("similarity_threshold") = MatchingOptions{}.similarity_threshold,
        py::arg("samples_per_part") = VertexBlendOptions{}.samples_per_part, py::arg("blend_parts") = py::none(),
        py::arg("relink") = true, py::arg("basic_part") = "largest",
        py::arg("set_tolerance") = RelinkOptions{}.set_tolerance, py::arg("seed") = 0, py::arg("progress") = py::none(),
        "Seed 000's vertex-correspondence morph (§3-§7). Returns a dict: weights (K,), keys (K, N, 3) float32,\n"
        "the source's polygons, vertex/face origins and the report. progress(fraction, stage) -> False cancels.");
}

}  // namespace shapeblend::python
