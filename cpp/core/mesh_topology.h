#pragma once
/// Combinatorial checks of triangle meshes, in one place for every method that needs an oriented
/// 2-manifold (the spherical parameterization, the spherical overlay, hole filling).
#include <vector>

#include "core/types.h"

namespace shapeblend {

/// The directed edges of a triangle mesh grouped by their origin (a counting sort, no hashing).
/// Corner c = 3f + k of triangle f leaves vertex T(f, k) along the edge T(f, k) → T(f, k + 1);
/// the edges out of one vertex are ordered by destination (then corner).
/// T: #T×3 vertex indices, each in [0, vertex_count) (the caller checks).
class DirectedEdges {
public:
    DirectedEdges(const RowMatrixX3i& T, int vertex_count);

    /// The first corner (in corner order) whose edge runs a → b, or −1.
    int corner(int a, int b) const;
    /// How many corners' edges run a → b.
    int count(int a, int b) const;
    /// Destinations and corners of the edges leaving a: [begin(a), begin(a + 1)).
    int begin(int a) const { return first_[static_cast<std::size_t>(a)]; }
    int destination(int i) const { return to_[static_cast<std::size_t>(i)]; }
    int corner_at(int i) const { return corner_[static_cast<std::size_t>(i)]; }
    int vertex_count() const { return static_cast<int>(first_.size()) - 1; }

private:
    std::vector<int> first_, to_, corner_;
};

/// The first way in which a triangle mesh fails to be an oriented 2-manifold, checked in this
/// order: an edge with more than two triangles, an edge used twice in the same direction
/// (inconsistent orientation), a boundary edge (only when `closed` is asked for), a vertex whose
/// triangles form more than one fan (two cones touching at their tips, open or closed).
struct ManifoldDefect {
    enum class Kind { None, NonManifoldEdge, Misoriented, Boundary, NonManifoldVertex };
    Kind kind = Kind::None;
    int a = -1, b = -1;  ///< the directed edge a → b at fault (edge kinds), or the vertex a
    int triangle = -1;   ///< a triangle holding that edge (its second use for Misoriented), or one at vertex a
    int uses = 0;        ///< triangles on that edge (NonManifoldEdge), fans at that vertex (NonManifoldVertex)
    int count = 0;       ///< how many edges (vertices) have a defect of this kind
    explicit operator bool() const { return kind != Kind::None; }
};

/// T: #T×3, indices in [0, vertex_count), three distinct vertices per triangle (the caller checks).
/// Unreferenced vertices are no defect.
ManifoldDefect find_manifold_defect(const RowMatrixX3i& T, int vertex_count, bool closed);
ManifoldDefect find_manifold_defect(const RowMatrixX3i& T, const DirectedEdges& edges, bool closed);

/// Number of connected pieces of the triangles (vertices joined by edges; unreferenced vertices
/// are pieces of their own).
int connected_pieces(const RowMatrixX3i& T, int vertex_count);

}  // namespace shapeblend
