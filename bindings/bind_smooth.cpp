#include <pybind11/eigen.h>
#include <pybind11/functional.h>
#include <pybind11/numpy.h>
#include <pybind11/stl.h>

#include <memory>
#include <numbers>

#include "arrays.h"
#include "bindings.h"
#include "correspondence_report.h"
#include "shared.h"
#include "smooth/smooth_blend.h"

namespace shapeblend::python {
namespace {

py::dict report_dict(const std::vector<const Shape*>& keys, const SmoothBlendReport& r) {
    py::list per_key;
    for (std::size_t k = 0; k < r.keys.size(); ++k) {
        const SmoothKeyReport& key = r.keys[k];
        py::dict d;
        d["name"] = keys[k]->name;
        d["vertices"] = key.vertices;
        d["triangles"] = key.triangles;
        d["holes"] = key.holes;
        d["inverted"] = key.inverted;
        d["paper_method"] = key.paper_method;
        d["alignment"] = alignment_dict(key.alignment);
        d["landmark_rotation_degrees"] = key.landmark_rotation_degrees;
        d["parameterize_ms"] = key.ms_parameterize;
        per_key.append(d);
    }
    py::dict timings;
    timings["preprocess"] = r.ms_preprocess, timings["parameterize"] = r.ms_parameterize;
    timings["overlay"] = r.ms_overlay, timings["detail"] = r.ms_detail, timings["solve"] = r.ms_solve;
    timings["keys"] = r.ms_keys, timings["total"] = r.ms_total;
    py::dict interpolation;
    interpolation["free_layers"] = r.interpolation.free_layers;
    interpolation["constraints"] = r.interpolation.constraints;
    interpolation["iterations"] = r.interpolation.iterations;
    py::dict report;
    report["method"] = "smooth";
    report["keys"] = per_key;
    report["key_times"] = r.key_times;
    report["layer_times"] = r.layer_times;
    report["shared_vertices"] = r.shared_vertices;
    report["shared_triangles"] = r.shared_triangles;
    report["crossings"] = r.crossings;
    report["shared_inverted"] = r.shared_inverted;
    report["overlay_rotated"] = r.overlay_rotated;
    report["sharp_edges"] = r.sharp_edges;
    report["landmark_constraints"] = r.landmark_constraints;
    report["pull_constraints"] = r.pull_constraints;
    report["interpolation"] = interpolation;
    report["detail_smoothing"] = r.detail_smoothing;
    report["max_key_error"] = r.max_key_error;

    report["topology"] = r.topology == OutputTopology::Source ? "source" : "combined";
    if (r.topology == OutputTopology::Source) {  // as the spherical source topology reports them
        py::list correspondences;
        for (const SourceTopologyPair& c : r.correspondences) correspondences.append(source_topology_pair_report(c));
        report["correspondence"] = correspondences;
        report["hausdorff"] = r.hausdorff;
        timings["correspond"] = r.ms_correspond, timings["refine"] = r.ms_refine;
    }
    report["timings_ms"] = timings;
    report["by_parts"] = r.by_parts;
    if (r.by_parts) {  // two keys of several parts: the matching and the pairs, by part label
        report["matching"] = matching_dict(*keys[0], *keys[1], r.matching);
        py::list pairs;
        for (const auto& [p, t] : r.part_pairs) pairs.append(py::make_tuple(keys[0]->part_labels[p], keys[1]->part_labels[t]));
        report["part_pairs"] = pairs;
        report["source_only"] = labels_of(*keys[0], r.source_only);
        report["target_only"] = labels_of(*keys[1], r.target_only);
    }
    return report;
}

/// (E, 2) integer array-likes per key → vertex pairs (the engine checks the range).
std::vector<std::vector<std::array<int, 2>>> sharp_edge_lists(const std::optional<std::vector<py::object>>& lists) {
    std::vector<std::vector<std::array<int, 2>>> out;
    if (!lists) return out;
    for (std::size_t k = 0; k < lists->size(); ++k) {
        const auto edges = py::array_t<std::int64_t, py::array::c_style | py::array::forcecast>::ensure((*lists)[k]);
        if (!edges || (edges.size() > 0 && (edges.ndim() != 2 || edges.shape(1) != 2)))
            throw InvalidInput("sharp_edges[" + std::to_string(k) + "] must be an (E, 2) array of vertex indices");
        std::vector<std::array<int, 2>> list;
        const std::int64_t* p = edges.data();
        for (py::ssize_t e = 0; e < (edges.size() > 0 ? edges.shape(0) : 0); ++e) {
            for (int c = 0; c < 2; ++c)
                if (p[2 * e + c] < 0 || p[2 * e + c] > std::numeric_limits<int>::max())
                    throw InvalidInput("sharp_edges[" + std::to_string(k) + "] holds the vertex index " +
                                       std::to_string(p[2 * e + c]));
            list.push_back({static_cast<int>(p[2 * e]), static_cast<int>(p[2 * e + 1])});
        }
        out.push_back(std::move(list));
    }
    return out;
}

}  // namespace

void bind_smooth(py::module_& m) {
    py::class_<SmoothPlan, std::shared_ptr<SmoothPlan>>(
        m, "SmoothPlan",
        "A planned smooth blend (seed 002): the I-mesh of every blended surface, the keys' details and the parts\n"
        "kept as seed 000 §7 shows, so that the slice at any blend value (§2.2 step 4, warped as §2.4.4) takes one\n"
        "pass over the output vertices. Made by morph_smooth.")
        .def_property_readonly("vertex_count", [](const SmoothPlan& plan) { return plan.vertex_count; },
                               "N, the output vertices")
        .def_property_readonly("key_times", [](const SmoothPlan& plan) { return plan.key_times; },
                               "the blend value of each key shape")
        .def(
            "evaluate",
            [](const SmoothPlan& plan, double w, std::optional<py::array_t<float, py::array::c_style>> out,
               std::optional<Eigen::Matrix4d> matrix) {
                return evaluate_into(plan.vertex_count, out, matrix, [&](float* data) { plan.slice(w, data); });
            },
            py::arg("w"), py::arg("out").noconvert() = py::none(), py::arg("matrix") = py::none(),
            "(N, 3) float32: the I-mesh's slice at blend value w in [0, 1], as the keys are computed (a key's own\n"
            "time gives that key); out: an (N, 3) C-contiguous float32 array to write into instead of a new one; matrix: a 4x4\n"
            "transform applied to them (e.g. world -> an object's local frame). Releases the GIL.");
    m.def(
        "morph_smooth",
        [](const std::vector<const Shape*>& keys, std::vector<double> weights, std::vector<double> key_times,
           const std::string& alignment, double max_rotation_degrees, const std::string& placement, const Vector3& up,
           const std::string& size, double similarity_threshold, int layers,
           double surface_smoothness,
           bool detail_transfer, double detail_smoothing, std::vector<std::vector<int>> landmarks,
           std::vector<std::vector<Vector3>> landmark_bulges, int landmark_level, bool align_landmarks,
           std::vector<std::tuple<int, int, double, Vector3, int>> pulls,
           std::optional<std::vector<py::object>> sharp_edges, std::vector<double> warp, int sweep_axis,
           double sweep_strength, bool fill_holes, int relaxation_sweeps, const std::string& topology,
           double refinement_tolerance, std::uint64_t seed, const std::string& matching,
           const std::optional<LabelPairs>& pairs, std::optional<py::function> progress) {
            SmoothBlendOptions options;
            options.weights = std::move(weights);
            options.key_times = std::move(key_times);
            options.alignment = alignment_options(alignment, max_rotation_degrees, seed, placement, up);
            options.size = parse_size(size);
            options.matching.similarity_threshold = similarity_threshold;
            options.layers = layers;
            options.interpolation.surface_smoothness = surface_smoothness;
            options.detail_transfer = detail_transfer;
            options.detail_smoothing = detail_smoothing;
            if (!landmark_bulges.empty() && landmark_bulges.size() != landmarks.size())
                throw InvalidInput("landmark_bulges has " + std::to_string(landmark_bulges.size()) + " entries for " +
                                   std::to_string(landmarks.size()) + " landmarks; give one per landmark or none");
            for (std::size_t i = 0; i < landmarks.size(); ++i)
                options.landmarks.push_back(
                    {landmarks[i], landmark_bulges.empty() ? std::vector<Vector3>{} : landmark_bulges[i], landmark_level});
            options.align_landmarks = align_landmarks;
            for (const auto& [key, vertex, t, offset, level] : pulls) options.pulls.push_back({key, vertex, t, offset, level});
            options.sharp_edges = sharp_edge_lists(sharp_edges);
            if (sweep_axis >= 0) {
                if (!warp.empty()) throw InvalidInput("give either a warp or a sweep, not both");
                options.warp = Warp::sweep(sweep_axis, sweep_strength);
            } else {
                options.warp.control = std::move(warp);
            }
            options.fill_holes = fill_holes;
            if (relaxation_sweeps < 0)
                throw InvalidInput("relaxation_sweeps must be >= 0 (the paper: 50), got " + std::to_string(relaxation_sweeps));
            options.parameterization.relaxation_sweeps = relaxation_sweeps;
            if (topology != "combined" && topology != "source")
                throw InvalidInput("topology '" + topology + "' is not known; use 'combined' (the overlay of the keys' "
                                   "spheres) or 'source' (the source's own mesh)");
            options.topology = topology == "source" ? OutputTopology::Source : OutputTopology::Combined;
            options.refinement_tolerance = refinement_tolerance;
            for (std::size_t k = 0; k < keys.size(); ++k)
                if (!keys[k]) throw InvalidInput("key shape " + std::to_string(k) + " is None");
            if (pairs && keys.size() != 2)
                throw InvalidInput("pairs name the parts of two shapes; a chain of " + std::to_string(keys.size()) +
                                   " key shapes does not match parts: leave pairs out");
            if (keys.size() == 2) set_matching_options(options.matching, *keys[0], *keys[1], matching, pairs);
            ProgressCallback callback = progress_callback(progress);
            SmoothBlendResult result;
            {
                py::gil_scoped_release release;
                result = morph_smooth(keys, options, Progress(std::move(callback)));
            }
            const auto K = static_cast<py::ssize_t>(result.progress.size());
            const auto V = static_cast<py::ssize_t>(result.sequence.vertex_count);
            std::vector<float> progress_values;
            progress_values.reserve(static_cast<std::size_t>(K * V));
            for (const std::vector<float>& p : result.progress) progress_values.insert(progress_values.end(), p.begin(), p.end());
            py::dict out = sequence_dict(std::move(result.sequence));
            out["report"] = report_dict(keys, result.report);
            out["progress"] = to_numpy(std::move(progress_values), {K, V});
            out["warp_coordinates"] = result.plan.warp_coordinates;
            out["plan"] = std::make_shared<SmoothPlan>(std::move(result.plan));
            return out;
        },
        py::arg("keys"), py::arg("weights"), py::kw_only(), py::arg("key_times") = std::vector<double>{},
        py::arg("alignment") = "pca", py::arg("max_rotation") = AlignmentOptions{}.max_rotation * 180.0 / std::numbers::pi,
        SHAPEBLEND_PLACEMENT_ARGS,
        py::arg("similarity_threshold") = MatchingOptions{}.similarity_threshold, py::arg("layers") = SmoothBlendOptions{}.layers,
        py::arg("surface_smoothness") = InterpolatorOptions{}.surface_smoothness, py::arg("detail_transfer") = true,
        py::arg("detail_smoothing") = SmoothBlendOptions{}.detail_smoothing,
        py::arg("landmarks") = std::vector<std::vector<int>>{},
        py::arg("landmark_bulges") = std::vector<std::vector<Vector3>>{}, py::arg("landmark_level") = kFinestLevel,
        py::arg("align_landmarks") = true, py::arg("pulls") = std::vector<std::tuple<int, int, double, Vector3, int>>{},
        py::arg("sharp_edges") = py::none(), py::arg("warp") = std::vector<double>{}, py::arg("sweep_axis") = -1,
        py::arg("sweep_strength") = 0.5, py::arg("fill_holes") = true,
        py::arg("relaxation_sweeps") = SphericalOptions{}.relaxation_sweeps, py::arg("topology") = "combined",
        py::arg("refinement_tolerance") = SmoothBlendOptions{}.refinement_tolerance, py::arg("seed") = 0,
        SHAPEBLEND_MATCHING_ARGS, py::arg("progress") = py::none(),
        "Seed 002's smooth interpolator through n >= 2 closed genus-0 key shapes (or the matched part pairs of two\n"
        "shapes of several parts, seed 000 §4): the shared surface of their spherical\n"
        "parameterizations (topology 'source', two one-piece keys: the source's own mesh carried onto the target by the\n"
        "feature-aligned cross-parameterization, refined until within refinement_tolerance of the target's diagonal;\n"
        "report['correspondence'], report['hausdorff']), the I-mesh (surface x layers) solved with the keys as hard constraints, landmarks as line\n"
        "constraints, pulls at levels, sharp edges, the eq. 9 warp (256 control values or a sweep), the keys' details\n"
        "added back. Returns the dict of morph_spherical (one corner map per key) plus progress (K, N) float32 (the t\n"
        "each vertex's slice took), warp_coordinates (N, 3) and plan (a SmoothPlan).");
}

}  // namespace shapeblend::python
