// make_shape validation, part renumbering, fan triangulation and split_parts (core/shape.h).
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <string>
#include <vector>

#include "core/errors.h"
#include "core/shape.h"
#include "generators.h"

namespace shapeblend {
namespace {

using I64 = std::vector<std::int64_t>;

RowMatrixX3d unit_square_vertices() {
    RowMatrixX3d V(4, 3);
    V << 0, 0, 0, 1, 0, 0, 1, 1, 0, 0, 1, 0;
    return V;
}

/// The InvalidInput message of make_shape for these arrays ("" when it does not throw).
std::string rejection(const RowMatrixX3d& V, const I64& indices, const I64& offsets, const I64& parts = {},
                      const std::string& name = "square") {
    try {
        make_shape(name, V, indices, offsets, parts);
    } catch (const InvalidInput& e) {
        return e.what();
    }
    return "";
}

bool contains(const std::string& text, const std::string& part) { return text.find(part) != std::string::npos; }

TEST(MakeShape, AcceptsAQuadAndCopiesTheArrays) {
    const Shape s = make_shape("square", unit_square_vertices(), I64{0, 1, 2, 3}, I64{0, 4}, I64{});
    EXPECT_EQ(s.name, "square");
    EXPECT_EQ(s.vertex_count(), 4);
    EXPECT_EQ(s.face_count(), 1);
    EXPECT_EQ(s.part_count(), 1);
    EXPECT_EQ(s.face_indices, (std::vector<int>{0, 1, 2, 3}));
    EXPECT_EQ(s.face_offsets, (std::vector<int>{0, 4}));
    EXPECT_EQ(s.face_parts, (std::vector<int>{0}));
    EXPECT_EQ(s.part_labels, (std::vector<std::int64_t>{0}));
    EXPECT_EQ(s.vertices, unit_square_vertices());
}

TEST(MakeShape, RejectsNoVertices) {
    const std::string m = rejection(RowMatrixX3d(0, 3), I64{}, I64{0});
    EXPECT_TRUE(contains(m, "square: ")) << m;
    EXPECT_TRUE(contains(m, "no vertices")) << m;
}

TEST(MakeShape, RejectsNoFaces) {
    EXPECT_TRUE(contains(rejection(unit_square_vertices(), I64{}, I64{0}), "no faces"));
    EXPECT_TRUE(contains(rejection(unit_square_vertices(), I64{}, I64{}), "no faces"));
}

TEST(MakeShape, RejectsNaNAndInfinityNamingTheRow) {
    for (const double bad : {std::numeric_limits<double>::quiet_NaN(), std::numeric_limits<double>::infinity(),
                             -std::numeric_limits<double>::infinity()}) {
        RowMatrixX3d V = unit_square_vertices();
        V(2, 1) = bad;
        const std::string m = rejection(V, I64{0, 1, 2, 3}, I64{0, 4});
        EXPECT_TRUE(contains(m, "NaN or infinity")) << m;
        EXPECT_TRUE(contains(m, "first bad vertex: 2")) << m;
    }
}

TEST(MakeShape, RejectsCoordinatesBeyondFloatRange) {
    RowMatrixX3d V = unit_square_vertices();
    V(1, 2) = -1e31;  // finite, but no float32 shape key can hold it
    const std::string m = rejection(V, I64{0, 1, 2, 3}, I64{0, 4});
    EXPECT_TRUE(contains(m, "vertex 1")) << m;
    V(1, 2) = -1e29;
    EXPECT_EQ(rejection(V, I64{0, 1, 2, 3}, I64{0, 4}), "");
}

TEST(MakeShape, RejectsOffsetsNotStartingAtZero) {
    const std::string m = rejection(unit_square_vertices(), I64{0, 1, 2, 3}, I64{1, 4});
    EXPECT_TRUE(contains(m, "must start at 0, got 1")) << m;
}

TEST(MakeShape, RejectsLastOffsetDifferentFromIndexCount) {
    const std::string m = rejection(unit_square_vertices(), I64{0, 1, 2, 3, 0}, I64{0, 4});
    EXPECT_TRUE(contains(m, "last face offset is 4 but there are 5 face indices")) << m;
}

TEST(MakeShape, RejectsPolygonsWithFewerThanThreeVertices) {
    // face 1 has two vertices; also a decreasing offset (negative count)
    std::string m = rejection(unit_square_vertices(), I64{0, 1, 2, 2, 3}, I64{0, 3, 5});
    EXPECT_TRUE(contains(m, "face 1 has 2 vertices")) << m;
    // offsets that run past the indices and come back (face 1 would read beyond the array)
    m = rejection(unit_square_vertices(), I64{0, 1, 2, 3, 0, 1}, I64{0, 3, 7, 6});
    EXPECT_TRUE(contains(m, "offset")) << m;
    EXPECT_TRUE(contains(rejection(unit_square_vertices(), I64{0, 1, 2, 3, 0, 1}, I64{0, 3, -1, 6}), "offset"));
}

TEST(MakeShape, RejectsOutOfRangeAndNegativeIndices) {
    std::string m = rejection(unit_square_vertices(), I64{0, 1, 4}, I64{0, 3});
    EXPECT_TRUE(contains(m, "face index 4 (at position 2) is out of range for 4 vertices")) << m;
    m = rejection(unit_square_vertices(), I64{0, -1, 2}, I64{0, 3});
    EXPECT_TRUE(contains(m, "face index -1 (at position 1)")) << m;
    m = rejection(unit_square_vertices(), I64{0, 1, std::int64_t{1} << 40}, I64{0, 3});
    EXPECT_TRUE(contains(m, "out of range")) << m;
}

TEST(MakeShape, RejectsWrongLabelCount) {
    const std::string m = rejection(unit_square_vertices(), I64{0, 1, 2, 0, 2, 3}, I64{0, 3, 6}, I64{7});
    EXPECT_TRUE(contains(m, "got 1 part labels for 2 faces")) << m;
}

TEST(MakeShape, UnnamedShapeGetsAGenericPrefix) {
    const std::string m = rejection(RowMatrixX3d(0, 3), I64{}, I64{0}, I64{}, "");
    EXPECT_EQ(m.rfind("shape: ", 0), 0u) << m;
}

TEST(MakeShape, RenumbersLabelsAscending) {
    RowMatrixX3d V(5, 3);
    V << 0, 0, 0, 1, 0, 0, 1, 1, 0, 0, 1, 0, 2, 2, 0;
    const Shape s = make_shape("labels", V, I64{0, 1, 2, 0, 2, 3, 1, 4, 2, 3, 2, 4}, I64{0, 3, 6, 9, 12},
                               I64{10, -3, 10, std::int64_t{1} << 40});
    EXPECT_EQ(s.part_labels, (std::vector<std::int64_t>{-3, 10, std::int64_t{1} << 40}));
    EXPECT_EQ(s.face_parts, (std::vector<int>{1, 0, 1, 2}));
    EXPECT_EQ(s.part_count(), 3);
}

TEST(SetFaceParts, EmptyLabelsMeanOnePart) {
    Shape s = test::make_table();
    ASSERT_EQ(s.part_count(), 5);
    set_face_parts(s, {});
    EXPECT_EQ(s.part_count(), 1);
    EXPECT_EQ(s.face_parts, std::vector<int>(30, 0));
    EXPECT_THROW(set_face_parts(s, I64{1, 2}), InvalidInput);
}

TEST(Triangulate, FanOfAPentagonAndAQuad) {
    RowMatrixX3d V = RowMatrixX3d::Zero(9, 3);
    for (int i = 0; i < 9; ++i) V(i, 0) = i;  // positions do not matter
    const Shape s = make_shape("fan", V, I64{8, 3, 5, 1, 7, 0, 2, 4, 6}, I64{0, 5, 9}, I64{});
    const Triangulation t = triangulate(s);
    ASSERT_EQ(t.triangles.rows(), (5 - 2) + (4 - 2));
    RowMatrixX3i expected(5, 3);
    expected << 8, 3, 5, 8, 5, 1, 8, 1, 7, 0, 2, 4, 0, 4, 6;
    EXPECT_EQ(t.triangles, expected);
    EXPECT_EQ(t.face, (std::vector<int>{0, 0, 0, 1, 1}));
}

TEST(Triangulate, BoxGivesTwoTrianglesPerQuad) {
    const Triangulation t = triangulate(test::make_box());
    EXPECT_EQ(t.triangles.rows(), 12);
    for (int f = 0; f < 6; ++f) {
        EXPECT_EQ(t.face[2 * static_cast<std::size_t>(f)], f);
        EXPECT_EQ(t.face[2 * static_cast<std::size_t>(f) + 1], f);
    }
}

TEST(SplitParts, TableGivesEightVerticesAndTwelveTrianglesPerBox) {
    const Shape s = test::make_table();
    const Triangulation t = triangulate(s);
    const std::vector<Part> parts = split_parts(s, t);
    ASSERT_EQ(parts.size(), 5u);
    for (std::size_t p = 0; p < parts.size(); ++p) {
        std::vector<int> expected(8);
        for (int i = 0; i < 8; ++i) expected[static_cast<std::size_t>(i)] = 8 * static_cast<int>(p) + i;
        EXPECT_EQ(parts[p].vertices, expected);
        ASSERT_EQ(parts[p].triangles.size(), 12u);
        for (const int tri : parts[p].triangles) EXPECT_EQ(s.face_parts[static_cast<std::size_t>(t.face[static_cast<std::size_t>(tri)])], static_cast<int>(p));
    }
}

TEST(SplitParts, SharedVertexBelongsToBothPartsAndVerticesAscend) {
    RowMatrixX3d V(5, 3);
    V << 0, 0, 0, 1, 0, 0, 1, 1, 0, 0, 1, 0, 2, 2, 0;
    // part "b" (label 5) = faces 0 and 2, part "a" (label 1) = face 1; vertex 2 is shared.
    const Shape s = make_shape("shared", V, I64{4, 2, 1, 0, 2, 3, 1, 2, 4}, I64{0, 3, 6, 9}, I64{5, 1, 5});
    const std::vector<Part> parts = split_parts(s, triangulate(s));
    ASSERT_EQ(parts.size(), 2u);
    EXPECT_EQ(parts[0].vertices, (std::vector<int>{0, 2, 3}));
    EXPECT_EQ(parts[0].triangles, (std::vector<int>{1}));
    EXPECT_EQ(parts[1].vertices, (std::vector<int>{1, 2, 4}));
    EXPECT_EQ(parts[1].triangles, (std::vector<int>{0, 2}));
}

TEST(SplitParts, LooseVerticesBelongToNoPart) {
    RowMatrixX3d V(4, 3);
    V << 0, 0, 0, 1, 0, 0, 0, 1, 0, 5, 5, 5;
    const Shape s = make_shape("loose", V, I64{0, 1, 2}, I64{0, 3}, I64{});
    const std::vector<Part> parts = split_parts(s, triangulate(s));
    ASSERT_EQ(parts.size(), 1u);
    EXPECT_EQ(parts[0].vertices, (std::vector<int>{0, 1, 2}));
}

}  // namespace
}  // namespace shapeblend
