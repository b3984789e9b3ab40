#pragma once
/// What the bind_*.cpp files share beyond arrays.h: the progress callback, the alignment option
/// and report, MorphSequence -> dict.
#include <pybind11/eigen.h>
#include <pybind11/functional.h>
#include <pybind11/pybind11.h>

#include <algorithm>
#include <cstdint>
#include <initializer_list>
#include <utility>
#include <numbers>
#include <optional>
#include <string>

#include "arrays.h"
#include "core/progress.h"
#include "layout/relink.h"
#include "matching/alignment.h"
#include "matching/part_matching.h"
#include "morph/pair_preparation.h"
#include "morph/morph_sequence.h"

namespace shapeblend::python {

inline AlignmentMode parse_alignment(const std::string& name) {
    if (name == "pca") return AlignmentMode::Pca;
    if (name == "centres") return AlignmentMode::Centres;
    if (name == "world") return AlignmentMode::World;
    throw InvalidInput("alignment '" + name + "' is not known; use 'pca', 'centres' or 'world'");
}

inline PlacementMode parse_placement(const std::string& name) {
    if (name == "upright") return PlacementMode::Upright;
    if (name == "pca") return PlacementMode::Pca;
    throw InvalidInput("placement '" + name + "' is not known; use 'upright' (turn the target only about the up axis) "
                       "or 'pca' (the full PCA turn)");
}

inline SizeMode parse_size(const std::string& name) {
    if (name == "shape") return SizeMode::Shape;
    if (name == "world") return SizeMode::World;
    throw InvalidInput("size '" + name + "' is not known; use 'shape' (shape and size apart, the size geometric) or "
                       "'world' (positions blended in world units)");
}

/// The alignment options of the morph bindings: mode "pca" | "centres" | "world", the largest rotation in
/// degrees ([0, 180]), the seed of the fit samples, placement "upright" | "pca" and the up axis.
inline AlignmentOptions alignment_options(const std::string& mode, double max_rotation_degrees, std::uint64_t seed,
                                          const std::string& placement, const Vector3& up) {
    AlignmentOptions options;
    options.mode = parse_alignment(mode);
    options.placement = parse_placement(placement);
    if (!up.allFinite() || !(up.norm() > 0.0))
        throw InvalidInput("up must be a non-zero direction of 3 finite numbers, e.g. (0, 0, 1) for +Z");
    options.up = up;
    if (!(max_rotation_degrees >= 0.0 && max_rotation_degrees <= 180.0))
        throw InvalidInput("max_rotation must lie in [0, 180] degrees, got " + std::to_string(max_rotation_degrees));
    options.max_rotation = max_rotation_degrees * std::numbers::pi / 180.0;
    options.seed = seed;
    return options;
}

/// The placement keywords every morph binding takes after max_rotation: placement, up, size.
#define SHAPEBLEND_PLACEMENT_ARGS                                                                        \
    py::arg("placement") = "upright", py::arg_v("up", Vector3(Vector3::UnitZ()), "(0.0, 0.0, 1.0)"), \
        py::arg("size") = "shape"

/// The engine's progress callback around progress(fraction, stage) -> False cancels; it takes the
/// GIL (the engine runs without it) and turns Ctrl-C into the Python exception.
inline ProgressCallback progress_callback(const std::optional<py::function>& progress) {
    if (!progress) return {};
    return [fn = *progress](double fraction, const std::string& stage) {
        py::gil_scoped_acquire gil;
        if (PyErr_CheckSignals() != 0) throw py::error_already_set();  // Ctrl-C
        const py::object answer = fn(fraction, stage);
        return answer.is_none() || answer.cast<bool>();
    };
}

/// The report's "alignment": mode, winning candidate, residual, the target's matching rotation (the full PCA
/// turn, §3) and placement rotation (how the output turns it: placement, up), centres, sizes.
inline py::dict alignment_dict(const PairAlignment& a) {
    static const char* modes[] = {"pca", "centres", "world"};
    py::dict d;
    d["mode"] = modes[static_cast<int>(a.mode)];
    d["candidate"] = a.candidate;
    d["residual"] = a.residual;
    d["matching_rotation"] = Matrix3(a.target.rotation);
    d["placement_rotation"] = Matrix3(a.placement_rotation);
    d["placement"] = a.placement == PlacementMode::Upright ? "upright" : "pca";
    d["up"] = Vector3(a.up);
    d["source_centre"] = Vector3(a.source.centre);
    d["target_centre"] = Vector3(a.target.centre);
    d["source_size"] = a.source_size;
    d["target_size"] = a.target_size;
    return d;
}

inline BasicPart parse_basic_part(const std::string& name) {
    if (name == "largest") return BasicPart::Largest;
    if (name == "central") return BasicPart::Central;
    throw InvalidInput("basic_part '" + name + "' is not known; use 'largest' or 'central'");
}

/// Part ids (0..P-1) of the caller's labels; \throws InvalidInput for a label the shape lacks.
inline std::vector<int> ids_of_labels(const Shape& shape, const std::vector<std::int64_t>& labels) {
    std::vector<int> ids;
    for (const std::int64_t label : labels) {
        const auto it = std::lower_bound(shape.part_labels.begin(), shape.part_labels.end(), label);
        if (it == shape.part_labels.end() || *it != label)
            throw InvalidInput("blend_parts names part " + std::to_string(label) + ", which the source does not have");
        ids.push_back(static_cast<int>(it - shape.part_labels.begin()));
    }
    return ids;
}

inline py::list labels_of(const Shape& shape, const std::vector<int>& ids) {
    py::list out;
    for (const int id : ids) out.append(shape.part_labels[id]);
    return out;
}

/// The part-pair morphs' common options (PairOptions) from the binding's keyword arguments.
inline void set_pair_options(PairOptions& options, const Shape& source, const std::string& alignment,
                             double max_rotation_degrees, const std::string& placement, const Vector3& up,
                             const std::string& size, double similarity_threshold, int samples_per_part,
                             const std::optional<std::vector<std::int64_t>>& blend_parts, bool relink,
                             const std::string& basic_part, double set_tolerance, std::uint64_t seed) {
    options.alignment = alignment_options(alignment, max_rotation_degrees, seed, placement, up);
    options.size = parse_size(size);
    options.matching.similarity_threshold = similarity_threshold;
    options.samples_per_part = samples_per_part;
    if (blend_parts) options.blend_parts = ids_of_labels(source, *blend_parts);
    options.relink = relink;
    options.relinking.basic_part = parse_basic_part(basic_part);
    options.relinking.set_tolerance = set_tolerance;
    options.seed = seed;
}

/// Explicit pairs of label groups, as the bindings take them: [([source labels], [target labels]), …].
using LabelPairs = std::vector<std::pair<std::vector<std::int64_t>, std::vector<std::int64_t>>>;

#define SHAPEBLEND_MATCHING_ARGS py::arg("matching") = "groups", py::arg("pairs") = py::none()

/// The matching rule ('groups' or 'one_to_one') and the explicit pairs (labels -> part ids, ascending);
/// \throws InvalidInput naming an unknown rule or the labels a shape does not have.
inline void set_matching_options(MatchingOptions& options, const Shape& source, const Shape& target,
                                 const std::string& rule, const std::optional<LabelPairs>& pairs) {
    if (rule == "groups") options.rule = MatchingRule::Groups;
    else if (rule == "one_to_one") options.rule = MatchingRule::OneToOne;
    else throw InvalidInput("matching '" + rule + "' is not known; use 'groups' (parts against groups of parts) or "
                            "'one_to_one' (seed 000 §4's greedy pairs)");
    options.explicit_groups.clear();
    if (!pairs) return;
    if (pairs->empty()) throw InvalidInput("pairs is an empty list; give ([source labels], [target labels]) pairs or None");
    std::string missing;
    const auto ids = [&](const Shape& shape, const std::vector<std::int64_t>& labels, const char* side) {
        std::vector<int> out;
        for (const std::int64_t label : labels) {
            const auto it = std::lower_bound(shape.part_labels.begin(), shape.part_labels.end(), label);
            if (it == shape.part_labels.end() || *it != label)
                missing += (missing.empty() ? "" : ", ") + std::string(side) + " " + std::to_string(label);
            else
                out.push_back(static_cast<int>(it - shape.part_labels.begin()));
        }
        std::sort(out.begin(), out.end());
        return out;
    };
    for (const auto& [s, t] : *pairs) options.explicit_groups.push_back({ids(source, s, "source"), ids(target, t, "target"), 0.0});
    if (!missing.empty())
        throw InvalidInput("pairs names part labels the models do not have: " + missing +
                           " (see Shape.part_labels of each model)");
}

/// The report's "matching": pairs ([source labels], [target labels], cost: dH of the unions) and the
/// unmatched labels.
inline py::dict matching_dict(const Shape& source, const Shape& target, const PartMatching& m) {
    py::list pairs;
    std::vector<int> unmatched_source, unmatched_target;
    for (const auto& g : m.groups)
        pairs.append(py::make_tuple(labels_of(source, g.source), labels_of(target, g.target), g.cost));
    for (std::size_t s = 0; s < m.group_of_source.size(); ++s)
        if (m.group_of_source[s] < 0) unmatched_source.push_back(static_cast<int>(s));
    for (std::size_t t = 0; t < m.group_of_target.size(); ++t)
        if (m.group_of_target[t] < 0) unmatched_target.push_back(static_cast<int>(t));
    py::dict matching;
    matching["pairs"] = pairs;
    matching["unmatched_source"] = labels_of(source, unmatched_source);
    matching["unmatched_target"] = labels_of(target, unmatched_target);
    return matching;
}

/// The report's "relinking": the basic part's label (None without connections) and the (parent, child, gap) tree.
inline py::dict relinking_dict(const Shape& source, const RelinkPlan& plan) {
    py::list connections;
    for (const auto& c : plan.connections)
        connections.append(py::make_tuple(source.part_labels[c.parent], source.part_labels[c.child], c.gap));
    py::dict relinking;
    relinking["basic_part"] = plan.connections.empty() ? py::object(py::none()) : py::int_(source.part_labels[plan.basic_part]);
    relinking["connections"] = connections;
    return relinking;
}

/// The report of a part-pair morph: method, alignment, matching, blended_parts, relinking and
/// timings_ms (preprocess, match, then the method's own `stages`, relink, keys, total); the caller
/// adds the method's own entries.
inline py::dict pair_report_dict(const Shape& source, const Shape& target, const PairReport& r, const char* method,
                                 std::initializer_list<std::pair<const char*, double>> stages) {
    py::dict timings;
    timings["preprocess"] = r.ms_preprocess;
    timings["match"] = r.ms_match;
    for (const auto& [name, ms] : stages) timings[name] = ms;
    timings["relink"] = r.ms_relink;
    timings["keys"] = r.ms_keys;
    timings["total"] = r.ms_total;
    py::dict report;
    report["method"] = method;
    report["alignment"] = alignment_dict(r.alignment);
    report["matching"] = matching_dict(source, target, r.matching);
    report["blended_parts"] = labels_of(source, r.blended_parts);
    report["relinking"] = relinking_dict(source, r.relinking);
    report["timings_ms"] = timings;
    return report;
}

/// `write(data)` fills N×3 float32 values: into `out` when given (checked to be (N, 3) and writable),
/// else into a new array, then transforms them by the 4×4 `matrix` when given (x ↦ R x + t); the GIL is
/// released meanwhile. Returns the array.
template <typename Write>
py::array_t<float, py::array::c_style> evaluate_into(int vertex_count,
                                                     std::optional<py::array_t<float, py::array::c_style>>& out,
                                                     const std::optional<Eigen::Matrix4d>& matrix, Write&& write) {
    const auto N = static_cast<py::ssize_t>(vertex_count);
    if (out && (out->ndim() != 2 || out->shape(0) != N || out->shape(1) != 3 || !out->writeable()))
        throw InvalidInput("out must be a writable C-contiguous float32 array of shape (" + std::to_string(N) +
                           ", 3), got shape (" + [&] {
                               std::string shape;
                               for (py::ssize_t d = 0; d < out->ndim(); ++d) shape += (d ? ", " : "") + std::to_string(out->shape(d));
                               return shape;
                           }() + ")");
    py::array_t<float, py::array::c_style> result =
        out ? *out : py::array_t<float, py::array::c_style>({N, py::ssize_t{3}});
    float* data = result.mutable_data();
    {
        py::gil_scoped_release release;
        write(data);
        if (matrix) {  // x -> M x in the same pass over memory (numpy's matmul of (N, 3) by (3, 3) is slower)
            const Eigen::Matrix<float, 3, 3> R = matrix->topLeftCorner<3, 3>().cast<float>();
            const Eigen::Vector3f t = matrix->topRightCorner<3, 1>().cast<float>();
            Eigen::Map<Eigen::Matrix<float, 3, Eigen::Dynamic>> points(data, 3, N);
            points = (R * points).colwise() + t;
        }
    }
    return result;
}

/// weights (K,), keys (K, N, 3) float32, the polygons and the vertex/face origins (numpy, no copy).
inline py::dict sequence_dict(MorphSequence&& s) {
    const auto K = static_cast<py::ssize_t>(s.weights.size()), N = static_cast<py::ssize_t>(s.vertex_count);
    py::dict d;
    d["weights"] = to_numpy(s.weights);
    d["keys"] = to_numpy(std::move(s.keys), {K, N, 3});
    d["face_indices"] = to_numpy(s.face_indices);
    d["face_offsets"] = to_numpy(s.face_offsets);
    d["vertex_shape"] = to_numpy(s.vertex_shape);
    d["vertex_index"] = to_numpy(s.vertex_index);
    d["face_shape"] = to_numpy(s.face_shape);
    d["face_index"] = to_numpy(s.face_index);
    py::list corner_maps;  // (face (C,), corners (C, 3), weights (C, 3)) per input shape, or none
    for (CornerMap& map : s.corner_maps) {
        const auto C = static_cast<py::ssize_t>(map.face.size());
        corner_maps.append(py::make_tuple(to_numpy(map.face), to_numpy(std::move(map.corners), {C, 3}),
                                          to_numpy(std::move(map.weights), {C, 3})));
    }
    d["corner_maps"] = py::tuple(corner_maps);
    return d;
}

}  // namespace shapeblend::python
