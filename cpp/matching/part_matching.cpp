#include "matching/part_matching.h"

#include <algorithm>
#include <cmath>
#include <queue>
#include <tuple>

#include "core/disjoint_sets.h"

namespace shapeblend {

namespace {

/// The 13 directions of a cube's face normals, edge diagonals and vertex diagonals (unit length).
Eigen::Matrix<double, 3, PartPoints::kDirections> dop_directions() {
    Eigen::Matrix<double, 3, PartPoints::kDirections> u;
    u << 1, 0, 0, 1, 1, 0, 0, 1, 1, 1, 1, 1, 1,  //
        0, 1, 0, 1, -1, 1, 1, 0, 0, 1, 1, -1, -1,  //
        0, 0, 1, 0, 0, 1, -1, 1, -1, 1, -1, 1, -1;
    u.colwise().normalize();
    return u;
}

}  // namespace

PartPoints::PartPoints(RowMatrixX3d samples) : points(std::move(samples)), index(points) {
    static const auto directions = dop_directions();
    lowest.setZero(), highest.setZero();
    if (points.rows() == 0) return;
    const Eigen::Matrix<double, Eigen::Dynamic, kDirections> along = points * directions;
    lowest = along.colwise().minCoeff().transpose();
    highest = along.colwise().maxCoeff().transpose();
}

double hausdorff_lower_bound(const PartPoints& X, const PartPoints& Y) {
    return std::max((X.lowest - Y.lowest).cwiseAbs().maxCoeff(), (X.highest - Y.highest).cwiseAbs().maxCoeff());
}

double directed_hausdorff(const PartPoints& X, const PartPoints& Y, double bound) {
    if (Y.points.rows() == 0) return X.points.rows() ? kInfinity : 0.0;
    // Early break (Taha & Hanbury 2015): a point with a neighbour closer than the current maximum
    // cannot raise it, and the yes/no query is cheaper than the nearest-neighbour one.
    const double bound2 = bound * bound;
    double worst2 = 0.0;
    for (Eigen::Index i = 0; i < X.points.rows(); ++i) {
        if (worst2 > 0.0 && Y.index.any_within(X.points.row(i), std::sqrt(worst2))) continue;
        const double d2 = Y.index.nearest(X.points.row(i)).squared_distance;
        if (d2 >= bound2) return kInfinity;
        worst2 = std::max(worst2, d2);
    }
    return std::sqrt(worst2);
}

double hausdorff_distance(const PartPoints& X, const PartPoints& Y, double bound) {
    if (hausdorff_lower_bound(X, Y) >= bound) return kInfinity;
    const double forward = directed_hausdorff(X, Y, bound);
    if (forward >= bound) return kInfinity;
    return std::max(forward, directed_hausdorff(Y, X, bound));
}

PartMatching match_parts(const std::vector<PartPoints>& source, const std::vector<PartPoints>& target,
                         const MatchingOptions& options) {
    PartMatching result;
    result.target_of_source.assign(source.size(), -1);
    result.source_of_target.assign(target.size(), -1);
    if (source.size() == 1 && target.size() == 1) {  // a one-part shape always matches a one-part shape
        result.pairs.push_back({0, 0, hausdorff_distance(source[0], target[0])});
        result.target_of_source[0] = result.source_of_target[0] = 0;
        return result;
    }
    // (key, exact?, source, target): smallest key first, then smaller part ids (the eager rule's
    // tie break, so a bound of a smaller pair is resolved before an equal exact key is accepted),
    // then exact before bound.
    using Item = std::tuple<double, bool, int, int>;
    const auto later = [](const Item& a, const Item& b) {
        return std::make_tuple(std::get<0>(a), std::get<2>(a), std::get<3>(a), !std::get<1>(a)) >
               std::make_tuple(std::get<0>(b), std::get<2>(b), std::get<3>(b), !std::get<1>(b));
    };
    std::priority_queue<Item, std::vector<Item>, decltype(later)> queue(later);
    const double theta = options.similarity_threshold;
    for (std::size_t s = 0; s < source.size(); ++s)
        for (std::size_t t = 0; t < target.size(); ++t) {
            const double bound = hausdorff_lower_bound(source[s], target[t]);
            if (bound < theta) queue.emplace(bound, false, static_cast<int>(s), static_cast<int>(t));
        }
    while (!queue.empty()) {
        const auto [key, exact, s, t] = queue.top();
        queue.pop();
        if (result.target_of_source[s] >= 0 || result.source_of_target[t] >= 0) continue;
        if (!exact) {
            const double d = hausdorff_distance(source[s], target[t], theta);
            if (d < theta) queue.emplace(d, true, s, t);
            continue;
        }
        result.target_of_source[s] = t;
        result.source_of_target[t] = s;
        result.pairs.push_back({s, t, key});
    }
    return result;
}

void index_groups(PartMatching& matching, std::size_t source_count, std::size_t target_count) {
    matching.group_of_source.assign(source_count, -1);
    matching.group_of_target.assign(target_count, -1);
    matching.target_of_source.assign(source_count, -1);
    matching.source_of_target.assign(target_count, -1);
    matching.pairs.clear();
    for (std::size_t g = 0; g < matching.groups.size(); ++g) {
        const PartGroup& group = matching.groups[g];
        for (const int s : group.source) matching.group_of_source[static_cast<std::size_t>(s)] = static_cast<int>(g);
        for (const int t : group.target) matching.group_of_target[static_cast<std::size_t>(t)] = static_cast<int>(g);
        if (group.source.size() == 1 && group.target.size() == 1) {
            const int s = group.source[0], t = group.target[0];
            matching.target_of_source[static_cast<std::size_t>(s)] = t;
            matching.source_of_target[static_cast<std::size_t>(t)] = s;
            matching.pairs.push_back({s, t, group.cost});
        }
    }
}

PartPoints union_points(const std::vector<PartPoints>& parts, const std::vector<int>& ids) {
    Eigen::Index rows = 0;
    for (const int id : ids) rows += parts[static_cast<std::size_t>(id)].points.rows();
    RowMatrixX3d points(rows, 3);
    rows = 0;
    for (const int id : ids) {
        const RowMatrixX3d& part = parts[static_cast<std::size_t>(id)].points;
        points.middleRows(rows, part.rows()) = part;
        rows += part.rows();
    }
    return PartPoints(std::move(points));
}

double coverage(const PartPoints& X, const PartPoints& Y, double distance) {
    if (X.points.rows() == 0) return 0.0;
    Eigen::Index covered = 0;
    for (Eigen::Index i = 0; i < X.points.rows(); ++i) covered += Y.index.any_within(X.points.row(i), distance) ? 1 : 0;
    return static_cast<double>(covered) / static_cast<double>(X.points.rows());
}

namespace {

/// Whether two parts' 26-DOPs, grown by `distance`, overlap: otherwise no sample of one lies within
/// `distance` of the other.
bool near_enough(const PartPoints& X, const PartPoints& Y, double distance) {
    return ((X.lowest.array() - distance <= Y.highest.array()) && (Y.lowest.array() - distance <= X.highest.array())).all();
}

/// A group replaces one-to-one pairs only where its cost is below this share of their largest dH.
constexpr double kGroupGain = 0.75;

PartMatching as_groups(const PartMatching& pairs) {
    PartMatching result;
    for (const PartMatch& p : pairs.pairs) result.groups.push_back({{p.source_part}, {p.target_part}, p.distance});
    return result;
}

}  // namespace

PartMatching match_part_groups(const std::vector<PartPoints>& source, const std::vector<PartPoints>& target,
                               const MatchingOptions& options) {
    const std::size_t S = source.size(), T = target.size();
    const double theta = options.similarity_threshold;
    PartMatching result;
    if (!options.explicit_groups.empty()) {
        for (PartGroup group : options.explicit_groups) {
            group.cost = hausdorff_distance(union_points(source, group.source), union_points(target, group.target));
            result.groups.push_back(std::move(group));
        }
        index_groups(result, S, T);
        return result;
    }
    const PartMatching one_to_one = match_parts(source, target, options);
    result = as_groups(one_to_one);
    if (options.rule == MatchingRule::OneToOne || S + T < 3) {
        index_groups(result, S, T);
        return result;
    }
    // The coverage graph over S + T nodes (targets numbered after the sources): the one-to-one pairs, and
    // an edge x–y where x lies over y (coverage(x, y) ≥ coverage_share) and one of them has no pair.
    const double distance = options.coverage_distance * theta;
    DisjointSets components(S + T);
    std::vector<int> lying_over(S + T, 0);  // per part without a pair: the parts without a pair lying over it
    for (const PartMatch& p : one_to_one.pairs) components.unite(p.source_part, static_cast<int>(S) + p.target_part);
    for (std::size_t s = 0; s < S; ++s)
        for (std::size_t t = 0; t < T; ++t) {
            const bool s_free = one_to_one.target_of_source[s] < 0, t_free = one_to_one.source_of_target[t] < 0;
            if (!(s_free || t_free) || !near_enough(source[s], target[t], distance)) continue;
            const bool t_over_s = coverage(target[t], source[s], distance) >= options.coverage_share;
            const bool s_over_t = coverage(source[s], target[t], distance) >= options.coverage_share;
            if (!t_over_s && !s_over_t) continue;
            components.unite(static_cast<int>(s), static_cast<int>(S + t));
            if (t_over_s && s_free && t_free) ++lying_over[s];
            if (s_over_t && t_free && s_free) ++lying_over[S + t];
        }
    std::vector<std::vector<int>> members(S + T);
    for (std::size_t n = 0; n < S + T; ++n) members[static_cast<std::size_t>(components.find(static_cast<int>(n)))].push_back(static_cast<int>(n));
    std::vector<PartGroup> accepted;
    std::vector<char> dropped(result.groups.size(), 0);
    for (const auto& nodes : members) {
        if (nodes.size() < 3) continue;
        PartGroup group;
        bool anchor = false;
        for (const int n : nodes) {
            (n < static_cast<int>(S) ? group.source : group.target).push_back(n < static_cast<int>(S) ? n : n - static_cast<int>(S));
            anchor = anchor || lying_over[static_cast<std::size_t>(n)] >= 2;
        }
        if (group.source.empty() || group.target.empty()) continue;
        // The one-to-one alternative on the component: θ where a part without a pair has two or more parts
        // without a pair lying over it (it blends with nothing, though a group covers it), else kGroupGain × its
        // pairs' largest dH: a group must cover clearly better than the pairs it replaces (so a target-only engine
        // lying on a matched wing stays one-to-null, as §4 has it).
        double alternative = anchor ? theta : 0.0;
        std::vector<int> touching;
        for (std::size_t g = 0; g < result.groups.size(); ++g) {
            const PartGroup& pair = result.groups[g];
            if (std::binary_search(group.source.begin(), group.source.end(), pair.source[0])) {
                touching.push_back(static_cast<int>(g));
                alternative = std::max(alternative, kGroupGain * pair.cost);
            }
        }
        const double bound = std::min(theta, alternative);
        group.cost = hausdorff_distance(union_points(source, group.source), union_points(target, group.target), bound);
        if (!(group.cost < bound)) continue;
        for (const int g : touching) dropped[static_cast<std::size_t>(g)] = 1;
        accepted.push_back(std::move(group));
    }
    std::vector<PartGroup> kept;
    for (std::size_t g = 0; g < result.groups.size(); ++g)
        if (!dropped[g]) kept.push_back(std::move(result.groups[g]));
    std::sort(accepted.begin(), accepted.end(), [](const PartGroup& a, const PartGroup& b) { return a.cost < b.cost; });
    kept.insert(kept.end(), accepted.begin(), accepted.end());
    result.groups = std::move(kept);
    index_groups(result, S, T);
    return result;
}

}  // namespace shapeblend
