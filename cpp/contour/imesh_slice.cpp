#include "contour/imesh_slice.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <unordered_map>

#include "core/errors.h"

namespace shapeblend {

std::vector<Contour> slice_imesh(const ContourIMesh& mesh, double T, const std::vector<double>& level) {
    const int N = mesh.vertex_count();
    const bool inclusive = T >= mesh.key_times.back();
    std::vector<double> f(static_cast<std::size_t>(N));
    std::vector<bool> above(static_cast<std::size_t>(N));
    for (int v = 0; v < N; ++v) {
        f[v] = mesh.vertices(v, 2) - (level.empty() ? T : level[v]);
        above[v] = inclusive ? f[v] >= 0.0 : f[v] > 0.0;
    }
    std::unordered_map<std::uint64_t, int> point_of;  // crossing edge → point
    std::vector<Eigen::Vector2d> points;
    std::vector<std::array<int, 2>> next;  // the two segments' other ends per point
    const auto crossing = [&](int a, int b) {
        const std::uint64_t key = (static_cast<std::uint64_t>(std::min(a, b)) << 32) | static_cast<std::uint32_t>(std::max(a, b));
        const auto [it, added] = point_of.emplace(key, static_cast<int>(points.size()));
        if (added) {
            if (above[a]) std::swap(a, b);  // a below, b above
            const double denominator = f[b] - f[a];
            const double s = denominator > 0.0 ? std::clamp(-f[a] / denominator, 0.0, 1.0) : 0.0;
            points.push_back((1.0 - s) * mesh.vertices.row(a).head<2>().transpose() + s * mesh.vertices.row(b).head<2>().transpose());
            next.push_back({-1, -1});
        }
        return it->second;
    };
    const auto link = [&](int p, int q) {
        for (const auto& [x, y] : {std::pair{p, q}, std::pair{q, p}}) {
            if (next[x][0] < 0) next[x][0] = y;
            else if (next[x][1] < 0) next[x][1] = y;
            else throw Error("the I-mesh is not a manifold at a slice point; this is a bug, please report it with the contours");
        }
    };
    for (Eigen::Index t = 0; t < mesh.triangles.rows(); ++t) {
        std::array<int, 2> ends{};
        int found = 0;
        for (int e = 0; e < 3; ++e) {
            const int a = mesh.triangles(t, e), b = mesh.triangles(t, (e + 1) % 3);
            if (above[a] != above[b]) ends[found++ % 2] = crossing(a, b);
        }
        if (found == 2) link(ends[0], ends[1]);
    }
    // Chain the segments into loops.
    std::vector<Contour> loops;
    std::vector<bool> visited(points.size(), false);
    double extent = 0.0;
    for (const Eigen::Vector2d& p : points) extent = std::max(extent, p.cwiseAbs().maxCoeff());
    const double tolerance = 1e-12 * std::max(extent, 1.0);
    for (std::size_t start = 0; start < points.size(); ++start) {
        if (visited[start]) continue;
        std::vector<Eigen::Vector2d> chain;
        int previous = -1, current = static_cast<int>(start);
        while (current >= 0 && !visited[current]) {
            visited[current] = true;
            if (chain.empty() || (points[current] - chain.back()).norm() > tolerance) chain.push_back(points[current]);
            const int candidate = next[current][0] != previous ? next[current][0] : next[current][1];
            previous = current, current = candidate;
        }
        if (current < 0)
            throw Error("a slice of the I-mesh ends on its boundary; this is a bug, please report it with the contours");
        while (chain.size() > 1 && (chain.front() - chain.back()).norm() <= tolerance) chain.pop_back();
        if (chain.size() < 3) continue;
        Contour loop(static_cast<Eigen::Index>(chain.size()), 2);
        for (std::size_t i = 0; i < chain.size(); ++i) loop.row(static_cast<Eigen::Index>(i)) = chain[i].transpose();
        if (std::abs(twice_signed_area(loop)) <= tolerance * tolerance) continue;
        loops.push_back(std::move(loop));
    }
    orient_by_nesting(loops);
    return loops;
}

}  // namespace shapeblend
