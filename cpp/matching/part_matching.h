#pragma once
/// Part matching by the Hausdorff distance with the greedy rule of seed 000 §4.
#include <limits>
#include <vector>

#include "core/spatial.h"
#include "core/types.h"

namespace shapeblend {

/// A part's point set for matching: #S×3 samples, their kd-tree and their extents along the 13
/// directions of a cube's axes and diagonals (a 26-DOP), for cheap lower bounds of dH.
struct PartPoints {
    static constexpr int kDirections = 13;
    RowMatrixX3d points;
    PointIndex index;
    Eigen::Matrix<double, kDirections, 1> lowest, highest;  ///< min / max of u·x over the points, per direction u
    explicit PartPoints(RowMatrixX3d samples);
};

constexpr double kInfinity = std::numeric_limits<double>::infinity();

/// Directed Hausdorff distance h(X, Y) = max_x min_y |x − y| (eq. 1). Stops early and
/// returns +inf once it is known to reach `bound`.
double directed_hausdorff(const PartPoints& X, const PartPoints& Y, double bound = kInfinity);

/// A lower bound of dH(X, Y): for any unit direction u, the point of X extreme along u lies at
/// least |max_X u·x − max_Y u·y| from every point of Y (or the reverse), likewise for the minima.
double hausdorff_lower_bound(const PartPoints& X, const PartPoints& Y);

/// Symmetric Hausdorff distance dH(X, Y) = max{h(X, Y), h(Y, X)} (eq. 2); +inf once it is
/// known to reach `bound`.
double hausdorff_distance(const PartPoints& X, const PartPoints& Y, double bound = kInfinity);

struct MatchingOptions {
    /// θ of §4, in units of the normalized shape size (ShapeFrame::size = 1). The paper
    /// gives no value; 0.25 matches corresponding parts of aircraft pairs (wing to wing, fin to
    /// fin) and leaves parts with no counterpart unmatched (see README, "Matching").
    double similarity_threshold = 0.25;
};

struct PartMatch {
    int source_part = -1, target_part = -1;
    double distance = 0.0;  ///< dH between the two parts
};

struct PartMatching {
    std::vector<PartMatch> pairs;       ///< in the order the greedy rule accepted them
    std::vector<int> target_of_source;  ///< #Ps: matched target part or -1 (one-to-null)
    std::vector<int> source_of_target;  ///< #Pt: matched source part or -1
};

/// Greedy matching of §4: repeatedly take the globally smallest remaining dH; if it is below θ
/// the pair matches and both parts leave the candidate set. Two one-part shapes always match.
/// Evaluated lazily: pairs wait in a queue keyed by their lower bound and pay for the exact dH
/// only when they reach the front, so pairs of parts matched earlier are never computed. The
/// result equals the eager greedy rule (ties broken by part ids).
PartMatching match_parts(const std::vector<PartPoints>& source, const std::vector<PartPoints>& target,
                         const MatchingOptions& options = {});

}  // namespace shapeblend
