#pragma once
/// What a mesh state looks like, for the quality benchmark of issue 12 item 5 (and issue 13 item 3):
/// self-intersections, visible area and diagonal, disconnected clusters, the normalized frame, and the
/// Hausdorff distance between two states. A state is a key of a MorphSequence or an input shape.
#include <cstdint>
#include <span>
#include <vector>

#include "core/types.h"

namespace shapeblend {

/// Options of measure_state.
struct StateQualityOptions {
    /// Pieces closer than this fraction of the visible bounding-box diagonal count as one cluster
    /// (issue 12 item 2: 1 %).
    double cluster_distance = 0.01;
};

/// The measurements of one state. "Visible" triangles are those of positive area (CGAL's exact
/// collinearity predicate), so parts collapsed to a point, a line or zero area are left out of everything
/// below. Pieces are connected through shared vertex indices: parts that only touch stay apart.
struct StateQuality {
    int triangles = 0;               ///< #T given
    int visible_triangles = 0;       ///< of positive area
    int intersecting_triangles = 0;  ///< visible triangles that cut another triangle of their piece
    double self_intersection = 0.0;  ///< intersecting / visible triangles (0 without visible ones)
    double area = 0.0;               ///< A: total area of the visible triangles
    double diagonal = 0.0;           ///< d: bounding-box diagonal of the visible triangles' corners
    int pieces = 0;                  ///< connected pieces of visible triangles (sharing vertex indices)
    int clusters = 0;                ///< pieces with those within cluster_distance·d of each other united
    Vector3 centre = Vector3::Zero();  ///< area-weighted centroid of the visible surface
    /// 2 × the largest distance of a visible corner from `centre`: the engine's size (surface_extent, ShapeFrame::size,
    /// seed 000 §3), rotation invariant.
    double size = 0.0;
    std::vector<std::uint8_t> intersecting;  ///< #T: 1 for a triangle counted in intersecting_triangles
    std::vector<int> cluster;                ///< #T: cluster of each visible triangle 0..clusters-1, -1 if not visible
};

/// Measures one state.
/// - vertices: #V×3 (finite); triangles: #T×3 rows into vertices (polygons fan-triangulated by the caller);
/// - labels: #T labels or empty: two triangles are in one piece only when they are connected through
///   shared vertices *and* carry the same label (empty: connectivity alone).
/// Self-intersection (CGAL box_intersection_d, then exact predicates): two triangles of one piece
/// (vertices at the same position count as shared, so a seam of copied vertices does not cut)
/// intersect when they share no vertex and meet (CGAL::do_intersect); sharing one vertex, when the edge
/// opposite it in either meets the other; sharing an edge, when they are coplanar and fold onto each
/// other (as CGAL::Polygon_mesh_processing::self_intersections decides); copies of one triangle (the same
/// three vertices) coincide rather than cut and are not counted.
/// Clusters: pieces whose bounding boxes come within the distance are tested with CGAL's exact-predicate
/// triangle-triangle distance on the triangles near each other (box_intersection_d), and united.
/// \throws InvalidInput for a non-finite vertex, an index out of range or labels of the wrong length.
StateQuality measure_state(const RowMatrixX3d& vertices, const RowMatrixX3i& triangles, std::span<const int> labels,
                           const StateQualityOptions& options = {});

/// Options of hausdorff_distance.
struct HausdorffOptions {
    int samples = 5000;         ///< area-weighted surface samples of each side, besides its corners
    int max_corners = 200000;   ///< corners (vertices of visible triangles) used per side; more are subsampled
    std::uint64_t seed = 0;     ///< of the samples and the subsampling
};

/// Symmetric Hausdorff distance between the visible surfaces of two states (world units), approximated
/// from below as Metro does: the largest distance of a point of either side (its corners and area-weighted
/// samples) to the other side's triangles (CGAL AABB tree). +infinity when exactly one side has no
/// visible triangle, 0 when neither has.
double hausdorff_distance(const RowMatrixX3d& vertices_a, const RowMatrixX3i& triangles_a,
                          const RowMatrixX3d& vertices_b, const RowMatrixX3i& triangles_b,
                          const HausdorffOptions& options = {});

}  // namespace shapeblend
