#include <pybind11/eigen.h>
#include <pybind11/stl.h>

#include "arrays.h"
#include "bindings.h"
#include "matching/part_matching.h"

namespace shapeblend::python {

void bind_matching(py::module_& m) {
    m.def(
        "hausdorff_distance",
        [](Eigen::Ref<const RowMatrixX3d> X, Eigen::Ref<const RowMatrixX3d> Y) {
            if (X.rows() == 0 || Y.rows() == 0) throw InvalidInput("hausdorff_distance needs two non-empty point sets");
            if (!X.allFinite() || !Y.allFinite())
                throw InvalidInput("hausdorff_distance: the point sets contain NaN or infinity");
            return hausdorff_distance(PartPoints(X), PartPoints(Y));
        },
        py::arg("X").noconvert(), py::arg("Y").noconvert(), py::call_guard<py::gil_scoped_release>(),
        "Symmetric Hausdorff distance dH(X, Y) of two (n, 3) float64 point sets (seed 000 eq. 1-2).");

    m.def(
        "match_parts",
        [](const std::vector<RowMatrixX3d>& source, const std::vector<RowMatrixX3d>& target, double threshold) {
            for (const auto* side : {&source, &target})
                for (const auto& points : *side)
                    if (points.rows() == 0 || !points.allFinite())
                        throw InvalidInput("every part needs at least one finite point");
            if (!(threshold > 0.0)) throw InvalidInput("the similarity threshold must be positive");
            std::vector<PartPoints> s, t;
            for (const auto& points : source) s.emplace_back(points);
            for (const auto& points : target) t.emplace_back(points);
            MatchingOptions options;
            options.similarity_threshold = threshold;
            const PartMatching matching = match_parts(s, t, options);
            std::vector<std::tuple<int, int, double>> pairs;
            for (const auto& p : matching.pairs) pairs.emplace_back(p.source_part, p.target_part, p.distance);
            return pairs;
        },
        py::arg("source"), py::arg("target"), py::arg("similarity_threshold"),
        "Greedy Hausdorff matching of seed 000 §4 on lists of (n, 3) point sets; returns\n"
        "[(source index, target index, distance)] in the order the pairs were accepted.");
}

}  // namespace shapeblend::python
