#pragma once
/// One bind_<area>() per engine folder, all registered into the module `shapeblend._core`.
#include <pybind11/pybind11.h>

namespace shapeblend::python {

void bind_errors(pybind11::module_& m);
void bind_core(pybind11::module_& m);
void bind_analysis(pybind11::module_& m);
void bind_matching(pybind11::module_& m);
void bind_morph(pybind11::module_& m);
void bind_recombine(pybind11::module_& m);
void bind_spherical(pybind11::module_& m);
void bind_smooth(pybind11::module_& m);
void bind_quality(pybind11::module_& m);
void bind_correspondence(pybind11::module_& m);
void bind_contour(pybind11::module_& m);

}  // namespace shapeblend::python
