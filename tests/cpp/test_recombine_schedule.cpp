// Shape interpolation of Jain et al. 2012 §3.2.2 (recombine/switch_order.h) and the node frames of
// Algorithm 1 (recombine/node_frames.h) on synthetic inputs.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numeric>
#include <vector>

#include "analysis/eigen_transform.h"
#include "core/errors.h"
#include "generators.h"
#include "recombine/node_frames.h"
#include "recombine/switch_order.h"

namespace shapeblend {
namespace {

SwitchInput sizes(std::vector<double> s) {
    SwitchInput in;
    in.size = std::move(s);
    in.height.assign(in.size.size(), 0.0);
    return in;
}

/// The slots' sizes in switching order.
std::vector<double> sizes_in_order(const SwitchInput& in, const SwitchSchedule& s) {
    std::vector<double> out;
    for (const int j : s.order) out.push_back(in.size[static_cast<std::size_t>(j)]);
    return out;
}

TEST(RecombineSchedule, CentredBySizePutsTheLargestAtHalfAndSizesFallTowardsBothEnds) {
    const SwitchInput in = sizes({3, 9, 1, 7, 5, 2, 8});
    const SwitchSchedule s = schedule_switches(in, SwitchOrder::CentredBySize);
    EXPECT_DOUBLE_EQ(s.threshold[1], 0.5);  // the largest (9) of 7 slots: index 3, (3 + ½)/7
    const std::vector<double> order = sizes_in_order(in, s);
    const auto peak = std::max_element(order.begin(), order.end()) - order.begin();
    EXPECT_EQ(peak, 3);
    EXPECT_TRUE(std::is_sorted(order.begin(), order.begin() + peak + 1));                     // rising to the middle
    EXPECT_TRUE(std::is_sorted(order.begin() + peak, order.end(), std::greater<double>()));  // falling after it
    // the paper's rule j < w·n, evaluated at interval centres: thresholds (i + ½)/n in order
    for (std::size_t i = 0; i < s.order.size(); ++i)
        EXPECT_DOUBLE_EQ(s.threshold[static_cast<std::size_t>(s.order[i])], (static_cast<double>(i) + 0.5) / 7.0);
}

TEST(RecombineSchedule, OtherCriteriaOrderAsNamed) {
    SwitchInput in = sizes({3, 9, 1, 7});
    in.height = {0.5, -1.0, 2.0, 0.0};
    EXPECT_EQ(schedule_switches(in, SwitchOrder::LargestFirst).order, (std::vector<int>{1, 3, 0, 2}));
    EXPECT_EQ(schedule_switches(in, SwitchOrder::SmallestFirst).order, (std::vector<int>{2, 0, 3, 1}));
    EXPECT_EQ(schedule_switches(in, SwitchOrder::Matching).order, (std::vector<int>{0, 1, 2, 3}));
    EXPECT_EQ(schedule_switches(in, SwitchOrder::BottomUp).order, (std::vector<int>{1, 3, 0, 2}));
}

TEST(RecombineSchedule, GroupsSwitchTogetherAndEveryThresholdLiesInsideTheBlend) {
    SwitchInput in = sizes({1, 1, 5, 2, 2, 3});
    in.groups = {{0, 1}, {2}, {3, 4}, {5}};
    for (const SwitchOrder order : {SwitchOrder::CentredBySize, SwitchOrder::LargestFirst, SwitchOrder::SmallestFirst,
                                    SwitchOrder::Matching, SwitchOrder::BottomUp}) {
        const SwitchSchedule s = schedule_switches(in, order);
        EXPECT_EQ(s.threshold[0], s.threshold[1]);
        EXPECT_EQ(s.threshold[3], s.threshold[4]);
        for (const double t : s.threshold) EXPECT_TRUE(t > 0.0 && t < 1.0);
        // monotone: once from the target, always from the target
        for (int j = 0; j < 6; ++j) {
            bool before = false;
            for (int i = 0; i <= 100; ++i) {
                const bool now = s.from_target(j, i / 100.0);
                EXPECT_TRUE(now || !before);
                before = now;
            }
            EXPECT_FALSE(s.from_target(j, 0.0));
            EXPECT_TRUE(s.from_target(j, 1.0));
        }
    }
}

TEST(RecombineSchedule, ForcedSlotsComeFromTheTargetAtEveryWeightAndTheRestShareTheBlend) {
    SwitchInput in = sizes({1, 2, 3, 4});
    in.groups = {{0}, {1, 2}, {3}};
    in.forced = {2};
    const SwitchSchedule s = schedule_switches(in, SwitchOrder::Matching);
    EXPECT_TRUE(s.from_target(1, 0.0) && s.from_target(2, 0.0));  // forced with its group
    EXPECT_DOUBLE_EQ(s.threshold[0], 0.25);                       // two slots left: (0 + ½)/2
    EXPECT_DOUBLE_EQ(s.threshold[3], 0.75);
    in.forced = {7};
    EXPECT_THROW(schedule_switches(in), InvalidInput);
    in.forced.clear();
    in.groups = {{0, 1}, {1, 2, 3}};
    EXPECT_THROW(schedule_switches(in), InvalidInput);
}

TEST(RecombineSchedule, SlotGroupsAreTheComponentsOfThePairs) {
    EXPECT_EQ(slot_groups(6, {{0, 3}, {3, 5}, {1, 2}}), (std::vector<std::vector<int>>{{0, 3, 5}, {1, 2}, {4}}));
    EXPECT_THROW(slot_groups(3, {{0, 3}}), InvalidInput);
}

TEST(RecombineSchedule, SymmetricSlotsByTheAreaTheSymmetryRelatesBothWays) {
    // Parts 0 (large, on the mirror plane) and 1, 2 (mirror images).
    Hierarchy h;
    HierarchyNode root;
    root.parts = {0, 1, 2};
    root.symmetry.kind = SymmetryKind::Reflection;
    root.symmetry.partner = {0, 2, 1};
    h.levels.push_back({root});
    const std::vector<double> area = {10.0, 1.0, 1.0};
    // the mirror images in slots of their own pair
    EXPECT_EQ(symmetric_slot_pairs(h, {0, 1, 2}, area, 3), (std::vector<std::pair<int, int>>{{1, 2}}));
    // a small part riding on the large one does not tie that slot to the small part's mirror image
    EXPECT_TRUE(symmetric_slot_pairs(h, {0, 0, 1}, area, 2).empty());
    // a row under a translation (the last part has no forward partner) pairs its neighbours
    HierarchyNode row;
    row.parts = {0, 1, 2};
    row.symmetry.kind = SymmetryKind::Translation;
    row.symmetry.partner = {1, 2, -1};
    h.levels[0][0] = row;
    EXPECT_EQ(symmetric_slot_pairs(h, {0, 1, 2}, {1.0, 1.0, 1.0}, 3), (std::vector<std::pair<int, int>>{{0, 1}, {1, 2}}));
    row.symmetry.kind = SymmetryKind::None;
    h.levels[0][0] = row;
    EXPECT_TRUE(symmetric_slot_pairs(h, {0, 1, 2}, {1.0, 1.0, 1.0}, 3).empty());
}

TEST(RecombineFrames, MomentFramesAgreeWithTheAnalysisAndFollowTheWorldAxes) {
    // A box of extents 1 × 3 × 2, turned by 10° about z: the frame's rows follow world x, y, z.
    const RowMatrixX3d P = test::random_points(4000, 7).array().rowwise() * Eigen::RowVector3d(0.5, 1.5, 1.0).array();
    const Matrix3 R = test::rotation_deg(10, Vector3::UnitZ());
    const RowMatrixX3d Q = (P * R.transpose()).rowwise() + Eigen::RowVector3d(5, -2, 1);
    const Vector3 origin(4, -1, 0);
    PointMoments m = point_moments(Q.topRows(1000), origin);
    m += point_moments(Q.bottomRows(3000), origin);  // moments add
    const EigenTransform world = frame_from_moments(m, origin, FrameAxes::World);
    const EigenTransform reference = eigen_transform(Q);
    EXPECT_LT((world.centre - reference.centre).norm(), 1e-9);
    for (int i = 0; i < 3; ++i) EXPECT_GT(world.rotation(i, i), 0.9) << "row " << i;  // x, y, z in order, positive
    EXPECT_NEAR(world.singular_values(1), reference.singular_values(0), 1e-9);           // the longest is y
    const EigenTransform extent = frame_from_moments(m, origin, FrameAxes::Extent);
    EXPECT_NEAR(extent.singular_values(0), reference.singular_values(0), 1e-9);
    EXPECT_GT(extent.rotation.row(0).cwiseAbs().maxCoeff(), 0.9);
    // apply/inverse round trip
    const Vector3 p(1, 2, 3);
    EXPECT_LT((world.inverse(world.apply(p)) - p).norm(), 1e-12);
    // moments of a rigidly moved set
    const Matrix3 S = test::rotation_deg(30, Vector3(1, 1, 0));
    const EigenTransform moved = frame_from_moments(m.rotated(S), S * origin, FrameAxes::Extent);
    EXPECT_LT((moved.centre - S * world.centre).norm(), 1e-9);
    EXPECT_THROW(frame_from_moments(PointMoments{}, origin), InvalidInput);
}

TEST(RecombineFrames, MomentFramesAreRightHandedAndAccurateForNearlyEqualExtents) {
    // Six points ±sqrt(3 λ) q for variances λ along axes q turned about (1, 2, 3).
    const auto cloud = [](double angle, const Vector3& variance) {
        const Matrix3 Q = Eigen::AngleAxisd(angle, Vector3(1, 2, 3).normalized()).toRotationMatrix();
        RowMatrixX3d P(6, 3);
        for (int i = 0; i < 3; ++i) {
            P.row(2 * i) = (std::sqrt(3.0 * variance(i)) * Q.col(i)).transpose();
            P.row(2 * i + 1) = -P.row(2 * i);
        }
        return std::pair{P, Matrix3(Q * variance.asDiagonal() * Q.transpose())};
    };
    // Each extent axis signed by its largest coordinate makes a reflection for every one of these turns
    // (measured: 1000 of 1000 angles in [0, 1)): the third axis must complete a right-handed frame.
    for (const double angle : {0.05, 0.3, 0.7}) {
        const auto [P, C] = cloud(angle, Vector3(1, 2, 3));
        for (const FrameAxes axes : {FrameAxes::World, FrameAxes::Extent}) {
            const EigenTransform f = frame_from_moments(point_moments(P, Vector3::Zero()), Vector3::Zero(), axes);
            EXPECT_NEAR(f.rotation.determinant(), 1.0, 1e-12) << "angle " << angle;
            const Matrix3 back = f.rotation.transpose() * f.singular_values.cwiseAbs2().asDiagonal() * f.rotation;
            EXPECT_LT((back - C).norm(), 1e-12) << "angle " << angle;
        }
    }
    // Variances 1, 1 + 1e-8, 3: the closed-form 3×3 solver gives axes orthogonal only to ≈ 7e-9.
    const auto [P, C] = cloud(0.7, Vector3(1.0, 1.0 + 1e-8, 3.0));
    for (const FrameAxes axes : {FrameAxes::World, FrameAxes::Extent}) {
        const EigenTransform f = frame_from_moments(point_moments(P, Vector3::Zero()), Vector3::Zero(), axes);
        EXPECT_LT((f.rotation * f.rotation.transpose() - Matrix3::Identity()).norm(), 1e-13);
        const Matrix3 back = f.rotation.transpose() * f.singular_values.cwiseAbs2().asDiagonal() * f.rotation;
        EXPECT_LT((back - C).norm(), 1e-13);
    }
}

}  // namespace
}  // namespace shapeblend
