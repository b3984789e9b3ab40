#include "contour/initial_imesh.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <string>
#include <unordered_map>

#include "core/errors.h"

namespace shapeblend {
namespace {

/// The I-mesh under construction: vertices grow one by one.
struct Builder {
    std::vector<Eigen::Vector3d> positions;
    std::vector<int> key_of;
    std::vector<std::uint8_t> t_fixed, in_cap, on_bridge;
    std::vector<std::array<int, 3>> triangles;

    int add(const Eigen::Vector3d& p, int key, bool fixed_t = false) {
        positions.push_back(p), key_of.push_back(key), t_fixed.push_back(fixed_t ? 1 : 0), on_bridge.push_back(0);
        return static_cast<int>(positions.size()) - 1;
    }
    Eigen::Vector2d xy(int v) const { return positions[v].head<2>(); }
};

/// Cumulative normalized xy arc length of a closed sequence of vertices from its entry `start`:
/// s[0] = 0, …, s[n] = 1 (the way back to the start). Edges on a bridge count nothing: the other
/// loop's arc is spread over the composite's loops, and the bridges hang from single vertices.
std::vector<double> arc_length(const Builder& b, const std::vector<int>& loop, int start) {
    const std::size_t n = loop.size();
    std::vector<double> s(n + 1, 0.0);
    for (std::size_t i = 0; i < n; ++i) {
        const int u = loop[(start + i) % n], v = loop[(start + i + 1) % n];
        s[i + 1] = s[i] + (b.on_bridge[u] || b.on_bridge[v] ? 0.0 : (b.xy(v) - b.xy(u)).norm());
    }
    for (double& x : s) x = s[n] > 0.0 ? x / s[n] : 0.0;
    return s;
}

/// A strip between two closed sequences of the same orientation, lower (A) and upper (B),
/// from their closest pair of vertices on (§2.1, Shinagawa et al.).
void strip(Builder& b, const std::vector<int>& A, const std::vector<int>& B) {
    const int n = static_cast<int>(A.size()), m = static_cast<int>(B.size());
    int i0 = 0, j0 = 0;
    double best = std::numeric_limits<double>::infinity();
    for (int i = 0; i < n; ++i)
        for (int j = 0; j < m; ++j) {
            const double d = (b.xy(A[i]) - b.xy(B[j])).squaredNorm();
            if (d < best) best = d, i0 = i, j0 = j;
        }
    const std::vector<double> sa = arc_length(b, A, i0), sb = arc_length(b, B, j0);
    const auto a = [&](int i) { return A[(i0 + i) % n]; };
    const auto c = [&](int j) { return B[(j0 + j) % m]; };
    int i = 0, j = 0;
    while (i < n || j < m) {
        if (j == m || (i < n && sa[i + 1] <= sb[j + 1])) {
            b.triangles.push_back({a(i), a(i + 1), c(j)});
            ++i;
        } else {
            b.triangles.push_back({a(i), c(j + 1), c(j)});
            ++j;
        }
    }
}

/// The loop closes off at an apex above its area centroid at t_apex (a fan).
void cap(Builder& b, const std::vector<int>& loop, double t_apex, bool upper) {
    double area = 0.0;
    Eigen::Vector2d centroid = Eigen::Vector2d::Zero();
    const std::size_t n = loop.size();
    for (std::size_t i = 0; i < n; ++i) {
        const Eigen::Vector2d p = b.xy(loop[i]), q = b.xy(loop[(i + 1) % n]);
        const double cross = p.x() * q.y() - q.x() * p.y();
        area += cross, centroid += cross * (p + q);
    }
    centroid /= 3.0 * area;
    const int apex = b.add(Eigen::Vector3d(centroid.x(), centroid.y(), t_apex), -1, true);
    for (std::size_t i = 0; i < n; ++i) {
        const int u = loop[i], v = loop[(i + 1) % n];
        b.triangles.push_back(upper ? std::array<int, 3>{v, u, apex} : std::array<int, 3>{u, v, apex});
        b.in_cap.resize(b.triangles.size(), 0), b.in_cap.back() = 1;
    }
}

/// Several loops joined into one composite closed sequence by bridges at t_mid along the minimum
/// spanning tree of their closest vertex pairs (the branching I-mesh of initial_imesh.h).
std::vector<int> composite(Builder& b, const std::vector<std::vector<int>>& loops, double t_mid) {
    const int q = static_cast<int>(loops.size());
    double mean_edge = 0.0;
    int edges = 0;
    for (const auto& loop : loops)
        for (std::size_t i = 0; i < loop.size(); ++i, ++edges)
            mean_edge += (b.xy(loop[(i + 1) % loop.size()]) - b.xy(loop[i])).norm();
    mean_edge /= edges;
    struct Bridge {
        int parent = -1, at_parent = -1, at_child = -1;  // loop, and vertex positions within the loops
        double length = std::numeric_limits<double>::infinity();
    };
    const auto closest = [&](int x, int y, int& ix, int& iy) {
        double best = std::numeric_limits<double>::infinity();
        for (std::size_t i = 0; i < loops[x].size(); ++i)
            for (std::size_t j = 0; j < loops[y].size(); ++j) {
                const double d = (b.xy(loops[x][i]) - b.xy(loops[y][j])).squaredNorm();
                if (d < best) best = d, ix = static_cast<int>(i), iy = static_cast<int>(j);
            }
        return std::sqrt(best);
    };
    // Prim's algorithm from loop 0.
    std::vector<Bridge> bridge(static_cast<std::size_t>(q));
    std::vector<bool> in_tree(static_cast<std::size_t>(q), false);
    in_tree[0] = true;
    for (int added = 1; added < q; ++added) {
        int best_child = -1;
        Bridge best;
        for (int x = 0; x < q; ++x) {
            if (!in_tree[x]) continue;
            for (int y = 0; y < q; ++y) {
                if (in_tree[y]) continue;
                Bridge candidate;
                candidate.parent = x;
                candidate.length = closest(x, y, candidate.at_parent, candidate.at_child);
                if (candidate.length < best.length) best = candidate, best_child = y;
            }
        }
        bridge[best_child] = best, in_tree[best_child] = true;
    }
    // The bridges' vertices, then the Euler tour.
    std::vector<std::vector<int>> bridge_vertices(static_cast<std::size_t>(q));
    for (int y = 1; y < q; ++y) {
        const Eigen::Vector2d u = b.xy(loops[bridge[y].parent][bridge[y].at_parent]), v = b.xy(loops[y][bridge[y].at_child]);
        const int s = std::clamp(static_cast<int>(std::lround(bridge[y].length / mean_edge)), 1, 64);
        for (int r = 1; r <= s; ++r) {
            const Eigen::Vector2d p = u + (v - u) * (static_cast<double>(r) / (s + 1));
            bridge_vertices[y].push_back(b.add(Eigen::Vector3d(p.x(), p.y(), t_mid), -1, true));
            b.on_bridge.back() = 1;
        }
    }
    std::vector<int> out;
    const auto tour = [&](auto&& self, int x, int entry, bool closing) -> void {
        const int n = static_cast<int>(loops[x].size());
        for (int k = 0; k < n + (closing ? 1 : 0); ++k) {
            const int at = (entry + k) % n;
            out.push_back(loops[x][at]);
            if (k == n) break;
            for (int y = 1; y < q; ++y) {
                if (bridge[y].parent != x || bridge[y].at_parent != at) continue;
                out.insert(out.end(), bridge_vertices[y].begin(), bridge_vertices[y].end());
                self(self, y, bridge[y].at_child, true);
                out.insert(out.end(), bridge_vertices[y].rbegin(), bridge_vertices[y].rend());
                out.push_back(loops[x][at]);
            }
        }
    };
    tour(tour, 0, 0, false);
    return out;
}

std::uint64_t edge_key(int a, int b) {
    return (static_cast<std::uint64_t>(std::min(a, b)) << 32) | static_cast<std::uint32_t>(std::max(a, b));
}

}  // namespace

ContourIMesh initial_imesh(const std::vector<ContourKey>& keys, const std::vector<double>& key_times,
                           const std::vector<std::vector<LoopGroup>>& groups) {
    Builder b;
    std::vector<std::vector<std::vector<int>>> ids(keys.size());
    std::vector<int> sharp_vertices;
    for (std::size_t k = 0; k < keys.size(); ++k)
        for (std::size_t l = 0; l < keys[k].loops.size(); ++l) {
            const Contour& c = keys[k].loops[l];
            std::vector<int>& loop = ids[k].emplace_back();
            for (Eigen::Index i = 0; i < c.rows(); ++i) {
                loop.push_back(b.add(Eigen::Vector3d(c(i, 0), c(i, 1), key_times[k]), static_cast<int>(k)));
                if (l < keys[k].sharp.size() && !keys[k].sharp[l].empty() && keys[k].sharp[l][i])
                    sharp_vertices.push_back(loop.back());
            }
        }
    for (std::size_t s = 0; s < groups.size(); ++s) {
        const double t_lo = key_times[s], t_hi = key_times[s + 1], t_mid = 0.5 * (t_lo + t_hi);
        const std::size_t first_triangle = b.triangles.size();
        for (const LoopGroup& g : groups[s]) {
            std::vector<std::vector<int>> lower, upper;
            for (const int l : g.lower) lower.push_back(ids[s][l]);
            for (const int l : g.upper) upper.push_back(ids[s + 1][l]);
            if (upper.empty()) cap(b, lower[0], t_mid, false);
            else if (lower.empty()) cap(b, upper[0], t_mid, true);
            else if (lower.size() == 1 && upper.size() == 1) strip(b, lower[0], upper[0]);
            else {  // a split (or a join): copies of the many loops at t_mid, their composite stitched to the one loop
                const bool split = lower.size() == 1;
                std::vector<std::vector<int>> copies;
                for (const std::vector<int>& loop : split ? upper : lower) {
                    std::vector<int>& copy = copies.emplace_back();
                    for (const int v : loop) copy.push_back(b.add(Eigen::Vector3d(b.xy(v).x(), b.xy(v).y(), t_mid), -1, true));
                    split ? strip(b, copy, loop) : strip(b, loop, copy);
                }
                const std::vector<int> joined = composite(b, copies, t_mid);
                split ? strip(b, lower[0], joined) : strip(b, joined, upper[0]);
            }
        }
        std::unordered_map<std::uint64_t, int> uses;
        for (std::size_t f = first_triangle; f < b.triangles.size(); ++f)
            for (int e = 0; e < 3; ++e)
                if (++uses[edge_key(b.triangles[f][e], b.triangles[f][(e + 1) % 3])] > 2)
                    throw Unsupported("the I-mesh between keys " + std::to_string(s) + " and " + std::to_string(s + 1) +
                                      " folds onto itself where loops join or split (a loop has too few vertices for "
                                      "the bridge between the others); give that loop more vertices or insert a "
                                      "topological key-shape in between");
    }
    ContourIMesh mesh;
    const int N = static_cast<int>(b.positions.size());
    mesh.vertices.resize(N, 3);
    for (int v = 0; v < N; ++v) mesh.vertices.row(v) = b.positions[v].transpose();
    mesh.triangles.resize(static_cast<Eigen::Index>(b.triangles.size()), 3);
    for (std::size_t f = 0; f < b.triangles.size(); ++f)
        for (int e = 0; e < 3; ++e) mesh.triangles(static_cast<Eigen::Index>(f), e) = b.triangles[f][e];
    mesh.key_of = std::move(b.key_of);
    mesh.t_fixed = std::move(b.t_fixed);
    b.in_cap.resize(b.triangles.size(), 0);
    mesh.in_cap = b.in_cap;
    mesh.key_times = key_times;
    // Sharp corners (§2.4.2): the rung to the nearest neighbour below and above each sharp vertex.
    std::vector<std::vector<int>> neighbours(static_cast<std::size_t>(N));
    for (const auto& t : b.triangles)
        for (int e = 0; e < 3; ++e) neighbours[t[e]].push_back(t[(e + 1) % 3]), neighbours[t[(e + 1) % 3]].push_back(t[e]);
    for (const int v : sharp_vertices)
        for (const int side : {-1, 1}) {
            int best = -1;
            double best_d = std::numeric_limits<double>::infinity();
            for (const int w : neighbours[v]) {
                if ((mesh.vertices(w, 2) - mesh.vertices(v, 2)) * side <= 0.0) continue;
                const double d = (mesh.vertices.row(w).head<2>() - mesh.vertices.row(v).head<2>()).squaredNorm();
                if (d < best_d) best_d = d, best = w;
            }
            if (best >= 0) mesh.sharp_edges.push_back({std::min(v, best), std::max(v, best)});
        }
    std::sort(mesh.sharp_edges.begin(), mesh.sharp_edges.end());
    mesh.sharp_edges.erase(std::unique(mesh.sharp_edges.begin(), mesh.sharp_edges.end()), mesh.sharp_edges.end());
    return mesh;
}

}  // namespace shapeblend
