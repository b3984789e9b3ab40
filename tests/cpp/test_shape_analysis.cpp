// The whole analysis of Jain et al. 2012 §3.1 (analyze), the shape hash and the cached binary form.
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstring>
#include <functional>
#include <limits>
#include <random>
#include <set>

#include "analysis/shape_analysis.h"
#include "core/errors.h"
#include "generators.h"

namespace shapeblend {
namespace {

/// The default options but for a coarser sample spacing (the sanitized Debug build samples slowly;
/// from 0.025 on, the symmetry's shape check no longer matches the legs' samples).
AnalysisOptions table_options() {
    AnalysisOptions o;
    o.sampling.relative_spacing = 0.02;
    return o;
}

/// The table of five boxes analysed once per test process.
const ShapeAnalysis& table_analysis() {
    static const ShapeAnalysis analysis = analyze(test::make_table(), table_options());
    return analysis;
}

/// A small analysis (few samples) for the byte-level tests.
const ShapeAnalysis& small_analysis() {
    static const ShapeAnalysis analysis = [] {
        AnalysisOptions o;
        o.sampling.min_samples = o.sampling.max_samples = 16;
        return analyze(test::make_table(), o);
    }();
    return analysis;
}
AnalysisOptions small_options() {
    AnalysisOptions o;
    o.sampling.min_samples = o.sampling.max_samples = 16;
    return o;
}

template <typename F>
std::string invalid_input_message(F&& f) {
    try {
        f();
    } catch (const InvalidInput& e) {
        return e.what();
    }
    return "(no InvalidInput thrown)";
}

bool contains(const std::string& text, const std::string& part) { return text.find(part) != std::string::npos; }

// ---- field-by-field equality ----------------------------------------------------------------

void expect_same_frame(const EigenTransform& a, const EigenTransform& b, const std::string& where) {
    EXPECT_EQ(a.centre, b.centre) << where;
    EXPECT_EQ(a.rotation, b.rotation) << where;
    EXPECT_EQ(a.singular_values, b.singular_values) << where;
}

void expect_same_symmetry(const Symmetry& a, const Symmetry& b, const std::string& where) {
    EXPECT_EQ(a.kind, b.kind) << where;
    EXPECT_EQ(a.normal, b.normal) << where;
    EXPECT_EQ(a.point, b.point) << where;
    EXPECT_EQ(a.offset, b.offset) << where;
    EXPECT_EQ(a.axis, b.axis) << where;
    EXPECT_EQ(a.centre, b.centre) << where;
    EXPECT_EQ(a.angle, b.angle) << where;
    EXPECT_EQ(a.support, b.support) << where;
    EXPECT_EQ(a.partner, b.partner) << where;
}

/// Every field but the timings (timings: only when `timings`).
void expect_same_analysis(const ShapeAnalysis& a, const ShapeAnalysis& b, bool timings) {
    EXPECT_EQ(a.face_parts, b.face_parts);
    EXPECT_EQ(a.part_labels, b.part_labels);
    EXPECT_EQ(a.triangle_count, b.triangle_count);
    EXPECT_EQ(a.diagonal, b.diagonal);
    EXPECT_EQ(a.areas, b.areas);
    ASSERT_EQ(a.samples.size(), b.samples.size());
    for (std::size_t p = 0; p < a.samples.size(); ++p) {
        EXPECT_EQ(a.samples[p].points, b.samples[p].points) << "part " << p;
        EXPECT_EQ(a.samples[p].triangles, b.samples[p].triangles) << "part " << p;
        EXPECT_EQ(a.samples[p].spacing, b.samples[p].spacing) << "part " << p;
    }
    ASSERT_EQ(a.frames.size(), b.frames.size());
    for (std::size_t p = 0; p < a.frames.size(); ++p) expect_same_frame(a.frames[p], b.frames[p], "part frame");
    ASSERT_EQ(a.contacts.size(), b.contacts.size());
    for (std::size_t c = 0; c < a.contacts.size(); ++c) {
        EXPECT_EQ(a.contacts[c].part_a, b.contacts[c].part_a);
        EXPECT_EQ(a.contacts[c].part_b, b.contacts[c].part_b);
        EXPECT_EQ(a.contacts[c].samples, b.contacts[c].samples);
    }
    EXPECT_EQ(a.adjacency, b.adjacency);
    expect_same_symmetry(a.symmetry, b.symmetry, "global symmetry");
    ASSERT_EQ(a.hierarchy.levels.size(), b.hierarchy.levels.size());
    for (std::size_t k = 0; k < a.hierarchy.levels.size(); ++k) {
        ASSERT_EQ(a.hierarchy.levels[k].size(), b.hierarchy.levels[k].size()) << "level " << k;
        for (std::size_t i = 0; i < a.hierarchy.levels[k].size(); ++i) {
            const HierarchyNode &x = a.hierarchy.levels[k][i], &y = b.hierarchy.levels[k][i];
            const std::string where = "level " + std::to_string(k) + " node " + std::to_string(i);
            EXPECT_EQ(x.parts, y.parts) << where;
            EXPECT_EQ(x.parent, y.parent) << where;
            EXPECT_EQ(x.children, y.children) << where;
            expect_same_frame(x.frame, y.frame, where);
            expect_same_symmetry(x.symmetry, y.symmetry, where);
            EXPECT_EQ(x.area, y.area) << where;
        }
    }
    EXPECT_EQ(a.mesh_hash, b.mesh_hash);
    if (timings) {
        EXPECT_EQ(a.ms_segmentation, b.ms_segmentation);
        EXPECT_EQ(a.ms_sampling, b.ms_sampling);
        EXPECT_EQ(a.ms_contacts, b.ms_contacts);
        EXPECT_EQ(a.ms_symmetry, b.ms_symmetry);
        EXPECT_EQ(a.ms_hierarchy, b.ms_hierarchy);
        EXPECT_EQ(a.ms_total, b.ms_total);
    }
}

/// Every level holds every part exactly once (hierarchy.h).
void expect_levels_cover_every_part_once(const Hierarchy& h, int part_count) {
    ASSERT_FALSE(h.levels.empty());
    for (std::size_t k = 0; k < h.levels.size(); ++k) {
        std::vector<int> seen(static_cast<std::size_t>(part_count), 0);
        for (const HierarchyNode& node : h.levels[k])
            for (const int p : node.parts) ++seen[static_cast<std::size_t>(p)];
        EXPECT_EQ(seen, std::vector<int>(static_cast<std::size_t>(part_count), 1)) << "level " << k;
    }
}

// ---- the documented format, re-implemented independently ------------------------------------

std::uint64_t fnv1a(const std::string& bytes, std::size_t size) {
    std::uint64_t h = 0xcbf29ce484222325ull;
    for (std::size_t i = 0; i < size; ++i) h = (h ^ static_cast<unsigned char>(bytes[i])) * 0x100000001b3ull;
    return h;
}
/// Rewrites the trailing checksum so that a modified body reaches the field checks.
void reseal(std::string& bytes) {
    if (bytes.size() < 8) return;
    const std::size_t body = bytes.size() - 8;
    std::uint64_t h = fnv1a(bytes, body);
    for (int i = 0; i < 8; ++i, h >>= 8) bytes[body + static_cast<std::size_t>(i)] = static_cast<char>(h & 0xff);
}
std::uint64_t read_le(const std::string& bytes, std::size_t at, int size) {
    std::uint64_t v = 0;
    for (int i = 0; i < size; ++i) v |= static_cast<std::uint64_t>(static_cast<unsigned char>(bytes[at + i])) << (8 * i);
    return v;
}

// ============================================================================== analyze

TEST(ShapeAnalysis, TableOfFiveBoxesHasItsPartsAreasAndDiagonal) {
    const Shape table = test::make_table();
    const ShapeAnalysis& a = table_analysis();
    ASSERT_EQ(a.part_count(), 5);
    EXPECT_EQ(a.face_parts, table.face_parts);
    EXPECT_EQ(a.part_labels, (std::vector<std::int64_t>{0, 1, 2, 3, 4}));
    EXPECT_EQ(a.triangle_count, 60);  // 30 quads
    EXPECT_NEAR(a.diagonal, std::sqrt(2.0 * 2.0 + 1.2 * 1.2 + 1.0 * 1.0), 1e-12);
    EXPECT_NEAR(a.areas[0], 2 * (2.0 * 1.2 + 2.0 * 0.1 + 1.2 * 0.1), 1e-12);
    for (int leg = 1; leg <= 4; ++leg) EXPECT_NEAR(a.areas[leg], 4 * 0.15 * 0.9 + 2 * 0.15 * 0.15, 1e-12);
    ASSERT_EQ(a.samples.size(), 5u);
    ASSERT_EQ(a.frames.size(), 5u);
    for (int p = 0; p < 5; ++p) {
        // sample count tied to area: A / (0.02 diagonal)², clamped to [8, 4096]
        const double wanted = a.areas[p] / std::pow(0.02 * a.diagonal, 2);
        EXPECT_EQ(a.samples[p].points.rows(), std::clamp(std::round(wanted), 8.0, 4096.0)) << p;
        EXPECT_EQ(a.samples[p].triangles.size(), static_cast<std::size_t>(a.samples[p].points.rows()));
        for (const int t : a.samples[p].triangles) EXPECT_EQ(table.face_parts[t / 2], p);  // fan: 2 triangles per quad
    }
    EXPECT_EQ(a.mesh_hash, shape_hash(table));
}

TEST(ShapeAnalysis, TableLegsTouchTheTopAndNotEachOther) {
    const ShapeAnalysis& a = table_analysis();
    ASSERT_EQ(a.adjacency.size(), 5u);
    EXPECT_EQ(a.adjacency[0], (std::vector<int>{1, 2, 3, 4}));
    for (int leg = 1; leg <= 4; ++leg) EXPECT_EQ(a.adjacency[leg], (std::vector<int>{0})) << leg;
    ASSERT_EQ(a.contacts.size(), 8u);
    for (const Contact& c : a.contacts) {
        EXPECT_TRUE(c.part_a == 0 || c.part_b == 0) << c.part_a << "-" << c.part_b;
        ASSERT_FALSE(c.samples.empty());
        for (const int i : c.samples)  // where the legs meet the top's underside, z = 0.9
            EXPECT_LT(std::abs(a.samples[c.part_a].points(i, 2) - 0.9), 1e-3 * a.diagonal);
    }
}

TEST(ShapeAnalysis, TableIsReflectiveThroughItsMiddle) {
    const Symmetry& s = table_analysis().symmetry;
    ASSERT_EQ(s.kind, SymmetryKind::Reflection);
    EXPECT_GE(s.support, 0.8);
    EXPECT_GT(std::max(std::abs(s.normal.x()), std::abs(s.normal.y())), 0.999) << s.normal.transpose();
    EXPECT_NEAR(s.normal.dot(s.point), 0.0, 0.01);  // through the origin: x = 0 or y = 0
    EXPECT_EQ(s.partner.size(), 5u);
}

TEST(ShapeAnalysis, TableFramesRecoverTheBoxAxesAndExtents) {
    const ShapeAnalysis& a = table_analysis();
    const EigenTransform& top = a.frames[0];
    EXPECT_NEAR(top.centre.z(), 0.95, 0.01);
    EXPECT_NEAR(std::abs(top.rotation(0, 0)), 1.0, 1e-3);  // longest: x (2), then y (1.2), then z (0.1)
    EXPECT_NEAR(std::abs(top.rotation(1, 1)), 1.0, 1e-3);
    EXPECT_NEAR(std::abs(top.rotation(2, 2)), 1.0, 1e-3);
    for (int leg = 1; leg <= 4; ++leg) {
        EXPECT_NEAR(a.frames[leg].centre.z(), 0.45, 0.01) << leg;
        EXPECT_NEAR(std::abs(a.frames[leg].rotation(0, 2)), 1.0, 1e-3) << leg;  // a leg is longest along z
    }
}

TEST(ShapeAnalysis, TableHierarchyCoversEveryPartOncePerLevelWithConnectedNodes) {
    const ShapeAnalysis& a = table_analysis();
    const Hierarchy& h = a.hierarchy;
    ASSERT_FALSE(h.levels.empty());
    ASSERT_EQ(h.levels[0].size(), 1u);
    EXPECT_EQ(h.levels[0][0].parts, (std::vector<int>{0, 1, 2, 3, 4}));
    EXPECT_EQ(h.levels[0][0].parent, -1);
    EXPECT_NEAR(h.levels[0][0].area, a.areas[0] + 4 * a.areas[1], 1e-9);
    expect_same_symmetry(h.levels[0][0].symmetry, a.symmetry, "root symmetry = the global one");
    EXPECT_GE(h.levels.size(), 2u);  // the table splits
    expect_levels_cover_every_part_once(h, 5);
    EXPECT_TRUE(nodes_are_connected(h, a.adjacency));
}

TEST(ShapeAnalysis, SameSeedGivesIdenticalResultsAnotherSeedOtherSamples) {
    const ShapeAnalysis again = analyze(test::make_table(), table_options());
    expect_same_analysis(table_analysis(), again, /*timings=*/false);
    AnalysisOptions other = table_options();
    other.sampling.seed = 7;
    other.symmetry.seed = 7;
    const ShapeAnalysis moved = analyze(test::make_table(), other);
    EXPECT_NE(moved.samples[0].points, table_analysis().samples[0].points);
    EXPECT_EQ(moved.adjacency, table_analysis().adjacency);  // the structure does not depend on the seed
    EXPECT_EQ(moved.symmetry.kind, SymmetryKind::Reflection);
}

TEST(ShapeAnalysis, TimingsArePositiveAndAddUpWithinTheCall) {
    const Shape table = test::make_table();
    const auto start = std::chrono::steady_clock::now();
    const ShapeAnalysis a = analyze(table, table_options());
    const double wall_ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
    for (const double ms : {a.ms_segmentation, a.ms_sampling, a.ms_contacts, a.ms_symmetry, a.ms_hierarchy})
        EXPECT_GT(ms, 0.0);  // every stage ran and was timed
    const double stages = a.ms_segmentation + a.ms_sampling + a.ms_contacts + a.ms_symmetry + a.ms_hierarchy;
    EXPECT_GE(a.ms_total, stages);
    EXPECT_LE(a.ms_total, wall_ms);  // the stages' clock, not another unit or a sum counted twice
}

TEST(ShapeAnalysis, LooseSegmentationFindsTheComponentsGivenKeepsTheLabels) {
    test::MeshBuilder b;
    test::add_table(b);
    const Shape one_label = b.build("table", /*with_parts=*/false);  // every face part 0
    AnalysisOptions loose;
    loose.segmentation = PartSource::Loose;
    loose.sampling.max_samples = 64;
    const ShapeAnalysis a = analyze(one_label, loose);
    EXPECT_EQ(a.part_count(), 5);
    EXPECT_EQ(a.part_labels, (std::vector<std::int64_t>{0, 1, 2, 3, 4}));
    EXPECT_EQ(a.face_parts, test::make_table().face_parts);  // components in order of first face
    EXPECT_EQ(a.adjacency[0], (std::vector<int>{1, 2, 3, 4}));
    EXPECT_EQ(a.mesh_hash, shape_hash(one_label));  // the hash of the input, not of the relabelled copy

    const ShapeAnalysis given = analyze(one_label, small_options());
    EXPECT_EQ(given.part_count(), 1);

    // given labels are carried (any integers, renumbered ascending by make_shape)
    test::MeshBuilder c;
    c.add_box({0, 0, 0}, {1, 1, 1}, 40);
    c.add_box({1, 0, 0}, {2, 1, 1}, -3);
    EXPECT_EQ(analyze(c.build(), small_options()).part_labels, (std::vector<std::int64_t>{-3, 40}));
}

TEST(ShapeAnalysis, AutomaticSegmentationCutsAOnePieceMeshIntoLabelledParts) {
    // One closed piece with one label: the SDF segmentation cuts it into its two balls and the bar.
    const Shape dumbbell = test::make_dumbbell();
    ASSERT_EQ(dumbbell.part_count(), 1);
    AnalysisOptions o;
    o.segmentation = PartSource::Automatic;
    o.sdf.part_count = 3;
    o.sampling.max_samples = 64;
    const ShapeAnalysis a = analyze(dumbbell, o);
    ASSERT_EQ(a.part_count(), 3);
    ASSERT_EQ(a.face_parts.size(), static_cast<std::size_t>(dumbbell.face_count()));
    for (int p = 0; p < a.part_count(); ++p) EXPECT_EQ(a.part_labels[p], p);
    // the two ends and the bar: the part of the faces around x = -2.5, 0 and 2.5 (all faces there agree)
    std::array<std::set<int>, 3> near;
    for (int f = 0; f < dumbbell.face_count(); ++f) {
        double x = 0;
        for (int i = dumbbell.face_offsets[f]; i < dumbbell.face_offsets[f + 1]; ++i) x += dumbbell.vertices(dumbbell.face_indices[i], 0);
        x /= dumbbell.face_offsets[f + 1] - dumbbell.face_offsets[f];
        for (int k = 0; k < 3; ++k)
            if (std::abs(x - 2.5 * (k - 1)) < 0.5) near[static_cast<std::size_t>(k)].insert(a.face_parts[static_cast<std::size_t>(f)]);
    }
    for (const auto& parts : near) ASSERT_EQ(parts.size(), 1u);
    EXPECT_EQ((std::set<int>{*near[0].begin(), *near[1].begin(), *near[2].begin()}).size(), 3u);
    expect_levels_cover_every_part_once(a.hierarchy, a.part_count());
}

TEST(ShapeAnalysis, OnePartShapeHasNoContactsNoSymmetryAndOneNode) {
    const ShapeAnalysis a = analyze(test::make_centred_box(1, 2, 3), table_options());
    EXPECT_EQ(a.part_count(), 1);
    EXPECT_TRUE(a.contacts.empty());
    EXPECT_EQ(a.adjacency, (std::vector<std::vector<int>>{{}}));
    EXPECT_EQ(a.symmetry.kind, SymmetryKind::None);
    ASSERT_FALSE(a.hierarchy.levels.empty());
    for (const auto& level : a.hierarchy.levels) {
        ASSERT_EQ(level.size(), 1u);
        EXPECT_EQ(level[0].parts, std::vector<int>{0});
    }
    const Vector3 s = a.frames[0].singular_values;
    EXPECT_GT(s(0), s(1));
    EXPECT_GT(s(1), s(2));
    EXPECT_NEAR(std::abs(a.frames[0].rotation(0, 2)), 1.0, 1e-3);  // longest along z (3)
}

TEST(ShapeAnalysis, PartOfZeroAreaGetsItsCornersAndAnalyses) {
    test::MeshBuilder b;
    test::add_table(b);
    const int v0 = b.add_vertex({0, 0, 2}), v1 = b.add_vertex({0.5, 0, 2}), v2 = b.add_vertex({1, 0, 2});
    b.add_face({v0, v1, v2}, 9);  // a collinear triangle: part 5 of no area
    const ShapeAnalysis a = analyze(b.build(), table_options());
    ASSERT_EQ(a.part_count(), 6);
    EXPECT_EQ(a.areas[5], 0.0);
    EXPECT_EQ(a.samples[5].points.rows(), 3);  // its distinct corners
    EXPECT_EQ(a.samples[5].spacing, 0.0);
    EXPECT_TRUE(a.frames[5].singular_values.allFinite());
    EXPECT_GT(a.frames[5].singular_values.minCoeff(), 0.0);  // floored
    EXPECT_TRUE(a.adjacency[5].empty());
    expect_levels_cover_every_part_once(a.hierarchy, 6);
}

TEST(ShapeAnalysis, CoincidentDuplicatePartsTouchEachOther) {
    test::MeshBuilder b;
    b.add_box({0, 0, 0}, {1, 2, 3}, 0);
    b.add_box({0, 0, 0}, {1, 2, 3}, 1);  // the same box again, as another part
    const ShapeAnalysis a = analyze(b.build(), table_options());
    ASSERT_EQ(a.part_count(), 2);
    EXPECT_EQ(a.adjacency, (std::vector<std::vector<int>>{{1}, {0}}));
    EXPECT_EQ(a.contacts.size(), 2u);
    expect_levels_cover_every_part_once(a.hierarchy, 2);
    EXPECT_TRUE(nodes_are_connected(a.hierarchy, a.adjacency));
}

TEST(ShapeAnalysis, HugeCoordinatesGiveTheSameStructure) {
    const double scale = 1e25;
    const Shape huge = test::transformed(test::make_table(), Matrix3::Identity(), Vector3(3e25, -1e25, 0), scale);
    const ShapeAnalysis a = analyze(huge, table_options());
    const ShapeAnalysis& unit = table_analysis();
    EXPECT_NEAR(a.diagonal / scale, unit.diagonal, 1e-9);
    EXPECT_EQ(a.adjacency, unit.adjacency);
    EXPECT_EQ(a.symmetry.kind, SymmetryKind::Reflection);
    for (int p = 0; p < 5; ++p) {
        EXPECT_EQ(a.samples[p].points.rows(), unit.samples[p].points.rows());
        EXPECT_NEAR(a.areas[p] / (scale * scale), unit.areas[p], 1e-9);
        EXPECT_TRUE(a.frames[p].singular_values.allFinite());
    }
    expect_levels_cover_every_part_once(a.hierarchy, 5);
}

TEST(ShapeAnalysis, MeshWithoutExtentIsInvalidInput) {
    test::MeshBuilder b;
    for (int i = 0; i < 3; ++i) b.add_vertex({1, 2, 3});
    b.add_face({0, 1, 2}, 0);
    const std::string message = invalid_input_message([&] { analyze(b.build("dot")); });
    EXPECT_TRUE(contains(message, "dot: the faces have no extent")) << message;
}

TEST(ShapeAnalysis, MalformedShapeStructIsInvalidInput) {
    Shape shape = test::make_table();
    shape.face_parts.pop_back();
    EXPECT_TRUE(contains(invalid_input_message([&] { analyze(shape); }), "face parts for")) << "short face_parts";
    shape = test::make_table();
    shape.part_labels.push_back(99);  // a label without faces
    EXPECT_TRUE(contains(invalid_input_message([&] { analyze(shape); }), "part label 99 has no faces"));
    shape = test::make_table();
    shape.face_indices[3] = 10'000;
    EXPECT_TRUE(contains(invalid_input_message([&] { analyze(shape); }), "out of range"));
}

TEST(AnalysisOptions, OutOfRangeOptionsAreInvalidInputNamingTheOption) {
    const Shape table = test::make_table();
    const double nan = std::numeric_limits<double>::quiet_NaN();
    const std::vector<std::pair<std::string, std::function<void(AnalysisOptions&)>>> cases = {
        {"segmentation", [](AnalysisOptions& o) { o.segmentation = static_cast<PartSource>(7); }},
        {"part_count", [](AnalysisOptions& o) { o.sdf.part_count = 0; }},
        {"part_count", [](AnalysisOptions& o) { o.sdf.part_count = 65; }},
        {"smoothing", [](AnalysisOptions& o) { o.sdf.smoothing_lambda = 1.5; }},
        {"spacing", [](AnalysisOptions& o) { o.sampling.relative_spacing = 0.0; }},
        {"spacing", [=](AnalysisOptions& o) { o.sampling.relative_spacing = nan; }},
        {"min_samples", [](AnalysisOptions& o) { o.sampling.min_samples = 0; }},
        {"max_samples", [](AnalysisOptions& o) { o.sampling.max_samples = 4; }},
        {"max_samples", [](AnalysisOptions& o) { o.sampling.max_samples = 1 << 30; }},
        {"contact_distance", [](AnalysisOptions& o) { o.contacts.relative_distance = -1e-3; }},
        {"contact_distance", [](AnalysisOptions& o) { o.contacts.relative_distance = std::numeric_limits<double>::infinity(); }},
        {"symmetry_support", [](AnalysisOptions& o) { o.symmetry.min_support = 1.01; }},
        {"symmetry_trials", [](AnalysisOptions& o) { o.symmetry.trials = 0; }},
        {"position_tolerance", [](AnalysisOptions& o) { o.symmetry.position_tolerance = 0.0; }},
        {"eigenvalue_tolerance", [=](AnalysisOptions& o) { o.symmetry.eigenvalue_tolerance = nan; }},
        {"shape_tolerance", [](AnalysisOptions& o) { o.symmetry.shape_tolerance = -1.0; }},
        {"near_plane", [](AnalysisOptions& o) { o.hierarchy.near_plane = -0.1; }},
        {"size_exception", [](AnalysisOptions& o) { o.hierarchy.size_exception = 2.0; }},
        {"size_exception", [](AnalysisOptions& o) { o.hierarchy.size_exception = 0.0; }},
        {"max_levels", [](AnalysisOptions& o) { o.hierarchy.max_levels = 0; }},
    };
    for (const auto& [name, change] : cases) {
        AnalysisOptions o;
        change(o);
        const std::string message = invalid_input_message([&] { analyze(table, o); });
        EXPECT_TRUE(contains(message, name)) << name << ": " << message;
        EXPECT_TRUE(contains(message, "got")) << message;  // says what it received
    }
    EXPECT_NO_THROW(validate_options(AnalysisOptions{}));
}

TEST(ShapeAnalysis, ProgressReportsTheStagesInOrderAndCancels) {
    std::vector<std::string> stages;
    std::vector<double> fractions;
    analyze(test::make_table(), small_options(), Progress([&](double f, const std::string& stage) {
                stages.push_back(stage), fractions.push_back(f);
                return true;
            }));
    EXPECT_EQ(stages, (std::vector<std::string>{"segmentation", "sampling", "contacts", "symmetry", "hierarchy", "done"}));
    EXPECT_TRUE(std::is_sorted(fractions.begin(), fractions.end()));
    EXPECT_EQ(fractions.front(), 0.0);
    EXPECT_EQ(fractions.back(), 1.0);
    EXPECT_THROW(analyze(test::make_table(), small_options(),
                         Progress([](double, const std::string& stage) { return stage != "contacts"; })),
                 Cancelled);
}

// ============================================================================== shape_hash

TEST(AnalysisShapeHash, ChangesWithEveryInputButNotTheName) {
    const Shape table = test::make_table();
    const std::uint64_t h = shape_hash(table);
    EXPECT_EQ(shape_hash(table), h);
    Shape renamed = table;
    renamed.name = "other";
    EXPECT_EQ(shape_hash(renamed), h);

    std::set<std::uint64_t> hashes{h};
    Shape s = table;
    s.vertices(3, 1) = std::nextafter(s.vertices(3, 1), 10.0);  // one ulp
    hashes.insert(shape_hash(s));
    s = table;
    s.vertices(0, 0) = -s.vertices(0, 0);
    hashes.insert(shape_hash(s));
    s = table;
    std::swap(s.face_indices[0], s.face_indices[1]);  // another polygon winding
    hashes.insert(shape_hash(s));
    s = table;
    s.face_parts[0] = 1;  // another part
    hashes.insert(shape_hash(s));
    s = table;
    s.part_labels[4] = 17;  // another label
    hashes.insert(shape_hash(s));
    s = table;
    s.vertices.conservativeResize(s.vertices.rows() + 1, 3);  // an unused vertex
    s.vertices.row(s.vertices.rows() - 1) << 0, 0, 0;
    hashes.insert(shape_hash(s));
    // the same indices as two triangles instead of one quad: offsets differ
    test::MeshBuilder quad, tris;
    for (const auto& p : {Vector3(0, 0, 0), Vector3(1, 0, 0), Vector3(1, 1, 0), Vector3(0, 1, 0), Vector3(0, 0, 0),
                          Vector3(1, 1, 0)})
        quad.add_vertex(p), tris.add_vertex(p);
    quad.add_face({0, 1, 2, 3, 4, 5}, 0);
    tris.add_face({0, 1, 2}, 0), tris.add_face({3, 4, 5}, 0);
    hashes.insert(shape_hash(quad.build()));
    hashes.insert(shape_hash(tris.build()));
    EXPECT_EQ(hashes.size(), 9u);
}

// ============================================================================== serialization

TEST(Serialization, RoundTripEqualsFieldByField) {
    const ShapeAnalysis& a = table_analysis();
    AnalysisOptions options;
    options.sampling.relative_spacing = 0.0125;
    options.symmetry.trials = 123;
    options.hierarchy.size_exception = 0.9;
    options.segmentation = PartSource::Loose;
    const std::string bytes = to_bytes(a, options);
    AnalysisOptions loaded_options;
    const ShapeAnalysis b = from_bytes(bytes, shape_hash(test::make_table()), &loaded_options);
    expect_same_analysis(a, b, /*timings=*/true);
    EXPECT_EQ(loaded_options.segmentation, PartSource::Loose);
    EXPECT_EQ(loaded_options.sampling.relative_spacing, 0.0125);
    EXPECT_EQ(loaded_options.symmetry.trials, 123);
    EXPECT_EQ(loaded_options.hierarchy.size_exception, 0.9);
    EXPECT_EQ(to_bytes(b, loaded_options), bytes);  // and back to the same bytes
}

TEST(Serialization, HeaderAndChecksumAreAsDocumented) {
    const std::string bytes = to_bytes(small_analysis(), small_options());
    ASSERT_GT(bytes.size(), 24u);
    EXPECT_EQ(bytes.substr(0, 4), "SBAN");
    EXPECT_EQ(read_le(bytes, 4, 4), 3u);                              // version
    EXPECT_EQ(read_le(bytes, 8, 8), small_analysis().mesh_hash);      // mesh hash
    EXPECT_EQ(read_le(bytes, bytes.size() - 8, 8), fnv1a(bytes, bytes.size() - 8));
}

TEST(Serialization, AChangedVertexChangesTheHashAndRefusesTheCache) {
    const Shape table = test::make_table();
    const std::string bytes = to_bytes(small_analysis(), small_options());
    Shape edited = table;
    edited.vertices(5, 2) += 1e-9;
    ASSERT_NE(shape_hash(edited), shape_hash(table));
    const std::string message = invalid_input_message([&] { from_bytes(bytes, shape_hash(edited)); });
    EXPECT_TRUE(contains(message, "the cached analysis was made for another mesh")) << message;
    EXPECT_TRUE(contains(message, "analyse again")) << message;
    EXPECT_NO_THROW(from_bytes(bytes, shape_hash(table)));
}

TEST(Serialization, TruncatedBytesAreInvalidInput) {
    const std::string bytes = to_bytes(small_analysis(), small_options());
    const std::uint64_t hash = small_analysis().mesh_hash;
    for (std::size_t size = 0; size < bytes.size(); size += (size < 64 ? 1 : 97)) {
        const std::string message = invalid_input_message([&] { from_bytes(bytes.substr(0, size), hash); });
        EXPECT_TRUE(contains(message, "analys")) << size << ": " << message;  // says to analyse again
    }
    EXPECT_TRUE(contains(invalid_input_message([&] { from_bytes(bytes.substr(0, bytes.size() - 1), hash); }),
                         "checksum"));
    EXPECT_TRUE(contains(invalid_input_message([&] { from_bytes(bytes.substr(0, 12), hash); }), "truncated"));
    EXPECT_TRUE(contains(invalid_input_message([&] { from_bytes(bytes + "x", hash); }), "damaged"));
}

TEST(Serialization, WrongMagicOrVersionIsInvalidInput) {
    const std::uint64_t hash = small_analysis().mesh_hash;
    std::string bytes = to_bytes(small_analysis(), small_options());
    std::string magic = bytes;
    magic[0] = 'X';
    EXPECT_TRUE(contains(invalid_input_message([&] { from_bytes(magic, hash); }), "not a shapeblend analysis"));
    EXPECT_TRUE(contains(invalid_input_message([&] { from_bytes("", hash); }), "not a shapeblend analysis"));
    EXPECT_TRUE(contains(invalid_input_message([&] { from_bytes("{\"json\": 1}", hash); }), "not a shapeblend analysis"));
    std::string version = bytes;
    version[4] = 2;  // an analysis of the previous format
    reseal(version);
    const std::string message = invalid_input_message([&] { from_bytes(version, hash); });
    EXPECT_TRUE(contains(message, "format version 2; this shapeblend reads version 3")) << message;
}

TEST(Serialization, EveryBitFlipIsInvalidInput) {
    const std::string bytes = to_bytes(small_analysis(), small_options());
    const std::uint64_t hash = small_analysis().mesh_hash;
    std::mt19937_64 rng(1);
    for (int trial = 0; trial < 300; ++trial) {
        std::string flipped = bytes;
        const std::size_t bit = rng() % (8 * bytes.size());
        flipped[bit / 8] = static_cast<char>(flipped[bit / 8] ^ (1 << (bit % 8)));
        EXPECT_THROW(from_bytes(flipped, hash), InvalidInput) << "bit " << bit;
    }
}

/// An analysis written by to_bytes after `change`: from_bytes must name the problem.
std::string load_error(const std::function<void(ShapeAnalysis&)>& change) {
    ShapeAnalysis a = small_analysis();
    change(a);
    const std::string bytes = to_bytes(a, small_options());
    return invalid_input_message([&] { from_bytes(bytes, a.mesh_hash); });
}

TEST(Serialization, OutOfRangeIndicesAreInvalidInput) {
    EXPECT_TRUE(contains(load_error([](ShapeAnalysis& a) { a.face_parts[3] = 5; }), "face part 5 is out of range"));
    EXPECT_TRUE(contains(load_error([](ShapeAnalysis& a) { a.face_parts[3] = -1; }), "face part -1"));
    EXPECT_TRUE(contains(load_error([](ShapeAnalysis& a) { a.samples[2].triangles[0] = a.triangle_count; }),
                         "sample triangle 60 is out of range"));
    EXPECT_TRUE(contains(load_error([](ShapeAnalysis& a) { a.contacts[0].part_b = 5; }), "contact part 5"));
    EXPECT_TRUE(contains(load_error([](ShapeAnalysis& a) { a.contacts[0].part_b = a.contacts[0].part_a; }), "itself"));
    EXPECT_TRUE(contains(load_error([](ShapeAnalysis& a) {
                             a.contacts[0].samples.push_back(static_cast<int>(a.samples[a.contacts[0].part_a].points.rows()));
                         }),
                         "contact samples"));
    EXPECT_TRUE(contains(load_error([](ShapeAnalysis& a) { a.adjacency[1].push_back(9); }), "adjacent parts 9"));
    EXPECT_TRUE(contains(load_error([](ShapeAnalysis& a) { a.symmetry.partner[0] = 5; }), "symmetry partners 5"));
    EXPECT_TRUE(contains(load_error([](ShapeAnalysis& a) { a.symmetry.partner.pop_back(); }), "partners for"));
    EXPECT_TRUE(contains(load_error([](ShapeAnalysis& a) { a.symmetry.kind = static_cast<SymmetryKind>(9); }),
                         "symmetry kind 9"));
    EXPECT_TRUE(contains(load_error([](ShapeAnalysis& a) { a.hierarchy.levels[0][0].parts.push_back(7); }),
                         "hierarchy node parts 7"));
    EXPECT_TRUE(contains(load_error([](ShapeAnalysis& a) {
                             a.hierarchy.levels[0][0].parts.pop_back();
                             a.hierarchy.levels[0][0].symmetry.partner.pop_back();
                         }),
                         "every part exactly once"));
    EXPECT_TRUE(contains(load_error([](ShapeAnalysis& a) { a.hierarchy.levels[0][0].parent = 0; }), "hierarchy parent 0"));
    EXPECT_TRUE(contains(load_error([](ShapeAnalysis& a) { a.hierarchy.levels[0][0].children.push_back(50); }),
                         "child 50"));
    EXPECT_TRUE(contains(load_error([](ShapeAnalysis& a) { a.hierarchy.levels.clear(); }), "no levels"));
    EXPECT_TRUE(contains(load_error([](ShapeAnalysis& a) { a.part_labels = {4, 3, 2, 1, 0}; }), "not ascending"));
    EXPECT_TRUE(contains(load_error([](ShapeAnalysis& a) { a.areas[1] = -1.0; }), "negative"));
    EXPECT_TRUE(contains(load_error([](ShapeAnalysis& a) { a.frames[1].centre.x() = std::nan(""); }), "finite"));
    EXPECT_TRUE(contains(load_error([](ShapeAnalysis& a) { a.frames[1].singular_values.z() = 0.0; }), "singular"));
    EXPECT_TRUE(contains(load_error([](ShapeAnalysis& a) { a.triangle_count = 2; }), "triangles for"));
}

TEST(Serialization, InconsistentSizesAreRefusedWhenWritten) {
    ShapeAnalysis a = small_analysis();
    a.frames.pop_back();
    EXPECT_THROW(to_bytes(a, small_options()), InvalidInput);
    a = small_analysis();
    a.samples[0].triangles.pop_back();
    EXPECT_THROW(to_bytes(a, small_options()), InvalidInput);
}

TEST(Serialization, InvalidStoredOptionsAreInvalidInput) {
    AnalysisOptions bad = small_options();
    bad.sampling.min_samples = 0;
    const std::string bytes = to_bytes(small_analysis(), bad);
    const std::string message = invalid_input_message([&] { from_bytes(bytes, small_analysis().mesh_hash); });
    EXPECT_TRUE(contains(message, "options are invalid")) << message;
}

TEST(Serialization, ResealedRandomCorruptionNeverCrashes) {
    // Past the checksum (re-computed), every field check is exercised: random bytes, counts and
    // lengths must give InvalidInput or a valid analysis, never a crash or a huge allocation.
    const std::string bytes = to_bytes(small_analysis(), small_options());
    const std::uint64_t hash = small_analysis().mesh_hash;
    std::mt19937_64 rng(2);
    int rejected = 0;
    const int trials = 2000;
    for (int trial = 0; trial < trials; ++trial) {
        std::string corrupt = bytes;
        switch (trial % 4) {
            case 0:  // a few random bytes anywhere after the header
                for (int k = 0, n = 1 + static_cast<int>(rng() % 4); k < n; ++k)
                    corrupt[16 + rng() % (corrupt.size() - 24)] = static_cast<char>(rng());
                break;
            case 1: {  // a 32-bit field set to an extreme value
                const std::size_t at = 16 + rng() % (corrupt.size() - 28);
                const std::uint32_t values[] = {0u, 1u, 0x7fffffffu, 0x80000000u, 0xffffffffu, 1000u};
                const std::uint32_t v = values[rng() % 6];
                for (int i = 0; i < 4; ++i) corrupt[at + i] = static_cast<char>((v >> (8 * i)) & 0xff);
                break;
            }
            case 2:  // cut short
                corrupt.resize(16 + rng() % (corrupt.size() - 16));
                corrupt.append(8, '\0');
                break;
            default:  // bytes removed or inserted in the middle
                if (rng() % 2) corrupt.erase(16 + rng() % (corrupt.size() - 32), 1 + rng() % 8);
                else corrupt.insert(16 + rng() % (corrupt.size() - 24), 1 + rng() % 8, static_cast<char>(rng()));
        }
        reseal(corrupt);
        try {
            const ShapeAnalysis loaded = from_bytes(corrupt, hash);
            EXPECT_EQ(loaded.part_count(), 5);  // accepted: consistent enough to use
        } catch (const InvalidInput&) {
            ++rejected;
        }
    }
    EXPECT_GT(rejected, trials / 2);
}

}  // namespace
}  // namespace shapeblend
