#include <pybind11/eigen.h>
#include <pybind11/stl.h>

#include "analysis/components.h"
#include "arrays.h"
#include "bindings.h"
#include "core/mesh_file.h"
#include "core/shape.h"

namespace shapeblend::python {

void bind_core(py::module_& m) {
    py::class_<Shape>(m, "Shape", "A validated polygon mesh with per-face parts (engine side of shapeblend.Shape).")
        .def(py::init([](std::string name, Eigen::Ref<const RowMatrixX3d> vertices, const Int64Array& indices,
                         const Int64Array& offsets, std::optional<Int64Array> parts) {
                 const auto offset_span = as_span(offsets, "face offsets");
                 if (parts && offset_span.size() > 1 && as_span(*parts, "parts").size() != offset_span.size() - 1)
                     throw InvalidInput(name + ": got " + std::to_string(parts->size()) + " part labels for " +
                                        std::to_string(offset_span.size() - 1) +
                                        " faces; give one label per face (or None for loose parts)");
                 Shape shape = make_shape(std::move(name), vertices, as_span(indices, "face indices"), offset_span,
                                          parts ? as_span(*parts, "parts") : std::span<const std::int64_t>());
                 if (!parts) set_face_parts(shape, connected_components(shape));  // loose parts
                 return shape;
             }),
             py::arg("name"), py::arg("vertices").noconvert(), py::arg("face_indices").noconvert(),
             py::arg("face_offsets").noconvert(), py::arg("parts").noconvert() = py::none(),
             "vertices: (V, 3) float64 C-ordered; face_indices: flat int64; face_offsets: (F+1,) int64;\n"
             "parts: (F,) int64 labels or None for loose parts (connected components).")
        .def_readonly("name", &Shape::name)
        .def_property_readonly("vertices", [](const Shape& s) { return RowMatrixX3d(s.vertices); },
                               "(V, 3) float64 copy")
        .def_property_readonly("face_indices", [](const Shape& s) { return to_numpy(s.face_indices); })
        .def_property_readonly("face_offsets", [](const Shape& s) { return to_numpy(s.face_offsets); })
        .def_property_readonly("face_parts", [](const Shape& s) { return to_numpy(s.face_parts); },
                               "(F,) int32: part index of each face, 0..P-1")
        .def_property_readonly("part_labels", [](const Shape& s) { return to_numpy(s.part_labels); },
                               "(P,) int64: the caller's label of each part, ascending")
        .def_property_readonly("vertex_count", &Shape::vertex_count)
        .def_property_readonly("face_count", &Shape::face_count)
        .def_property_readonly("part_count", &Shape::part_count);

    m.def(
        "read_mesh_file",
        [](const std::string& path) {
            MeshFile f = read_mesh_file(path);
            py::dict d;
            d["vertices"] = RowMatrixX3d(std::move(f.vertices));
            d["face_indices"] = to_numpy(std::move(f.indices), {static_cast<py::ssize_t>(f.indices.size())});
            d["face_offsets"] = to_numpy(std::move(f.offsets), {static_cast<py::ssize_t>(f.offsets.size())});
            d["parts"] = to_numpy(std::move(f.parts), {static_cast<py::ssize_t>(f.parts.size())});
            d["part_names"] = f.part_names;
            return d;
        },
        py::arg("path"), "Reads OBJ (groups as parts) or OFF/PLY/STL (OpenMesh) into raw arrays.");
}

}  // namespace shapeblend::python
