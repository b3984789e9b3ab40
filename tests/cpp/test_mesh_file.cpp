// Reading OBJ (own reader: groups, n-gons, negative indices, v/vt/vn corners) and OFF through
// OpenMesh (core/mesh_file.h). Files in tests/cpp/data/, bad files written to a temp dir.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <fstream>
#include <string>
#include <utility>
#include <vector>

#include <unistd.h>

#include "analysis/components.h"
#include "core/errors.h"
#include "core/mesh_file.h"
#include "core/shape.h"

namespace shapeblend {
namespace {

using I64 = std::vector<std::int64_t>;

std::string data(const std::string& name) { return std::string(SHAPEBLEND_TEST_DATA_DIR) + "/" + name; }

/// Files written by this process, removed when it exits.
struct TempFiles {
    std::vector<std::string> paths;
    ~TempFiles() {
        for (const std::string& path : paths) std::remove(path.c_str());
    }
};
TempFiles temp_files;

/// Writes `text` to a file of this process and test in the temp dir (ctest -j and concurrent
/// builds never share one).
std::string write_temp(const std::string& name, const std::string& text) {
    const std::string path = ::testing::TempDir() + "shapeblend_" + std::to_string(::getpid()) + "_" +
                             ::testing::UnitTest::GetInstance()->current_test_info()->name() + "_" + name;
    std::ofstream(path) << text;
    temp_files.paths.push_back(path);
    return path;
}

std::vector<I64> polygons(const MeshFile& m) {
    std::vector<I64> result;
    for (std::size_t f = 0; f + 1 < m.offsets.size(); ++f)
        result.emplace_back(m.indices.begin() + m.offsets[f], m.indices.begin() + m.offsets[f + 1]);
    return result;
}

/// True when b is a cyclic rotation of a (the same polygon with the same winding).
bool same_polygon(const I64& a, const I64& b) {
    if (a.size() != b.size()) return false;
    for (std::size_t shift = 0; shift < a.size(); ++shift) {
        bool equal = true;
        for (std::size_t i = 0; i < a.size() && equal; ++i) equal = a[i] == b[(i + shift) % b.size()];
        if (equal) return true;
    }
    return false;
}

std::string invalid_input_message(const std::string& path) {
    try {
        read_mesh_file(path);
    } catch (const InvalidInput& e) {
        return e.what();
    }
    return "";
}

TEST(ReadMeshFile, ObjWithTwoObjectsNgonsNegativeIndicesAndSlashCorners) {
    const MeshFile m = read_mesh_file(data("two_objects.obj"));
    ASSERT_EQ(m.vertices.rows(), 14);
    EXPECT_EQ(Eigen::RowVector3d(m.vertices.row(6)), Eigen::RowVector3d(1, 1, 1));
    EXPECT_EQ(Eigen::RowVector3d(m.vertices.row(10)), Eigen::RowVector3d(4.5, 0.5, 0));
    EXPECT_EQ(m.part_names, (std::vector<std::string>{"cube", "pyramid"}));
    EXPECT_EQ(m.parts, (I64{0, 0, 0, 0, 0, 0, 1, 1, 1, 1, 1, 1}));
    EXPECT_EQ(m.offsets, (I64{0, 4, 8, 12, 16, 20, 24, 29, 32, 35, 38, 41, 44}));
    const std::vector<I64> p = polygons(m);
    EXPECT_EQ(p[0], (I64{0, 3, 2, 1}));        // 1/1/1 4/2/1 3/1/1 2/2/1
    EXPECT_EQ(p[2], (I64{0, 1, 5, 4}));        // v//vn
    EXPECT_EQ(p[3], (I64{1, 2, 6, 5}));        // v/vt
    EXPECT_EQ(p[6], (I64{8, 12, 11, 10, 9}));  // the pentagon, -6 -2 -3 -4 -5 after 14 vertices
    EXPECT_EQ(p[11], (I64{12, 8, 13}));        // -2 -6 -1

    const Shape s = make_shape("two objects", m.vertices, m.indices, m.offsets, m.parts);
    EXPECT_EQ(s.part_count(), 2);
    EXPECT_EQ(triangulate(s).triangles.rows(), 6 * 2 + 3 + 5);
    EXPECT_EQ(connected_components(s), m.parts);  // each object is one loose part
}

TEST(ReadMeshFile, FacesBeforeAnyGroupGoToDefault) {
    const MeshFile m = read_mesh_file(data("ungrouped_then_group.obj"));
    EXPECT_EQ(m.part_names, (std::vector<std::string>{"default", "second", "empty"}));
    EXPECT_EQ(m.parts, (I64{0, 1}));
    EXPECT_EQ(polygons(m)[1], (I64{0, 3, 1}));
    EXPECT_EQ(make_shape("ungrouped", m.vertices, m.indices, m.offsets, m.parts).part_count(), 2);
}

TEST(ReadMeshFile, UppercaseObjExtensionUsesTheObjReader) {
    const std::string path = write_temp("UPPER.OBJ", "v 0 0 0\nv 1 0 0\nv 0 1 0\no a\nf 1 2 3\no b\nf 3 2 1\n");
    const MeshFile m = read_mesh_file(path);
    EXPECT_EQ(m.part_names, (std::vector<std::string>{"a", "b"}));
    EXPECT_EQ(m.parts, (I64{0, 1}));
}

TEST(ReadMeshFile, OffTetrahedronThroughOpenMesh) {
    const MeshFile m = read_mesh_file(data("tetrahedron.off"));
    ASSERT_EQ(m.vertices.rows(), 4);
    RowMatrixX3d expected(4, 3);
    expected << 0, 0, 0, 1, 0, 0, 0, 1, 0, 0, 0, 1;
    EXPECT_EQ(m.vertices, expected);
    EXPECT_EQ(m.parts, (I64{0, 0, 0, 0}));
    EXPECT_EQ(m.part_names, (std::vector<std::string>{"mesh"}));
    const std::vector<I64> file_faces = {{0, 2, 1}, {0, 1, 3}, {1, 2, 3}, {2, 0, 3}};
    const std::vector<I64> p = polygons(m);
    ASSERT_EQ(p.size(), 4u);
    for (std::size_t f = 0; f < 4; ++f) EXPECT_TRUE(same_polygon(file_faces[f], p[f])) << "face " << f;  // winding kept
}

TEST(ReadMeshFile, OffQuadsStayQuads) {
    const MeshFile m = read_mesh_file(data("cube_quads.off"));
    ASSERT_EQ(m.vertices.rows(), 8);
    const std::vector<I64> file_faces = {{0, 4, 6, 2}, {1, 3, 7, 5}, {0, 1, 5, 4}, {2, 6, 7, 3}, {0, 2, 3, 1}, {4, 5, 7, 6}};
    const std::vector<I64> p = polygons(m);
    ASSERT_EQ(p.size(), 6u);
    for (std::size_t f = 0; f < 6; ++f) EXPECT_TRUE(same_polygon(file_faces[f], p[f])) << "face " << f;
    const Shape s = make_shape("cube", m.vertices, m.indices, m.offsets, m.parts);
    EXPECT_EQ(triangulate(s).triangles.rows(), 12);
}

TEST(ReadMeshFile, NonManifoldObjReadsWhole) {
    const MeshFile obj = read_mesh_file(data("three_pages.obj"));
    EXPECT_EQ(obj.offsets.size(), 4u);
    EXPECT_EQ(polygons(obj)[2], (I64{0, 1, 4}));
    EXPECT_EQ(obj.vertices.rows(), 5);
}

TEST(ReadMeshFile, NonManifoldOffIsReadWhole) {
    // OFF is read as a polygon soup: the third face on edge 0-1 is kept on the file's own vertices.
    // (Found failing through OpenMesh, which re-added that face on copies of its vertices: 8
    // vertices instead of 5 and the face detached, without an error.)
    const MeshFile m = read_mesh_file(data("three_pages.off"));
    EXPECT_EQ(m.vertices.rows(), 5);
    EXPECT_EQ(polygons(m), (std::vector<I64>{{0, 1, 2}, {1, 0, 3}, {0, 1, 4}}));
    const Shape s = make_shape("pages", m.vertices, m.indices, m.offsets, m.parts);
    EXPECT_EQ(connected_components(s), (I64{0, 0, 0}));
}

TEST(ReadMeshFile, OffWithCommentsColoursAndSplitHeader) {
    const std::string path = write_temp("commented.off",
                                        "# a comment line\nOFF\n# another\n4 2 0\n0 0 0 255 0 0\n1 0 0\n1 1 0 # trailing\n"
                                        "0 1 0\n3 0 1 2\n3 0 2 3\n");
    const MeshFile m = read_mesh_file(path);
    ASSERT_EQ(m.vertices.rows(), 4);
    EXPECT_EQ(Eigen::RowVector3d(m.vertices.row(2)), Eigen::RowVector3d(1, 1, 0));
    EXPECT_EQ(polygons(m), (std::vector<I64>{{0, 1, 2}, {0, 2, 3}}));
    EXPECT_EQ(m.parts, (I64{0, 0}));
}

TEST(ReadMeshFile, BrokenOffThrowsInvalidInput) {
    for (const auto& [name, text] : std::vector<std::pair<std::string, std::string>>{
             {"not_off.off", "PLY\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n"},
             {"short.off", "OFF\n3 1 0\n0 0 0\n1 0 0\n"},
             {"nan_word.off", "OFF\n3 1 0\n0 0 0\n1 x 0\n0 1 0\n3 0 1 2\n"},
             {"few_indices.off", "OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n4 0 1 2\n"}}) {
        EXPECT_THROW(read_mesh_file(write_temp(name, text)), InvalidInput) << name;
    }
}

TEST(ReadMeshFile, OffWithHugeCountsThrowsInvalidInput) {
    for (const char* text : {"OFF\n4611686018427387904 4611686018427387904 0\n0 0 0\n", "OFF\n9223372036854775807 1 0\n0 0 0\n",
                             "OFF\n3 9223372036854775807 0\n0 0 0\n"})
        EXPECT_THROW(read_mesh_file(write_temp("huge.off", text)), InvalidInput) << text;
}

TEST(ReadMeshFile, PlyThroughOpenMesh) {
    const std::string path = write_temp("tetra.ply",
                                        "ply\nformat ascii 1.0\nelement vertex 4\nproperty float x\nproperty float y\n"
                                        "property float z\nelement face 4\nproperty list uchar int vertex_indices\n"
                                        "end_header\n0 0 0\n1 0 0\n0 1 0\n0 0 1\n3 0 2 1\n3 0 1 3\n3 1 2 3\n3 2 0 3\n");
    const MeshFile m = read_mesh_file(path);
    ASSERT_EQ(m.vertices.rows(), 4);
    EXPECT_EQ(Eigen::RowVector3d(m.vertices.row(3)), Eigen::RowVector3d(0, 0, 1));
    const std::vector<I64> file_faces = {{0, 2, 1}, {0, 1, 3}, {1, 2, 3}, {2, 0, 3}};
    const std::vector<I64> p = polygons(m);
    ASSERT_EQ(p.size(), 4u);
    for (std::size_t f = 0; f < 4; ++f) EXPECT_TRUE(same_polygon(file_faces[f], p[f])) << "face " << f;
}

TEST(ReadMeshFile, NonManifoldPlyIsRefused) {
    const std::string path = write_temp("pages.ply",
                                        "ply\nformat ascii 1.0\nelement vertex 5\nproperty float x\nproperty float y\n"
                                        "property float z\nelement face 3\nproperty list uchar int vertex_indices\n"
                                        "end_header\n0 0 0\n1 0 0\n0 1 0\n0 -1 0\n0 0 1\n3 0 1 2\n3 1 0 3\n3 0 1 4\n");
    EXPECT_THROW(read_mesh_file(path), InvalidInput);
}

TEST(ReadMeshFile, MissingFileThrowsInvalidInput) {
    for (const std::string path : {"/nonexistent/shapeblend/none.obj", "/nonexistent/shapeblend/none.off"}) {
        const std::string m = invalid_input_message(path);
        EXPECT_NE(m.find("cannot open '" + path + "'"), std::string::npos) << m;
    }
}

TEST(ReadMeshFile, BrokenObjLinesThrowInvalidInputWithTheLineNumber) {
    const struct {
        const char* name;
        const char* text;
        const char* message;
    } cases[] = {
        {"bad_vertex.obj", "v 0 0 0\nv 1 x 0\n", ":2: bad vertex line"},
        {"bad_corner.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 /3\n", ":4: bad face corner '/3'"},
        {"zero_index.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 0 1 2\n", ":4: face index 0 out of range"},
        {"far_index.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 4\n", ":4: face index 4 out of range"},
        {"far_negative.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf -1 -2 -4\n", ":4: face index -4 out of range"},
    };
    for (const auto& c : cases) {
        const std::string m = invalid_input_message(write_temp(c.name, c.text));
        EXPECT_NE(m.find(c.message), std::string::npos) << c.name << ": " << m;
    }
}

TEST(ReadMeshFile, UnknownFormatThrowsInvalidInput) {
    const std::string path = write_temp("mesh.unknownformat", "this is not a mesh\n");
    EXPECT_THROW(read_mesh_file(path), InvalidInput);
}

TEST(ReadMeshFile, ObjPolygonWithTwoCornersIsRejectedByMakeShape) {
    const MeshFile m = read_mesh_file(write_temp("two_corners.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\nf 1 2\n"));
    EXPECT_THROW(make_shape("two corners", m.vertices, m.indices, m.offsets, m.parts), InvalidInput);
}

}  // namespace
}  // namespace shapeblend
