#include <pybind11/eigen.h>
#include <pybind11/stl.h>

#include <optional>

#include "arrays.h"
#include "bindings.h"
#include "quality/morph_quality.h"
#include "quality/skeleton_surface.h"

namespace shapeblend::python {
namespace {

using Int32Array = py::array_t<int, py::array::c_style>;

py::dict state_dict(StateQuality&& q) {
    const auto T = static_cast<py::ssize_t>(q.triangles);
    py::dict d;
    d["triangles"] = q.triangles;
    d["visible_triangles"] = q.visible_triangles;
    d["intersecting_triangles"] = q.intersecting_triangles;
    d["self_intersection"] = q.self_intersection;
    d["area"] = q.area;
    d["diagonal"] = q.diagonal;
    d["pieces"] = q.pieces;
    d["clusters"] = q.clusters;
    d["centre"] = Vector3(q.centre);
    d["size"] = q.size;
    d["intersecting"] = to_numpy(std::move(q.intersecting), {T});
    d["cluster"] = to_numpy(std::move(q.cluster), {T});
    return d;
}

py::tuple surface_tuple(TriangleSurface&& s) { return py::make_tuple(std::move(s.vertices), std::move(s.triangles)); }

}  // namespace

void bind_quality(py::module_& m) {
    m.def(
        "measure_state",
        [](const RowMatrixX3d& vertices, const RowMatrixX3i& triangles, std::optional<Int32Array> labels,
           double cluster_distance) {
            std::span<const int> label_span;
            if (labels) {
                if (labels->ndim() != 1) throw InvalidInput("labels must be a 1-D array, one per triangle");
                label_span = {labels->data(), static_cast<std::size_t>(labels->shape(0))};
            }
            StateQuality q;
            {
                py::gil_scoped_release release;
                q = measure_state(vertices, triangles, label_span, {.cluster_distance = cluster_distance});
            }
            return state_dict(std::move(q));
        },
        py::arg("vertices"), py::arg("triangles"), py::arg("labels") = py::none(), py::kw_only(),
        py::arg("cluster_distance") = StateQualityOptions{}.cluster_distance,
        "One mesh state (issue 12 item 5): vertices (V, 3) float64, triangles (T, 3) int32, labels (T,) int32 or None.\n"
        "Returns triangles, visible_triangles, intersecting_triangles, self_intersection (share), area, diagonal,\n"
        "pieces, clusters, centre, size, intersecting ((T,) uint8) and cluster ((T,) int32, -1: not visible).");
    m.def(
        "surface_hausdorff_distance",
        [](const RowMatrixX3d& va, const RowMatrixX3i& ta, const RowMatrixX3d& vb, const RowMatrixX3i& tb, int samples,
           int max_corners, std::uint64_t seed) {
            return hausdorff_distance(va, ta, vb, tb, {.samples = samples, .max_corners = max_corners, .seed = seed});
        },
        py::arg("vertices_a"), py::arg("triangles_a"), py::arg("vertices_b"), py::arg("triangles_b"), py::kw_only(),
        py::arg("samples") = HausdorffOptions{}.samples, py::arg("max_corners") = HausdorffOptions{}.max_corners,
        py::arg("seed") = 0, py::call_guard<py::gil_scoped_release>(),
        "Symmetric Hausdorff distance of two triangle meshes' visible surfaces (corners + area samples, AABB tree).");
    m.def(
        "mesh_capsule_union",
        [](const Eigen::Matrix<double, Eigen::Dynamic, 8, Eigen::RowMajor>& bones, double edge_length, double blend,
           double facet_angle, std::uint64_t seed) {
            std::vector<Capsule> capsules(static_cast<std::size_t>(bones.rows()));
            for (Eigen::Index i = 0; i < bones.rows(); ++i)
                capsules[i] = {bones.row(i).segment<3>(0).transpose(), bones.row(i).segment<3>(3).transpose(), bones(i, 6),
                               bones(i, 7)};
            TriangleSurface s;
            {
                py::gil_scoped_release release;
                s = mesh_capsule_union(capsules, {.edge_length = edge_length, .blend = blend, .facet_angle = facet_angle,
                                                  .seed = seed});
            }
            return surface_tuple(std::move(s));
        },
        py::arg("capsules"), py::kw_only(), py::arg("edge_length") = CapsuleSurfaceOptions{}.edge_length,
        py::arg("blend") = CapsuleSurfaceOptions{}.blend, py::arg("facet_angle") = CapsuleSurfaceOptions{}.facet_angle,
        py::arg("seed") = 0,
        "Closed surface of a smooth union of capsules (C, 8): a (3), b (3), radius at a, radius at b (CGAL Mesh_3).\n"
        "Returns (vertices (V, 3), triangles (T, 3) int32).");
    m.def(
        "remesh_isotropic",
        [](const RowMatrixX3d& vertices, const RowMatrixX3i& triangles, double edge_length, int iterations) {
            return surface_tuple(remesh_isotropic(vertices, triangles, edge_length, iterations));
        },
        py::arg("vertices"), py::arg("triangles"), py::arg("edge_length"), py::kw_only(), py::arg("iterations") = 3,
        "CGAL isotropic remeshing of a manifold triangle mesh: (vertices, triangles) of another triangulation.");
    m.def(
        "locate_on_surface",
        [](const RowMatrixX3d& vertices, const RowMatrixX3i& triangles, const RowMatrixX3d& points) {
            SurfaceLocation l;
            {
                py::gil_scoped_release release;
                l = locate_on_surface(vertices, triangles, points);
            }
            const auto P = static_cast<py::ssize_t>(l.triangle.size());
            return py::make_tuple(to_numpy(std::move(l.triangle), {P}), std::move(l.barycentric),
                                  to_numpy(std::move(l.distance), {P}));
        },
        py::arg("vertices"), py::arg("triangles"), py::arg("points"),
        "Closest triangle (P,), barycentric coordinates (P, 3) and distance (P,) of each point on the surface.");
}

}  // namespace shapeblend::python
