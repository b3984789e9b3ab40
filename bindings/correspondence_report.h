#pragma once
/// The cross-parameterization's report as a dict, for _core.cross_parameterize and the spherical blend's source
/// topology, and a source topology's carried pair (bind_correspondence.cpp).
#include <pybind11/pybind11.h>

#include "correspondence/cross_parameterization.h"
#include "spherical/spherical_blend.h"

namespace shapeblend::python {

/// features_a/_b, pairs, cones, diagnostics, timings_ms.
pybind11::dict cross_parameterization_report(const CrossParameterization& result);

/// A source topology's carried pair (spherical per part pair, smooth per block): the cross-parameterization's report
/// plus added_vertices, refinement_rounds, budget_reached, hausdorff, correspond_ms, refine_ms.
pybind11::dict source_topology_pair_report(const SourceTopologyPair& pair);

}  // namespace shapeblend::python
