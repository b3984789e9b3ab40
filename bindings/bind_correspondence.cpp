#include <pybind11/eigen.h>
#include <pybind11/functional.h>
#include <pybind11/stl.h>

#include <optional>
#include <utility>

#include "bindings.h"
#include "correspondence_report.h"
#include "correspondence/cross_parameterization.h"
#include "core/shape.h"
#include "shared.h"

namespace shapeblend::python {
namespace {

/// The cross-parameterization with the triangulations it was computed on (the shapes' polygons fan-triangulated),
/// kept so that surface points can be mapped later.
struct BoundCrossParameterization {
    CrossParameterization result;
    Triangulation triangulation_a, triangulation_b;
};

using Array2d = py::array_t<double, py::array::c_style>;
using Array1i = py::array_t<std::int32_t, py::array::c_style>;

Array1i int_array(const std::vector<int>& v) {
    Array1i a(static_cast<py::ssize_t>(v.size()));
    std::copy(v.begin(), v.end(), a.mutable_data());
    return a;
}

/// Per-corner layout (T, 3, 2) in the caller's corner order.
Array2d corner_layout(const OrbifoldEmbedding& e) {
    const auto T = static_cast<py::ssize_t>(e.triangles.rows());
    Array2d out({T, py::ssize_t{3}, py::ssize_t{2}});
    auto r = out.mutable_unchecked<3>();
    for (py::ssize_t t = 0; t < T; ++t)
        for (int k = 0; k < 3; ++k) {
            const int layout_corner = e.flipped && k > 0 ? 3 - k : k;  // corners 1 and 2 swap for an inward mesh
            const Point2 p = e.corner_position(static_cast<int>(3 * t + layout_corner));
            r(t, k, 0) = p.x(), r(t, k, 1) = p.y();
        }
    return out;
}

py::dict features_dict(const Extremities& x) {
    py::dict d;
    d["vertices"] = int_array(x.vertices);
    d["protrusion"] = to_numpy(x.protrusion);
    std::vector<std::int32_t> top_up(x.top_up.begin(), x.top_up.end());
    d["top_up"] = to_numpy(top_up);
    d["max_agd"] = x.max_agd;
    return d;
}

py::dict layout_check_dict(const LayoutCheck& c) {
    py::dict d;
    d["inverted_triangles"] = c.inverted_triangles;
    d["min_area"] = c.min_area;
    d["total_area"] = c.total_area;
    return d;
}

}  // namespace

py::dict cross_parameterization_report(const CrossParameterization& r) {
    py::list pairs;
    for (const MatchedFeature& m : r.pairs) {
        py::dict p;
        p["a"] = m.pair.a, p["b"] = m.pair.b, p["cost"] = m.pair.cost, p["landmark"] = m.pair.landmark;
        p["pass"] = m.pass, p["cone"] = m.cone, p["residual_ab"] = m.residual_ab, p["residual_ba"] = m.residual_ba;
        pairs.append(p);
    }
    const CrossParameterizationDiagnostics& d = r.diagnostics;
    py::dict flow;
    flow["progress"] = d.flow.progress, flow["steps"] = d.flow.steps, flow["rejected_steps"] = d.flow.rejected_steps;
    flow["snapped"] = d.flow.snapped, flow["repaired_vertices"] = d.flow.repaired_vertices;
    flow["features"] = d.flow_features, flow["residual"] = to_numpy(d.flow.residual);
    py::dict diagnostics;
    diagnostics["layout_a"] = layout_check_dict(d.layout_a);
    diagnostics["layout_b"] = layout_check_dict(d.layout_b);
    diagnostics["flow"] = flow;
    diagnostics["cone_sets_tried"] = d.cone_sets_tried;
    diagnostics["fallbacks"] = d.fallbacks;
    diagnostics["mean_walk_steps"] = d.mean_walk_steps;
    diagnostics["max_residual"] = d.max_residual;
    const CrossParameterizationTimings& t = r.timings;
    py::dict ms;
    ms["validate"] = t.validate_ms, ms["features"] = t.features_ms, ms["matching"] = t.matching_ms;
    ms["embed"] = t.embed_ms, ms["flow"] = t.flow_ms, ms["map"] = t.map_ms, ms["total"] = t.total_ms;
    py::dict report;
    report["features_a"] = features_dict(r.features_a);
    report["features_b"] = features_dict(r.features_b);
    report["pairs"] = pairs;
    report["cones"] = py::make_tuple(r.cones[0], r.cones[1], r.cones[2], r.cones[3]);
    report["diagnostics"] = diagnostics;
    report["timings_ms"] = ms;
    return report;
}

py::dict source_topology_pair_report(const SourceTopologyPair& c) {
    py::dict d = cross_parameterization_report(c.correspondence);
    d["added_vertices"] = c.added_vertices;
    d["refinement_rounds"] = c.refinement_rounds;
    d["budget_reached"] = c.budget_reached;
    d["hausdorff"] = c.hausdorff;
    d["correspond_ms"] = c.ms_correspond;
    d["refine_ms"] = c.ms_refine;
    return d;
}

namespace {

TutteWeights parse_weights(const std::string& name) {
    if (name == "mean_value") return TutteWeights::MeanValue;
    if (name == "symmetric_mean_value") return TutteWeights::SymmetricMeanValue;
    if (name == "uniform") return TutteWeights::Uniform;
    throw InvalidInput("weights '" + name + "' is not known; use 'mean_value', 'symmetric_mean_value' or 'uniform'");
}

/// The map of one side as (triangles (V,), barycentric (V, 3)).
py::tuple vertex_map_tuple(const VertexMap& m) { return py::make_tuple(int_array(m.triangle), RowMatrixX3d(m.barycentric)); }

}  // namespace

void bind_correspondence(py::module_& m) {
    py::class_<BoundCrossParameterization, std::shared_ptr<BoundCrossParameterization>>(
        m, "CrossParameterization",
        "A feature-aligned, fold-free cross-parameterization of two closed genus-0 shapes (cross_parameterize).")
        .def_property_readonly("report", [](const BoundCrossParameterization& b) { return cross_parameterization_report(b.result); },
                               "features, pairs, cones, diagnostics and timings_ms (dict)")
        .def_property_readonly("triangles_a", [](const BoundCrossParameterization& b) { return RowMatrixX3i(b.triangulation_a.triangles); },
                               "(TA, 3) int32: A's polygons fan-triangulated (the triangles the maps refer to)")
        .def_property_readonly("triangles_b", [](const BoundCrossParameterization& b) { return RowMatrixX3i(b.triangulation_b.triangles); })
        .def_property_readonly("triangle_face_a", [](const BoundCrossParameterization& b) { return int_array(b.triangulation_a.face); },
                               "(TA,) int32: A's polygon of each triangle")
        .def_property_readonly("triangle_face_b", [](const BoundCrossParameterization& b) { return int_array(b.triangulation_b.face); })
        .def_property_readonly("a_to_b", [](const BoundCrossParameterization& b) { return vertex_map_tuple(b.result.a_to_b); },
                               "per vertex of A: (B's triangle (VA,) int32, barycentric weights (VA, 3))")
        .def_property_readonly("b_to_a", [](const BoundCrossParameterization& b) { return vertex_map_tuple(b.result.b_to_a); })
        .def_property_readonly("positions_a", [](const BoundCrossParameterization& b) { return RowMatrixX2d(b.result.layout_a.positions); },
                               "(VA, 2): A's vertices on the orbifold (the left side of the cut)")
        .def_property_readonly("positions_b", [](const BoundCrossParameterization& b) { return RowMatrixX2d(b.result.layout_b.positions); })
        .def_property_readonly("layout_a", [](const BoundCrossParameterization& b) { return corner_layout(b.result.layout_a); },
                               "(TA, 3, 2): A's per-corner layout (a disk of area 2 in the plane)")
        .def_property_readonly("layout_b", [](const BoundCrossParameterization& b) { return corner_layout(b.result.layout_b); })
        .def_property_readonly("cut_a", [](const BoundCrossParameterization& b) { return int_array(b.result.layout_a.cut); })
        .def_property_readonly("cut_b", [](const BoundCrossParameterization& b) { return int_array(b.result.layout_b.cut); })
        .def(
            "map_points",
            [](const BoundCrossParameterization& b, bool a_to_b, const std::vector<int>& triangles, const RowMatrixX3d& barycentric) {
                if (barycentric.rows() != static_cast<Eigen::Index>(triangles.size()))
                    throw InvalidInput("map_points needs one barycentric row per triangle (got " + std::to_string(triangles.size()) +
                                       " triangles, " + std::to_string(barycentric.rows()) + " rows)");
                std::vector<SurfacePoint> points(triangles.size());
                for (std::size_t i = 0; i < triangles.size(); ++i) points[i] = {triangles[i], barycentric.row(static_cast<Eigen::Index>(i)).transpose()};
                std::vector<SurfacePoint> mapped;
                {
                    py::gil_scoped_release release;
                    mapped = map_points(b.result, a_to_b, points);
                }
                std::vector<int> out_triangles(mapped.size());
                RowMatrixX3d out_weights(static_cast<Eigen::Index>(mapped.size()), 3);
                for (std::size_t i = 0; i < mapped.size(); ++i)
                    out_triangles[i] = mapped[i].triangle, out_weights.row(static_cast<Eigen::Index>(i)) = mapped[i].barycentric.transpose();
                return py::make_tuple(int_array(out_triangles), out_weights);
            },
            py::arg("a_to_b"), py::arg("triangles"), py::arg("barycentric"),
            "Maps surface points (triangle ids (P,) of the source side's triangles, barycentric (P, 3)) to the other side: "
            "(triangles (P,), barycentric (P, 3)).");

    m.def(
        "cross_parameterize",
        [](const Shape& a, const Shape& b, const std::vector<std::pair<int, int>>& landmarks, int feature_sources,
           double feature_radius, int minimum_features, double match_threshold, bool second_pass, double second_pass_threshold,
           const std::string& weights, double sigma, int cone_candidates, int threads, std::optional<py::function> progress) {
            CrossParameterizationOptions options;
            options.features.agd_sources = feature_sources;
            options.features.radius = feature_radius;
            options.features.minimum_features = minimum_features;
            options.matching.threshold = match_threshold;
            options.second_pass = second_pass;
            options.second_pass_threshold = second_pass_threshold;
            options.orbifold.weights = parse_weights(weights);
            options.flow.sigma = sigma;
            if (cone_candidates < 1) throw InvalidInput("cone_candidates must be >= 1, got " + std::to_string(cone_candidates));
            options.cone_candidates = cone_candidates;
            options.threads = threads;
            ProgressCallback callback = progress_callback(progress);
            auto bound = std::make_shared<BoundCrossParameterization>();
            {
                py::gil_scoped_release release;
                bound->triangulation_a = triangulate(a);
                bound->triangulation_b = triangulate(b);
                bound->result = cross_parameterize(a.vertices, bound->triangulation_a.triangles, b.vertices,
                                                   bound->triangulation_b.triangles, landmarks, options, Progress(std::move(callback)));
            }
            return bound;
        },
        py::arg("a"), py::arg("b"), py::kw_only(), py::arg("landmarks") = std::vector<std::pair<int, int>>{},
        py::arg("feature_sources") = ExtremityOptions{}.agd_sources, py::arg("feature_radius") = ExtremityOptions{}.radius,
        py::arg("minimum_features") = ExtremityOptions{}.minimum_features,
        py::arg("match_threshold") = FeatureMatchingOptions{}.threshold,
        py::arg("second_pass") = CrossParameterizationOptions{}.second_pass,
        py::arg("second_pass_threshold") = CrossParameterizationOptions{}.second_pass_threshold,
        py::arg("weights") = "symmetric_mean_value", py::arg("sigma") = FlowOptions{}.sigma,
        py::arg("cone_candidates") = CrossParameterizationOptions{}.cone_candidates,
        py::arg("threads") = CrossParameterizationOptions{}.threads, py::arg("progress") = py::none(),
        "Feature-aligned, fold-free cross-parameterization of two closed genus-0 shapes (one part each; polygons are\n"
        "fan-triangulated): extremity features matched (landmarks = (vertex of a, vertex of b) pairs first), both laid out\n"
        "on the (2,2,2,2) Euclidean orbifold with four pairs as cones (Aigerman & Lipman 2015), the other features aligned by\n"
        "an equivariant flow, the maps by walks with exact predicates. Returns a CrossParameterization; UnsupportedError for\n"
        "shapes that are not closed genus-0 surfaces.");
}

}  // namespace shapeblend::python
