#include "contour/loop_pairing.h"

#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Polygon_2_algorithms.h>

#include <algorithm>
#include <limits>
#include <set>
#include <string>

#include "core/errors.h"

namespace shapeblend {
namespace {

using Kernel = CGAL::Exact_predicates_inexact_constructions_kernel;
using Point2 = Kernel::Point_2;

std::vector<Point2> points_of(const Contour& loop) {
    std::vector<Point2> p;
    for (Eigen::Index i = 0; i < loop.rows(); ++i) p.emplace_back(loop(i, 0), loop(i, 1));
    return p;
}

bool any_inside(const std::vector<Point2>& points, const std::vector<Point2>& polygon) {
    for (const Point2& p : points)
        if (CGAL::bounded_side_2(polygon.begin(), polygon.end(), p, Kernel()) == CGAL::ON_BOUNDED_SIDE) return true;
    return false;
}

double closest_vertex_distance(const Contour& a, const Contour& b) {
    double best = std::numeric_limits<double>::infinity();
    for (Eigen::Index i = 0; i < a.rows(); ++i)
        best = std::min(best, (b.rowwise() - a.row(i)).rowwise().squaredNorm().minCoeff());
    return best;
}

}  // namespace

std::vector<LoopPair> pair_loops(const std::vector<Contour>& lower, const std::vector<Contour>& upper) {
    const std::vector<int> depth_a = nesting_depths(lower), depth_b = nesting_depths(upper);
    std::vector<std::vector<Point2>> pa, pb;
    for (const Contour& c : lower) pa.push_back(points_of(c));
    for (const Contour& c : upper) pb.push_back(points_of(c));
    std::vector<LoopPair> pairs;
    std::vector<bool> paired_a(lower.size(), false), paired_b(upper.size(), false);
    for (std::size_t a = 0; a < lower.size(); ++a)
        for (std::size_t b = 0; b < upper.size(); ++b)
            if (depth_a[a] % 2 == depth_b[b] % 2 && (any_inside(pa[a], pb[b]) || any_inside(pb[b], pa[a]))) {
                pairs.push_back({static_cast<int>(a), static_cast<int>(b)});
                paired_a[a] = paired_b[b] = true;
            }
    // Closest-vertex pairing among the loops left over on both sides (mutual nearest loops).
    const auto nearest = [](const std::vector<Contour>& from, int i, const std::vector<Contour>& to,
                            const std::vector<int>& depth_to, int parity, const std::vector<bool>& taken) {
        int best = -1;
        double best_d = std::numeric_limits<double>::infinity();
        for (std::size_t j = 0; j < to.size(); ++j) {
            if (taken[j] || depth_to[j] % 2 != parity) continue;
            const double d = closest_vertex_distance(from[i], to[j]);
            if (d < best_d) best_d = d, best = static_cast<int>(j);
        }
        return best;
    };
    for (std::size_t a = 0; a < lower.size(); ++a) {
        if (paired_a[a]) continue;
        const int b = nearest(lower, static_cast<int>(a), upper, depth_b, depth_a[a] % 2, paired_b);
        if (b < 0) continue;
        if (nearest(upper, b, lower, depth_a, depth_b[b] % 2, paired_a) != static_cast<int>(a)) continue;
        pairs.push_back({static_cast<int>(a), b});
        paired_a[a] = paired_b[b] = true;
    }
    std::sort(pairs.begin(), pairs.end());
    return pairs;
}

std::vector<LoopGroup> group_loops(int lower_count, int upper_count, const std::vector<LoopPair>& pairs, int span) {
    const std::string between = "between keys " + std::to_string(span) + " and " + std::to_string(span + 1);
    // Union-find over lower loops 0..p-1 and upper loops p..p+q-1.
    std::vector<int> parent(static_cast<std::size_t>(lower_count + upper_count));
    for (std::size_t i = 0; i < parent.size(); ++i) parent[i] = static_cast<int>(i);
    const auto find = [&](int x) {
        while (parent[x] != x) x = parent[x] = parent[parent[x]];
        return x;
    };
    std::set<LoopPair> seen;
    for (const LoopPair& p : pairs) {
        if (p[0] < 0 || p[0] >= lower_count || p[1] < 0 || p[1] >= upper_count)
            throw InvalidInput("loop pair (" + std::to_string(p[0]) + ", " + std::to_string(p[1]) + ") " + between +
                               " is out of range: the keys have " + std::to_string(lower_count) + " and " +
                               std::to_string(upper_count) + " loops");
        if (!seen.insert(p).second)
            throw InvalidInput("loop pair (" + std::to_string(p[0]) + ", " + std::to_string(p[1]) + ") " + between +
                               " is given twice");
        parent[find(p[0])] = find(lower_count + p[1]);
    }
    std::vector<int> group_of(parent.size(), -1);
    std::vector<LoopGroup> groups;
    for (int i = 0; i < lower_count + upper_count; ++i) {
        const int r = find(i);
        if (group_of[r] < 0) group_of[r] = static_cast<int>(groups.size()), groups.emplace_back();
        LoopGroup& g = groups[group_of[r]];
        (i < lower_count ? g.lower : g.upper).push_back(i < lower_count ? i : i - lower_count);
    }
    for (const LoopGroup& g : groups)
        if (g.lower.size() >= 2 && g.upper.size() >= 2)
            throw Unsupported("loops " + between + " both split and join (" + std::to_string(g.lower.size()) +
                              " loops related to " + std::to_string(g.upper.size()) +
                              "); insert a topological key-shape between them (§2.1) or give loop_pairs so that each "
                              "loop joins or splits at most once per span");
    return groups;
}

}  // namespace shapeblend
