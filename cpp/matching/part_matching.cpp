#include "matching/part_matching.h"

#include <algorithm>
#include <cmath>
#include <queue>
#include <tuple>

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

}  // namespace shapeblend
