// Hausdorff distances (seed 000 eq. 1-2), their lower bound and early exit, and the greedy part
// matching of §4 (matching/part_matching.h), against brute force.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>
#include <tuple>
#include <vector>

#include "matching/part_matching.h"
#include "generators.h"

namespace shapeblend {
namespace {

/// h(X, Y) of eq. 1 by brute force.
double brute_directed(const RowMatrixX3d& X, const RowMatrixX3d& Y) {
    double worst = 0.0;
    for (Eigen::Index i = 0; i < X.rows(); ++i)
        worst = std::max(worst, std::sqrt((Y.rowwise() - X.row(i)).rowwise().squaredNorm().minCoeff()));
    return worst;
}
/// dH(X, Y) of eq. 2 by brute force.
double brute_hausdorff(const RowMatrixX3d& X, const RowMatrixX3d& Y) {
    return std::max(brute_directed(X, Y), brute_directed(Y, X));
}

/// A cluster of n points around `centre` with radius r (uniform in a cube).
RowMatrixX3d cluster(int n, const Vector3& centre, double r, std::uint64_t seed) {
    return test::random_points(n, seed, r, centre);
}

RowMatrixX3d points(std::initializer_list<Vector3> list) {
    RowMatrixX3d P(static_cast<Eigen::Index>(list.size()), 3);
    Eigen::Index i = 0;
    for (const Vector3& p : list) P.row(i++) = p.transpose();
    return P;
}

MatchingOptions with_threshold(double theta) {
    MatchingOptions options;
    options.similarity_threshold = theta;
    return options;
}

std::vector<PartPoints> parts_of(const std::vector<RowMatrixX3d>& sets) {
    std::vector<PartPoints> parts;
    parts.reserve(sets.size());
    for (const RowMatrixX3d& s : sets) parts.emplace_back(s);
    return parts;
}

TEST(Hausdorff, MatchesBruteForceOnRandomSets) {
    std::mt19937_64 rng(1);
    std::uniform_int_distribution<int> size(1, 200);
    for (int trial = 0; trial < 40; ++trial) {
        const RowMatrixX3d X = cluster(size(rng), Vector3::Zero(), 1.0, 100 + trial);
        const RowMatrixX3d Y = cluster(size(rng), Vector3(0.3, 0, 0.1 * trial), 0.7, 200 + trial);
        const PartPoints px(X), py(Y);
        const double hxy = brute_directed(X, Y), hyx = brute_directed(Y, X);
        EXPECT_NEAR(directed_hausdorff(px, py), hxy, 1e-12);
        EXPECT_NEAR(directed_hausdorff(py, px), hyx, 1e-12);
        EXPECT_NEAR(hausdorff_distance(px, py), std::max(hxy, hyx), 1e-12);
        EXPECT_NEAR(hausdorff_distance(py, px), std::max(hxy, hyx), 1e-12);  // symmetric
    }
}

TEST(Hausdorff, ClosedFormForShiftedSets) {
    // X: the corners of the unit square, Y: X shifted by 0.3 along x plus one far point at (0.5, 5, 0)
    const RowMatrixX3d X = points({{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {1, 1, 0}});
    RowMatrixX3d Y = (X.rowwise() + Eigen::RowVector3d(0.3, 0, 0)).eval();
    const PartPoints px(X), py(Y);
    EXPECT_NEAR(directed_hausdorff(px, py), 0.3, 1e-15);
    EXPECT_NEAR(hausdorff_distance(px, py), 0.3, 1e-15);
    Y.conservativeResize(5, 3);
    Y.row(4) << 0.5, 5, 0;
    const PartPoints pz(Y);
    EXPECT_NEAR(directed_hausdorff(px, pz), 0.3, 1e-15);
    EXPECT_NEAR(directed_hausdorff(pz, px), std::sqrt(0.25 + 16.0), 1e-12);
    EXPECT_NEAR(hausdorff_distance(px, pz), std::sqrt(0.25 + 16.0), 1e-12);
}

TEST(Hausdorff, BoundGivesInfinityExactlyWhenTheTrueValueReachesIt) {
    std::mt19937_64 rng(2);
    for (int trial = 0; trial < 30; ++trial) {
        const RowMatrixX3d X = cluster(80, Vector3::Zero(), 1.0, 300 + trial);
        const RowMatrixX3d Y = cluster(60, Vector3(0.05 * trial, 0.2, 0), 0.8, 400 + trial);
        const PartPoints px(X), py(Y);
        const double h = brute_directed(X, Y), d = brute_hausdorff(X, Y);
        for (const double factor : {0.0, 0.5, 1.0 - 1e-9, 1.0 + 1e-9, 2.0}) {
            const double hb = directed_hausdorff(px, py, factor * h);
            if (factor < 1.0) {
                EXPECT_EQ(hb, kInfinity) << trial << " " << factor;
            } else {
                EXPECT_NEAR(hb, h, 1e-12) << trial << " " << factor;
            }
            const double db = hausdorff_distance(px, py, factor * d);
            if (factor < 1.0) {
                EXPECT_EQ(db, kInfinity) << trial << " " << factor;
            } else {
                EXPECT_NEAR(db, d, 1e-12) << trial << " " << factor;
            }
        }
        EXPECT_NEAR(hausdorff_distance(px, py, kInfinity), d, 1e-12);
    }
}

TEST(Hausdorff, EmptySets) {
    const PartPoints empty{RowMatrixX3d(0, 3)}, one{points({{1, 2, 3}})};
    EXPECT_EQ(directed_hausdorff(one, empty), kInfinity);
    EXPECT_EQ(directed_hausdorff(empty, one), 0.0);
    EXPECT_EQ(directed_hausdorff(empty, empty), 0.0);
}

TEST(HausdorffLowerBound, NeverExceedsTheTrueDistance) {
    std::mt19937_64 rng(3);
    std::uniform_real_distribution<double> u(-2, 2);
    std::uniform_int_distribution<int> size(1, 60);
    for (int trial = 0; trial < 300; ++trial) {
        const RowMatrixX3d X = cluster(size(rng), Vector3(u(rng), u(rng), u(rng)), std::abs(u(rng)) + 0.01, 1000 + trial);
        const RowMatrixX3d Y = cluster(size(rng), Vector3(u(rng), u(rng), u(rng)), std::abs(u(rng)) + 0.01, 5000 + trial);
        const PartPoints px(X), py(Y);
        const double d = brute_hausdorff(X, Y);
        EXPECT_LE(hausdorff_lower_bound(px, py), d + 1e-12) << trial;
        EXPECT_EQ(hausdorff_lower_bound(px, py), hausdorff_lower_bound(py, px));
    }
}

TEST(HausdorffLowerBound, TightForPointsAlongADopDirection) {
    const PartPoints a{points({{0, 0, 0}})}, b{points({{0, 0, 2.5}})}, c{points({{1, 1, 1}})};
    EXPECT_NEAR(hausdorff_lower_bound(a, b), 2.5, 1e-15);
    EXPECT_NEAR(hausdorff_lower_bound(a, c), std::sqrt(3.0), 1e-12);  // the cube diagonal is one of the 13
    // a translated set: the extents shift by u·t, so the bound is the largest |u·t|
    const RowMatrixX3d X = cluster(50, Vector3::Zero(), 1.0, 9);
    const PartPoints px(X), py((X.rowwise() + Eigen::RowVector3d(0.4, 0, 0)).eval());
    EXPECT_NEAR(hausdorff_lower_bound(px, py), 0.4, 1e-12);
}

// ---- match_parts ------------------------------------------------------------------------

/// Eager greedy rule of §4: all dH, ascending (ties by source id, then target id), accept
/// while below θ and both parts are free.
PartMatching eager_greedy(const std::vector<RowMatrixX3d>& source, const std::vector<RowMatrixX3d>& target, double theta) {
    std::vector<std::tuple<double, int, int>> all;
    for (std::size_t s = 0; s < source.size(); ++s)
        for (std::size_t t = 0; t < target.size(); ++t)
            all.emplace_back(brute_hausdorff(source[s], target[t]), static_cast<int>(s), static_cast<int>(t));
    std::sort(all.begin(), all.end());
    PartMatching m;
    m.target_of_source.assign(source.size(), -1);
    m.source_of_target.assign(target.size(), -1);
    for (const auto& [d, s, t] : all) {
        if (!(d < theta)) break;
        if (m.target_of_source[static_cast<std::size_t>(s)] >= 0 || m.source_of_target[static_cast<std::size_t>(t)] >= 0) continue;
        m.target_of_source[static_cast<std::size_t>(s)] = t;
        m.source_of_target[static_cast<std::size_t>(t)] = s;
        m.pairs.push_back({s, t, d});
    }
    return m;
}

void expect_same_matching(const PartMatching& actual, const PartMatching& expected) {
    EXPECT_EQ(actual.target_of_source, expected.target_of_source);
    EXPECT_EQ(actual.source_of_target, expected.source_of_target);
    ASSERT_EQ(actual.pairs.size(), expected.pairs.size());
    for (std::size_t i = 0; i < actual.pairs.size(); ++i) {
        EXPECT_EQ(actual.pairs[i].source_part, expected.pairs[i].source_part) << "pair " << i;
        EXPECT_EQ(actual.pairs[i].target_part, expected.pairs[i].target_part) << "pair " << i;
        EXPECT_NEAR(actual.pairs[i].distance, expected.pairs[i].distance, 1e-12) << "pair " << i;
    }
}

TEST(MatchParts, GreedyTakesTheSmallestPairFirstNotTheBestAssignment) {
    // single points on the x axis: A = 0, B = 2.5 (source); X = 1, Y = -2 (target)
    // dH: (A,X) = 1, (A,Y) = 2, (B,X) = 1.5, (B,Y) = 4.5. The assignment {(A,Y), (B,X)} keeps both
    // pairs under θ = 3, but the greedy rule takes (A,X) first and leaves B and Y unmatched.
    const std::vector<RowMatrixX3d> source = {points({{0, 0, 0}}), points({{2.5, 0, 0}})};
    const std::vector<RowMatrixX3d> target = {points({{1, 0, 0}}), points({{-2, 0, 0}})};
    const PartMatching m = match_parts(parts_of(source), parts_of(target), with_threshold(3.0));
    ASSERT_EQ(m.pairs.size(), 1u);
    EXPECT_EQ(m.pairs[0].source_part, 0);
    EXPECT_EQ(m.pairs[0].target_part, 0);
    EXPECT_NEAR(m.pairs[0].distance, 1.0, 1e-15);
    EXPECT_EQ(m.target_of_source, (std::vector<int>{0, -1}));
    EXPECT_EQ(m.source_of_target, (std::vector<int>{0, -1}));

    // with θ = 5 the second pair (B,Y) = 4.5 is accepted after the first
    const PartMatching loose = match_parts(parts_of(source), parts_of(target), with_threshold(5.0));
    ASSERT_EQ(loose.pairs.size(), 2u);
    EXPECT_EQ(loose.pairs[1].source_part, 1);
    EXPECT_EQ(loose.pairs[1].target_part, 1);
    EXPECT_NEAR(loose.pairs[1].distance, 4.5, 1e-15);
}

TEST(MatchParts, APartMatchesAtMostOnce) {
    // three source parts all closest to target part 0; only the closest gets it
    const std::vector<RowMatrixX3d> source = {points({{0.3, 0, 0}}), points({{0.1, 0, 0}}), points({{0.2, 0, 0}})};
    const std::vector<RowMatrixX3d> target = {points({{0, 0, 0}}), points({{5, 0, 0}})};
    const PartMatching m = match_parts(parts_of(source), parts_of(target), with_threshold(1.0));
    EXPECT_EQ(m.target_of_source, (std::vector<int>{-1, 0, -1}));
    EXPECT_EQ(m.source_of_target, (std::vector<int>{1, -1}));
    ASSERT_EQ(m.pairs.size(), 1u);
    EXPECT_NEAR(m.pairs[0].distance, 0.1, 1e-15);
}

TEST(MatchParts, NothingBelowThresholdMatchesNothing) {
    const std::vector<RowMatrixX3d> source = {points({{0, 0, 0}}), points({{1, 0, 0}})};
    const std::vector<RowMatrixX3d> target = {points({{0, 0, 3}})};
    const PartMatching m = match_parts(parts_of(source), parts_of(target), with_threshold(0.5));
    EXPECT_TRUE(m.pairs.empty());
    EXPECT_EQ(m.target_of_source, (std::vector<int>{-1, -1}));
    EXPECT_EQ(m.source_of_target, (std::vector<int>{-1}));
}

TEST(MatchParts, OnePartShapesAlwaysMatchEvenAboveTheThreshold) {
    const RowMatrixX3d X = cluster(40, Vector3::Zero(), 0.2, 1), Y = cluster(30, Vector3(10, 0, 0), 0.2, 2);
    const PartMatching m = match_parts(parts_of({X}), parts_of({Y}), with_threshold(0.2));
    ASSERT_EQ(m.pairs.size(), 1u);
    EXPECT_EQ(m.target_of_source, (std::vector<int>{0}));
    EXPECT_EQ(m.source_of_target, (std::vector<int>{0}));
    EXPECT_NEAR(m.pairs[0].distance, brute_hausdorff(X, Y), 1e-12);
}

TEST(MatchParts, EqualsTheEagerGreedyRuleOnRandomCases) {
    std::mt19937_64 rng(4);
    std::uniform_int_distribution<int> count(1, 6), size(5, 40);
    std::uniform_real_distribution<double> u(-1, 1), r(0.05, 0.4);
    int matched = 0, unmatched = 0;
    for (int trial = 0; trial < 60; ++trial) {
        std::vector<RowMatrixX3d> source, target;
        const int ns = count(rng), nt = count(rng);
        if (ns == 1 && nt == 1) continue;  // the special case, tested above
        for (int i = 0; i < ns; ++i) source.push_back(cluster(size(rng), Vector3(u(rng), u(rng), u(rng)), r(rng), rng()));
        for (int i = 0; i < nt; ++i) target.push_back(cluster(size(rng), Vector3(u(rng), u(rng), u(rng)), r(rng), rng()));
        const double theta = 0.4 + 0.6 * (trial % 4);
        const PartMatching expected = eager_greedy(source, target, theta);
        SCOPED_TRACE("trial " + std::to_string(trial));
        expect_same_matching(match_parts(parts_of(source), parts_of(target), with_threshold(theta)), expected);
        matched += static_cast<int>(expected.pairs.size());
        for (const int t : expected.target_of_source) unmatched += t < 0;
    }
    EXPECT_GT(matched, 20);   // the random cases exercise both outcomes
    EXPECT_GT(unmatched, 20);
}

TEST(MatchParts, ExactTiesAreBrokenByPartIds) {
    // Source part 0 at (5,0,0) and part 1 at (3,4,0) are both at dH = 5 (exactly) from the one
    // target point at the origin. The eager rule with ties broken by part ids matches source 0.
    const std::vector<RowMatrixX3d> source = {points({{5, 0, 0}}), points({{3, 4, 0}})};
    const std::vector<RowMatrixX3d> target = {points({{0, 0, 0}})};
    const PartMatching expected = eager_greedy(source, target, 10.0);
    ASSERT_EQ(expected.target_of_source, (std::vector<int>{0, -1}));
    // The lazy queue must not accept source 1's exact item (dH 5, bound 4.95) before resolving
    // source 0's bound item of the same key (bound = dH = 5). (Found failing: the queue ordered
    // exact items before bound items of equal key.)
    const PartMatching m = match_parts(parts_of(source), parts_of(target), with_threshold(10.0));
    expect_same_matching(m, expected);
}


// ---- groups of parts across granularity (issue 12 item 1) ------------------------------------------

namespace groups {

/// Samples of the surface of the box [lo, hi] on a grid of about `spacing` on each face.
RowMatrixX3d box_surface(const Vector3& lo, const Vector3& hi, double spacing = 0.1) {
    std::vector<Vector3> out;
    for (int axis = 0; axis < 3; ++axis) {
        const int u = (axis + 1) % 3, v = (axis + 2) % 3;
        const int nu = static_cast<int>(std::ceil((hi[u] - lo[u]) / spacing)), nv = static_cast<int>(std::ceil((hi[v] - lo[v]) / spacing));
        for (const double side : {lo[axis], hi[axis]})
            for (int i = 0; i <= nu; ++i)
                for (int j = 0; j <= nv; ++j) {
                    Vector3 p;
                    p[axis] = side, p[u] = lo[u] + (hi[u] - lo[u]) * i / nu, p[v] = lo[v] + (hi[v] - lo[v]) * j / nv;
                    out.push_back(p);
                }
    }
    RowMatrixX3d P(static_cast<Eigen::Index>(out.size()), 3);
    for (std::size_t i = 0; i < out.size(); ++i) P.row(static_cast<Eigen::Index>(i)) = out[i].transpose();
    return P;
}

RowMatrixX3d stacked(const std::vector<RowMatrixX3d>& sets) {
    Eigen::Index rows = 0;
    for (const auto& s : sets) rows += s.rows();
    RowMatrixX3d all(rows, 3);
    rows = 0;
    for (const auto& s : sets) all.middleRows(rows, s.rows()) = s, rows += s.rows();
    return all;
}

/// A bar 3 × 1 × 1 and the same bar cut into three unit cubes.
std::vector<RowMatrixX3d> bar() { return {box_surface(Vector3::Zero(), Vector3(3, 1, 1))}; }
std::vector<RowMatrixX3d> cut_bar() {
    return {box_surface(Vector3(0, 0, 0), Vector3(1, 1, 1)), box_surface(Vector3(1, 0, 0), Vector3(2, 1, 1)),
            box_surface(Vector3(2, 0, 0), Vector3(3, 1, 1))};
}

MatchingOptions options(MatchingRule rule = MatchingRule::Groups) {
    MatchingOptions o;
    o.similarity_threshold = 1.5;  // loose enough that the one-to-one rule pairs the bar with a cube
    o.rule = rule;
    return o;
}

}  // namespace groups

TEST(PartGroups, OneBarMatchesTheThreeCubesItIsCutIntoAsOneGroup) {
    const auto source = parts_of(groups::bar()), target = parts_of(groups::cut_bar());
    // The one-to-one rule pairs the bar with the middle cube (dH = 1: the bar's ends lie 1 from it).
    const PartMatching pairs = match_parts(source, target, groups::options());
    ASSERT_EQ(pairs.pairs.size(), 1u);
    EXPECT_EQ(pairs.pairs[0].target_part, 1);
    EXPECT_NEAR(pairs.pairs[0].distance, 1.0, 1e-9);
    // The groups rule: the end cubes, left without a pair, lie over the bar; the union's cost is the cut
    // faces' centres, 0.5 from the bar's surface, below 3/4 of the one pair's 1.0.
    const PartMatching m = match_part_groups(source, target, groups::options());
    ASSERT_EQ(m.groups.size(), 1u);
    EXPECT_EQ(m.groups[0].source, (std::vector<int>{0}));
    EXPECT_EQ(m.groups[0].target, (std::vector<int>{0, 1, 2}));
    EXPECT_NEAR(m.groups[0].cost, brute_hausdorff(groups::bar()[0], groups::stacked(groups::cut_bar())), 1e-12);
    EXPECT_NEAR(m.groups[0].cost, 0.5, 1e-9);
    EXPECT_EQ(m.group_of_source, (std::vector<int>{0}));
    EXPECT_EQ(m.group_of_target, (std::vector<int>{0, 0, 0}));
    EXPECT_TRUE(m.pairs.empty());  // no one-to-one pair left
    EXPECT_EQ(m.target_of_source, (std::vector<int>{-1}));
}

TEST(PartGroups, TheCutCubesMatchTheBarManyToOne) {
    const PartMatching m = match_part_groups(parts_of(groups::cut_bar()), parts_of(groups::bar()), groups::options());
    ASSERT_EQ(m.groups.size(), 1u);
    EXPECT_EQ(m.groups[0].source, (std::vector<int>{0, 1, 2}));
    EXPECT_EQ(m.groups[0].target, (std::vector<int>{0}));
    EXPECT_NEAR(m.groups[0].cost, 0.5, 1e-9);
}

TEST(PartGroups, OneToOneRuleKeepsTheGreedyPairs) {
    const auto source = parts_of(groups::bar()), target = parts_of(groups::cut_bar());
    const PartMatching greedy = match_parts(source, target, groups::options());
    const PartMatching m = match_part_groups(source, target, groups::options(MatchingRule::OneToOne));
    ASSERT_EQ(m.groups.size(), greedy.pairs.size());
    for (std::size_t i = 0; i < m.groups.size(); ++i) {
        EXPECT_EQ(m.groups[i].source, (std::vector<int>{greedy.pairs[i].source_part}));
        EXPECT_EQ(m.groups[i].target, (std::vector<int>{greedy.pairs[i].target_part}));
        EXPECT_EQ(m.groups[i].cost, greedy.pairs[i].distance);
    }
    EXPECT_EQ(m.target_of_source, greedy.target_of_source);
    EXPECT_EQ(m.source_of_target, greedy.source_of_target);
}

TEST(PartGroups, PartsThatCorrespondOneToOneStayPairs) {
    // Two cubes far apart against the same two cubes moved by 0.05: every component has two parts.
    const std::vector<RowMatrixX3d> source = {groups::box_surface(Vector3::Zero(), Vector3::Ones()),
                                              groups::box_surface(Vector3(5, 0, 0), Vector3(6, 1, 1))};
    const std::vector<RowMatrixX3d> target = {groups::box_surface(Vector3(5.05, 0, 0), Vector3(6.05, 1, 1)),
                                              groups::box_surface(Vector3(0.05, 0, 0), Vector3(1.05, 1, 1))};
    MatchingOptions o;
    o.similarity_threshold = 0.5;
    const PartMatching m = match_part_groups(parts_of(source), parts_of(target), o);
    ASSERT_EQ(m.groups.size(), 2u);
    EXPECT_EQ(m.target_of_source, (std::vector<int>{1, 0}));
    for (const PartGroup& g : m.groups) EXPECT_NEAR(g.cost, 0.05, 1e-9);
}

TEST(PartGroups, AGroupMustCoverClearlyBetterThanThePairsItReplaces) {
    // The bar against the three cubes, the end ones moved out along x by 0.9: they still lie mostly over
    // the bar (most of their samples within θ/2 = 0.75 of it), but the union has points 0.9 beyond it, so
    // its cost is no longer below 3/4 of the pair's 1.0.
    const std::vector<RowMatrixX3d> spread = {groups::box_surface(Vector3(-0.9, 0, 0), Vector3(0.1, 1, 1)),
                                              groups::box_surface(Vector3(1, 0, 0), Vector3(2, 1, 1)),
                                              groups::box_surface(Vector3(2.9, 0, 0), Vector3(3.9, 1, 1))};
    const PartMatching m = match_part_groups(parts_of(groups::bar()), parts_of(spread), groups::options());
    const double group = brute_hausdorff(groups::bar()[0], groups::stacked(spread));
    ASSERT_EQ(m.groups.size(), 1u);
    EXPECT_EQ(m.groups[0].target, (std::vector<int>{1}));  // the greedy pair stays
    EXPECT_NEAR(m.groups[0].cost, 1.0, 1e-9);
    EXPECT_NEAR(group, 0.9, 1e-9);
}

TEST(PartGroups, ExplicitGroupsAreHonouredWithTheirCosts) {
    MatchingOptions o = groups::options();
    o.explicit_groups = {{{0}, {0, 2}, 0.0}};  // the bar against the two end cubes only
    const PartMatching m = match_part_groups(parts_of(groups::bar()), parts_of(groups::cut_bar()), o);
    ASSERT_EQ(m.groups.size(), 1u);
    EXPECT_EQ(m.groups[0].target, (std::vector<int>{0, 2}));
    const RowMatrixX3d ends = groups::stacked({groups::cut_bar()[0], groups::cut_bar()[2]});
    EXPECT_NEAR(m.groups[0].cost, brute_hausdorff(groups::bar()[0], ends), 1e-12);
    EXPECT_EQ(m.group_of_target, (std::vector<int>{0, -1, 0}));
}

}  // namespace
}  // namespace shapeblend
