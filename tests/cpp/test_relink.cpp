// Part re-linking of seed 000 §6 (layout/relink.h): the connection tree and the translations
// that keep blended parts attached, c_b(w) = (1 − w) c_1 + w c_2.
#include <gtest/gtest.h>

#include <algorithm>
#include <set>
#include <vector>

#include "layout/relink.h"
#include "morph/vertex_blend.h"
#include "generators.h"

namespace shapeblend {
namespace {

/// Source and target with identical topology, parts split, and identity correspondences
/// (v_ave of every source vertex = the same vertex of the target).
struct Pair {
    Shape source, target;
    std::vector<Part> source_parts, target_parts;
    std::vector<BlendedPart> blended;
    Pair(Shape s, Shape t) : source(std::move(s)), target(std::move(t)) {
        source_parts = split_parts(source, triangulate(source));
        target_parts = split_parts(target, triangulate(target));
        averages.resize(source_parts.size());
        for (std::size_t p = 0; p < source_parts.size(); ++p) {
            const auto& ids = source_parts[p].vertices;
            averages[p].resize(static_cast<Eigen::Index>(ids.size()), 3);
            for (std::size_t i = 0; i < ids.size(); ++i) averages[p].row(static_cast<Eigen::Index>(i)) = target.vertices.row(ids[i]);
            blended.push_back({static_cast<int>(p), &source_parts[p].vertices, &averages[p]});
        }
    }
    RelinkPlan plan(const RelinkOptions& options = {}) const {
        return plan_relinking(source.vertices, source_parts, target.vertices, target_parts, blended, options);
    }
    std::vector<RowMatrixX3d> averages;
};

/// Base [-1,1]²×[-1,0] (part 0) with a child box of half-width h and height z on top (part 1).
Shape base_and_child(double h, double z) {
    test::MeshBuilder b;
    b.add_box({-1, -1, -1}, {1, 1, 0}, 0);
    b.add_box({-h, -h, 0}, {h, h, z}, 1);
    return b.build("base and child");
}

TEST(PlanRelinking, TouchingBoxesConnectThroughTheirNearestVertexSets) {
    const Pair pair(base_and_child(0.25, 0.5), base_and_child(0.5, 1.0));
    const RelinkPlan plan = pair.plan();
    EXPECT_EQ(plan.basic_part, 0);
    ASSERT_EQ(plan.connections.size(), 1u);
    const Connection& c = plan.connections[0];
    EXPECT_EQ(c.parent, 0);
    EXPECT_EQ(c.child, 1);
    EXPECT_NEAR(c.gap, std::sqrt(2 * 0.75 * 0.75), 1e-12);         // base top corner to child bottom corner
    EXPECT_EQ(c.parent_set, (std::vector<int>{4, 5, 6, 7}));        // the base's top corners
    EXPECT_EQ(c.child_set, (std::vector<int>{8, 9, 10, 11}));       // the child's bottom corners
    EXPECT_NEAR(c.source_offset.norm(), 0.0, 1e-15);
    EXPECT_TRUE(c.has_target);
    EXPECT_EQ(c.parent_target_set, (std::vector<int>{4, 5, 6, 7}));
    EXPECT_EQ(c.child_target_set, (std::vector<int>{8, 9, 10, 11}));
    EXPECT_NEAR(c.target_offset.norm(), 0.0, 1e-15);
}

TEST(RelinkTranslations, ScaledChildStaysTouchingAtEveryWeight) {
    // Blended positions: the child grows about its own centre (1 + w)× and sinks into the base;
    // re-linking lifts it by exactly the sunk depth 0.25 w, so its bottom stays on the base's top.
    const Pair pair(base_and_child(0.25, 0.5), base_and_child(0.5, 1.0));
    const RelinkPlan plan = pair.plan();
    const std::vector<int>& child = pair.source_parts[1].vertices;
    for (const double w : {0.0, 0.1, 0.5, 0.9, 1.0}) {
        RowMatrixX3d blended = pair.source.vertices;
        const Eigen::RowVector3d centre(0, 0, 0.25);
        for (const int v : child) blended.row(v) = centre + (1 + w) * (pair.source.vertices.row(v) - centre);
        const std::vector<Vector3> t = relink_translations(plan, blended, w, 2);
        ASSERT_EQ(t.size(), 2u);
        EXPECT_EQ(t[0], Vector3::Zero()) << "the basic part never moves";
        EXPECT_NEAR((t[1] - Vector3(0, 0, 0.25 * w)).norm(), 0.0, 1e-12) << "w = " << w;
        double lowest = 1e9;
        for (const int v : child) lowest = std::min(lowest, blended(v, 2) + t[1].z());
        EXPECT_NEAR(lowest, 0.0, 1e-12) << "w = " << w;
    }
}

TEST(RelinkTranslations, ZeroAtWeightZeroAndUndoesSidewaysDrift) {
    const Pair pair(base_and_child(0.25, 0.5), base_and_child(0.25, 0.5));
    const RelinkPlan plan = pair.plan();
    // w = 0 with unmoved positions: no translation at all
    for (const Vector3& t : relink_translations(plan, pair.source.vertices, 0.0, 2)) EXPECT_EQ(t, Vector3::Zero());
    // the child drifted sideways by d during blending; source and target both connect it centred
    RowMatrixX3d blended = pair.source.vertices;
    const Eigen::RowVector3d d(0.2, -0.1, 0.05);
    for (const int v : pair.source_parts[1].vertices) blended.row(v) += d;
    const std::vector<Vector3> t = relink_translations(plan, blended, 0.6, 2);
    EXPECT_NEAR((t[1] + d.transpose()).norm(), 0.0, 1e-12);
}

TEST(RelinkTranslations, UnblendedChildFollowsItsParent) {
    // without a target connection (child not blended), c_b = c_1 and the child follows the parent
    Pair pair(base_and_child(0.25, 0.5), base_and_child(0.25, 0.5));
    pair.blended[1] = {};
    const RelinkPlan plan = pair.plan();
    ASSERT_EQ(plan.connections.size(), 1u);
    EXPECT_FALSE(plan.connections[0].has_target);
    RowMatrixX3d blended = pair.source.vertices;
    for (const int v : pair.source_parts[0].vertices) blended(v, 2) += 0.3;  // the base grew upwards
    const std::vector<Vector3> t = relink_translations(plan, blended, 0.5, 2);
    EXPECT_NEAR((t[1] - Vector3(0, 0, 0.3)).norm(), 0.0, 1e-12);
}

TEST(PlanRelinking, TableTreeHasFourConnectionsRootedAtTheTop) {
    const Shape table = test::make_table();
    const Pair pair(table, table);
    const RelinkPlan plan = pair.plan();
    EXPECT_EQ(plan.basic_part, 0);  // the top: largest bounding-box diagonal
    ASSERT_EQ(plan.connections.size(), 4u);
    std::set<int> children;
    for (const Connection& c : plan.connections) {
        EXPECT_EQ(c.parent, 0);
        children.insert(c.child);
        EXPECT_NEAR(c.gap, std::sqrt(2 * 0.05 * 0.05), 1e-12);  // leg corner to top corner
        EXPECT_EQ(c.parent_set.size(), 1u);                      // the top's nearest corner
        EXPECT_EQ(c.child_set.size(), 1u);                       // the leg's nearest top corner
    }
    EXPECT_EQ(children, (std::set<int>{1, 2, 3, 4}));
}

/// Three stacked boxes: small on medium on base; labels make the base part 1 and the medium part 2.
Shape stack() {
    test::MeshBuilder b;
    b.add_box({-0.3, -0.3, 2}, {0.3, 0.3, 2.6}, 0);  // small (part 0)
    b.add_box({-2, -2, 0}, {2, 2, 1}, 1);            // base (part 1)
    b.add_box({-1, -1, 1}, {1, 1, 2}, 2);            // medium (part 2)
    return b.build("stack");
}

TEST(PlanRelinking, ChainIsAMinimumSpanningTreeWithParentsFirst) {
    const Pair pair(stack(), stack());
    const RelinkPlan largest = pair.plan();
    EXPECT_EQ(largest.basic_part, 1);
    ASSERT_EQ(largest.connections.size(), 2u);
    EXPECT_EQ(std::pair(largest.connections[0].parent, largest.connections[0].child), std::pair(1, 2));
    EXPECT_EQ(std::pair(largest.connections[1].parent, largest.connections[1].child), std::pair(2, 0));

    const RelinkPlan central = pair.plan({.basic_part = BasicPart::Central});
    EXPECT_EQ(central.basic_part, 2);  // the medium box sits nearest the mean vertex
    ASSERT_EQ(central.connections.size(), 2u);
    EXPECT_EQ(std::pair(central.connections[0].parent, central.connections[0].child), std::pair(2, 0));  // gap 0.99
    EXPECT_EQ(std::pair(central.connections[1].parent, central.connections[1].child), std::pair(2, 1));  // gap 1.41
}

TEST(RelinkTranslations, ChildrenInheritTheirParentsTranslation) {
    // the medium box (part 2) grows 0.3 upwards and drifts sideways by d while blending: it is
    // moved back by -d, and the small box on top (part 0) rides along: -d + (d + 0.3 z) = 0.3 z
    const Pair pair(stack(), stack());
    const RelinkPlan plan = pair.plan();
    RowMatrixX3d blended = pair.source.vertices;
    const Eigen::RowVector3d d(0.15, -0.05, 0);
    for (const int v : pair.source_parts[2].vertices) {
        blended.row(v) += d;
        if (pair.source.vertices(v, 2) > 1.5) blended(v, 2) += 0.3;
    }
    const std::vector<Vector3> t = relink_translations(plan, blended, 0.5, 3);
    EXPECT_EQ(t[1], Vector3::Zero());
    EXPECT_NEAR((t[2] + d.transpose()).norm(), 0.0, 1e-12);
    EXPECT_NEAR((t[0] - Vector3(0, 0, 0.3)).norm(), 0.0, 1e-12);
}

TEST(PlanRelinking, PartsThatDoNotTouchAreStillConnected) {
    test::MeshBuilder b;
    for (int i = 0; i < 4; ++i) b.add_box({3.0 * i, 0, 0}, {3.0 * i + 1, 1.0 + (i == 2), 1.0 + (i == 2)}, i);  // part 2 largest
    const Shape s = b.build("row");
    const Pair pair(s, s);
    const RelinkPlan plan = pair.plan();
    EXPECT_EQ(plan.basic_part, 2);
    ASSERT_EQ(plan.connections.size(), 3u);
    std::vector<char> placed(4, 0);
    placed[2] = 1;
    for (const Connection& c : plan.connections) {  // parents come before their children
        EXPECT_TRUE(placed[static_cast<std::size_t>(c.parent)]) << c.parent << "->" << c.child;
        placed[static_cast<std::size_t>(c.child)] = 1;
        EXPECT_GT(c.gap, 1.9);
    }
    EXPECT_EQ(std::count(placed.begin(), placed.end(), 1), 4);
}

// ---- re-linking inside the vertex blend -----------------------------------------------------

RowMatrixX3d key_of(const VertexBlendResult& r, std::size_t k) { return test::key(r.sequence, k); }

/// Highest z of part `base` and lowest z of part `child` in key k.
std::pair<double, double> contact_heights(const RowMatrixX3d& key, const std::vector<Part>& parts, int base, int child) {
    double top = -1e9, bottom = 1e9;
    for (const int v : parts[static_cast<std::size_t>(base)].vertices) top = std::max(top, key(v, 2));
    for (const int v : parts[static_cast<std::size_t>(child)].vertices) bottom = std::min(bottom, key(v, 2));
    return {top, bottom};
}

Vector3 mean_rows(const RowMatrixX3d& P, const std::vector<int>& ids) {
    Vector3 sum = Vector3::Zero();
    for (const int id : ids) sum += P.row(id).transpose();
    return sum / static_cast<double>(ids.size());
}

TEST(RelinkInMorph, ScaledAndShiftedChildStaysOnTheBaseWhileRelinkingMovesIt) {
    // source: a block centred on a thick slab; target: the block 1.2× larger, nearer the slab's +x
    // edge, still standing on it. The nearest base vertex sets differ (all four top corners vs
    // the two +x ones), so re-linking translates the block between the ends, and it must keep it
    // standing on the slab.
    const auto shape = [](double scale, double x, const char* name) {
        test::MeshBuilder b;
        b.add_box({-1, -0.6, -0.6}, {1, 0.6, 0}, 0);
        b.add_box({x - 0.25 * scale, -0.15 * scale, 0}, {x + 0.25 * scale, 0.15 * scale, 0.4 * scale}, 1);
        return b.build(name);
    };
    const Shape source = shape(1.0, 0.0, "source"), target = shape(1.2, 0.3, "target");
    const std::vector<Part> parts = split_parts(source, triangulate(source));
    const std::vector<double> weights = {0.0, 0.25, 0.5, 0.75, 1.0};
    VertexBlendOptions options;
    options.weights = weights;
    options.matching.similarity_threshold = 0.3;
    const VertexBlendResult r = morph_vertex_blend(source, target, options);
    ASSERT_EQ(r.report.blended_parts, (std::vector<int>{0, 1}));
    ASSERT_EQ(r.report.relinking.connections.size(), 1u);
    const Connection& c = r.report.relinking.connections[0];
    EXPECT_EQ(c.parent_set, (std::vector<int>{4, 5, 6, 7}));
    EXPECT_EQ(c.parent_target_set, (std::vector<int>{5, 7}));
    options.relink = false;
    const VertexBlendResult unlinked = morph_vertex_blend(source, target, options);
    for (std::size_t k = 0; k < weights.size(); ++k) {
        const RowMatrixX3d key = key_of(r, k);
        const auto [top, bottom] = contact_heights(key, parts, 0, 1);
        EXPECT_NEAR(bottom, top, 1e-5) << "key " << k;
        const double moved = (key - key_of(unlinked, k)).cwiseAbs().maxCoeff();
        if (k == 2) {
            EXPECT_GT(moved, 1e-3) << "re-linking moves the block mid-way";
        } else if (k == 0 || k == 4) {
            EXPECT_LT(moved, 1e-5) << "and not at the ends, key " << k;
        }
    }
}

TEST(RelinkInMorph, ConnectionsFollowTheInterpolatedOffsetsAtEveryKey) {
    // different meshes (plain boxes -> subdivided boxes, the block twice as large): whatever the
    // blended geometry, after re-linking the connection points satisfy c_b(w) = (1-w) c_1 + w c_2
    test::MeshBuilder s, t;
    s.add_box({-1, -0.6, -0.2}, {1, 0.6, 0}, 0);
    s.add_box({-0.25, -0.15, 0}, {0.25, 0.15, 0.4}, 1);
    t.add_subdivided_box({-1, -0.6, -0.2}, {1, 0.6, 0}, 2, 0);
    t.add_subdivided_box({-0.5, -0.3, 0}, {0.5, 0.3, 0.8}, 3, 1);
    const Shape source = s.build("source"), target = t.build("target");
    VertexBlendOptions options;
    options.weights = {0.0, 0.25, 0.5, 0.75, 1.0};
    options.size = SizeMode::World;  // the normalized space below is the world blend's: scale (1-w)s0 + w s1
    const VertexBlendResult r = morph_vertex_blend(source, target, options);
    ASSERT_EQ(r.report.blended_parts, (std::vector<int>{0, 1}));
    ASSERT_EQ(r.report.relinking.connections.size(), 1u);
    const Connection& c = r.report.relinking.connections[0];
    ASSERT_TRUE(c.has_target);
    const Placement& ps = r.report.alignment.source;
    const Placement& pt = r.report.alignment.target;
    for (std::size_t k = 0; k < options.weights.size(); ++k) {
        const double w = options.weights[k];
        // back to the normalized space the plan lives in
        const RowMatrixX3d P = ((key_of(r, k).rowwise() - ps.centre.transpose()) / ((1 - w) * ps.scale + w * pt.scale)).eval();
        const Vector3 a = (1 - w) * mean_rows(P, c.parent_set) + w * mean_rows(P, c.parent_target_set);
        const Vector3 b = (1 - w) * mean_rows(P, c.child_set) + w * mean_rows(P, c.child_target_set);
        const Vector3 expected = (1 - w) * c.source_offset + w * c.target_offset;
        EXPECT_NEAR((b - a - expected).norm(), 0.0, 1e-5) << "key " << k;
    }
}

}  // namespace
}  // namespace shapeblend
