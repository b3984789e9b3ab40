#include "contour/imesh_slice.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <map>
#include <unordered_map>

#include "core/errors.h"

namespace shapeblend {
namespace {

/// A closed chain that touches itself — a slice exactly at a branch's level runs along each bridge
/// and back — split at its repeated points into sub-loops (the bridges' back-and-forth pieces come
/// out with fewer than three points).
std::vector<std::vector<Eigen::Vector2d>> split_at_repeats(std::vector<Eigen::Vector2d> chain) {
    const auto key = [](const Eigen::Vector2d& p) { return std::pair{p.x(), p.y()}; };
    std::map<std::pair<double, double>, int> count;
    for (const Eigen::Vector2d& p : chain) ++count[key(p)];
    if (count.size() == chain.size()) return {std::move(chain)};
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
    std::unordered_map<std::uint64_t, int> point_of;  // crossing edge → point
    std::vector<Eigen::Vector2d> points;
    std::vector<std::array<int, 2>> next;  // the two segments' other ends per point
    const auto crossing = [&](int a, int b) {
        const std::uint64_t key = (static_cast<std::uint64_t>(std::min(a, b)) << 32) | static_cast<std::uint32_t>(std::max(a, b));
        const auto [it, added] = point_of.emplace(key, static_cast<int>(points.size()));
        if (added) {
            if (above[a]) std::swap(a, b);  // a below, b above
            const double denominator = f[b] - f[a];
            double s = denominator > 0.0 ? std::clamp(-f[a] / denominator, 0.0, 1.0) : 0.0;
            if (s < kSnap) s = 0.0;  // at a vertex within rounding: one point for all its edges
            if (s > 1.0 - kSnap) s = 1.0;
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
