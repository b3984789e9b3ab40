#pragma once
/// What the bind_*.cpp files share beyond arrays.h: the progress callback, the alignment option
/// and report, MorphSequence -> dict.
#include <pybind11/eigen.h>
#include <pybind11/functional.h>
#include <pybind11/pybind11.h>

#include <cstdint>
#include <numbers>
#include <optional>
#include <string>

#include "arrays.h"
#include "core/progress.h"
#include "matching/alignment.h"
#include "morph/morph_sequence.h"

namespace shapeblend::python {

inline AlignmentMode parse_alignment(const std::string& name) {
    if (name == "pca") return AlignmentMode::Pca;
    if (name == "centres") return AlignmentMode::Centres;
    if (name == "world") return AlignmentMode::World;
    throw InvalidInput("alignment '" + name + "' is not known; use 'pca', 'centres' or 'world'");
}

/// The alignment options of the morph bindings: mode "pca" | "centres" | "world", the largest rotation in
/// degrees ([0, 180]), the seed of the fit samples.
inline AlignmentOptions alignment_options(const std::string& mode, double max_rotation_degrees, std::uint64_t seed) {
    AlignmentOptions options;
    options.mode = parse_alignment(mode);
    if (!(max_rotation_degrees >= 0.0 && max_rotation_degrees <= 180.0))
        throw InvalidInput("max_rotation must lie in [0, 180] degrees, got " + std::to_string(max_rotation_degrees));
    options.max_rotation = max_rotation_degrees * std::numbers::pi / 180.0;
    options.seed = seed;
    return options;
}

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

/// The report's "alignment": mode, winning candidate, residual, the target's rotation, centres, sizes.
inline py::dict alignment_dict(const PairAlignment& a) {
    static const char* modes[] = {"pca", "centres", "world"};
    py::dict d;
    d["mode"] = modes[static_cast<int>(a.mode)];
    d["candidate"] = a.candidate;
    d["residual"] = a.residual;
    d["rotation"] = Matrix3(a.target.rotation);
    d["source_centre"] = Vector3(a.source.centre);
    d["target_centre"] = Vector3(a.target.centre);
    d["source_size"] = a.source_size;
    d["target_size"] = a.target_size;
    return d;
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
    return d;
}

}  // namespace shapeblend::python
