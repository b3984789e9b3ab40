#pragma once
/// Corner table and edge graph of a closed, oriented, manifold triangle mesh: the connectivity that the
/// correspondence engine (geodesics, the orbifold cut, the walks of the cross map) runs on.
#include <string>
#include <vector>

#include "core/types.h"

namespace shapeblend {

/// Corner c = 3 t + k is vertex T(t, k) of triangle t; its directed edge runs from T(t, k) to T(t, k + 1).
/// For a closed oriented manifold every directed edge has a twin running the other way.
struct CornerTable {
    int vertex_count = 0;
    int triangle_count = 0;
    std::vector<int> twin;           ///< #3T: the corner whose directed edge is the reverse of corner c's
    std::vector<int> vertex_corner;  ///< #V: one corner at each vertex

    static int next(int c) { return c % 3 == 2 ? c - 2 : c + 1; }
    static int prev(int c) { return c % 3 == 0 ? c + 2 : c - 1; }
    /// The next corner counter-clockwise around the same vertex (seen from outside).
    int around(int c) const { return twin[static_cast<std::size_t>(prev(c))]; }
};

/// Throws Unsupported (the message starts with `name`) unless T is a closed, edge- and vertex-manifold,
/// consistently oriented, connected genus-0 triangle mesh using every vertex; InvalidInput for NaN or indices out
/// of range. The project's one closed-genus-0 check (spherical parameterization's), called from here only.
/// V: #V×3, T: #T×3.
void require_closed_genus0(const RowMatrixX3d& V, const RowMatrixX3i& T, const std::string& name);

/// The corner table of T (#T×3 on #V vertices), which must be closed and oriented (require_closed_genus0).
CornerTable corner_table(const RowMatrixX3i& T, int vertex_count);

/// Undirected edge graph in compressed rows: the neighbours of v are targets[offsets[v] .. offsets[v + 1]),
/// in counter-clockwise order around v, with their Euclidean edge lengths.
struct EdgeGraph {
    std::vector<int> offsets;      ///< #V+1
    std::vector<int> targets;      ///< #2E
    std::vector<double> lengths;   ///< #2E, world units
    int vertex_count() const { return static_cast<int>(offsets.size()) - 1; }
};
EdgeGraph edge_graph(const RowMatrixX3d& V, const RowMatrixX3i& T, const CornerTable& topology);

/// +1 when the closed mesh is oriented outwards (positive signed volume), −1 when inwards.
int orientation_sign(const RowMatrixX3d& V, const RowMatrixX3i& T);

}  // namespace shapeblend
