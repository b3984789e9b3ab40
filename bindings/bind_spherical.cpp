#include <pybind11/eigen.h>
#include <pybind11/functional.h>
#include <pybind11/stl.h>

#include <numbers>

#include "bindings.h"
#include "correspondence_report.h"
#include "shared.h"
#include "spherical/spherical_blend.h"
#include "spherical/spherical_parameterization.h"

namespace shapeblend::python {
namespace {

py::dict report_dict(const Shape& source, const Shape& target, const SphericalBlendReport& r) {
    py::list pairs;
    for (const SphericalPairReport& p : r.pairs) {
        py::dict d;
        d["source_part"] = source.part_labels[p.source_part];
        d["target_part"] = target.part_labels[p.target_part];
        d["vertex_blend"] = p.vertex_blend;
        d["reason"] = p.reason;
        d["source_vertices"] = p.source_vertices;
        d["target_vertices"] = p.target_vertices;
        d["source_holes"] = p.source_holes;
        d["target_holes"] = p.target_holes;
        d["combined_vertices"] = p.combined_vertices;
        d["combined_triangles"] = p.combined_triangles;
        d["crossings"] = p.crossings;
        d["source_inverted"] = p.source_inverted;
        d["target_inverted"] = p.target_inverted;
        d["combined_inverted"] = p.combined_inverted;
        d["source_paper_method"] = p.source_paper_method;
        d["target_paper_method"] = p.target_paper_method;
        d["overlay_rotated"] = p.overlay_rotated;
        d["normalization_degrees"] = p.normalization_degrees;
        d["parameterize_ms"] = p.ms_parameterize;
        d["overlay_ms"] = p.ms_overlay;
        pairs.append(d);
    }
    py::dict report = r.topology == OutputTopology::Source
                          ? pair_report_dict(source, target, r, "spherical", {{"correspond", r.ms_correspond}, {"refine", r.ms_refine}})
                          : pair_report_dict(source, target, r, "spherical",
                                             {{"parameterize", r.ms_parameterize}, {"overlay", r.ms_overlay}});
    report["pairs"] = pairs;
    if (r.topology == OutputTopology::Source) {
        py::list correspondences;
        for (const SourceTopologyPair& c : r.correspondences) {
            py::dict d = source_topology_pair_report(c);
            d["source_part"] = source.part_labels[c.source_part];
            d["target_part"] = target.part_labels[c.target_part];
            correspondences.append(d);
        }
        report["topology"] = "source";
        report["correspondence"] = correspondences;
        report["hausdorff"] = r.hausdorff;
    } else {
        report["topology"] = "combined";
    }
    report["source_only"] = labels_of(source, r.source_only);
    report["target_only"] = labels_of(target, r.target_only);
    return report;
}

}  // namespace

void bind_spherical(py::module_& m) {
    m.def(
        "spherical_parameterization",
        [](const RowMatrixX3d& vertices, const RowMatrixX3i& triangles, int relaxation_sweeps) {
            SphericalOptions options;
            options.relaxation_sweeps = relaxation_sweeps;
            SphericalEmbedding e;
            {
                py::gil_scoped_release release;
                e = spherical_parameterization(vertices, triangles, options);
            }
            py::dict d;
            d["positions"] = e.positions;
            d["inverted_triangles"] = e.inverted_triangles;
            d["min_orientation"] = e.min_orientation;
            d["total_area"] = e.total_area;
            d["paper_method"] = e.paper_method;
            d["levels"] = e.levels;
            py::dict ms;
            ms["validate"] = e.timings.validate_ms, ms["paper"] = e.timings.paper_ms, ms["simplify"] = e.timings.simplify_ms;
            ms["embed"] = e.timings.embed_ms, ms["refine"] = e.timings.refine_ms, ms["relax"] = e.timings.relax_ms;
            ms["check"] = e.timings.check_ms, ms["total"] = e.timings.total_ms;
            d["timings_ms"] = ms;
            return d;
        },
        py::arg("vertices"), py::arg("triangles"), py::arg("relaxation_sweeps") = SphericalOptions{}.relaxation_sweeps,
        "Foldover-free spherical parameterization (seed 000 §5.2.2) of a closed genus-0 triangle mesh:\n"
        "vertices (V, 3) float64, triangles (T, 3) int32 -> dict(positions (V, 3) unit vectors, inverted_triangles,\n"
        "min_orientation, total_area (4π), paper_method, levels, timings_ms per stage). The building block of the spherical\n"
        "blend; UnsupportedError for meshes that are not closed genus-0 manifolds.");

    m.def(
        "morph_spherical",
        [](const Shape& source, const Shape& target, std::vector<double> weights, const std::string& alignment,
           double max_rotation_degrees, const std::string& placement, const Vector3& up, const std::string& size,
           double similarity_threshold, int samples_per_part,
           std::optional<std::vector<std::int64_t>> blend_parts, bool relink, const std::string& basic_part,
           double set_tolerance, bool normalize_parts, bool fill_holes, bool vertex_blend_fallback, int relaxation_sweeps,
           const std::string& topology, const std::vector<std::pair<int, int>>& landmarks, double refinement_tolerance,
           int refinement_rounds, std::uint64_t seed, const std::string& matching, const std::optional<LabelPairs>& pairs,
           std::optional<py::function> progress) {
            SphericalBlendOptions options;
            options.weights = std::move(weights);
            set_pair_options(options, source, alignment, max_rotation_degrees, placement, up, size, similarity_threshold,
                             samples_per_part, blend_parts, relink, basic_part, set_tolerance, seed);
            set_matching_options(options.matching, source, target, matching, pairs);
            options.normalize_parts = normalize_parts;
            options.fill_holes = fill_holes;
            options.vertex_blend_fallback = vertex_blend_fallback;
            if (relaxation_sweeps < 0)
                throw InvalidInput("relaxation_sweeps must be >= 0 (the paper: 50), got " + std::to_string(relaxation_sweeps));
            options.parameterization.relaxation_sweeps = relaxation_sweeps;
            if (topology != "combined" && topology != "source")
                throw InvalidInput("topology '" + topology + "' is not known; use 'combined' (seed 000's M_c) or 'source' (the "
                                   "source's own mesh)");
            options.topology = topology == "source" ? OutputTopology::Source : OutputTopology::Combined;
            if (!landmarks.empty() && options.topology != OutputTopology::Source)
                throw InvalidInput("landmarks of the spherical blend need topology 'source' (the combined mesh does not use them)");
            options.landmarks = landmarks;
            options.refinement_tolerance = refinement_tolerance;
            options.refinement_rounds = refinement_rounds;
            ProgressCallback callback = progress_callback(progress);
            SphericalBlendResult result;
            {
                py::gil_scoped_release release;
                result = morph_spherical(source, target, options, Progress(std::move(callback)));
            }
            py::dict out = sequence_dict(std::move(result.sequence));
            out["report"] = report_dict(source, target, result.report);
            return out;
        },
        py::arg("source"), py::arg("target"), py::arg("weights"), py::kw_only(), py::arg("alignment") = "pca",
        py::arg("max_rotation") = AlignmentOptions{}.max_rotation * 180.0 / std::numbers::pi, SHAPEBLEND_PLACEMENT_ARGS,
        py::arg("similarity_threshold") = MatchingOptions{}.similarity_threshold,
        py::arg("samples_per_part") = PairOptions{}.samples_per_part, py::arg("blend_parts") = py::none(),
        py::arg("relink") = true, py::arg("basic_part") = "largest", py::arg("set_tolerance") = RelinkOptions{}.set_tolerance,
        py::arg("normalize_parts") = true, py::arg("fill_holes") = true, py::arg("vertex_blend_fallback") = false,
        py::arg("relaxation_sweeps") = SphericalOptions{}.relaxation_sweeps, py::arg("topology") = "combined",
        py::arg("landmarks") = std::vector<std::pair<int, int>>{},
        py::arg("refinement_tolerance") = SphericalBlendOptions{}.refinement_tolerance,
        py::arg("refinement_rounds") = SphericalBlendOptions{}.refinement_rounds, py::arg("seed") = 0,
        SHAPEBLEND_MATCHING_ARGS, py::arg("progress") = py::none(),
        "Seed 000's spherical part blend (§5.2): per matched pair M_c and eq. 10, one-to-null parts as §7, re-linking\n"
        "(§6). Returns the dict of morph_vertex_blend plus corner_maps (face, corners, weights per input shape).\n"
        "topology='source': the source's own mesh, each pair carried onto the target by the orbifold cross-parameterization\n"
        "(landmarks: (source vertex, target vertex) pairs), refined where the last key would leave the target by more than\n"
        "refinement_tolerance of its diagonal; report['correspondence'] per pair, report['hausdorff'].");
}

}  // namespace shapeblend::python
