#pragma once
/// Automatic features of a closed surface: its extremities (tips of limbs, head, tail) as the local maxima of
/// the average geodesic distance (AGD; Hilaga et al. 2001, Zhang et al. 2005 "feature points"), topped up by
/// farthest-point samples so that every shape has at least the four features the orbifold embedding needs as
/// cones (wings, fuselages and blobs have fewer extremities).
#include <vector>

#include "correspondence/geodesics.h"

namespace shapeblend {

/// Options of find_extremities (the defaults were measured on CGAL's organic models: cow 8 features, camel 7,
/// man 5, hand 6).
struct ExtremityOptions {
    int agd_sources = 16;        ///< farthest-point sources whose distance fields are averaged into the AGD (24 found
                                 ///< the same extremities on 9 of 11 of CGAL's organic models, at 1.5× the cost)
    double radius = 0.12;        ///< a feature is the AGD maximum within this geodesic radius, as a fraction of 2·max AGD
    double min_prominence = 0.06;  ///< ... whose AGD exceeds the ball's mean by this fraction of the radius (measured:
                                   ///< every extremity of CGAL's organic models ≥ 0.099, an ellipsoid's tips 0.083, the
                                   ///< spurious maxima on its sides ≤ 0.045)
    int minimum_features = 4;    ///< farthest-point top-up to at least this many features (the four cones)
};

/// The features of one surface, ordered by decreasing AGD (the extremities first, then the top-up samples).
struct Extremities {
    std::vector<int> vertices;       ///< #F feature vertex ids
    std::vector<double> protrusion;  ///< #F: AGD(v) / max AGD, in (0, 1]: 1 at the most protruding tip
    std::vector<char> top_up;        ///< #F: 1 for farthest-point samples that are not AGD maxima
    std::vector<double> agd;         ///< #V: the average geodesic distance of every vertex (world units)
    double max_agd = 0.0;
};

/// AGD(v) = mean of the edge-graph distances from `agd_sources` farthest-point samples, each weighted by the area of
/// its geodesic Voronoi cell (with equal weights the 24 samples made the two tips of an ellipsoid differ by 5 % and
/// added a spurious maximum on its side); a vertex is an extremity when no vertex within geodesic distance
/// radius·2·max AGD has a larger AGD (ties broken by the lower vertex id, so the result is deterministic) and its
/// prominence, (AGD − the ball's mean AGD) / that distance, is at least min_prominence. Fewer than
/// `minimum_features` extremities: the vertex farthest from the features so far is added until there are enough
/// (the mesh has at least 4 vertices); the fourth is the one, among the vertices at least half that far, that spans
/// the largest tetrahedron with the first three, so that four features of a blob (an ellipsoid: two tips, then two
/// points of its equator) do not lie in one plane.
/// V: #V×3; T: #T×3; graph: edge_graph of the mesh.
Extremities find_extremities(const RowMatrixX3d& V, const RowMatrixX3i& T, const EdgeGraph& graph,
                             const ExtremityOptions& options = {});

}  // namespace shapeblend
