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
    std::vector<std::int8_t> diagonal;  // per triangle (contour_imesh.h)

    int add(const Eigen::Vector3d& p, int key, bool fixed_t = false) {
        positions.push_back(p), key_of.push_back(key), t_fixed.push_back(fixed_t ? 1 : 0), on_bridge.push_back(0);
        return static_cast<int>(positions.size()) - 1;
    }
    Eigen::Vector2d xy(int v) const { return positions[v].head<2>(); }
    void triangle(int a, int b, int c, int diagonal_edge = -1) {
        triangles.push_back({a, b, c}), diagonal.push_back(static_cast<std::int8_t>(diagonal_edge));
    }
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

/// A vertex on the edge (u, v) at fraction f of it: on the key (or the branch's level) that holds both.
int on_edge(Builder& b, int u, int v, double f) {
    const int key = b.key_of[u] >= 0 && b.key_of[u] == b.key_of[v] ? b.key_of[u] : -1;
    return b.add((1.0 - f) * b.positions[u] + f * b.positions[v], key, b.t_fixed[u] && b.t_fixed[v]);
}

std::uint64_t edge_key(int a, int b) {
    return (static_cast<std::uint64_t>(std::min(a, b)) << 32) | static_cast<std::uint32_t>(std::max(a, b));
}

/// Vertices inserted on a loop's edge (u, v), in order from u to v.
struct EdgeSplit {
    int u, v;
    std::vector<int> inner;
};

/// Triangles [0, end) that hold a split edge: a quad's two triangles (diagonal) become as many quads
/// as the edge has pieces, its opposite edge split at the same fractions (and that split passed on to
/// the triangles beyond it, so a middle key's loop refined by the next span keeps the previous span
/// rung by rung); any other triangle (a cap's fan) becomes a fan over the inserted vertices. The mesh
/// stays a manifold and its slices keep their shape (the new points are on the edges).
void split_earlier_triangles(Builder& b, std::vector<EdgeSplit> splits, std::size_t end) {
    if (splits.empty()) return;
    b.in_cap.resize(b.triangles.size(), 0);
    std::unordered_map<std::uint64_t, std::array<int, 2>> faces;  // edge → its (at most two) triangles < end
    const auto attach = [&](int f) {
        for (int e = 0; e < 3; ++e) {
            auto [it, added] = faces.try_emplace(edge_key(b.triangles[f][e], b.triangles[f][(e + 1) % 3]), std::array{f, -1});
            if (!added) it->second[it->second[0] < 0 ? 0 : 1] = f;
        }
    };
    const auto detach = [&](int f) {
        for (int e = 0; e < 3; ++e) {
            const auto it = faces.find(edge_key(b.triangles[f][e], b.triangles[f][(e + 1) % 3]));
            if (it == faces.end()) continue;
            for (int& g : it->second) g = g == f ? -1 : g;
        }
    };
    for (std::size_t f = 0; f < end; ++f) attach(static_cast<int>(f));
    const auto place = [&](int f, std::array<int, 3> t, int diagonal_edge) {  // f < 0: a new triangle
        if (f < 0) {
            f = static_cast<int>(b.triangles.size());
            b.triangles.push_back(t), b.diagonal.push_back(static_cast<std::int8_t>(diagonal_edge)), b.in_cap.push_back(0);
        } else {
            b.triangles[f] = t, b.diagonal[f] = static_cast<std::int8_t>(diagonal_edge);
        }
        attach(f);
        return f;
    };
    for (std::size_t k = 0; k < splits.size(); ++k) {
        const EdgeSplit split = splits[k];
        const auto found = faces.find(edge_key(split.u, split.v));
        if (found == faces.end()) continue;
        const std::array<int, 2> holders = found->second;  // (attach may rehash the map)
        for (const int f : holders) {
            if (f < 0) continue;
            int e = 0;
            while (edge_key(b.triangles[f][e], b.triangles[f][(e + 1) % 3]) != edge_key(split.u, split.v)) ++e;
            const int p = b.triangles[f][e], q = b.triangles[f][(e + 1) % 3], r = b.triangles[f][(e + 2) % 3];
            std::vector<int> P{p};
            split.u == p ? P.insert(P.end(), split.inner.begin(), split.inner.end())
                         : P.insert(P.end(), split.inner.rbegin(), split.inner.rend());
            P.push_back(q);
            const int diagonal = b.diagonal[f] < 0 ? -1 : (b.diagonal[f] - e + 3) % 3;  // 1: (q, r), 2: (r, p)
            const std::uint8_t cap = b.in_cap[f];
            int g = -1, o = -1;  // the quad's other triangle and fourth corner
            if (diagonal > 0) {
                const auto across = faces.find(diagonal == 1 ? edge_key(q, r) : edge_key(r, p));
                for (const int h : across->second)
                    if (h >= 0 && h != f) g = h;
                if (g >= 0)
                    for (const int x : b.triangles[g])
                        if (x != q && x != r && x != p) o = x;
            }
            detach(f);
            if (g < 0 || o < 0) {  // a fan over the inserted vertices
                place(f, {P[0], P[1], r}, diagonal == 2 ? 2 : -1);
                for (std::size_t c = 1; c + 1 < P.size(); ++c)
                    b.in_cap[place(-1, {P[c], P[c + 1], r}, c + 2 == P.size() && diagonal == 1 ? 1 : -1)] = cap;
                continue;
            }
            detach(g);
            // The opposite edge, from p's partner to q's, split at the same fractions.
            const int from = diagonal == 1 ? r : o, to = diagonal == 1 ? o : r;
            const double length = (b.positions[q] - b.positions[p]).norm();
            std::vector<int> Q{from};
            EdgeSplit passed{from, to, {}};
            for (std::size_t c = 1; c + 1 < P.size(); ++c) {
                const double fraction = length > 0.0 ? (b.positions[P[c]] - b.positions[p]).norm() / length : 0.5;
                passed.inner.push_back(on_edge(b, from, to, fraction));
                Q.push_back(passed.inner.back());
            }
            Q.push_back(to);
            std::array<int, 2> reuse{f, g};
            int used = 0;
            const auto next = [&] { return used < 2 ? reuse[used++] : -1; };
            for (std::size_t c = 0; c + 1 < P.size(); ++c) {
                int x, y;
                if (diagonal == 1) x = place(next(), {P[c], P[c + 1], Q[c]}, 1), y = place(next(), {P[c + 1], Q[c + 1], Q[c]}, 2);
                else x = place(next(), {P[c], P[c + 1], Q[c + 1]}, 2), y = place(next(), {P[c], Q[c + 1], Q[c]}, 0);
                b.in_cap[x] = b.in_cap[y] = cap;
            }
            splits.push_back(std::move(passed));
        }
    }
}

/// A strip between two closed sequences of the same orientation, lower (A) and upper (B), from their
/// closest pair of vertices on (§2.1, Shinagawa et al.), rung by rung at common normalized arc
/// length: each loop gets a vertex on its edge at every arc-length parameter of the other loop
/// (unless the two parameters lie within kMerge of the shorter of their edges, with no other between
/// them: one rung), so the rungs join A(u) to B(u) one to one and every piece between two rungs is a
/// quad of two triangles (no fans, which the optimization would shear into a staircase); a slice is
/// then the polyline of the points (1 − s) A(u) + s B(u), with no staircase of alternating steps along
/// A and along B where the two loops are sampled differently. Edges of zero arc length (bridges) fan
/// from one vertex. A and B come back with the inserted vertices; earlier triangles on their split
/// edges are split along (split_earlier_triangles). aligned: A[i] and B[i] correspond already (a cap's
/// ring), the strip starts at them.
void strip(Builder& b, std::vector<int>& A, std::vector<int>& B, bool aligned = false) {
    constexpr double kMerge = 0.45;  // of the shorter edge's arc length: a closer parameter reuses the vertex (no slivers)
    const int n = static_cast<int>(A.size()), m = static_cast<int>(B.size());
    int i0 = 0, j0 = 0;
    double best = std::numeric_limits<double>::infinity();
    for (int i = 0; i < n && !aligned; ++i)
        for (int j = 0; j < m; ++j) {
            const double d = (b.xy(A[i]) - b.xy(B[j])).squaredNorm();
            if (d < best) best = d, i0 = i, j0 = j;
        }
    const std::vector<double> sa = arc_length(b, A, i0), sb = arc_length(b, B, j0);
    const auto a = [&](int i) { return A[(i0 + i) % n]; };
    const auto c = [&](int j) { return B[(j0 + j) % m]; };
    const std::size_t first_triangle = b.triangles.size();
    std::vector<EdgeSplit> splits;
    std::vector<int> refined_a{a(0)}, refined_b{c(0)};
    // The current point of each loop (a vertex, or one inserted on the edge after original vertex i or j).
    int i = 0, j = 0, ca = a(0), cb = c(0);
    double pa = 0.0, pb = 0.0;
    const auto insert = [&](int u, int v, double s0, double s1, double at, int& current, double& p,
                            std::vector<int>& refined) {
        const int x = on_edge(b, u, v, (at - s0) / (s1 - s0));
        if (splits.empty() || splits.back().u != u || splits.back().v != v) splits.push_back({u, v, {}});
        splits.back().inner.push_back(x);
        current = x, p = at, refined.push_back(x);
    };
    const auto add = [&](int x, int y, int z, int diagonal_edge = -1) { b.triangle(x, y, z, diagonal_edge); };
    while (i < n || j < m) {
        const double na = i < n ? sa[i + 1] : std::numeric_limits<double>::infinity();
        const double nb = j < m ? sb[j + 1] : std::numeric_limits<double>::infinity();
        const double ea = i < n ? sa[i + 1] - sa[i] : 0.0, eb = j < m ? sb[j + 1] - sb[j] : 0.0;
        if (i < n && (na <= pa || j == m)) {  // a zero-length edge (a bridge), or B done: A alone
            add(ca, a(i + 1), cb), ca = a(++i), pa = na, refined_a.push_back(ca);
        } else if (j < m && (nb <= pb || i == n)) {
            add(ca, c(j + 1), cb), cb = c(++j), pb = nb, refined_b.push_back(cb);
        } else if (std::abs(na - nb) <= kMerge * std::min(ea, eb) &&
                   (na <= nb ? i + 1 == n || sa[i + 2] > nb : j + 1 == m || sb[j + 2] > na)) {
            // matching vertices (no other parameter between them): a quad
            const int xa = a(i + 1), xb = c(j + 1);
            if ((b.xy(xa) - b.xy(cb)).squaredNorm() <= (b.xy(xb) - b.xy(ca)).squaredNorm()) add(ca, xa, cb, 1), add(xa, xb, cb, 2);
            else add(ca, xb, cb, 0), add(ca, xa, xb, 2);
            ca = xa, cb = xb, pa = na, pb = nb, ++i, ++j, refined_a.push_back(ca), refined_b.push_back(cb);
        } else if (na < nb) {  // A's vertex first: B gets one at its parameter (a fan only where none fits)
            const int xa = a(i + 1);
            if (na <= pb) {
                add(ca, xa, cb);
            } else {
                const int previous = cb;
                insert(c(j), c(j + 1), sb[j], sb[j + 1], na, cb, pb, refined_b);
                add(ca, xa, previous, 1), add(xa, cb, previous, 2);
            }
            ca = xa, pa = na, ++i, refined_a.push_back(ca);
        } else {
            const int xb = c(j + 1);
            if (nb <= pa) {
                add(ca, xb, cb);
            } else {
                const int previous = ca;
                insert(a(i), a(i + 1), sa[i], sa[i + 1], nb, ca, pa, refined_a);
                add(previous, ca, cb, 1), add(ca, xb, cb, 2);
            }
            cb = xb, pb = nb, ++j, refined_b.push_back(cb);
        }
    }
    refined_a.pop_back(), refined_b.pop_back();  // the way back to the start
    A = std::move(refined_a), B = std::move(refined_b);
    split_earlier_triangles(b, splits, first_triangle);
}

/// The loop closes off at t_apex: a strip to a ring, the loop shrunk about its area centroid to
/// kRing of its size at t_apex (rung by rung, so its slices are the loop shrinking, no staircase), and
/// a flat fan from the ring to an apex at the centroid. Every vertex of a cap keeps its t (in_cap).
void cap(Builder& b, std::vector<int>& loop, double t_apex, bool upper) {
    constexpr double kRing = 0.02;  // the ring's size, of the loop's: its slices vanish at t_apex
    double area = 0.0;
    Eigen::Vector2d centroid = Eigen::Vector2d::Zero();
    const std::size_t n = loop.size();
    for (std::size_t i = 0; i < n; ++i) {
        const Eigen::Vector2d p = b.xy(loop[i]), q = b.xy(loop[(i + 1) % n]);
        const double cross = p.x() * q.y() - q.x() * p.y();
        area += cross, centroid += cross * (p + q);
    }
    centroid /= 3.0 * area;
    const std::size_t first = b.triangles.size();
    std::vector<int> ring;
    for (const int v : loop) {
        const Eigen::Vector2d p = centroid + kRing * (b.xy(v) - centroid);
        ring.push_back(b.add(Eigen::Vector3d(p.x(), p.y(), t_apex), -1, true));
    }
    upper ? strip(b, ring, loop, true) : strip(b, loop, ring, true);
    const int apex = b.add(Eigen::Vector3d(centroid.x(), centroid.y(), t_apex), -1, true);
    for (std::size_t i = 0; i < ring.size(); ++i) {
        const int u = ring[i], v = ring[(i + 1) % ring.size()];
        upper ? b.triangle(v, u, apex) : b.triangle(u, v, apex);
    }
    b.in_cap.resize(b.triangles.size(), 0);
    std::fill(b.in_cap.begin() + static_cast<std::ptrdiff_t>(first), b.in_cap.end(), 1);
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
            std::vector<std::vector<int>*> lower, upper;  // the keys' loops, refined by the strips
            for (const int l : g.lower) lower.push_back(&ids[s][l]);
            for (const int l : g.upper) upper.push_back(&ids[s + 1][l]);
            if (upper.empty()) cap(b, *lower[0], t_mid, false);
            else if (lower.empty()) cap(b, *upper[0], t_mid, true);
            else if (lower.size() == 1 && upper.size() == 1) strip(b, *lower[0], *upper[0]);
            else {  // a split (or a join): copies of the many loops at t_mid, their composite stitched to the one loop
                const bool split = lower.size() == 1;
                std::vector<std::vector<int>> copies;
                for (std::vector<int>* loop : split ? upper : lower) {
                    std::vector<int>& copy = copies.emplace_back();
                    for (const int v : *loop) copy.push_back(b.add(Eigen::Vector3d(b.xy(v).x(), b.xy(v).y(), t_mid), -1, true));
                    split ? strip(b, copy, *loop) : strip(b, *loop, copy);
                }
                std::vector<int> joined = composite(b, copies, t_mid);
                split ? strip(b, *lower[0], joined) : strip(b, joined, *upper[0]);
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
    mesh.diagonal = std::move(b.diagonal);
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
