#include <pybind11/eigen.h>
#include <pybind11/stl.h>

#include "bindings.h"
#include "shared.h"
#include "spherical/spherical_parameterization.h"

namespace shapeblend::python {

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
            d["total_ms"] = e.timings.total_ms;
            return d;
        },
        py::arg("vertices"), py::arg("triangles"), py::arg("relaxation_sweeps") = SphericalOptions{}.relaxation_sweeps,
        "Foldover-free spherical parameterization (seed 000 §5.2.2) of a closed genus-0 triangle mesh:\n"
        "vertices (V, 3) float64, triangles (T, 3) int32 -> dict(positions (V, 3) unit vectors, inverted_triangles,\n"
        "min_orientation, total_area (4π), paper_method, levels, total_ms). The building block of the spherical\n"
        "blend (not yet a morph method); UnsupportedError for meshes that are not closed genus-0 manifolds.");
}

}  // namespace shapeblend::python
