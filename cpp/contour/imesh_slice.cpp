#include "contour/imesh_slice.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <map>

#include "core/errors.h"

namespace shapeblend {
namespace {

/// A closed chain that touches itself — a slice exactly at a branch's level runs along each bridge
/// and back — split at its repeated points into sub-loops (the bridges' back-and-forth pieces come
/// out with fewer than three points).
std::vector<std::vector<Eigen::Vector2d>> split_at_repeats(std::vector<Eigen::Vector2d> chain) {
    const auto key = [](const Eigen::Vector2d& p) { return std::pair{p.x(), p.y()}; };
    std::vector<std::pair<double, double>> sorted;
    sorted.reserve(chain.size());
    for (const Eigen::Vector2d& p : chain) sorted.push_back(key(p));
    std::sort(sorted.begin(), sorted.end());
    if (std::adjacent_find(sorted.begin(), sorted.end()) == sorted.end()) return {std::move(chain)};
    std::map<std::pair<double, double>, int> count;
    for (const Eigen::Vector2d& p : chain) ++count[key(p)];
    const auto once = std::find_if(chain.begin(), chain.end(), [&](const Eigen::Vector2d& p) { return count[key(p)] == 1; });
    if (once == chain.end()) return {};  // nothing but back-and-forth pieces
    std::rotate(chain.begin(), once, chain.end());
    std::vector<std::vector<Eigen::Vector2d>> out;
    std::vector<Eigen::Vector2d> stack;
    std::map<std::pair<double, double>, std::size_t> at;
    for (const Eigen::Vector2d& p : chain) {
        const auto found = at.find(key(p));
        if (found == at.end()) {
            at.emplace(key(p), stack.size());
            stack.push_back(p);
            continue;
        }
        out.emplace_back(stack.begin() + static_cast<std::ptrdiff_t>(found->second), stack.end());
        for (std::size_t i = found->second + 1; i < stack.size(); ++i) at.erase(key(stack[i]));
        stack.resize(found->second + 1);
    }
    out.push_back(std::move(stack));
    return out;
}

}  // namespace

std::vector<Contour> slice_imesh(const ContourIMesh& mesh, double T, const std::vector<double>& level) {
    constexpr double kSnap = 1e-6;  // of an edge: crossings this close to an end are taken at the end
    const int N = mesh.vertex_count();
    const bool inclusive = T >= mesh.key_times.back();
    std::vector<double> f(static_cast<std::size_t>(N));
    std::vector<bool> above(static_cast<std::size_t>(N));
    for (int v = 0; v < N; ++v) {
        f[v] = mesh.vertices(v, 2) - (level.empty() ? T : level[v]);
        above[v] = inclusive ? f[v] >= 0.0 : f[v] > 0.0;
    }
    const auto edge_key = [](int a, int b) {
        return (static_cast<std::uint64_t>(std::min(a, b)) << 32) | static_cast<std::uint32_t>(std::max(a, b));
    };
    // The crossing edges (sorted, each one point) and the triangles' segments between them.
    std::vector<std::uint64_t> crossing, diagonals;  // diagonals: the crossing ones of the strips' quads (contour_imesh.h)
    std::vector<std::array<std::uint64_t, 2>> segments;
    for (Eigen::Index t = 0; t < mesh.triangles.rows(); ++t) {
        std::array<std::uint64_t, 2> ends{};
        int found = 0;
        for (int e = 0; e < 3; ++e) {
            const int a = mesh.triangles(t, e), b = mesh.triangles(t, (e + 1) % 3);
            if (above[a] == above[b]) continue;
            ends[found++ % 2] = edge_key(a, b);
            if (!mesh.diagonal.empty() && mesh.diagonal[static_cast<std::size_t>(t)] == e) diagonals.push_back(edge_key(a, b));
        }
        if (found == 2) segments.push_back(ends), crossing.push_back(ends[0]), crossing.push_back(ends[1]);
    }
    std::sort(crossing.begin(), crossing.end());
    crossing.erase(std::unique(crossing.begin(), crossing.end()), crossing.end());
    std::sort(diagonals.begin(), diagonals.end());
    std::vector<bool> skipped(crossing.size(), false);  // inside a diagonal: the quad's slice goes straight over it
    const auto point_of = [&](std::uint64_t key) {
        return static_cast<int>(std::lower_bound(crossing.begin(), crossing.end(), key) - crossing.begin());
    };
    std::vector<Eigen::Vector2d> points(crossing.size());
    for (std::size_t i = 0; i < crossing.size(); ++i) {
        int a = static_cast<int>(crossing[i] >> 32), b = static_cast<int>(crossing[i] & 0xffffffffu);
        if (above[a]) std::swap(a, b);  // a below, b above
        const double denominator = f[b] - f[a];
        double s = denominator > 0.0 ? std::clamp(-f[a] / denominator, 0.0, 1.0) : 0.0;
        if (s < kSnap) s = 0.0;  // at a vertex within rounding: one point for all its edges
        if (s > 1.0 - kSnap) s = 1.0;
        skipped[i] = s > 0.0 && s < 1.0 && std::binary_search(diagonals.begin(), diagonals.end(), crossing[i]);
        points[i] = (1.0 - s) * mesh.vertices.row(a).head<2>().transpose() + s * mesh.vertices.row(b).head<2>().transpose();
    }
    std::vector<std::array<int, 2>> next(points.size(), {-1, -1});  // the two segments' other ends per point
    for (const auto& [u, v] : segments) {
        const int p = point_of(u), q = point_of(v);
        for (const auto& [x, y] : {std::pair{p, q}, std::pair{q, p}}) {
            if (next[x][0] < 0) next[x][0] = y;
            else if (next[x][1] < 0) next[x][1] = y;
            else throw Error("the I-mesh is not a manifold at a slice point; this is a bug, please report it with the contours");
        }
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
            if (!skipped[current] && (chain.empty() || (points[current] - chain.back()).norm() > tolerance))
                chain.push_back(points[current]);
            const int candidate = next[current][0] != previous ? next[current][0] : next[current][1];
            previous = current, current = candidate;
        }
        if (current < 0)
            throw Error("a slice of the I-mesh ends on its boundary; this is a bug, please report it with the contours");
        while (chain.size() > 1 && (chain.front() - chain.back()).norm() <= tolerance) chain.pop_back();
        for (const std::vector<Eigen::Vector2d>& piece : split_at_repeats(std::move(chain))) {
            if (piece.size() < 3) continue;
            Contour loop(static_cast<Eigen::Index>(piece.size()), 2);
            for (std::size_t i = 0; i < piece.size(); ++i) loop.row(static_cast<Eigen::Index>(i)) = piece[i].transpose();
            if (std::abs(twice_signed_area(loop)) <= tolerance * tolerance) continue;
            loops.push_back(std::move(loop));
        }
    }
    orient_by_nesting(loops);
    return loops;
}

}  // namespace shapeblend
