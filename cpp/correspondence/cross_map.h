#pragma once
/// Point location in an orbifold layout, and the maps between two surfaces laid out on the same orbifold: a point
/// of A (its layout position) is found in B's layout under the group by a walk through B's triangles that crosses
/// the cut into the twin triangle with the cut's group element, so the walk runs in the universal cover (the plane
/// tiled by the images of the layout) and always ends in a triangle. Every decision is CGAL's exact orientation
/// predicate on double coordinates; the walk is the remembering stochastic walk (Devillers, Pion & Teillaud 2002,
/// "Walking in a triangulation", §3.4), which terminates on any triangulation.
#include <vector>

#include "correspondence/orbifold_tutte.h"

namespace shapeblend {

/// A point on a surface: a triangle and the barycentric weights of its three corners (in the triangle's corner
/// order of the caller's mesh), non-negative, summing to 1.
struct SurfacePoint {
    int triangle = -1;
    Vector3 barycentric = Vector3::Zero();
};

/// Where a planar point lies in a layout: the layout triangle (corner order of the layout), the barycentric weights,
/// and the group element that takes the point into that triangle's frame.
struct LayoutLocation {
    int triangle = -1;
    Vector3 barycentric = Vector3::Zero();
    OrbifoldTransform frame;
    int steps = 0;            ///< triangles the walk crossed
    bool fallback = false;    ///< the walk gave up (step limit) and the exhaustive search answered
};

/// Locates points in one layout. Holds a reference to the embedding, which must outlive it.
class OrbifoldLocator {
public:
    explicit OrbifoldLocator(const OrbifoldEmbedding& layout);

    /// The triangle containing frame(q) (in some image of the layout), walking from `start_triangle`; frame is the
    /// first guess of the group element (the walk corrects it). A point on an edge or a vertex goes to one of its
    /// triangles. Never fails: after 4·#T + 64 steps an exhaustive test of every triangle under the group's images
    /// answers (then the closest triangle if rounding left the point in none).
    LayoutLocation locate(const Point2& q, int start_triangle, OrbifoldTransform frame = {}) const;

private:
    LayoutLocation exhaustive(const Point2& q) const;
    const OrbifoldEmbedding& e_;
    Point2 lo_, hi_;  ///< the layout's bounding box
};

/// A map from the vertices of one surface onto another.
struct VertexMap {
    std::vector<int> triangle;           ///< #V: triangle of the other surface (its input triangle order)
    RowMatrixX3d barycentric;            ///< #V×3: weights of that triangle's corners (its input corner order)
    std::vector<OrbifoldTransform> frame;  ///< #V: group element from this vertex's layout position to that triangle's frame
    std::vector<int> layout_triangle;    ///< #V: the same triangle in the other layout's corner order (for walks)
    int fallbacks = 0;                   ///< locations answered by the exhaustive search (0 in practice)
    double mean_steps = 0.0;             ///< mean walk length per vertex
};

/// Maps every vertex of `from` into `to` (both layouts on the same orbifold: the same cones at the same points):
/// breadth-first over `from`'s edges, each vertex's walk starting in the triangle where its parent landed.
VertexMap map_vertices(const OrbifoldEmbedding& from, const OrbifoldEmbedding& to);

/// Maps a point of `from` (a triangle and barycentric weights in the caller's corner order) into `to`, starting
/// the walk where the vertex map put the triangle's first corner.
SurfacePoint map_point(const OrbifoldEmbedding& from, const OrbifoldEmbedding& to, const VertexMap& vertex_map,
                       const OrbifoldLocator& locator, const SurfacePoint& point);

/// 3D positions of surface points: #P×3 from V (#V×3) and the caller's triangles T (#T×3).
RowMatrixX3d surface_positions(const RowMatrixX3d& V, const RowMatrixX3i& T, const std::vector<int>& triangle,
                               const RowMatrixX3d& barycentric);

}  // namespace shapeblend
