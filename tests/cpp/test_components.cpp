// Loose parts: connected components over shared vertices (analysis/components.h).
#include <gtest/gtest.h>

#include <vector>

#include "analysis/components.h"
#include "generators.h"

namespace shapeblend {
namespace {

using I64 = std::vector<std::int64_t>;

TEST(ConnectedComponents, DisjointBoxesGiveOneLabelEach) {
    for (const int n : {1, 2, 5}) {
        test::MeshBuilder b;
        for (int i = 0; i < n; ++i) b.add_box(Vector3(3.0 * i, 0, 0), Vector3(3.0 * i + 1, 1, 1), 0);
        const std::vector<std::int64_t> labels = connected_components(b.build("boxes", false));
        ASSERT_EQ(labels.size(), 6u * static_cast<std::size_t>(n));
        for (std::size_t f = 0; f < labels.size(); ++f) EXPECT_EQ(labels[f], static_cast<std::int64_t>(f / 6));
    }
}

TEST(ConnectedComponents, TouchingButUnsharedBoxesStaySeparate) {
    // the table's legs touch its top geometrically but share no vertex
    const std::vector<std::int64_t> labels = connected_components(test::make_table());
    for (std::size_t f = 0; f < labels.size(); ++f) EXPECT_EQ(labels[f], static_cast<std::int64_t>(f / 6));
}

TEST(ConnectedComponents, FacesSharingOneVertexAreOneComponent) {
    RowMatrixX3d V(5, 3);
    V << 0, 0, 0, 1, 0, 0, 0, 1, 0, -1, 0, 0, 0, -1, 0;
    // two triangles meeting only at vertex 0, listed with the shared vertex last in one of them
    const Shape s = make_shape("bowtie", V, I64{0, 1, 2, 3, 4, 0}, I64{0, 3, 6}, I64{});
    EXPECT_EQ(connected_components(s), (I64{0, 0}));
}

TEST(ConnectedComponents, ChainThroughAnInnerPolygonVertexAndFirstFaceOrder) {
    RowMatrixX3d V = RowMatrixX3d::Zero(10, 3);
    for (int i = 0; i < 10; ++i) V(i, 0) = i;
    // face 0 {5,6,7}; face 1 {0,1,2}; face 2, a quad {8,9,3,7}, joins face 0 through its last
    // corner; face 3 {2,3,4} joins faces 1 and 2: one component.
    const Shape s = make_shape("chain", V, I64{5, 6, 7, 0, 1, 2, 8, 9, 3, 7, 2, 3, 4}, I64{0, 3, 6, 10, 13}, I64{});
    EXPECT_EQ(connected_components(s), (I64{0, 0, 0, 0}));

    // labels are numbered in order of first face: face 0 and 2 share vertex 1
    const Shape t = make_shape("order", V, I64{0, 1, 2, 5, 6, 7, 1, 3, 4, 8, 9, 5}, I64{0, 3, 6, 9, 12}, I64{});
    EXPECT_EQ(connected_components(t), (I64{0, 1, 0, 1}));
}

TEST(ConnectedComponents, SubdividedBoxIsOneComponentAndLabelsFeedSetFaceParts) {
    test::MeshBuilder b;
    b.add_subdivided_box(Vector3::Zero(), Vector3::Ones(), 3, 0);
    b.add_tetrahedron({5, 0, 0}, {6, 0, 0}, {5, 1, 0}, {5, 0, 1}, 0);
    Shape s = b.build("two", false);
    const I64 labels = connected_components(s);
    ASSERT_EQ(labels.size(), 6u * 9 + 4);
    for (std::size_t f = 0; f < labels.size(); ++f) EXPECT_EQ(labels[f], f < 54 ? 0 : 1);
    set_face_parts(s, labels);
    EXPECT_EQ(s.part_count(), 2);
    const std::vector<Part> parts = split_parts(s, triangulate(s));
    EXPECT_EQ(parts[0].vertices.size(), 6u * 9 + 2);
    EXPECT_EQ(parts[1].vertices.size(), 4u);
}

}  // namespace
}  // namespace shapeblend
