// The part-recombination morph of Jain et al. 2012 §3.2 and §4 (recombine/recombine.h): Algorithm 1
// gives equal hierarchies, w = 0 / w = 1 reproduce the inputs, every part switches once, symmetric
// nodes together, contact enforcement closes the enforced gaps, the object brush, multi-shape chains.
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <limits>
#include <cmath>
#include <map>
#include <set>
#include <string>
#include <vector>

#include "analysis/normalization.h"
#include "analysis/shape_analysis.h"
#include "core/errors.h"
#include "core/spatial.h"
#include "generators.h"
#include "recombine/contact_gaps.h"
#include "recombine/recombine.h"

namespace shapeblend {
namespace {

using test::MeshBuilder;

/// Coarse sampling keeps the analysis fast under the sanitizers.
AnalysisOptions coarse() {
    AnalysisOptions o;
    o.sampling.relative_spacing = 0.03;
    o.sampling.min_samples = 32;
    o.sampling.max_samples = 160;
    return o;
}

/// A chair: seat (part 0), four legs (1..4), backrest (5) at +y.
Shape make_chair(const std::string& name = "chair") {
    MeshBuilder b;
    b.add_box({-0.5, -0.5, 0.45}, {0.5, 0.5, 0.5}, 0);
    const double xs[2] = {-0.5, 0.42}, ys[2] = {-0.5, 0.42};
    int part = 1;
    for (const double y : ys)
        for (const double x : xs) b.add_box({x, y, 0.0}, {x + 0.08, y + 0.08, 0.45}, part++);
    b.add_box({-0.5, 0.42, 0.5}, {0.5, 0.5, 1.2}, part);
    return b.build(name);
}

/// A table: top (part 0) and `per_side` legs along each long side (parts 1..2·per_side).
Shape make_long_table(int per_side, const std::string& name = "table") {
    MeshBuilder b;
    b.add_box({-1.0, -0.6, 0.7}, {1.0, 0.6, 0.78}, 0);
    int part = 1;
    for (const double y : {-0.55, 0.45})
        for (int i = 0; i < per_side; ++i) {
            const double x = -0.95 + 1.8 * i / std::max(1, per_side - 1);
            b.add_box({x, y, 0.0}, {x + 0.1, y + 0.1, 0.7}, part++);
        }
    return b.build(name);
}

/// A robot: torso (0), head (1), two legs (2, 3), then per side `arms` horizontal arms, each an
/// upper arm box touching the torso and a hand box at its end.
Shape make_robot(int arms, const std::string& name = "robot") {
    MeshBuilder b;
    b.add_box({-0.3, -0.15, 1.0}, {0.3, 0.15, 1.8}, 0);
    b.add_box({-0.15, -0.12, 1.8}, {0.15, 0.12, 2.1}, 1);
    b.add_box({-0.25, -0.1, 0.0}, {-0.05, 0.1, 1.0}, 2);
    b.add_box({0.05, -0.1, 0.0}, {0.25, 0.1, 1.0}, 3);
    int part = 4;
    for (int i = 0; i < arms; ++i) {
        const double top = 1.75 - 0.7 * i / std::max(1, arms), bottom = top - 0.12;
        for (const double side : {-1.0, 1.0}) {
            const double x0 = 0.3 * side, x1 = 0.85 * side, x2 = 1.0 * side;
            b.add_box({std::min(x0, x1), -0.06, bottom}, {std::max(x0, x1), 0.06, top}, part++);
            b.add_box({std::min(x1, x2), -0.09, bottom - 0.03}, {std::max(x1, x2), 0.09, top + 0.03}, part++);
        }
    }
    return b.build(name);
}

/// A humanoid: torso (0), head (1), per side upper arm, forearm, hand, thigh, shin, foot. `arm`
/// scales the arms' length (hands hang lower), so that with long arms a hand hangs where the other
/// figure's foot is (Fig. 16).
Shape make_humanoid(double arm, const std::string& name) {
    MeshBuilder b;
    b.add_box({-0.2, -0.1, 0.9}, {0.2, 0.1, 1.5}, 0);
    b.add_box({-0.1, -0.1, 1.5}, {0.1, 0.1, 1.72}, 1);
    int part = 2;
    for (const double s : {-1.0, 1.0}) {
        const auto box = [&](double x0, double x1, double y0, double y1, double z0, double z1) {
            b.add_box({std::min(s * x0, s * x1), y0, z0}, {std::max(s * x0, s * x1), y1, z1}, part++);
        };
        const double shoulder = 1.48, upper = 0.3 * arm, fore = 0.3 * arm, hand = 0.15 * arm;
        box(0.2, 0.3, -0.05, 0.05, shoulder - upper, shoulder);
        box(0.2, 0.3, -0.05, 0.05, shoulder - upper - fore, shoulder - upper);
        box(0.21, 0.29, -0.04, 0.04, shoulder - upper - fore - hand, shoulder - upper - fore);
        box(0.04, 0.18, -0.07, 0.07, 0.5, 0.9);
        box(0.05, 0.17, -0.06, 0.06, 0.1, 0.5);
        box(0.04, 0.18, -0.06, 0.2, 0.0, 0.1);
    }
    return b.build(name);
}

struct Analysed {
    Shape shape;
    ShapeAnalysis analysis;
    explicit Analysed(Shape s, const AnalysisOptions& options = coarse()) : shape(std::move(s)), analysis(analyze(shape, options)) {}
};


/// A planned blend of two analysed shapes.
struct Blend {
    Analysed source, target;
    RecombinePlan plan;
    Blend(Shape s, Shape t, const RecombineOptions& options = {}, const AnalysisOptions& analysis = coarse())
        : source(std::move(s), analysis), target(std::move(t), analysis),
          plan(plan_recombination(source.shape, source.analysis, target.shape, target.analysis, options)) {}
    const Analysed& side(int s) const { return s == 0 ? source : target; }
};

std::vector<float> positions(const RecombinePlan& plan, double w) {
    std::vector<float> out(3 * static_cast<std::size_t>(plan.vertex_count()));
    evaluate(plan, w, out.data());
    return out;
}

/// Output vertices [begin, end) of part p of shape s.
std::pair<int, int> part_range(const RecombinePlan& plan, int s, int p) {
    const int base = s == 0 ? 0 : plan.layout[0].vertex_count();
    const auto& begin = plan.layout[static_cast<std::size_t>(s)].part_begin;
    return {base + begin[static_cast<std::size_t>(p)], base + begin[static_cast<std::size_t>(p) + 1]};
}

Vector3 at(const std::vector<float>& x, int v) {
    return {x[3 * static_cast<std::size_t>(v)], x[3 * static_cast<std::size_t>(v) + 1], x[3 * static_cast<std::size_t>(v) + 2]};
}

/// Whether every vertex of part p of shape s sits in one point.
bool collapsed(const RecombinePlan& plan, const std::vector<float>& x, int s, int p) {
    const auto [begin, end] = part_range(plan, s, p);
    for (int v = begin + 1; v < end; ++v)
        if (at(x, v) != at(x, begin)) return false;
    return true;
}

/// The largest distance of part p's vertices from their rest positions (the placed input).
double distance_from_rest(const RecombinePlan& plan, const std::vector<float>& x, int s, int p) {
    const auto [begin, end] = part_range(plan, s, p);
    const int base = s == 0 ? 0 : plan.layout[0].vertex_count();
    const auto& rest = plan.layout[static_cast<std::size_t>(s)].rest;
    double worst = 0.0;
    for (int v = begin; v < end; ++v)
        worst = std::max(worst, (at(x, v) - at(rest, v - base)).norm());
    return worst;
}

/// The surface of node `node` of shape s at positions x (fan triangles of its polygons).
SurfaceIndex node_surface(const Blend& blend, const std::vector<float>& x, int s, int node) {
    const RecombinePlan& plan = blend.plan;
    const Shape& shape = blend.side(s).shape;
    const ShapeLayout& layout = plan.layout[static_cast<std::size_t>(s)];
    const int base = s == 0 ? 0 : plan.layout[0].vertex_count();
    const auto& nodes = s == 0 ? plan.match.source_finest() : plan.match.target_finest();
    const std::set<int> parts(nodes[static_cast<std::size_t>(node)].parts.begin(), nodes[static_cast<std::size_t>(node)].parts.end());
    std::vector<Eigen::RowVector3i> tris;
    for (int f = 0; f < shape.face_count(); ++f) {
        if (!parts.count(blend.side(s).analysis.face_parts[static_cast<std::size_t>(f)])) continue;
        const int o = shape.face_offsets[static_cast<std::size_t>(f)], e = shape.face_offsets[static_cast<std::size_t>(f) + 1];
        for (int c = o + 1; c + 1 < e; ++c)
            tris.emplace_back(layout.corner[static_cast<std::size_t>(o)], layout.corner[static_cast<std::size_t>(c)],
                              layout.corner[static_cast<std::size_t>(c) + 1]);
    }
    RowMatrixX3d V(layout.vertex_count(), 3);
    for (int v = 0; v < layout.vertex_count(); ++v) V.row(v) = at(x, base + v).transpose();
    RowMatrixX3i T(static_cast<Eigen::Index>(tris.size()), 3);
    for (std::size_t i = 0; i < tris.size(); ++i) T.row(static_cast<Eigen::Index>(i)) = tris[i];
    return SurfaceIndex(V, T);
}

/// The gap a spring should close, measured on the surfaces at positions x near the spring's
/// contact point p (node a's, moved by t_a): the surface point of a nearest to p lies this far from
/// b's surface (or the other way round, whichever is smaller) — a distance between the two surfaces,
/// 0 where they touch there.
double contact_gap(const Blend& blend, const std::vector<float>& x, const ContactSpring& e, const Vector3& ta) {
    const Vector3 p = e.point_a + ta;
    const SurfaceIndex a = node_surface(blend, x, e.shape_a, e.node_a), b = node_surface(blend, x, e.shape_b, e.node_b);
    return std::min(std::sqrt(b.squared_distance(a.closest_point(p))), std::sqrt(a.squared_distance(b.closest_point(p))));
}

std::vector<double> sweep(int count) {
    std::vector<double> w;
    for (int i = 0; i < count; ++i) w.push_back(static_cast<double>(i) / (count - 1));
    return w;
}

const Blend& chair_to_table() {
    static const Blend blend(make_chair(), make_long_table(3));
    return blend;
}
const Blend& robot_to_more_arms() {
    static const Blend blend(make_robot(1), make_robot(2));
    return blend;
}
const Blend& short_to_long_arms() {
    static const Blend blend(make_humanoid(1.0, "short arms"), make_humanoid(2.1, "long arms"));
    return blend;
}

TEST(RecombineMatching, HierarchiesEndWithEqualLevelsAndOneToOneNodes) {
    const Analysed chair(make_chair()), table(make_long_table(3)), one(make_robot(1)), two(make_robot(2));
    const std::vector<std::pair<const Analysed*, const Analysed*>> cases = {{&chair, &table}, {&table, &chair}, {&one, &two}, {&two, &one}};
    for (const auto& [source, target] : cases) {
        const Shape& s = source->shape;
        const Shape& t = target->shape;
        const RecombinePlan plan = plan_recombination(s, source->analysis, t, target->analysis);
        const std::array<const Analysed*, 2> side_of = {source, target};
        const HierarchyMatch& m = plan.match;
        SCOPED_TRACE(s.name + " -> " + t.name);
        ASSERT_EQ(m.source.size(), m.target.size());
        EXPECT_EQ(m.source.size(), source->analysis.hierarchy.levels.size());  // one target level per source level
        for (std::size_t k = 0; k < m.source.size(); ++k) {
            ASSERT_EQ(m.source[k].size(), m.target[k].size()) << "level " << k;
            for (int level_side = 0; level_side < 2; ++level_side) {
                const auto& level = level_side == 0 ? m.source[k] : m.target[k];
                std::multiset<int> seen;
                for (const MatchedNode& node : level) seen.insert(node.parts.begin(), node.parts.end());
                EXPECT_EQ(static_cast<int>(seen.size()), side_of[static_cast<std::size_t>(level_side)]->analysis.part_count()) << "level " << k;
                EXPECT_EQ(std::set<int>(seen.begin(), seen.end()).size(), seen.size()) << "level " << k;
            }
            for (std::size_t j = 0; j < m.source[k].size(); ++j) {
                EXPECT_FALSE(m.target[k][j].parts.empty());
                EXPECT_EQ(m.source[k][j].parent, m.target[k][j].parent);
                EXPECT_EQ(m.source[k][j].children, m.target[k][j].children);
            }
        }
        EXPECT_EQ(plan.slot_count(), static_cast<int>(m.source.back().size()));
        EXPECT_EQ(m.target_disconnected, 0);  // every target node below the root is contact-connected
    }
}

TEST(RecombineMatching, MoreTargetPartsAreRegroupedIntoTheMatchedNodes) {
    // Two arms per side against one: the target's extra arms join a node (with the torso they
    // touch) instead of taking a source node away; the first arms match the source's arms.
    const Blend& blend = robot_to_more_arms();
    const auto& slot_t = blend.plan.part_slot[1];
    const auto& slot_s = blend.plan.part_slot[0];
    EXPECT_EQ(blend.plan.slot_count(), 8);  // the source's eight parts, one node each
    for (int p = 0; p < 8; ++p) EXPECT_EQ(slot_t[static_cast<std::size_t>(p)], slot_s[static_cast<std::size_t>(p)]) << "part " << p;
    for (int p = 8; p < 12; ++p) EXPECT_EQ(slot_t[static_cast<std::size_t>(p)], slot_s[0]) << "extra arm part " << p;
}

TEST(RecombineMatching, HierarchicalMatchingKeepsHandsWhereNearestPartMapsThemToFeet) {
    // Fig. 16: the target's long arms hang their hands next to the source's feet. Matching every
    // target part to the nearest source part (positions only, placed against the source) sends each
    // hand to a foot; Algorithm 1 compares positions inside the matched parents (the arms) and keeps
    // every part with its namesake (both figures number their parts alike).
    const Blend& blend = short_to_long_arms();
    const ShapeAnalysis& sa = blend.source.analysis;
    const ShapeAnalysis& ta = blend.target.analysis;
    const RigidPlacement& placed = blend.plan.layout[1].placement;
    const int hands[2] = {4, 10}, feet[2] = {7, 13};
    int baseline_right = 0, hierarchical_right = 0;
    for (int p = 0; p < ta.part_count(); ++p) {
        const Vector3 c = placed.apply(ta.frames[static_cast<std::size_t>(p)].centre);
        int nearest = 0;
        for (int q = 1; q < sa.part_count(); ++q)
            if ((sa.frames[static_cast<std::size_t>(q)].centre - c).norm() < (sa.frames[static_cast<std::size_t>(nearest)].centre - c).norm())
                nearest = q;
        baseline_right += nearest == p;
        const MatchedNode& node = blend.plan.match.source_finest()[static_cast<std::size_t>(blend.plan.part_slot[1][static_cast<std::size_t>(p)])];
        hierarchical_right += std::count(node.parts.begin(), node.parts.end(), p) > 0;
        for (int i = 0; i < 2; ++i)
            if (p == hands[i]) {
                EXPECT_EQ(nearest, feet[i]) << "the baseline should send hand " << p << " to the foot";
                EXPECT_TRUE(std::count(node.parts.begin(), node.parts.end(), hands[i])) << "hand " << p;
                EXPECT_FALSE(std::count(node.parts.begin(), node.parts.end(), feet[i])) << "hand " << p;
            }
    }
    EXPECT_EQ(hierarchical_right, ta.part_count());
    EXPECT_LT(baseline_right, ta.part_count() - 2);
}

TEST(RecombineMatching, LocalFramesMatchAStretchedCopyPartForPart) {
    // Fig. 8: positions are compared in the parents' eigen-frames, which normalise each parent's
    // extent. A copy stretched 1.8× in height (and 1.3× in width) matches part for part, though in
    // world coordinates its limbs reach past the source's. (The hands' small contact faces need
    // more samples per part than the other tests' analyses take.)
    const Shape source = make_humanoid(1.0, "figure");
    Shape stretched = source;
    stretched.name = "stretched figure";
    stretched.vertices.col(2) *= 1.8;
    stretched.vertices.col(0) *= 1.3;
    AnalysisOptions finer = coarse();
    finer.sampling.min_samples = 96;
    const Blend blend(source, stretched, {}, finer);
    ASSERT_EQ(blend.target.analysis.adjacency, blend.source.analysis.adjacency);
    for (int p = 0; p < blend.target.analysis.part_count(); ++p) {
        const MatchedNode& node = blend.plan.match.source_finest()[static_cast<std::size_t>(blend.plan.part_slot[1][static_cast<std::size_t>(p)])];
        EXPECT_EQ(node.parts, std::vector<int>{p}) << "target part " << p;
    }
    EXPECT_EQ(blend.plan.match.source_merges, 0);
}

TEST(RecombineMorph, KeyZeroIsTheSourceAndTheLastKeyTheTargetCentredOnIt) {
    RecombineOptions options;
    options.alignment.mode = AlignmentMode::Centres;  // placement known independently: centroids matched
    options.weights = {0.0, 0.5, 1.0};
    const Analysed source(make_chair()), target(make_long_table(3));
    const RecombineResult r = recombine(source.shape, source.analysis, target.shape, target.analysis, options);
    const MorphSequence& seq = r.sequence;
    ASSERT_EQ(seq.keys.size(), 3u * 3u * static_cast<std::size_t>(seq.vertex_count));
    EXPECT_EQ(seq.face_offsets.size(), static_cast<std::size_t>(source.shape.face_count() + target.shape.face_count() + 1));
    const Vector3 shift = shape_frame(source.shape, triangulate(source.shape)).centroid -
                          shape_frame(target.shape, triangulate(target.shape)).centroid;
    const std::size_t N3 = 3 * static_cast<std::size_t>(seq.vertex_count);
    const std::vector<float> first(seq.keys.begin(), seq.keys.begin() + static_cast<std::ptrdiff_t>(N3));
    const std::vector<float> last(seq.keys.end() - static_cast<std::ptrdiff_t>(N3), seq.keys.end());
    for (int v = 0; v < seq.vertex_count; ++v) {
        const int i = seq.vertex_index[static_cast<std::size_t>(v)];
        if (seq.vertex_shape[static_cast<std::size_t>(v)] == 0) {
            EXPECT_EQ(at(first, v), Vector3(source.shape.vertices.row(i).cast<float>().cast<double>().transpose())) << v;
        } else {
            const Vector3 expected = target.shape.vertices.row(i).transpose() + shift;
            EXPECT_LT((at(last, v) - expected).norm(), 1e-6) << v;
        }
    }
    for (int p = 0; p < target.analysis.part_count(); ++p) EXPECT_TRUE(collapsed(r.plan, first, 1, p)) << "target part " << p;
    for (int p = 0; p < source.analysis.part_count(); ++p) EXPECT_TRUE(collapsed(r.plan, last, 0, p)) << "source part " << p;
    // The topology points back into both inputs.
    for (std::size_t f = 0; f < seq.face_shape.size(); ++f) {
        const Shape& shape = seq.face_shape[f] == 0 ? source.shape : target.shape;
        const int g = seq.face_index[f];
        ASSERT_EQ(seq.face_offsets[f + 1] - seq.face_offsets[f], shape.face_offsets[static_cast<std::size_t>(g) + 1] - shape.face_offsets[static_cast<std::size_t>(g)]);
        for (int c = 0; c < seq.face_offsets[f + 1] - seq.face_offsets[f]; ++c) {
            const int v = seq.face_indices[static_cast<std::size_t>(seq.face_offsets[f] + c)];
            EXPECT_EQ(seq.vertex_shape[static_cast<std::size_t>(v)], seq.face_shape[f]);
            EXPECT_EQ(seq.vertex_index[static_cast<std::size_t>(v)], shape.face_indices[static_cast<std::size_t>(shape.face_offsets[static_cast<std::size_t>(g)] + c)]);
        }
    }
}

TEST(RecombineMorph, WeightZeroAndOneGiveEveryPartInPlaceWithDefaultPlacement) {
    for (const Blend* blend : {&chair_to_table(), &robot_to_more_arms()}) {
        const std::vector<float> x0 = positions(blend->plan, 0.0), x1 = positions(blend->plan, 1.0);
        for (int p = 0; p < blend->source.analysis.part_count(); ++p) {
            EXPECT_EQ(distance_from_rest(blend->plan, x0, 0, p), 0.0) << blend->source.shape.name << " part " << p;
            EXPECT_TRUE(collapsed(blend->plan, x1, 0, p));
        }
        for (int p = 0; p < blend->target.analysis.part_count(); ++p) {
            EXPECT_EQ(distance_from_rest(blend->plan, x1, 1, p), 0.0) << blend->target.shape.name << " part " << p;
            EXPECT_TRUE(collapsed(blend->plan, x0, 1, p));
        }
        // The target at rest is the target moved rigidly (its own size kept).
        const ShapeLayout& layout = blend->plan.layout[1];
        for (int v = 1; v < layout.vertex_count(); ++v) {
            const Vector3 a = blend->target.shape.vertices.row(layout.vertex[static_cast<std::size_t>(v)]).transpose();
            const Vector3 b = blend->target.shape.vertices.row(layout.vertex[0]).transpose();
            EXPECT_NEAR((at(layout.rest, v) - at(layout.rest, 0)).norm(), (a - b).norm(), 1e-5);
        }
    }
}

TEST(RecombineMorph, EveryPartSwitchesExactlyOnceAndNeverBack) {
    for (const Blend* blend : {&chair_to_table(), &robot_to_more_arms()}) {
        std::vector<std::vector<float>> keys;
        for (const double w : sweep(41)) keys.push_back(positions(blend->plan, w));
        for (int s = 0; s < 2; ++s)
            for (int p = 0; p < blend->side(s).analysis.part_count(); ++p) {
                std::vector<bool> present;
                for (const auto& x : keys) present.push_back(!collapsed(blend->plan, x, s, p));
                int switches = 0;
                for (std::size_t i = 1; i < present.size(); ++i) switches += present[i] != present[i - 1];
                EXPECT_EQ(present.front(), s == 0) << blend->side(s).shape.name << " part " << p;
                EXPECT_EQ(switches, 1) << blend->side(s).shape.name << " part " << p;
            }
        // the schedule: every threshold strictly inside (0, 1)
        for (const double t : blend->plan.schedule.threshold) EXPECT_TRUE(t > 0.0 && t < 1.0) << t;
    }
}

TEST(RecombineMorph, MirroredLegsSwitchInTheSameKey) {
    const Blend& blend = chair_to_table();
    const auto& slot = blend.plan.part_slot[0];
    // legs 1 (−x, −y) ↔ 2 (+x, −y) and 3 ↔ 4 are mirror images through x = 0
    for (const auto& [a, b] : {std::pair{1, 2}, std::pair{3, 4}}) {
        const int sa = slot[static_cast<std::size_t>(a)], sb = slot[static_cast<std::size_t>(b)];
        ASSERT_NE(sa, sb);
        EXPECT_EQ(blend.plan.schedule.group[static_cast<std::size_t>(sa)], blend.plan.schedule.group[static_cast<std::size_t>(sb)]);
        for (const double w : sweep(21)) {
            const std::vector<float> x = positions(blend.plan, w);
            EXPECT_EQ(collapsed(blend.plan, x, 0, a), collapsed(blend.plan, x, 0, b)) << "w " << w;
        }
    }
    // Without the rule the legs switch one by one.
    RecombinePlan plan = blend.plan;
    reschedule(plan, SwitchOrder::CentredBySize, false, {});
    EXPECT_NE(plan.schedule.threshold[static_cast<std::size_t>(slot[1])], plan.schedule.threshold[static_cast<std::size_t>(slot[2])]);
}

TEST(RecombineContacts, EnforcedGapsCloseOnAChairIntoATableAndARobotWithMoreArms) {
    for (const Blend* blend : {&chair_to_table(), &robot_to_more_arms()}) {
        const double cd = blend->plan.contacts.contact_distance;
        ASSERT_GT(cd, 0.0);
        int cross = 0;
        RecombinePlan layout = blend->plan;
        layout.renormalize = false;  // the gaps of the layout itself (the size track scales the whole in-between)
        for (const double w : sweep(21)) {
            const ContactSolution solution = solve_layout(blend->plan, w);
            EXPECT_LE(solution.residual, 1e-3 * cd) << blend->source.shape.name << " w " << w;
            const std::vector<float> x = positions(layout, w);
            for (const ContactSpring& e : solution.springs) {
                cross += e.shape_a != e.shape_b;
                EXPECT_LT(contact_gap(*blend, x, e, solution.translation[static_cast<std::size_t>(e.shape_a)][static_cast<std::size_t>(e.node_a)]), cd)
                    << blend->source.shape.name << " w " << w << " spring " << e.shape_a << ":" << e.node_a << " - "
                    << e.shape_b << ":" << e.node_b << (e.bidirectional ? " (bidirectional)" : " (unidirectional)");
            }
        }
        EXPECT_GT(cross, 0) << "the blend should join nodes of different shapes";
    }
}

/// Issue 12 item 2: contact_gaps reports, per key, the largest gap of the enforced springs (each: its
/// closest contact sample to the partner's surface, here on the evaluated layout), within the contact
/// distance, and the size track's scale of the key.
TEST(RecombineContacts, TheReportedGapsAreTheLargestSurfaceGapOfEveryKey) {
    for (const Blend* blend : {&chair_to_table(), &robot_to_more_arms()}) {
        const double cd = blend->plan.contacts.contact_distance;
        const std::vector<double> weights = sweep(11);
        const std::vector<KeyContactGaps> gaps = contact_gaps(blend->plan, blend->source.shape, blend->target.shape, weights);
        ASSERT_EQ(gaps.size(), weights.size());
        RecombinePlan layout = blend->plan;
        layout.renormalize = false;
        for (std::size_t k = 0; k < weights.size(); ++k) {
            const double w = weights[k];
            const ContactSolution solution = solve_layout(blend->plan, w);
            const std::vector<float> x = positions(layout, w);
            double worst = 0.0;  // per spring: the closest contact sample of either end to the other end's surface at x
            for (const ContactSpring& e : solution.springs) {
                double gap = std::numeric_limits<double>::infinity();
                const int shape[2] = {e.shape_a, e.shape_b}, node[2] = {e.node_a, e.node_b};
                for (int end = 0; end < 2; ++end) {
                    const SurfaceIndex other = node_surface(*blend, x, shape[1 - end], node[1 - end]);
                    const Vector3 t = solution.translation[static_cast<std::size_t>(shape[end])][static_cast<std::size_t>(node[end])];
                    for (const NodeContact& c : blend->plan.contacts.contacts[static_cast<std::size_t>(shape[end])])
                        if (c.node == node[end] && c.partner == node[1 - end])
                            for (const Vector3& p : c.points) gap = std::min(gap, std::sqrt(other.squared_distance(p + t)));
                }
                worst = std::max(worst, gap);
            }
            EXPECT_EQ(gaps[k].weight, w);
            EXPECT_EQ(gaps[k].springs, static_cast<int>(solution.springs.size()));
            EXPECT_NEAR(gaps[k].largest, worst, 1e-3 * cd) << blend->source.shape.name << " w " << w;
            EXPECT_LE(gaps[k].largest, cd) << blend->source.shape.name << " w " << w;
            // The scale: the key as evaluated (on the size track) against the layout, both whole arrays.
            const std::vector<float> scaled = positions(blend->plan, w);
            const auto diagonal = [](const std::vector<float>& y) {
                const Eigen::Map<const RowMatrixX3f> Y(y.data(), static_cast<Eigen::Index>(y.size() / 3), 3);
                return static_cast<double>((Y.colwise().maxCoeff() - Y.colwise().minCoeff()).norm());
            };
            EXPECT_NEAR(gaps[k].scale, diagonal(scaled) / diagonal(x), 1e-5) << blend->source.shape.name << " w " << w;
        }
        EXPECT_EQ(gaps.front().scale, 1.0);
        EXPECT_EQ(gaps.back().scale, 1.0);
    }
}

TEST(RecombineContacts, WithoutEnforcementNodesStayWhereTheyWereAndGapsOpen) {
    RecombinePlan plan = chair_to_table().plan;
    const Blend& blend = chair_to_table();
    plan.enforcement.enabled = false;
    double worst = 0.0;
    for (const double w : sweep(11)) {
        const ContactSolution enforced = solve_layout(blend.plan, w);
        const std::vector<float> x = positions(plan, w);
        for (const ContactSpring& e : enforced.springs)
            if (e.shape_a != e.shape_b) worst = std::max(worst, contact_gap(blend, x, e, Vector3::Zero()));
    }
    EXPECT_GT(worst, 10 * blend.plan.contacts.contact_distance);  // the chair's legs are shorter than the table's
}

TEST(RecombineContacts, TheLastSolutionIsReusedOnlyForTheSameSlotChoiceAndOptions) {
    RecombinePlan plan = chair_to_table().plan;  // (a copy: its memo starts empty)
    const auto same = [](const ContactSolution& a, const ContactSolution& b) {
        return a.from_target == b.from_target && a.translation == b.translation && a.collapse == b.collapse &&
               a.iterations == b.iterations && a.springs.size() == b.springs.size();
    };
    int reused = 0;
    std::vector<char> previous;
    for (const double w : sweep(41)) {  // every solution as a fresh solve, bit for bit
        const std::vector<char> choice = slots_from_target(plan, w);
        reused += choice == previous;
        previous = choice;
        EXPECT_TRUE(same(solve_layout(plan, w), enforce_contacts(plan.contacts, choice, plan.enforcement))) << w;
    }
    EXPECT_GT(reused, 0);  // (the sweep does pass weights of the same choice)
    const double w = 0.5;
    const ContactSolution enforced = solve_layout(plan, w);
    ASSERT_GT(enforced.iterations, 0);
    plan.enforcement.enabled = false;  // other options: solved again
    const ContactSolution loose = solve_layout(plan, w);
    EXPECT_EQ(loose.iterations, 0);
    EXPECT_TRUE(same(loose, enforce_contacts(plan.contacts, slots_from_target(plan, w), plan.enforcement)));
    RecombinePlan copy = plan;  // a copy does not share the memo
    copy.enforcement.enabled = true;
    EXPECT_TRUE(same(solve_layout(copy, w), enforced));
    EXPECT_TRUE(same(solve_layout(plan, w), loose));
}

TEST(RecombineContacts, AbsentPartsCollapseOntoTheSurfaceTheyAttachTo) {
    // At w = 0 every target node is absent: a node with contacts collapses to its attachment, a
    // point on a (present) source node's surface.
    const Blend& blend = robot_to_more_arms();
    const ContactSolution solution = solve_layout(blend.plan, 0.0);
    const std::vector<float> x = positions(blend.plan, 0.0);
    const Triangulation tri = triangulate(blend.source.shape);
    const SurfaceIndex source_surface(blend.source.shape.vertices, tri.triangles);
    for (int j = 0; j < blend.plan.slot_count(); ++j) {
        if (blend.plan.contacts.of_node[1][static_cast<std::size_t>(j)].empty()) continue;
        EXPECT_LT(std::sqrt(source_surface.squared_distance(solution.collapse[1][static_cast<std::size_t>(j)])),
                  blend.source.analysis.samples[0].spacing) << "target node " << j;
    }
}

TEST(RecombineBrush, BrushedNodesComeFromTheTargetAtEveryWeightWithTheirMirrorImages) {
    const Blend& blend = chair_to_table();
    RecombinePlan plan = blend.plan;
    reschedule(plan, SwitchOrder::CentredBySize, true, {1});  // source leg 1
    const int slot1 = plan.part_slot[0][1], slot2 = plan.part_slot[0][2];
    EXPECT_TRUE(slots_from_target(plan, 0.0)[static_cast<std::size_t>(slot1)]);
    EXPECT_TRUE(slots_from_target(plan, 0.0)[static_cast<std::size_t>(slot2)]);  // its mirror image
    const std::vector<float> x = positions(plan, 0.0);
    EXPECT_TRUE(collapsed(plan, x, 0, 1));
    EXPECT_TRUE(collapsed(plan, x, 0, 2));
    EXPECT_FALSE(collapsed(plan, x, 0, 0));  // the seat stays
    for (const int p : plan.match.target_finest()[static_cast<std::size_t>(slot1)].parts) EXPECT_FALSE(collapsed(plan, x, 1, p));
    int free = 0;
    for (const double t : plan.schedule.threshold)
        if (std::isfinite(t)) {
            EXPECT_TRUE(t > 0.0 && t < 1.0);
            ++free;
        }
    EXPECT_GT(free, 0);
    // Clearing the brush restores the blend.
    reschedule(plan, SwitchOrder::CentredBySize, true, {});
    EXPECT_EQ(positions(plan, 0.0), positions(blend.plan, 0.0));
    // The option does the same in one call; a part id out of range is refused.
    RecombineOptions options;
    options.brush = {1};
    const RecombinePlan brushed = plan_recombination(blend.source.shape, blend.source.analysis, blend.target.shape,
                                                     blend.target.analysis, options);
    EXPECT_TRUE(slots_from_target(brushed, 0.0)[static_cast<std::size_t>(slot1)]);
    options.brush = {99};
    EXPECT_THROW(plan_recombination(blend.source.shape, blend.source.analysis, blend.target.shape, blend.target.analysis, options),
                 InvalidInput);
}

TEST(RecombineChain, ThreeShapesOneSequenceEachShapeAtItsWeight) {
    const Analysed a(make_robot(1, "one")), b(make_robot(2, "two")), c(make_humanoid(1.0, "human"));
    RecombineOptions options;
    options.weights = sweep(9);
    const MorphSequence seq = recombine_chain({&a.shape, &b.shape, &c.shape}, {&a.analysis, &b.analysis, &c.analysis}, options);
    const ChainPlan chain = plan_chain({&a.shape, &b.shape, &c.shape}, {&a.analysis, &b.analysis, &c.analysis}, options);
    ASSERT_EQ(seq.vertex_count, chain.vertex_count());
    const std::size_t N3 = 3 * static_cast<std::size_t>(seq.vertex_count);
    const auto key = [&](std::size_t k) { return std::vector<float>(seq.keys.begin() + static_cast<std::ptrdiff_t>(k * N3), seq.keys.begin() + static_cast<std::ptrdiff_t>((k + 1) * N3)); };
    // Shape i in place at w = i/2 (keys 0, 4, 8), the others collapsed.
    const std::array<const Analysed*, 3> shapes = {&a, &b, &c};
    for (int i = 0; i < 3; ++i) {
        const std::vector<float> x = key(static_cast<std::size_t>(4 * i));
        for (int s = 0; s < 3; ++s) {
            const RecombinePlan& plan = chain.blends[static_cast<std::size_t>(s == 0 ? 0 : s - 1)];
            const int side = s == 0 ? 0 : 1;
            const ShapeLayout& layout = plan.layout[static_cast<std::size_t>(side)];
            for (int p = 0; p < shapes[static_cast<std::size_t>(s)]->analysis.part_count(); ++p) {
                const int begin = chain.vertex_offset[static_cast<std::size_t>(s)] + layout.part_begin[static_cast<std::size_t>(p)];
                const int end = chain.vertex_offset[static_cast<std::size_t>(s)] + layout.part_begin[static_cast<std::size_t>(p) + 1];
                bool in_place = true, point = true;
                for (int v = begin; v < end; ++v) {
                    in_place = in_place && at(x, v) == at(layout.rest, v - chain.vertex_offset[static_cast<std::size_t>(s)]);
                    point = point && at(x, v) == at(x, begin);
                }
                if (s == i) EXPECT_TRUE(in_place) << "shape " << s << " part " << p << " at w " << i / 2.0;
                else EXPECT_TRUE(point) << "shape " << s << " part " << p << " at w " << i / 2.0;
            }
        }
    }
    // The middle shape stands where both of its blends put it.
    EXPECT_EQ(chain.blends[0].layout[1].rest, chain.blends[1].layout[0].rest);
    std::vector<float> direct(N3);
    evaluate_chain(chain, options.weights[3], direct.data());
    EXPECT_EQ(direct, key(3));
    EXPECT_THROW(recombine_chain({&a.shape}, {&a.analysis}, options), InvalidInput);
}

TEST(RecombineMorph, EvaluateEqualsTheKeysAndOrdersAreSelectable) {
    const Blend& blend = robot_to_more_arms();
    const std::vector<double> weights = sweep(5);
    const MorphSequence seq = recombination_sequence(blend.plan, blend.source.shape, blend.target.shape, weights);
    const std::size_t N3 = 3 * static_cast<std::size_t>(seq.vertex_count);
    for (std::size_t k = 0; k < weights.size(); ++k)
        EXPECT_EQ(positions(blend.plan, weights[k]),
                  std::vector<float>(seq.keys.begin() + static_cast<std::ptrdiff_t>(k * N3), seq.keys.begin() + static_cast<std::ptrdiff_t>((k + 1) * N3)));
    RecombinePlan plan = blend.plan;
    reschedule(plan, SwitchOrder::BottomUp, false, {});
    // bottom up: the legs (lowest) switch first, the head (highest) last
    const auto& slot = plan.part_slot[0];
    EXPECT_LT(plan.schedule.threshold[static_cast<std::size_t>(slot[2])], plan.schedule.threshold[static_cast<std::size_t>(slot[1])]);
    EXPECT_EQ(plan.schedule.order.back(), slot[1]);
}

TEST(RecombineMorph, OnePartShapesSwapWholeInTheMiddle) {
    const Blend blend(test::make_centred_box(1, 2, 3, "box"), test::make_tetrahedron());
    ASSERT_EQ(blend.plan.slot_count(), 1);
    EXPECT_DOUBLE_EQ(blend.plan.schedule.threshold[0], 0.5);
    EXPECT_FALSE(collapsed(blend.plan, positions(blend.plan, 0.49), 0, 0));
    EXPECT_TRUE(collapsed(blend.plan, positions(blend.plan, 0.5), 0, 0));
    EXPECT_FALSE(collapsed(blend.plan, positions(blend.plan, 0.5), 1, 0));
    // no contacts: an absent shape collapses to its centre
    const ContactSolution solution = solve_layout(blend.plan, 0.0);
    EXPECT_LT((solution.collapse[1][0] - blend.plan.contacts.centre[1][0]).norm(), 1e-12);
}

TEST(RecombineMorph, InputsThatDoNotFitAreInvalidInput) {
    const Blend& blend = chair_to_table();
    // an analysis of another shape
    EXPECT_THROW(plan_recombination(blend.source.shape, blend.target.analysis, blend.target.shape, blend.target.analysis), InvalidInput);
    RecombineOptions options;
    options.weights = {0.5, 0.2};
    EXPECT_THROW(recombine(blend.source.shape, blend.source.analysis, blend.target.shape, blend.target.analysis, options), InvalidInput);
    options = {};
    options.enforcement.omega = 2.0;
    EXPECT_THROW(plan_recombination(blend.source.shape, blend.source.analysis, blend.target.shape, blend.target.analysis, options),
                 InvalidInput);
    EXPECT_THROW(slots_from_target(blend.plan, 1.5), InvalidInput);
    // a sequence for shapes the plan was not made for
    EXPECT_THROW(recombination_sequence(blend.plan, blend.target.shape, blend.target.shape, {0.0, 1.0}), InvalidInput);
    // cancellation
    EXPECT_THROW(plan_recombination(blend.source.shape, blend.source.analysis, blend.target.shape, blend.target.analysis, {},
                                    Progress([](double, const std::string&) { return false; })),
                 Cancelled);
}
}  // namespace
}  // namespace shapeblend
