#include "correspondence/extremities.h"

#include <algorithm>
#include <cmath>
#include <numeric>

#include "core/errors.h"
#include "core/geometry.h"

namespace shapeblend {

Extremities find_extremities(const RowMatrixX3d& V, const RowMatrixX3i& T, const EdgeGraph& graph,
                            const ExtremityOptions& options) {
    const int n = graph.vertex_count();
    if (n < 4 || V.rows() != n)
        throw InvalidInput("feature detection needs a mesh of at least 4 vertices matching its edge graph (got " +
                           std::to_string(n) + " graph vertices, " + std::to_string(V.rows()) + " positions)");
    if (T.rows() == 0 || T.minCoeff() < 0 || T.maxCoeff() >= n)
        throw InvalidInput("feature detection needs triangles whose vertex ids lie in [0, " + std::to_string(n) + ")");
    if (options.agd_sources < 1 || !(options.radius > 0.0) || options.minimum_features < 0)
        throw InvalidInput("feature options: agd_sources must be >= 1, radius > 0 and minimum_features >= 0");
    Extremities out;
    Dijkstra dijkstra(graph);
    std::vector<std::vector<double>> fields;
    farthest_point_samples(dijkstra, options.agd_sources, fields);
    // each source stands for the area of its geodesic Voronoi cell (a third of every incident triangle per vertex),
    // so the average is an area integral and not biased towards where the samples happen to crowd
    std::vector<double> vertex_area(static_cast<std::size_t>(n), 0.0);
    for (Eigen::Index t = 0; t < T.rows(); ++t) {
        const double a = triangle_area(V, T, t) / 3.0;
        for (int k = 0; k < 3; ++k) vertex_area[static_cast<std::size_t>(T(t, k))] += a;
    }
    std::vector<double> cell(fields.size(), 0.0);
    for (int v = 0; v < n; ++v) {
        std::size_t nearest = 0;
        for (std::size_t k = 1; k < fields.size(); ++k)
            if (fields[k][static_cast<std::size_t>(v)] < fields[nearest][static_cast<std::size_t>(v)]) nearest = k;
        cell[nearest] += vertex_area[static_cast<std::size_t>(v)];
    }
    const double total = std::accumulate(cell.begin(), cell.end(), 0.0);
    out.agd.assign(static_cast<std::size_t>(n), 0.0);
    for (std::size_t k = 0; k < fields.size(); ++k)
        for (int v = 0; v < n; ++v) out.agd[static_cast<std::size_t>(v)] += cell[k] / total * fields[k][static_cast<std::size_t>(v)];
    out.max_agd = *std::max_element(out.agd.begin(), out.agd.end());
    const auto& f = out.agd;
    const auto higher = [&](int a, int b) {  // a ranks above b: larger AGD, ties by the lower id
        return f[static_cast<std::size_t>(a)] > f[static_cast<std::size_t>(b)] ||
               (f[static_cast<std::size_t>(a)] == f[static_cast<std::size_t>(b)] && a < b);
    };

    // candidates: maxima of their one-ring, tested in decreasing rank against their geodesic ball; a run stops at
    // the first higher-ranked vertex it settles (most candidates fail within a few rings)
    std::vector<int> candidates;
    for (int v = 0; v < n; ++v) {
        bool top = true;
        for (int i = graph.offsets[static_cast<std::size_t>(v)]; i < graph.offsets[static_cast<std::size_t>(v) + 1] && top; ++i)
            top = higher(v, graph.targets[static_cast<std::size_t>(i)]);
        if (top) candidates.push_back(v);
    }
    std::sort(candidates.begin(), candidates.end(), higher);
    const double radius = options.radius * 2.0 * out.max_agd;
    for (const int v : candidates) {
        bool beaten = false;
        const int source[1] = {v};
        dijkstra.run(source, radius, nullptr, -1, [&](int w) { return beaten = higher(w, v); });
        if (beaten) continue;
        // prominence: a tip's AGD falls off about linearly across its ball, a flat region's (the sides of a blob, where
        // edge-graph metrication makes spurious maxima) hardly at all
        double mean = 0.0;
        for (const int w : dijkstra.settled()) mean += f[static_cast<std::size_t>(w)];
        mean /= static_cast<double>(dijkstra.settled().size());
        if ((f[static_cast<std::size_t>(v)] - mean) / radius < options.min_prominence) continue;
        out.vertices.push_back(v), out.top_up.push_back(0);
    }

    // farthest-point top-up; the fourth feature also spans a tetrahedron with the first three (so that four features
    // can serve as cones): among the vertices at least half the largest distance away, the one of largest volume
    while (static_cast<int>(out.vertices.size()) < std::min(options.minimum_features, n)) {
        dijkstra.run(out.vertices);
        int best = 0;
        for (int v = 1; v < n; ++v)
            if (dijkstra.distance(v) > dijkstra.distance(best)) best = v;
        const double far = dijkstra.distance(best);
        if (far <= 0.0) break;
        if (out.vertices.size() == 3) {
            const Vector3 a = V.row(out.vertices[0]).transpose(), b = V.row(out.vertices[1]).transpose(),
                          c = V.row(out.vertices[2]).transpose();
            double best_volume = -1.0;
            for (int v = 0; v < n; ++v) {
                if (dijkstra.distance(v) < 0.5 * far) continue;
                const double volume = std::abs((b - a).cross(c - a).dot(V.row(v).transpose() - a));
                if (volume > best_volume) best_volume = volume, best = v;
            }
        }
        out.vertices.push_back(best), out.top_up.push_back(1);
    }
    for (const int v : out.vertices) out.protrusion.push_back(f[static_cast<std::size_t>(v)] / out.max_agd);
    return out;
}

}  // namespace shapeblend
