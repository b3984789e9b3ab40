#include "core/mesh_topology.h"

#include "core/disjoint_sets.h"

namespace shapeblend {
namespace {

int next_corner(int c) { return c % 3 == 2 ? c - 2 : c + 1; }

}  // namespace

DirectedEdges::DirectedEdges(const RowMatrixX3i& T, int vertex_count)
    : first_(static_cast<std::size_t>(vertex_count) + 1, 0),
      to_(static_cast<std::size_t>(3 * T.rows())),
      corner_(static_cast<std::size_t>(3 * T.rows())) {
    const int m = static_cast<int>(T.rows());
    for (int f = 0; f < m; ++f)
        for (int k = 0; k < 3; ++k) ++first_[static_cast<std::size_t>(T(f, k)) + 1];
    for (int v = 0; v < vertex_count; ++v) first_[static_cast<std::size_t>(v) + 1] += first_[static_cast<std::size_t>(v)];
    std::vector<int> cursor(first_.begin(), first_.end() - 1);
    for (int f = 0; f < m; ++f)
        for (int k = 0; k < 3; ++k) {
            const int slot = cursor[static_cast<std::size_t>(T(f, k))]++;
            to_[static_cast<std::size_t>(slot)] = T(f, (k + 1) % 3);
            corner_[static_cast<std::size_t>(slot)] = 3 * f + k;
        }
    // By destination within each origin (insertion sort: a vertex has a handful of edges; stable, so
    // equal destinations keep their corner order).
    for (int v = 0; v < vertex_count; ++v)
        for (int i = first_[static_cast<std::size_t>(v)] + 1; i < first_[static_cast<std::size_t>(v) + 1]; ++i) {
            const int to = to_[static_cast<std::size_t>(i)], corner = corner_[static_cast<std::size_t>(i)];
            int j = i;
            for (; j > first_[static_cast<std::size_t>(v)] && to_[static_cast<std::size_t>(j) - 1] > to; --j) {
                to_[static_cast<std::size_t>(j)] = to_[static_cast<std::size_t>(j) - 1];
                corner_[static_cast<std::size_t>(j)] = corner_[static_cast<std::size_t>(j) - 1];
            }
            to_[static_cast<std::size_t>(j)] = to, corner_[static_cast<std::size_t>(j)] = corner;
        }
}

int DirectedEdges::corner(int a, int b) const {
    for (int i = begin(a); i < begin(a + 1); ++i)
        if (to_[static_cast<std::size_t>(i)] == b) return corner_[static_cast<std::size_t>(i)];
    return -1;
}

int DirectedEdges::count(int a, int b) const {
    int n = 0;
    for (int i = begin(a); i < begin(a + 1); ++i) n += to_[static_cast<std::size_t>(i)] == b;
    return n;
}

ManifoldDefect find_manifold_defect(const RowMatrixX3i& T, int vertex_count, bool closed) {
    return find_manifold_defect(T, DirectedEdges(T, vertex_count), closed);
}

ManifoldDefect find_manifold_defect(const RowMatrixX3i& T, const DirectedEdges& edges, bool closed) {
    const int corners = 3 * static_cast<int>(T.rows());
    const auto origin = [&](int c) { return T(c / 3, c % 3); };
    const auto end = [&](int c) { return T(c / 3, (c % 3 + 1) % 3); };
    // One pass per kind, in the order of the header; each reports its first corner and counts its edges.
    ManifoldDefect d;
    const auto note = [&](ManifoldDefect::Kind kind, int c, int uses) {
        if (d.kind == ManifoldDefect::Kind::None) d = {kind, origin(c), end(c), c / 3, uses, 0};
        ++d.count;
    };
    for (int c = 0; c < corners; ++c) {
        const int a = origin(c), b = end(c);
        const int uses = edges.count(a, b) + edges.count(b, a);
        const int back = edges.corner(b, a);
        const int first = back >= 0 && back < edges.corner(a, b) ? back : edges.corner(a, b);
        if (uses > 2 && c == first) note(ManifoldDefect::Kind::NonManifoldEdge, c, uses);
    }
    if (d) return d;
    for (int c = 0; c < corners; ++c) {
        const int a = origin(c), b = end(c);
        if (edges.count(a, b) > 1 && c != edges.corner(a, b)) note(ManifoldDefect::Kind::Misoriented, c, 2);
    }
    if (d) return d;
    if (closed) {
        for (int c = 0; c < corners; ++c)
            if (edges.corner(end(c), origin(c)) < 0) note(ManifoldDefect::Kind::Boundary, c, 1);
        if (d) return d;
    }
    // Fans: the corners at a vertex joined across its edges (corner c at v, the triangle on the other
    // side of v → w holds w → v, and its corner at v follows that one). A fan's representative is its
    // smallest corner, so a vertex has as many fans as it has corners that represent themselves.
    DisjointSets fans(static_cast<std::size_t>(corners));
    for (int c = 0; c < corners; ++c) {
        const int g = edges.corner(end(c), origin(c));
        if (g >= 0) fans.unite(c, next_corner(g));
    }
    std::vector<int> fan_count(static_cast<std::size_t>(edges.vertex_count()), 0), at(fan_count.size(), -1);
    for (int c = 0; c < corners; ++c)
        if (fans.find(c) == c) {
            ++fan_count[static_cast<std::size_t>(origin(c))];
            at[static_cast<std::size_t>(origin(c))] = c;  // the last fan's corner: one of a second fan
        }
    for (int v = 0; v < edges.vertex_count(); ++v)
        if (fan_count[static_cast<std::size_t>(v)] > 1) {
            if (!d) d = {ManifoldDefect::Kind::NonManifoldVertex, v, -1, at[static_cast<std::size_t>(v)] / 3,
                         fan_count[static_cast<std::size_t>(v)], 0};
            ++d.count;
        }
    return d;
}

int connected_pieces(const RowMatrixX3i& T, int vertex_count) {
    DisjointSets sets(static_cast<std::size_t>(vertex_count));
    int pieces = vertex_count;
    for (Eigen::Index f = 0; f < T.rows(); ++f)
        for (int k = 0; k < 2; ++k) pieces -= sets.unite(T(f, k), T(f, k + 1)) ? 1 : 0;
    return pieces;
}

}  // namespace shapeblend
