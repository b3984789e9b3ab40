// 2D contour blending of seed 002 §2.1 (contour/): key reproduction by the slices, loops that split,
// join and close off, the optimization's analytic cases, sharp corners (§2.4.2), the warp (§2.4.4),
// subdivision counts, and the input checks.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <vector>

#include "contour/contour_blend.h"
#include "contour/imesh_subdivision.h"
#include "core/errors.h"

namespace shapeblend {
namespace {

constexpr double kPi = std::numbers::pi;

Contour circle(int n, double r, double cx = 0.0, double cy = 0.0, double phase = 0.0) {
    Contour c(n, 2);
    for (int i = 0; i < n; ++i) {
        const double a = phase + 2.0 * kPi * i / n;
        c.row(i) << cx + r * std::cos(a), cy + r * std::sin(a);
    }
    return c;
}

/// A closed polyline through the corners, each side cut into `per_side` edges.
Contour polygon(const std::vector<Eigen::Vector2d>& corners, int per_side) {
    Contour c(static_cast<Eigen::Index>(corners.size()) * per_side, 2);
    for (std::size_t k = 0; k < corners.size(); ++k)
        for (int i = 0; i < per_side; ++i) {
            const Eigen::Vector2d p = corners[k] + (corners[(k + 1) % corners.size()] - corners[k]) * (double(i) / per_side);
            c.row(static_cast<Eigen::Index>(k) * per_side + i) = p.transpose();
        }
    return c;
}

Contour square(double half, int per_side) { return polygon({{-half, -half}, {half, -half}, {half, half}, {-half, half}}, per_side); }

/// A five-pointed star: radii 1 and `inner`, tips first; the tips' indices are even.
Contour star(double inner) {
    Contour c(10, 2);
    for (int i = 0; i < 10; ++i) {
        const double a = kPi / 2 + kPi * i / 5, r = i % 2 == 0 ? 1.0 : inner;
        c.row(i) << r * std::cos(a), r * std::sin(a);
    }
    return c;
}

ContourKey key(std::vector<Contour> loops) { return ContourKey{std::move(loops), {}}; }

double distance_to_loop(const Eigen::Vector2d& p, const Contour& loop) {
    double best = 1e300;
    for (Eigen::Index i = 0; i < loop.rows(); ++i) {
        const Eigen::Vector2d a = loop.row(i).transpose(), b = loop.row((i + 1) % loop.rows()).transpose();
        const double s = std::clamp((p - a).dot(b - a) / (b - a).squaredNorm(), 0.0, 1.0);
        best = std::min(best, (a + s * (b - a) - p).norm());
    }
    return best;
}

/// Symmetric Hausdorff distance between two loop sets (vertices to polylines, both ways).
double hausdorff(const std::vector<Contour>& A, const std::vector<Contour>& B) {
    const auto one_way = [](const std::vector<Contour>& X, const std::vector<Contour>& Y) {
        double worst = 0.0;
        for (const Contour& x : X)
            for (Eigen::Index i = 0; i < x.rows(); ++i) {
                double best = 1e300;
                for (const Contour& y : Y) best = std::min(best, distance_to_loop(x.row(i).transpose(), y));
                worst = std::max(worst, best);
            }
        return worst;
    };
    return std::max(one_way(A, B), one_way(B, A));
}

double area(const std::vector<Contour>& loops) {
    double a = 0.0;
    for (const Contour& c : loops) a += 0.5 * twice_signed_area(c);
    return a;
}

/// Every in-between (41 slices) is a valid key shape itself: simple loops that neither cross nor touch.
void expect_simple_slices(const ContourBlend& blend) {
    for (int i = 0; i <= 40; ++i) EXPECT_NO_THROW(check_contour_key(ContourKey{blend.slice(i / 40.0), {}}, i)) << "w = " << i / 40.0;
}

TEST(ContourBlend, SliceAtEveryKeyIsThatKey) {
    const std::vector<ContourKey> keys{key({square(1.0, 6)}), key({circle(40, 0.8, 0.2, 0.1), circle(12, 0.1, 0.2, 0.1)}),
                                       key({circle(24, 1.2, 0.0, 0.3, 0.3)})};
    const ContourBlend blend = blend_contours(keys, {0.0, 0.4, 1.0});
    const std::vector<double> times{0.0, 0.4, 1.0};
    for (std::size_t k = 0; k < keys.size(); ++k) {
        const std::vector<Contour> slice = blend.slice(times[k]);
        ASSERT_EQ(slice.size(), keys[k].loops.size()) << "key " << k;
        EXPECT_LT(hausdorff(slice, keys[k].loops), 1e-9) << "key " << k;
    }
}

TEST(ContourBlend, SquareSplitsIntoTwoCircles) {
    const std::vector<ContourKey> keys{key({square(1.0, 10)}), key({circle(32, 0.4, -0.5, 0.0), circle(32, 0.4, 0.5, 0.0)})};
    const ContourBlend blend = blend_contours(keys, {0.0, 1.0});
    ASSERT_EQ(blend.report.loop_pairs[0].size(), 2u);
    EXPECT_EQ(blend.slice(0.05).size(), 1u);
    EXPECT_EQ(blend.slice(0.95).size(), 2u);
    // The filled area shrinks from the square's 4 to the circles' 2π·0.16 without jumps, and the loop
    // count changes once.
    double previous = area(blend.slice(0.0));
    EXPECT_NEAR(previous, 4.0, 1e-9);
    int changes = 0;
    std::size_t loops = 1;
    for (int i = 1; i <= 40; ++i) {
        const std::vector<Contour> s = blend.slice(i / 40.0);
        const double a = area(s);
        EXPECT_LE(a, previous + 1e-6) << "w = " << i / 40.0;
        EXPECT_LT(previous - a, 0.3) << "w = " << i / 40.0;
        if (s.size() != loops) ++changes, loops = s.size();
        previous = a;
    }
    EXPECT_NEAR(previous, 2 * kPi * 0.16 * 32 / (2 * kPi) * std::sin(2 * kPi / 32), 1e-9);
    EXPECT_EQ(changes, 1);
    expect_simple_slices(blend);
}

TEST(ContourBlend, TwoCirclesJoinIntoOneMirrorsTheSplit) {
    const std::vector<ContourKey> keys{key({circle(32, 0.4, -0.5, 0.0), circle(32, 0.4, 0.5, 0.0)}), key({square(1.0, 10)})};
    const ContourBlend blend = blend_contours(keys, {0.0, 1.0});
    EXPECT_EQ(blend.slice(0.05).size(), 2u);
    EXPECT_EQ(blend.slice(0.95).size(), 1u);
    expect_simple_slices(blend);
}

TEST(ContourBlend, OneLoopSplitsIntoThreeAlongASpanningTree) {
    const std::vector<ContourKey> keys{key({circle(48, 1.2)}),
                                       key({circle(24, 0.3, -0.6, -0.3), circle(24, 0.3, 0.6, -0.3), circle(24, 0.3, 0.0, 0.6)})};
    const ContourBlend blend = blend_contours(keys, {0.0, 1.0});
    ASSERT_EQ(blend.report.loop_pairs[0].size(), 3u);
    EXPECT_EQ(blend.slice(0.45).size(), 1u);
    EXPECT_EQ(blend.slice(0.5).size(), 3u);  // the saddle is halfway
    EXPECT_EQ(blend.slice(0.95).size(), 3u);
    // Not yet: simple slices. Around the split the stitching of the circle to the composite zig-zags
    // and some slices cross themselves (README, contour limits).
}

/// An "8": outer boundary and two holes; the middle key keeps the upper hole only; a "7" has none.
std::vector<ContourKey> eight_to_seven() {
    const Contour outer8 = polygon({{-0.6, -1.0}, {0.6, -1.0}, {0.6, 1.0}, {-0.6, 1.0}}, 8);
    const Contour middle_outer = polygon({{-0.6, -1.0}, {0.5, -1.0}, {0.6, 1.0}, {-0.6, 1.0}}, 8);
    const Contour seven = polygon({{-0.1, -1.0}, {0.2, -1.0}, {0.6, 1.0}, {-0.6, 1.0}, {-0.6, 0.7}, {0.25, 0.7}}, 5);
    return {key({outer8, circle(16, 0.3, 0.0, 0.5), circle(16, 0.3, 0.0, -0.5)}),
            key({middle_outer, circle(16, 0.2, 0.0, 0.6)}), key({seven})};
}

TEST(ContourBlend, EightIntoSevenThroughATopologicalKeyShape) {
    const ContourBlend blend = blend_contours(eight_to_seven(), {0.0, 0.5, 1.0});
    // Span 0: outer ↔ outer, upper hole ↔ hole, lower hole closes off; span 1: outer ↔ outer, the hole closes.
    ASSERT_EQ(blend.report.loop_pairs[0].size(), 2u);
    ASSERT_EQ(blend.report.loop_pairs[1].size(), 1u);
    EXPECT_EQ(blend.slice(0.05).size(), 3u);
    EXPECT_EQ(blend.slice(0.5).size(), 2u);
    EXPECT_EQ(blend.slice(0.95).size(), 1u);
    std::size_t previous = 3;
    for (int i = 0; i <= 40; ++i) {
        const std::size_t n = blend.slice(i / 40.0).size();
        EXPECT_LE(n, previous) << "w = " << i / 40.0;  // loops only close, never reappear
        previous = n;
    }
    // Holes are clockwise (negative area), the outer boundary counter-clockwise.
    for (const Contour& c : blend.slice(0.05)) EXPECT_NE(twice_signed_area(c) > 0, c.col(0).maxCoeff() < 0.5);
    expect_simple_slices(blend);
}

TEST(ContourBlend, ScaledCircleStraightAndOptimized) {
    const std::vector<ContourKey> keys{key({circle(64, 1.0)}), key({circle(64, 2.0)})};
    ContourBlendOptions straight;
    straight.optimize = false;
    const auto radii = [](const std::vector<Contour>& s) {
        EXPECT_EQ(s.size(), 1u);
        return Eigen::VectorXd(s.at(0).rowwise().norm());
    };
    // Straight rungs: the middle slice lies between the chord midpoints and the circle of radius 1.5.
    const Eigen::VectorXd r0 = radii(blend_contours(keys, {0.0, 1.0}, straight).slice(0.5));
    EXPECT_LE(r0.maxCoeff(), 1.5 + 1e-9);
    EXPECT_GE(r0.minCoeff(), 1.5 * std::cos(kPi / 64) - 1e-9);
    // The optimized I-mesh (a discrete membrane, U X = 0) stays round and pulls in like a catenoid: at most
    // the straight radius, monotone in t.
    const ContourBlend blend = blend_contours(keys, {0.0, 1.0});
    const Eigen::VectorXd r = radii(blend.slice(0.5));
    EXPECT_LT(r.maxCoeff() - r.minCoeff(), 0.02);
    EXPECT_LE(r.mean(), r0.mean() + 1e-9);
    EXPECT_GT(r.mean(), 1.4);
    double previous = 1.0;
    for (int i = 1; i < 20; ++i) {
        const double m = radii(blend.slice(i / 20.0)).mean();
        EXPECT_GT(m, previous) << "w = " << i / 20.0;
        previous = m;
    }
}

TEST(ContourBlend, KeyVerticesStayFixedAndSubdivisionCounts) {
    const std::vector<ContourKey> keys{key({square(1.0, 4)}), key({circle(20, 0.7)})};
    ContourBlendOptions none;
    none.subdivision = 0;
    const ContourBlend coarse = blend_contours(keys, {0.0, 1.0}, none);
    // Each loop gains a vertex at the other's arc-length parameters (bar merged ones), all on the
    // keys' edges; every vertex is on one of the two loops, and an annulus has one triangle per
    // boundary edge.
    const Eigen::Index V = coarse.mesh.vertex_count();
    EXPECT_GT(V, 16 + 20);
    EXPECT_LE(V, 2 * (16 + 20));
    EXPECT_EQ(coarse.mesh.triangles.rows(), V);
    for (Eigen::Index v = 0; v < V; ++v) EXPECT_GE(coarse.mesh.key_of[v], 0) << v;
    ContourIMesh fine = coarse.mesh;
    for (int level = 1; level <= 3; ++level) {
        const ContourIMesh next = subdivide(fine);
        EXPECT_EQ(next.triangles.rows(), 4 * fine.triangles.rows());
        // Euler: an annulus keeps V − E + F = 0; V grows by E.
        const Eigen::Index E = 3 * fine.triangles.rows() / 2 + V * (1 << (level - 1)) / 2;
        EXPECT_EQ(next.vertex_count(), fine.vertex_count() + E);
        fine = next;
    }
    const ContourBlend blend = blend_contours(keys, {0.0, 1.0});
    for (int v = 0; v < coarse.mesh.vertex_count(); ++v)
        EXPECT_EQ(blend.mesh.vertices.row(v), coarse.mesh.vertices.row(v)) << v;
}

TEST(ContourBlend, LoopWithoutPartnerClosesHalfwayAndShrinks) {
    const std::vector<ContourKey> keys{key({circle(32, 1.0), circle(16, 0.2, 0.5, 0.0)}), key({circle(32, 1.0)})};
    const ContourBlend blend = blend_contours(keys, {0.0, 1.0});
    EXPECT_EQ(blend.slice(0.25).size(), 2u);
    EXPECT_EQ(blend.slice(0.75).size(), 1u);
    double previous = 1e9;
    for (int i = 0; i < 10; ++i) {  // the hole's area shrinks towards its apex at t = 0.5
        const std::vector<Contour> s = blend.slice(i / 20.0);
        ASSERT_EQ(s.size(), 2u) << "w = " << i / 20.0;
        const double hole = std::min(std::abs(twice_signed_area(s[0])), std::abs(twice_signed_area(s[1])));
        EXPECT_LT(hole, previous) << "w = " << i / 20.0;
        previous = hole;
    }
    expect_simple_slices(blend);
}

/// The exterior angle (radians) of the slice at the vertex nearest to direction (0, 1), the top tip.
double angle_at_top(const std::vector<Contour>& s) {
    const Contour& c = s.at(0);
    Eigen::Index best = 0;
    for (Eigen::Index i = 0; i < c.rows(); ++i)
        if (c(i, 1) > c(best, 1)) best = i;
    const Eigen::Index n = c.rows();
    const Eigen::Vector2d p = c.row(best).transpose(), a = c.row((best + n - 1) % n).transpose(), b = c.row((best + 1) % n).transpose();
    const Eigen::Vector2d u = (p - a).normalized(), v = (b - p).normalized();
    return std::acos(std::clamp(u.dot(v), -1.0, 1.0));
}

TEST(ContourBlend, SharpStarCornersStaySharp) {
    ContourKey sharp_star = key({star(0.45)});
    sharp_star.sharp = {{1, 0, 1, 0, 1, 0, 1, 0, 1, 0}};
    const std::vector<ContourKey> smooth_keys{key({star(0.45)}), key({circle(40, 0.7)})};
    const std::vector<ContourKey> sharp_keys{sharp_star, key({circle(40, 0.7)})};
    const ContourBlend smooth = blend_contours(smooth_keys, {0.0, 1.0});
    const ContourBlend sharp = blend_contours(sharp_keys, {0.0, 1.0});
    EXPECT_EQ(sharp.mesh.sharp_edges.size(), 5u * 4u);  // one rung per tip, 4 segments after 2 levels
    const double a_smooth = angle_at_top(smooth.slice(0.25)), a_sharp = angle_at_top(sharp.slice(0.25));
    EXPECT_GT(a_sharp, 1.5 * a_smooth) << a_sharp << " vs " << a_smooth;
    EXPECT_LT(hausdorff(sharp.slice(0.0), sharp_keys[0].loops), 1e-9);
    expect_simple_slices(sharp);
    expect_simple_slices(smooth);
}

TEST(ContourBlend, SweepWarpLetsTheLowEndLead) {
    const std::vector<ContourKey> keys{key({square(1.0, 10)}), key({circle(40, 1.0)})};
    ContourBlendOptions warped;
    warped.warp = Warp::sweep(1, 0.6);
    const ContourBlend uniform = blend_contours(keys, {0.0, 1.0}), swept = blend_contours(keys, {0.0, 1.0}, warped);
    // How far the points of one end of the slice still are from the circle (the square's corners: √2 − 1).
    const auto remaining = [](const std::vector<Contour>& s, bool low) {
        double sum = 0.0;
        int count = 0;
        for (Eigen::Index i = 0; i < s.at(0).rows(); ++i) {
            const Eigen::Vector2d p = s[0].row(i).transpose();
            if (low ? p.y() < -0.5 : p.y() > 0.5) sum += p.norm() - 1.0, ++count;
        }
        return sum / count;
    };
    const std::vector<Contour> u = uniform.slice(0.4), w = swept.slice(0.4);
    EXPECT_LT(remaining(w, true), remaining(u, true) - 0.01);
    EXPECT_GT(remaining(w, false), remaining(u, false) + 0.01);
    EXPECT_LT(hausdorff(swept.slice(0.0), keys[0].loops), 1e-9);
    EXPECT_LT(hausdorff(swept.slice(1.0), keys[1].loops), 1e-9);
}

TEST(ContourBlend, PullsExaggerateTransientlyAndTheirLevelSetsTheReach) {
    // §2.4.3, Figs. 12–13: a circle into itself, pulled out at (1, 0) halfway by 0.5.
    const std::vector<ContourKey> keys{key({circle(40, 1.0)}), key({circle(40, 1.0)})};
    const auto pulled = [&](int level) {
        ContourBlendOptions options;
        options.pulls = {ContourPull{0.5, {1.0, 0.0}, {0.5, 0.0}, level}};
        return blend_contours(keys, {0.0, 1.0}, options);
    };
    const auto max_x = [](const std::vector<Contour>& s) { return s.at(0).col(0).maxCoeff(); };
    // the largest distance from the unit circle among the slice's points more than 60° away from the pull
    const auto far_change = [](const std::vector<Contour>& s) {
        double m = 0.0;
        for (Eigen::Index i = 0; i < s.at(0).rows(); ++i) {
            const Eigen::Vector2d p = s[0].row(i).transpose();
            if (std::atan2(std::abs(p.y()), p.x()) > kPi / 3) m = std::max(m, std::abs(p.norm() - 1.0));
        }
        return m;
    };
    const ContourBlend plain = blend_contours(keys, {0.0, 1.0}), global = pulled(1), local = pulled(3);
    const double reach = max_x(plain.slice(0.5));  // 0.995: on the circle's chords
    EXPECT_NEAR(reach, 1.0, 0.01);
    for (const ContourBlend* b : {&global, &local}) {
        EXPECT_NEAR(max_x(b->slice(0.5)), reach + 0.5, 1e-9);                 // the pulled point lands exactly
        EXPECT_LT(hausdorff(b->slice(0.0), keys[0].loops), 1e-12);            // the keys stay as they are
        EXPECT_LT(hausdorff(b->slice(1.0), keys[1].loops), 1e-12);
        EXPECT_GT(max_x(b->slice(0.25)), 1.01);                               // transient: it grows ...
        EXPECT_LT(max_x(b->slice(0.25)), max_x(b->slice(0.5)) - 0.05);        // ... towards t and back
        EXPECT_NEAR(max_x(b->slice(0.25)), max_x(b->slice(0.75)), 1e-9);
    }
    EXPECT_GT(far_change(global.slice(0.5)), 2.0 * far_change(local.slice(0.5)));  // level 1 reaches further
    ContourBlendOptions bad;
    bad.pulls = {ContourPull{1.0, {1.0, 0.0}, {0.5, 0.0}, 1}};
    EXPECT_THROW(blend_contours(keys, {0.0, 1.0}, bad), InvalidInput);
    bad.pulls = {ContourPull{0.5, {1.0, 0.0}, {0.5, 0.0}, 9}};
    EXPECT_THROW(blend_contours(keys, {0.0, 1.0}, bad), InvalidInput);
}

TEST(ContourBlend, AStoredIMeshSlicesAsTheBlendThatMadeIt) {
    // What the Blender add-on saves (vertices, triangles, key times, the sweep, the diagonals) slices bit for bit as before.
    const std::vector<ContourKey> keys{key({square(1.0, 10)}), key({circle(24, 0.4, -0.5), circle(24, 0.4, 0.5)})};
    ContourBlendOptions swept;
    swept.warp = Warp::sweep(1, -0.5);
    for (const ContourBlendOptions& options : {ContourBlendOptions{}, swept}) {
        const ContourBlend blend = blend_contours(keys, {0.0, 1.0}, options);
        const ContourBlend stored = sliceable_imesh(blend.mesh.vertices, blend.mesh.triangles, blend.mesh.key_times,
                                                    options.warp, blend.mesh.diagonal);
        for (const double w : {0.0, 0.3, 0.5, 0.77, 1.0}) {
            const std::vector<Contour> a = blend.slice(w), b = stored.slice(w);
            ASSERT_EQ(a.size(), b.size()) << w;
            for (std::size_t l = 0; l < a.size(); ++l) EXPECT_EQ(a[l], b[l]) << w;
        }
    }
    const ContourBlend blend = blend_contours(keys, {0.0, 1.0});
    RowMatrixX3i bad = blend.mesh.triangles;
    bad(0, 0) = blend.mesh.vertex_count();
    EXPECT_THROW(sliceable_imesh(blend.mesh.vertices, bad, {0.0, 1.0}), InvalidInput);
    EXPECT_THROW(sliceable_imesh(blend.mesh.vertices, blend.mesh.triangles, {0.0, 0.5}), InvalidInput);
    RowMatrixX3d late = blend.mesh.vertices;
    late(0, 2) = 1.5;
    EXPECT_THROW(sliceable_imesh(late, blend.mesh.triangles, {0.0, 1.0}), InvalidInput);
    EXPECT_THROW(sliceable_imesh(blend.mesh.vertices, blend.mesh.triangles, {0.0, 1.0}, {}, {0, 1}), InvalidInput);
}

TEST(ContourBlend, ExplicitLoopPairsOverrideTheAutomaticOnes) {
    // Two circles swap sides: automatically each pairs with the one it overlaps; given pairs cross them.
    const std::vector<ContourKey> keys{key({circle(24, 0.3, -0.5, 0.0), circle(24, 0.3, 0.5, 0.0)}),
                                       key({circle(24, 0.3, -0.5, 0.1), circle(24, 0.3, 0.5, 0.1)})};
    ContourBlendOptions crossed;
    crossed.loop_pairs = std::vector<std::vector<LoopPair>>{{{0, 1}, {1, 0}}};
    const ContourBlend a = blend_contours(keys, {0.0, 1.0}), b = blend_contours(keys, {0.0, 1.0}, crossed);
    EXPECT_EQ(a.report.loop_pairs[0], (std::vector<LoopPair>{{0, 0}, {1, 1}}));
    // Halfway, the crossed pairing has both loops near the middle (x ≈ 0), the direct one keeps them apart.
    const auto min_abs_x = [](const std::vector<Contour>& s) {
        double m = 1e9;
        for (const Contour& c : s) m = std::min(m, std::abs(c.col(0).mean()));
        return m;
    };
    EXPECT_GT(min_abs_x(a.slice(0.5)), 0.4);
    EXPECT_LT(min_abs_x(b.slice(0.5)), 0.1);
}

TEST(ContourBlend, BadInputSaysWhatIsWrong) {
    const ContourKey ok = key({circle(8, 1.0)});
    EXPECT_THROW(blend_contours({ok}, {0.0}), InvalidInput);
    EXPECT_THROW(blend_contours({ok, ok}, {0.0, 0.0}), InvalidInput);
    EXPECT_THROW(blend_contours({ok, ok, ok}, {0.0, 0.7, 0.5}), InvalidInput);
    EXPECT_THROW(blend_contours({ok, key({circle(2, 1.0)})}, {0.0, 1.0}), InvalidInput);
    Contour bowtie(4, 2);
    bowtie << 0, 0, 1, 1, 1, 0, 0, 1;
    EXPECT_THROW(blend_contours({ok, key({bowtie})}, {0.0, 1.0}), InvalidInput);
    Contour flat(3, 2);
    flat << 0, 0, 1, 0, 2, 0;
    EXPECT_THROW(blend_contours({ok, key({flat})}, {0.0, 1.0}), InvalidInput);
    EXPECT_THROW(blend_contours({ok, key({circle(8, 1.0), circle(8, 1.0, 0.5)})}, {0.0, 1.0}), InvalidInput);  // crossing loops
    // Two loops into two other loops that overlap both: a split and a join in one span.
    const ContourKey two_wide = key({polygon({{-1, -0.6}, {1, -0.6}, {1, -0.1}, {-1, -0.1}}, 4),
                                     polygon({{-1, 0.1}, {1, 0.1}, {1, 0.6}, {-1, 0.6}}, 4)});
    const ContourKey two_tall = key({polygon({{-0.6, -1}, {-0.1, -1}, {-0.1, 1}, {-0.6, 1}}, 4),
                                     polygon({{0.1, -1}, {0.6, -1}, {0.6, 1}, {0.1, 1}}, 4)});
    EXPECT_THROW(blend_contours({two_wide, two_tall}, {0.0, 1.0}), Unsupported);
    ContourBlendOptions too_fine;
    too_fine.subdivision = 9;
    try {
        blend_contours({ok, ok}, {0.0, 1.0}, too_fine);
        ADD_FAILURE();
    } catch (const InvalidInput& e) {
        EXPECT_NE(std::string(e.what()).find("subdivision"), std::string::npos);
    }
    EXPECT_THROW(blend_contours({ok, ok}, {0.0, 1.0}).slice(1.5), InvalidInput);
}

}  // namespace
}  // namespace shapeblend
