#include <pybind11/eigen.h>
#include <pybind11/functional.h>
#include <pybind11/stl.h>

#include <optional>

#include "analysis/shape_analysis.h"
#include "arrays.h"
#include "bindings.h"
#include "bound_analysis.h"
#include "shared.h"

namespace shapeblend::python {
namespace {

constexpr const char* kSegmentations[] = {"given", "loose", "automatic"};
constexpr const char* kSymmetryKinds[] = {"none", "reflection", "translation", "rotation"};

PartSource parse_segmentation(const std::string& name) {
    for (int i = 0; i < 3; ++i)
        if (name == kSegmentations[i]) return static_cast<PartSource>(i);
    throw InvalidInput("segmentation '" + name + "' is not known; use 'given', 'loose' or 'automatic'");
}

py::dict frame_dict(const EigenTransform& t) {
    py::dict d;
    d["centre"] = Vector3(t.centre);
    d["rotation"] = Matrix3(t.rotation);
    d["singular_values"] = Vector3(t.singular_values);
    return d;
}

py::dict symmetry_dict(const Symmetry& s) {
    py::dict d;
    d["kind"] = kSymmetryKinds[static_cast<int>(s.kind)];
    d["normal"] = Vector3(s.normal);
    d["point"] = Vector3(s.point);
    d["offset"] = Vector3(s.offset);
    d["axis"] = Vector3(s.axis);
    d["centre"] = Vector3(s.centre);
    d["angle"] = s.angle;
    d["support"] = s.support;
    d["partner"] = s.partner;
    return d;
}

py::dict options_dict(const AnalysisOptions& o) {
    py::dict d;
    d["segmentation"] = kSegmentations[static_cast<int>(o.segmentation)];
    d["part_count"] = o.sdf.part_count;
    d["smoothing"] = o.sdf.smoothing_lambda;
    d["spacing"] = o.sampling.relative_spacing;
    d["min_samples"] = o.sampling.min_samples;
    d["max_samples"] = o.sampling.max_samples;
    d["contact_distance"] = o.contacts.relative_distance;
    d["symmetry_support"] = o.symmetry.min_support;
    d["symmetry_trials"] = o.symmetry.trials;
    d["seed"] = o.sampling.seed;
    return d;
}

}  // namespace

void bind_analysis(py::module_& m) {
    py::class_<BoundAnalysis>(m, "ShapeAnalysis",
                              "The offline analysis of one shape (Jain et al. 2012 §3.1); every property returns a copy.\n"
                              "Parts are indices 0..P-1 (part_labels[p] is the shape's label of part p).")
        .def_property_readonly("face_parts", [](const BoundAnalysis& b) { return to_numpy(b.analysis.face_parts); },
                               "(F,) int32: part of each face, 0..P-1")
        .def_property_readonly("part_labels", [](const BoundAnalysis& b) { return to_numpy(b.analysis.part_labels); },
                               "(P,) int64: the label of each part (the shape's for segmentation 'given', else 0..P-1)")
        .def_property_readonly("part_count", [](const BoundAnalysis& b) { return b.analysis.part_count(); })
        .def_property_readonly("triangle_count", [](const BoundAnalysis& b) { return b.analysis.triangle_count; },
                               "#T of the shape's fan triangulation (sample_triangles index it)")
        .def_property_readonly("diagonal", [](const BoundAnalysis& b) { return b.analysis.diagonal; },
                               "bounding-box diagonal of the vertices used by faces")
        .def_property_readonly("areas", [](const BoundAnalysis& b) { return to_numpy(b.analysis.areas); },
                               "(P,) float64 surface area of each part")
        .def_property_readonly(
            "samples",
            [](const BoundAnalysis& b) {
                py::list out;
                for (const PartSamples& s : b.analysis.samples) out.append(RowMatrixX3d(s.points));
                return out;
            },
            "P arrays (S_p, 3) float64: the blue-noise samples of each part")
        .def_property_readonly(
            "sample_triangles",
            [](const BoundAnalysis& b) {
                py::list out;
                for (const PartSamples& s : b.analysis.samples) out.append(to_numpy(s.triangles));
                return out;
            },
            "P arrays (S_p,) int32: the fan-triangulation triangle each sample lies on")
        .def_property_readonly(
            "sample_spacing",
            [](const BoundAnalysis& b) {
                std::vector<double> spacing;
                for (const PartSamples& s : b.analysis.samples) spacing.push_back(s.spacing);
                return to_numpy(spacing);
            },
            "(P,) float64: sqrt(area / #samples) of each part (0 for parts of no area)")
        .def_property_readonly(
            "frames",
            [](const BoundAnalysis& b) {
                py::list out;
                for (const EigenTransform& t : b.analysis.frames) out.append(frame_dict(t));
                return out;
            },
            "P dicts: centre (3,), rotation (3, 3) (rows: principal directions), singular_values (3,)\n"
            "of T = S R (p - c)")
        .def_property_readonly(
            "contacts",
            [](const BoundAnalysis& b) {
                py::list out;
                for (const Contact& c : b.analysis.contacts)
                    out.append(py::make_tuple(c.part_a, c.part_b, to_numpy(c.samples)));
                return out;
            },
            "list of (a, b, samples): samples (n,) int32 are indices into samples[a] lying within the contact\n"
            "distance of part b; both (a, b) and (b, a) are listed")
        .def_property_readonly("adjacency", [](const BoundAnalysis& b) { return b.analysis.adjacency; },
                               "P lists: the parts each part touches, ascending")
        .def_property_readonly("symmetry", [](const BoundAnalysis& b) { return symmetry_dict(b.analysis.symmetry); },
                               "the dominant global symmetry: kind 'none' | 'reflection' | 'translation' | 'rotation',\n"
                               "normal, point, offset, axis, centre (3,), angle, support, partner (list per part, -1: none)")
        .def_property_readonly(
            "hierarchy",
            [](const BoundAnalysis& b) {
                py::list levels;
                for (const auto& level : b.analysis.hierarchy.levels) {
                    py::list nodes;
                    for (const HierarchyNode& n : level) {
                        py::dict d;
                        d["parts"] = n.parts;
                        d["parent"] = n.parent;
                        d["children"] = n.children;
                        d["frame"] = frame_dict(n.frame);
                        d["symmetry"] = symmetry_dict(n.symmetry);
                        d["area"] = n.area;
                        nodes.append(d);
                    }
                    levels.append(nodes);
                }
                return levels;
            },
            "levels coarse to fine, each a list of node dicts: parts, parent (index into the previous level, -1\n"
            "for the root), children (indices into the next level), frame, symmetry (partner per node part), area")
        .def_property_readonly("mesh_hash", [](const BoundAnalysis& b) { return b.analysis.mesh_hash; },
                               "shape_hash of the analysed shape")
        .def_property_readonly(
            "timings_ms",
            [](const BoundAnalysis& b) {
                const ShapeAnalysis& a = b.analysis;
                py::dict d;
                d["segmentation"] = a.ms_segmentation;
                d["sampling"] = a.ms_sampling;
                d["contacts"] = a.ms_contacts;
                d["symmetry"] = a.ms_symmetry;
                d["hierarchy"] = a.ms_hierarchy;
                d["total"] = a.ms_total;
                return d;
            })
        .def_property_readonly("options", [](const BoundAnalysis& b) { return options_dict(b.options); },
                               "the options the analysis was made with (analyze's keywords)")
        .def(
            "to_bytes",
            [](const BoundAnalysis& b) {
                std::string bytes;
                {
                    py::gil_scoped_release release;
                    bytes = to_bytes(b.analysis, b.options);
                }
                return py::bytes(bytes);
            },
            "The versioned binary form (magic 'SBAN', version 1; see cpp/analysis/serialization.cpp).")
        .def("__repr__", [](const BoundAnalysis& b) {
            const ShapeAnalysis& a = b.analysis;
            return "<shapeblend._core.ShapeAnalysis: " + std::to_string(a.part_count()) + " parts, " +
                   std::to_string(a.contacts.size() / 2) + " contacts, symmetry " +
                   kSymmetryKinds[static_cast<int>(a.symmetry.kind)] + ", " +
                   std::to_string(a.hierarchy.levels.size()) + " hierarchy levels>";
        });

    m.def(
        "analyze",
        [](const Shape& shape, const std::string& segmentation, int part_count, double smoothing, double spacing,
           int min_samples, int max_samples, double contact_distance, double symmetry_support, int symmetry_trials,
           std::uint64_t seed, std::optional<py::function> progress) {
            BoundAnalysis out;
            AnalysisOptions& o = out.options;
            o.segmentation = parse_segmentation(segmentation);
            o.sdf.part_count = part_count;
            o.sdf.smoothing_lambda = smoothing;
            o.sampling.relative_spacing = spacing;
            o.sampling.min_samples = min_samples;
            o.sampling.max_samples = max_samples;
            o.sampling.seed = seed;
            o.contacts.relative_distance = contact_distance;
            o.symmetry.min_support = symmetry_support;
            o.symmetry.trials = symmetry_trials;
            o.symmetry.seed = seed;
            ProgressCallback callback = progress_callback(progress);
            {
                py::gil_scoped_release release;
                out.analysis = analyze(shape, o, Progress(std::move(callback)));
            }
            return out;
        },
        py::arg("shape"), py::kw_only(), py::arg("segmentation") = "given",
        py::arg("part_count") = SdfSegmentationOptions{}.part_count,
        py::arg("smoothing") = SdfSegmentationOptions{}.smoothing_lambda,
        py::arg("spacing") = SamplingOptions{}.relative_spacing, py::arg("min_samples") = SamplingOptions{}.min_samples,
        py::arg("max_samples") = SamplingOptions{}.max_samples,
        py::arg("contact_distance") = ContactOptions{}.relative_distance,
        py::arg("symmetry_support") = SymmetryOptions{}.min_support,
        py::arg("symmetry_trials") = SymmetryOptions{}.trials, py::arg("seed") = 0, py::arg("progress") = py::none(),
        "Jain et al. 2012 §3.1 for one shape: segmentation ('given' parts, 'loose' parts or 'automatic' SDF parts),\n"
        "blue-noise samples, PCA frames, contacts, dominant symmetry, hierarchy. progress(fraction, stage) -> False\n"
        "cancels.");

    m.def(
        "analysis_from_bytes",
        [](const py::bytes& data, const Shape& shape) {
            std::string bytes = data;
            BoundAnalysis out;
            {
                py::gil_scoped_release release;
                out.analysis = from_bytes(bytes, shape_hash(shape), &out.options);
            }
            return out;
        },
        py::arg("data"), py::arg("shape"),
        "Loads ShapeAnalysis.to_bytes() for `shape`; InvalidInputError if the data is damaged, of another version,\n"
        "or made for another mesh.");

    m.def("shape_hash", [](const Shape& shape) { return shape_hash(shape); }, py::arg("shape"),
          py::call_guard<py::gil_scoped_release>(),
          "64-bit hash of the shape's vertices (bit for bit), polygons and parts (FNV-1a over 64-bit words).");
}

}  // namespace shapeblend::python
