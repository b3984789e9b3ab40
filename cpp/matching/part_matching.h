#pragma once
/// Part matching by the Hausdorff distance: the greedy one-to-one rule of seed 000 §4, and groups of
/// parts across granularity (issue 12 item 1: a part against several parts of the other model).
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

/// Which correspondence the matching returns: seed 000 §4's one-to-one pairs, or groups of parts
/// where a group covers the other side better than the one-to-one pairs do (match_part_groups).
enum class MatchingRule { OneToOne, Groups };

/// A correspondence of part sets: source part ids ↔ target part ids (each ascending), and its cost, the
/// symmetric Hausdorff distance dH(∪ source, ∪ target) of the unions' samples (eq. 1–2 on unions).
struct PartGroup {
    std::vector<int> source, target;
    double cost = 0.0;
};

struct MatchingOptions {
    /// θ of §4, in units of the normalized shape size (ShapeFrame::size = 1). The paper
    /// gives no value; 0.25 matches corresponding parts of aircraft pairs (wing to wing, fin to
    /// fin) and leaves parts with no counterpart unmatched (see README, "Matching").
    double similarity_threshold = 0.25;
    MatchingRule rule = MatchingRule::Groups;
    /// The coverage graph's edge: at least this share of one part's samples lies within
    /// coverage_distance (a fraction of θ) of the other part's samples.
    double coverage_share = 0.5;
    double coverage_distance = 0.5;
    /// Explicit correspondence (part ids): when not empty it replaces the automatic rule; parts it does not
    /// name stay unmatched. Each group's cost is computed.
    std::vector<PartGroup> explicit_groups;
};

struct PartMatch {
    int source_part = -1, target_part = -1;
    double distance = 0.0;  ///< dH between the two parts
};

struct PartMatching {
    /// The correspondence every method uses: one-to-one pairs as groups of one part each, in the order
    /// they were accepted (greedy pairs first, then accepted groups by ascending cost).
    std::vector<PartGroup> groups;
    std::vector<int> group_of_source;   ///< #Ps: index into groups or -1 (one-to-null)
    std::vector<int> group_of_target;   ///< #Pt: index into groups or -1
    /// The groups of one part on each side (the §4 pairs) and their index: what the methods that need a
    /// single part on each side (spherical, smooth) read.
    std::vector<PartMatch> pairs;
    std::vector<int> target_of_source;  ///< #Ps: target part of a one-to-one group or -1
    std::vector<int> source_of_target;  ///< #Pt: source part of a one-to-one group or -1
};

/// Fills group_of_*, pairs, target_of_source and source_of_target from `groups` (#Ps, #Pt parts).
void index_groups(PartMatching& matching, std::size_t source_count, std::size_t target_count);

/// The part samples of a union of parts (ids into `parts`), as one PartPoints.
PartPoints union_points(const std::vector<PartPoints>& parts, const std::vector<int>& ids);

/// Share of X's points that have a point of Y within `distance` (0 for an empty X).
double coverage(const PartPoints& X, const PartPoints& Y, double distance);

/// Greedy matching of §4: repeatedly take the globally smallest remaining dH; if it is below θ
/// the pair matches and both parts leave the candidate set. Two one-part shapes always match.
/// Evaluated lazily: pairs wait in a queue keyed by their lower bound and pay for the exact dH
/// only when they reach the front, so pairs of parts matched earlier are never computed. The
/// result equals the eager greedy rule (ties broken by part ids).
PartMatching match_parts(const std::vector<PartPoints>& source, const std::vector<PartPoints>& target,
                         const MatchingOptions& options = {});

/// The correspondence of `options.rule` (or `options.explicit_groups`, their costs computed).
/// Groups (issue 12 item 1): the one-to-one pairs of match_parts first; then the coverage graph joins
/// the pairs' parts and, where x lies over y (coverage(x, y) ≥ coverage_share at coverage_distance·θ)
/// and one of them has no pair, x and y; its connected components of three or more parts are the
/// proposed groups. A component becomes one group where its cost dH(∪S, ∪T) is below θ and below the
/// one-to-one alternative on it: θ where a part without a pair has two or more parts of the other side
/// without a pair lying over it (it is split there; left alone they do not blend), else 3/4 of the largest dH of its
/// pairs (a group must cover clearly better than the pairs it replaces).
PartMatching match_part_groups(const std::vector<PartPoints>& source, const std::vector<PartPoints>& target,
                               const MatchingOptions& options = {});

}  // namespace shapeblend
