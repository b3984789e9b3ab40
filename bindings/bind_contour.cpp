// 2D contour blending (cpp/contour, seed 002 §2.1): the I-mesh of a contour sequence and its slices.
#include <pybind11/eigen.h>
#include <pybind11/numpy.h>
#include <pybind11/stl.h>

#include <array>
#include <cmath>
#include <memory>
#include <optional>

#include "arrays.h"
#include "bindings.h"
#include "contour/contour_blend.h"

namespace shapeblend::python {
namespace {

using Contour2 = py::array_t<double, py::array::c_style | py::array::forcecast>;
using Flags = py::array_t<bool, py::array::c_style | py::array::forcecast>;

Contour contour_of(const Contour2& a, std::size_t k, std::size_t l) {
    if (a.ndim() != 2 || a.shape(1) != 2)
        throw InvalidInput("keys[" + std::to_string(k) + "][" + std::to_string(l) + "] must be an (n, 2) array of x, y");
    return Eigen::Map<const Contour>(a.data(), a.shape(0), 2);
}

py::list slices_of(const std::vector<Contour>& loops) {
    py::list out;
    for (const Contour& c : loops) out.append(py::array_t<double>({c.rows(), Eigen::Index(2)}, c.data()));
    return out;
}

}  // namespace

void bind_contour(py::module_& m) {
    py::class_<ContourBlend, std::shared_ptr<ContourBlend>>(
        m, "ContourBlend",
        "The I-mesh of a 2D contour blend (seed 002 §2.1, Fig. 1c): triangles in (x, y, t) whose slice at t = w is\n"
        "the blended contour set. Made by blend_contours.")
        .def_property_readonly("vertices", [](const ContourBlend& b) { return RowMatrixX3d(b.mesh.vertices); },
                               "(N, 3) float64: x, y and the blending axis t")
        .def_property_readonly("triangles", [](const ContourBlend& b) { return RowMatrixX3i(b.mesh.triangles); },
                               "(F, 3) int32")
        .def_property_readonly("diagonals", [](const ContourBlend& b) { return to_numpy(b.mesh.diagonal); },
                               "(F,) int8: per triangle its edge (e, e + 1) that is a strip quad's diagonal, or -1; a slice "
                               "passes over it without a point")
        .def_property_readonly("key_of", [](const ContourBlend& b) { return to_numpy(b.mesh.key_of); },
                               "(N,) int32: the key whose contour a vertex lies on, -1 for the free vertices")
        .def_property_readonly("key_times", [](const ContourBlend& b) { return b.mesh.key_times; })
        .def_property_readonly("loop_pairs", [](const ContourBlend& b) { return b.report.loop_pairs; },
                               "per span, the related loops (loop of the lower key, loop of the upper key)")
        .def_property_readonly(
            "report",
            [](const ContourBlend& b) {
                const ContourBlendReport& r = b.report;
                py::dict d, t;
                d["initial_vertices"] = r.initial_vertices, d["initial_triangles"] = r.initial_triangles;
                d["vertices"] = b.mesh.vertex_count(), d["triangles"] = b.mesh.triangles.rows();
                d["free_vertices"] = r.optimization.free_vertices, d["sharp_edges"] = b.mesh.sharp_edges.size();
                t["initial"] = r.ms_initial, t["subdivide"] = r.ms_subdivide, t["optimize"] = r.optimization.ms;
                t["total"] = r.ms_total;
                d["timings_ms"] = t;
                return d;
            })
        .def(
            "slice",
            [](const ContourBlend& b, double w) {
                std::vector<Contour> loops;
                {
                    py::gil_scoped_release release;
                    loops = b.slice(w);
                }
                return slices_of(loops);
            },
            py::arg("w"),
            "The blended contours at w in [0, 1] (§2.1 step 4): a list of closed (n, 2) float64 loops, outer\n"
            "boundaries counter-clockwise, holes clockwise. Releases the GIL.");
    m.def(
        "blend_contours",
        [](const std::vector<std::vector<Contour2>>& keys, std::vector<double> key_times, int subdivision, bool optimize,
           std::optional<std::vector<std::vector<std::array<int, 2>>>> loop_pairs,
           std::optional<std::vector<std::vector<Flags>>> sharp, int sweep_axis, double sweep_strength,
           const std::vector<std::array<double, 6>>& pulls) {
            std::vector<ContourKey> engine_keys(keys.size());
            for (std::size_t k = 0; k < keys.size(); ++k) {
                for (std::size_t l = 0; l < keys[k].size(); ++l) engine_keys[k].loops.push_back(contour_of(keys[k][l], k, l));
                if (!sharp) continue;
                if (sharp->size() != keys.size())
                    throw InvalidInput("sharp needs one list per key (" + std::to_string(keys.size()) + "), got " +
                                       std::to_string(sharp->size()));
                for (const Flags& f : (*sharp)[k]) {
                    if (f.ndim() != 1) throw InvalidInput("sharp[" + std::to_string(k) + "] must hold 1-D boolean arrays");
                    engine_keys[k].sharp.emplace_back(f.data(), f.data() + f.shape(0));
                }
            }
            ContourBlendOptions options;
            options.subdivision = subdivision, options.optimize = optimize;
            options.loop_pairs = std::move(loop_pairs);
            if (sweep_axis >= 0) options.warp = Warp::sweep(sweep_axis, sweep_strength);
            for (const auto& [t, x, y, dx, dy, level] : pulls) {
                if (level != std::floor(level)) throw InvalidInput("a pull's level must be a whole number, got " + std::to_string(level));
                options.pulls.push_back(ContourPull{t, {x, y}, {dx, dy}, static_cast<int>(level)});
            }
            py::gil_scoped_release release;
            return std::make_shared<ContourBlend>(blend_contours(std::move(engine_keys), key_times, options));
        },
        py::arg("keys"), py::arg("key_times"), py::kw_only(), py::arg("subdivision") = 2, py::arg("optimize") = true,
        py::arg("loop_pairs") = py::none(), py::arg("sharp") = py::none(), py::arg("sweep_axis") = -1,
        py::arg("sweep_strength") = 0.0, py::arg("pulls") = std::vector<std::array<double, 6>>{},
        "The I-mesh of a 2D contour blend (seed 002 §2.1): keys: per key a list of closed (n, 2) loops; key_times:\n"
        "ascending from 0 to 1; loop_pairs: per span the related loops (default: overlapping loops of the same kind,\n"
        "then closest vertices); sharp: per key per loop (n,) flags of sharp corners (§2.4.2); sweep_axis 0 (x) or 1\n"
        "(y) and sweep_strength in (-1, 1): the spatially non-uniform transition of §2.4.4 (eq. 9); pulls: (t, x, y, dx,\n"
        "dy, level) rows, the transiently exaggerated shapes of §2.4.3.");
    m.def(
        "check_contours",
        [](const std::vector<Contour2>& loops) {
            ContourKey key;
            for (std::size_t l = 0; l < loops.size(); ++l) key.loops.push_back(contour_of(loops[l], 0, l));
            check_contour_key(key, 0);
        },
        py::arg("loops"),
        "Raises InvalidInputError unless the closed (n, 2) loops form a valid key shape (seed 002 §2.1): each loop\n"
        "simple (CGAL is_simple_2), of non-zero area, and no two loops crossing or touching.");
    m.def(
        "sliceable_contour_imesh",
        [](RowMatrixX3d vertices, RowMatrixX3i triangles, std::vector<double> key_times, int sweep_axis,
           double sweep_strength, std::vector<std::int8_t> diagonals) {
            Warp warp;
            if (sweep_axis >= 0) warp = Warp::sweep(sweep_axis, sweep_strength);
            return std::make_shared<ContourBlend>(
                sliceable_imesh(std::move(vertices), std::move(triangles), std::move(key_times), std::move(warp),
                                std::move(diagonals)));
        },
        py::arg("vertices"), py::arg("triangles"), py::arg("key_times"), py::kw_only(), py::arg("sweep_axis") = -1,
        py::arg("sweep_strength") = 0.0, py::arg("diagonals") = std::vector<std::int8_t>{},
        "A stored I-mesh ((N, 3) x, y, t float64; (F, 3) triangles; the key times; the sweep it was made with; its\n"
        "(F,) diagonals)\n"
        "made sliceable again: its slice(w) is the original blend's, bit for bit.");
}

}  // namespace shapeblend::python
