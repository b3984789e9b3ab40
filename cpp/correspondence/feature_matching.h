#pragma once
/// Matching the features of two surfaces: the user's landmarks first (always kept), then the automatic
/// features by a minimum-cost assignment (the Hungarian method, Kuhn 1955 / Munkres 1957) on their positions in a
/// common normalized frame, cheapest pairs first, below a threshold but at least the four cones.
#include <array>
#include <utility>
#include <vector>

#include "core/types.h"

namespace shapeblend {

/// Minimum-cost assignment of the rows of `cost` (#R×#C, finite) to distinct columns (all rows when
/// #R ≤ #C, else all columns): result[r] = the column of row r, or −1 for an unassigned row.
std::vector<int> minimum_cost_assignment(const Eigen::MatrixXd& cost);

/// A pair of corresponding vertices, one on each surface.
struct FeaturePair {
    int a = -1, b = -1;      ///< vertex ids on A and on B
    double cost = 0.0;       ///< the matching cost (0 for landmarks)
    bool landmark = false;   ///< given by the user
};

/// Options of match_features.
struct FeatureMatchingOptions {
    double threshold = 0.2;        ///< keep automatic pairs cheaper than this (distance in units of the diagonal);
                                   ///< forcing every pair matched a cow's ear to a camel's hump
    int minimum_pairs = 4;         ///< ... but at least this many pairs in all (the orbifold's four cones)
    double protrusion_weight = 0.0;  ///< cost += weight · |protrusion_a − protrusion_b| (extremities.h)
    double landmark_exclusion = 0.05;  ///< automatic features closer than this (× diagonal) to a landmark are dropped
};

/// Features of one surface in the common frame.
struct FeatureSet {
    std::vector<int> vertices;       ///< #F vertex ids
    RowMatrixX3d positions;          ///< #F×3, normalized (normalized_positions)
    std::vector<double> protrusion;  ///< #F, in (0, 1]
};

/// Positions in the common frame of a surface: centred on the area centroid, divided by the bounding-box
/// diagonal; the caller's orientation is kept (both shapes are expected upright in the same frame).
/// V: #V×3, T: #T×3 -> #V×3.
RowMatrixX3d normalized_positions(const RowMatrixX3d& V, const RowMatrixX3i& T);

/// Landmark pairs (as given, cost 0) followed by the automatic pairs of a minimum-cost assignment between the
/// features of A and B that are not near a landmark, sorted by cost; an automatic pair is kept while its cost is
/// below `threshold` or while there are fewer than `minimum_pairs` pairs. normalized_a/b: #V×3 from
/// normalized_positions (for the landmark exclusion).
std::vector<FeaturePair> match_features(const FeatureSet& a, const FeatureSet& b,
                                        const std::vector<std::pair<int, int>>& landmarks,
                                        const RowMatrixX3d& normalized_a, const RowMatrixX3d& normalized_b,
                                        const FeatureMatchingOptions& options = {});

/// Candidate cone sets, best first, at most `count`: the 4-subsets of `pairs` ranked by min(volume of the
/// tetrahedron of their A points, of their B points) (normalized positions), or, when every four lie in a plane on
/// one side, the largest sum of distances; each put in the cyclic order with the shortest closed tour c1 c2 c3 c4 (A and B summed), which
/// becomes the square (0,0), (1,0), (1,1), (0,1) (the map does not depend on that order: Tutte's equations are
/// affine invariant and GL(2, ℤ) permutes the cones). \returns indices into pairs, four per set.
/// \throws Unsupported for fewer than 4 pairs on distinct vertices.
std::vector<std::array<int, 4>> ranked_cone_sets(const std::vector<FeaturePair>& pairs, const RowMatrixX3d& normalized_a,
                                                 const RowMatrixX3d& normalized_b, int count);

}  // namespace shapeblend
