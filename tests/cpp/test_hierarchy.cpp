// Hierarchy generation with the enforcement of connected nodes (Jain et al. 2012 §3.1).
#include <gtest/gtest.h>

#include <numeric>
#include <set>

#include "analysis/contacts.h"
#include "analysis/hierarchy.h"
#include "core/errors.h"
#include "generators.h"

namespace shapeblend {
namespace {

/// Everything build_hierarchy needs, computed from a shape.
struct Prepared {
    Shape shape;
    Triangulation triangulation;
    std::vector<Part> parts;
    std::vector<PartSamples> samples;
    std::vector<EigenTransform> frames;
    std::vector<double> areas;
    std::vector<std::vector<int>> adjacency;
    double diagonal;

    explicit Prepared(Shape s)
        : shape(std::move(s)), triangulation(triangulate(shape)), parts(split_parts(shape, triangulation)),
          samples(sample_parts(shape, triangulation, parts, {.relative_spacing = 0.02})),
          diagonal((shape.vertices.colwise().maxCoeff() - shape.vertices.colwise().minCoeff()).norm()) {
        for (std::size_t p = 0; p < parts.size(); ++p) {
            frames.push_back(eigen_transform(samples[p].points));
            double area = 0.0;
            for (const int t : parts[p].triangles) {
                const Vector3 a = shape.vertices.row(triangulation.triangles(t, 0)),
                              b = shape.vertices.row(triangulation.triangles(t, 1)),
                              c = shape.vertices.row(triangulation.triangles(t, 2));
                area += 0.5 * (b - a).cross(c - a).norm();
            }
            areas.push_back(area);
        }
        adjacency = contact_adjacency(find_contacts(parts, samples, shape.vertices, triangulation.triangles, diagonal),
                                      static_cast<int>(parts.size()));
    }
    HierarchyInput input() const {
        std::vector<int> all(parts.size());
        std::iota(all.begin(), all.end(), 0);
        return {samples, frames, areas, adjacency, diagonal, dominant_symmetry({frames, samples, all, diagonal})};
    }
    Hierarchy build(const HierarchyOptions& options = {}) const { return build_hierarchy(input(), {}, options); }
};

/// Every level holds every part exactly once; parents and children point at each other.
void expect_well_formed(const Hierarchy& h, int part_count) {
    ASSERT_FALSE(h.levels.empty());
    ASSERT_EQ(h.levels[0].size(), 1u);
    EXPECT_EQ(static_cast<int>(h.levels[0][0].parts.size()), part_count);
    for (std::size_t k = 0; k < h.levels.size(); ++k) {
        std::multiset<int> seen;
        for (std::size_t j = 0; j < h.levels[k].size(); ++j) {
            const HierarchyNode& node = h.levels[k][j];
            EXPECT_TRUE(std::is_sorted(node.parts.begin(), node.parts.end()));
            seen.insert(node.parts.begin(), node.parts.end());
            if (k > 0) {
                const HierarchyNode& parent = h.levels[k - 1][static_cast<std::size_t>(node.parent)];
                EXPECT_NE(std::find(parent.children.begin(), parent.children.end(), static_cast<int>(j)), parent.children.end());
                EXPECT_TRUE(std::includes(parent.parts.begin(), parent.parts.end(), node.parts.begin(), node.parts.end()));
            }
            EXPECT_GT(node.area, 0.0);
        }
        EXPECT_EQ(static_cast<int>(seen.size()), part_count) << "level " << k;
        EXPECT_EQ(std::set<int>(seen.begin(), seen.end()).size(), seen.size()) << "level " << k;
    }
}

TEST(Hierarchy, TableSplitsByItsMirrorPlaneIntoConnectedNodes) {
    // The mirror plane x = 0 puts the top (on the plane) in a third child and the legs of each side
    // together; those legs do not touch each other, so the separating step splits them and the 95 %
    // exception keeps all four (equal areas) instead of merging them arbitrarily.
    const Prepared table(test::make_table());
    const Hierarchy h = table.build();
    expect_well_formed(h, 5);
    EXPECT_EQ(h.levels[0][0].symmetry.kind, SymmetryKind::Reflection);
    ASSERT_EQ(h.levels.size(), 2u);
    EXPECT_EQ(h.levels[1].size(), 5u);
    for (const HierarchyNode& node : h.levels[1]) EXPECT_EQ(node.parts.size(), 1u);
    EXPECT_TRUE(nodes_are_connected(h, table.adjacency));
}

TEST(Hierarchy, AChainOfTouchingBoxesSplitsInHalvesAboutLogTimes) {
    test::MeshBuilder b;
    const int n = 8;
    for (int i = 0; i < n; ++i) b.add_box({1.0 * i, 0, 0}, {1.0 * i + 1, 0.5 + 0.05 * i, 0.5}, i);  // touching, not equal
    const Prepared chain(b.build());
    const Hierarchy h = chain.build();
    expect_well_formed(h, n);
    EXPECT_TRUE(nodes_are_connected(h, chain.adjacency));
    EXPECT_GE(h.levels.size(), 3u);  // ≈ log2(8) + 1
    EXPECT_LE(h.levels.size(), 5u);
    for (const HierarchyNode& node : h.levels[1]) {  // the first split cuts the chain across its length
        const int first = node.parts.front(), last = node.parts.back();
        EXPECT_EQ(last - first + 1, static_cast<int>(node.parts.size()));  // consecutive boxes
    }
    EXPECT_EQ(h.levels.back().size(), static_cast<std::size_t>(n));
}

TEST(Hierarchy, NodesStoreTheirFramesAndSymmetries) {
    const Prepared table(test::make_table());
    const Hierarchy h = table.build();
    const HierarchyNode& root = h.levels[0][0];
    RowMatrixX3d all(0, 3);
    for (const PartSamples& s : table.samples) {
        all.conservativeResize(all.rows() + s.points.rows(), 3);
        all.bottomRows(s.points.rows()) = s.points;
    }
    EXPECT_LT((root.frame.centre - eigen_transform(all).centre).norm(), 1e-12);
    EXPECT_NEAR(root.area, std::accumulate(table.areas.begin(), table.areas.end(), 0.0), 1e-12);
    for (const HierarchyNode& node : h.levels[1]) {
        EXPECT_LT((node.frame.centre - table.frames[static_cast<std::size_t>(node.parts[0])].centre).norm(), 1e-12);
        EXPECT_EQ(node.symmetry.kind, SymmetryKind::None);  // one part: no symmetry of its own
    }
}

TEST(Hierarchy, DisconnectedPiecesBecomeSeparateNodes) {
    // Two separate tables: the root cannot be connected, every node below it is.
    test::MeshBuilder b;
    test::add_table(b);
    test::MeshBuilder second;
    test::add_table(second);
    for (int v = 0; v < second.vertex_count(); ++v)
        b.add_vertex(Vector3(second.xyz[3 * v] + 5.0, second.xyz[3 * v + 1], second.xyz[3 * v + 2]));
    for (int f = 0; f < second.face_count(); ++f) {
        std::vector<int> ids;
        for (auto i = second.offsets[f]; i < second.offsets[f + 1]; ++i) ids.push_back(static_cast<int>(second.indices[i]) + 40);
        b.add_face(ids, second.parts[f] + 5);
    }
    const Prepared two(b.build());
    const Hierarchy h = two.build();
    expect_well_formed(h, 10);
    EXPECT_TRUE(nodes_are_connected(h, two.adjacency));
}

TEST(Hierarchy, IsDeterministicAndValidatesItsInput) {
    const Prepared table(test::make_table());
    const Hierarchy a = table.build(), b = table.build();
    ASSERT_EQ(a.levels.size(), b.levels.size());
    for (std::size_t k = 0; k < a.levels.size(); ++k)
        for (std::size_t j = 0; j < a.levels[k].size(); ++j) EXPECT_EQ(a.levels[k][j].parts, b.levels[k][j].parts);
    HierarchyInput bad = table.input();
    bad.areas = {};  // no areas for the parts
    EXPECT_THROW(build_hierarchy(bad), InvalidInput);
    EXPECT_THROW(table.build({.size_exception = 0.0}), InvalidInput);
}

}  // namespace
}  // namespace shapeblend
