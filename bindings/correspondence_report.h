#pragma once
/// The cross-parameterization's report as a dict, for _core.cross_parameterize and the spherical blend's source
/// topology (bind_correspondence.cpp).
#include <pybind11/pybind11.h>

#include "correspondence/cross_parameterization.h"

namespace shapeblend::python {

/// features_a/_b, pairs, cones, diagnostics, timings_ms.
pybind11::dict cross_parameterization_report(const CrossParameterization& result);

}  // namespace shapeblend::python
