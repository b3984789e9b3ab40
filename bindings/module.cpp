#include "bindings.h"

PYBIND11_MODULE(_core, m) {
    m.doc() = "shapeblend's native engine (use the `shapeblend` package, which validates input first)";
    shapeblend::python::bind_errors(m);
    shapeblend::python::bind_core(m);
    shapeblend::python::bind_analysis(m);
    shapeblend::python::bind_matching(m);
    shapeblend::python::bind_morph(m);
    shapeblend::python::bind_recombine(m);
    shapeblend::python::bind_spherical(m);
    shapeblend::python::bind_smooth(m);
    shapeblend::python::bind_quality(m);
    shapeblend::python::bind_correspondence(m);
    shapeblend::python::bind_contour(m);
}
