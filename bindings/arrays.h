#pragma once
/// numpy <-> engine conversions shared by the bind_*.cpp files.
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>

#include <span>
#include <string>
#include <vector>

#include "core/errors.h"

namespace shapeblend::python {

namespace py = pybind11;
using Int64Array = py::array_t<std::int64_t, py::array::c_style>;

/// A 1-D int64 array as a span (no copy); `what` names it in the error.
inline std::span<const std::int64_t> as_span(const Int64Array& a, const char* what) {
    if (a.ndim() != 1)
        throw InvalidInput(std::string(what) + " must be a 1-D array, got " + std::to_string(a.ndim()) + " dimensions");
    return {a.data(), static_cast<std::size_t>(a.shape(0))};
}

/// Moves a vector into a numpy array of `shape` without copying (a capsule owns the buffer).
template <typename T>
py::array_t<T> to_numpy(std::vector<T>&& values, std::vector<py::ssize_t> shape) {
    auto* owner = new std::vector<T>(std::move(values));
    py::capsule release(owner, [](void* p) { delete static_cast<std::vector<T>*>(p); });
    return py::array_t<T>(std::move(shape), owner->data(), release);
}

template <typename T>
py::array_t<T> to_numpy(const std::vector<T>& values) {
    return to_numpy(std::vector<T>(values), {static_cast<py::ssize_t>(values.size())});
}

}  // namespace shapeblend::python
