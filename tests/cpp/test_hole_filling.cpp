// Hole filling before spherical parameterization (spherical/hole_filling.h, seed 000 §5.2).
#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <limits>
#include <map>
#include <numbers>
#include <set>
#include <string>
#include <utility>
#include <vector>

#include "core/errors.h"
#include "core/mesh_file.h"
#include "generators.h"
#include "spherical/hole_filling.h"
#include "spherical/spherical_parameterization.h"

namespace shapeblend {
namespace {

constexpr double kPi = std::numbers::pi;

using test::from_lists;
using test::TriMesh;

/// UV sphere of radius 1, outward triangles. Vertices: north pole (unless open_north: then the
/// first ring is the boundary of a removed polar cap), rings from north to south, south pole.
TriMesh uv_sphere(int rings, int segments, bool open_north) {
    std::vector<Vector3> pts;
    if (!open_north) pts.emplace_back(0, 0, 1);
    const int first = static_cast<int>(pts.size());
    for (int i = 1; i < rings; ++i)
        for (int j = 0; j < segments; ++j) {
            const double t = kPi * i / rings, a = 2 * kPi * j / segments;
            pts.emplace_back(std::sin(t) * std::cos(a), std::sin(t) * std::sin(a), std::cos(t));
        }
    const int south = static_cast<int>(pts.size());
    pts.emplace_back(0, 0, -1);
    const auto at = [&](int ring, int j) { return first + ring * segments + (j % segments); };
    std::vector<std::array<int, 3>> tris;
    if (!open_north)
        for (int j = 0; j < segments; ++j) tris.push_back({0, at(0, j), at(0, j + 1)});
    for (int i = 0; i + 2 < rings; ++i)
        for (int j = 0; j < segments; ++j) {
            tris.push_back({at(i, j), at(i + 1, j), at(i + 1, j + 1)});
            tris.push_back({at(i, j), at(i + 1, j + 1), at(i, j + 1)});
        }
    for (int j = 0; j < segments; ++j) tris.push_back({south, at(rings - 2, j + 1), at(rings - 2, j)});
    return from_lists(pts, tris);
}

/// Open cylinder of radius 1 along z from 0 to `length`: `rings` rings of `segments` vertices,
/// outward triangles, two boundary loops (z = 0 and z = length).
TriMesh tube(int rings, int segments, double length) {
    std::vector<Vector3> pts;
    for (int i = 0; i < rings; ++i)
        for (int j = 0; j < segments; ++j) {
            const double a = 2 * kPi * j / segments;
            pts.emplace_back(std::cos(a), std::sin(a), length * i / (rings - 1));
        }
    const auto at = [&](int ring, int j) { return ring * segments + (j % segments); };
    std::vector<std::array<int, 3>> tris;
    for (int i = 0; i + 1 < rings; ++i)
        for (int j = 0; j < segments; ++j) {
            tris.push_back({at(i, j), at(i, j + 1), at(i + 1, j + 1)});
            tris.push_back({at(i, j), at(i + 1, j + 1), at(i + 1, j)});
        }
    return from_lists(pts, tris);
}

/// Vertices on an edge that has a triangle on one side only.
std::set<int> boundary_vertices(const RowMatrixX3i& T) {
    std::set<std::pair<int, int>> directed;
    for (Eigen::Index f = 0; f < T.rows(); ++f)
        for (int k = 0; k < 3; ++k) directed.emplace(T(f, k), T(f, (k + 1) % 3));
    std::set<int> out;
    for (const auto& [a, b] : directed)
        if (!directed.contains({b, a})) out.insert({a, b});
    return out;
}

/// Closed and consistently oriented: every directed edge once, and its reverse present. Returns #E.
int expect_closed(const RowMatrixX3i& T, const std::string& what) {
    std::map<std::pair<int, int>, int> directed;
    for (Eigen::Index f = 0; f < T.rows(); ++f)
        for (int k = 0; k < 3; ++k) ++directed[{T(f, k), T(f, (k + 1) % 3)}];
    for (const auto& [e, count] : directed) {
        EXPECT_EQ(count, 1) << what << ": edge " << e.first << "-" << e.second << " used " << count << " times";
        EXPECT_TRUE(directed.contains({e.second, e.first}))
            << what << ": edge " << e.first << "-" << e.second << " has no opposite";
    }
    return static_cast<int>(directed.size() / 2);
}

/// Signed volume enclosed by the triangles (positive for outward orientation).
double signed_volume(const RowMatrixX3d& V, const RowMatrixX3i& T) {
    double vol = 0;
    for (Eigen::Index f = 0; f < T.rows(); ++f)
        vol += V.row(T(f, 0)).dot(V.row(T(f, 1)).cross(V.row(T(f, 2)))) / 6.0;
    return vol;
}

/// Checks of close_holes without refinement on an open mesh with `loops` boundary loops.
ClosedMesh expect_filled(const TriMesh& m, int loops, const std::string& what) {
    const ClosedMesh c = close_holes(m.V, m.T);
    EXPECT_EQ(c.holes, loops) << what;
    EXPECT_EQ(c.input_vertices, m.V.rows()) << what;
    EXPECT_EQ(c.input_triangles, m.T.rows()) << what;
    EXPECT_EQ(c.vertices.rows(), m.V.rows()) << what << ": no vertex is added without refinement";
    EXPECT_GT(c.triangles.rows(), m.T.rows()) << what;
    EXPECT_TRUE(c.vertices.topRows(m.V.rows()) == m.V) << what << ": vertices must be kept in order";
    EXPECT_TRUE(c.triangles.topRows(m.T.rows()) == m.T) << what << ": triangles must be kept in order";
    const int edges = expect_closed(c.triangles, what);
    EXPECT_EQ(c.vertices.rows() - edges + c.triangles.rows(), 2) << what << ": Euler characteristic";
    const std::set<int> boundary = boundary_vertices(m.T);
    for (Eigen::Index f = m.T.rows(); f < c.triangles.rows(); ++f)
        for (int k = 0; k < 3; ++k)
            EXPECT_TRUE(boundary.contains(c.triangles(f, k))) << what << ": fill triangle " << f << " uses vertex "
                                                              << c.triangles(f, k) << " not on a boundary loop";
    EXPECT_NO_THROW(check_closed_genus0(c.vertices, c.triangles)) << what;
    return c;
}

TEST(HoleFilling, OpenBoxGetsItsTopBack) {
    const TriMesh m = test::cube_triangles(true);
    const ClosedMesh c = expect_filled(m, 1, "open box");
    EXPECT_EQ(c.triangles.rows(), 12);
    for (Eigen::Index f = m.T.rows(); f < c.triangles.rows(); ++f) {  // the +z square, facing outward
        const Vector3 a = c.vertices.row(c.triangles(f, 0)), b = c.vertices.row(c.triangles(f, 1)),
                      d = c.vertices.row(c.triangles(f, 2));
        const Vector3 n = (b - a).cross(d - a);
        EXPECT_NEAR(n.z(), 1.0, 1e-12) << "fill triangle " << f;  // twice the area 1/2, pointing +z
        EXPECT_NEAR(a.z() + b.z() + d.z(), 3.0, 1e-12);
    }
    EXPECT_NEAR(signed_volume(c.vertices, c.triangles), 1.0, 1e-12);
}

TEST(HoleFilling, SphereWithoutPolarCap) {
    const TriMesh m = uv_sphere(12, 16, true);
    const ClosedMesh c = expect_filled(m, 1, "sphere without a cap");
    EXPECT_EQ(c.triangles.rows() - m.T.rows(), 16 - 2);  // a 16-gon needs 14 triangles
    // The cap is a flat 16-gon at z = cos(π/12) facing +z; the volume is the sphere's minus a thin slab.
    const double vol = signed_volume(c.vertices, c.triangles);
    EXPECT_GT(vol, 0.0);
    EXPECT_LT(vol, 4.0 / 3.0 * kPi);
    for (Eigen::Index f = m.T.rows(); f < c.triangles.rows(); ++f) {
        const Vector3 a = c.vertices.row(c.triangles(f, 0)), b = c.vertices.row(c.triangles(f, 1)),
                      d = c.vertices.row(c.triangles(f, 2));
        EXPECT_GT((b - a).cross(d - a).z(), 0.0) << "fill triangle " << f << " faces inward";
    }
}

TEST(HoleFilling, TubeWithTwoOpenEnds) {
    const TriMesh m = tube(5, 12, 3.0);
    const ClosedMesh c = expect_filled(m, 2, "tube");
    EXPECT_EQ(c.triangles.rows() - m.T.rows(), 2 * (12 - 2));
    EXPECT_GT(signed_volume(c.vertices, c.triangles), 0.0);
    EXPECT_LT(signed_volume(c.vertices, c.triangles), kPi * 3.0);
}

TEST(HoleFilling, RefinementAddsVerticesAndStaysClosed) {
    const TriMesh m = uv_sphere(8, 24, true);
    HoleFillingOptions o;
    o.refine = true;
    const ClosedMesh c = close_holes(m.V, m.T, o);
    EXPECT_EQ(c.holes, 1);
    EXPECT_GT(c.vertices.rows(), m.V.rows()) << "a 24-gon cap is refined towards the ring's edge length";
    EXPECT_TRUE(c.vertices.topRows(m.V.rows()) == m.V);
    EXPECT_TRUE(c.triangles.topRows(m.T.rows()) == m.T);
    const int edges = expect_closed(c.triangles, "refined cap");
    EXPECT_EQ(c.vertices.rows() - edges + c.triangles.rows(), 2);
    EXPECT_NO_THROW(check_closed_genus0(c.vertices, c.triangles));
}

TEST(HoleFilling, ClosedMeshComesBackUnchanged) {
    for (const TriMesh& m : {test::cube_triangles(false), uv_sphere(6, 8, false)}) {
        const ClosedMesh c = close_holes(m.V, m.T);
        EXPECT_EQ(c.holes, 0);
        EXPECT_TRUE(c.vertices == m.V);
        EXPECT_TRUE(c.triangles == m.T);
        EXPECT_EQ(c.input_vertices, m.V.rows());
        EXPECT_EQ(c.input_triangles, m.T.rows());
    }
}

TEST(HoleFilling, UnusedVerticesAreKept) {
    TriMesh m = test::cube_triangles(true);
    m.V.conservativeResize(9, 3);
    m.V.row(8) << 5, 5, 5;
    const ClosedMesh c = close_holes(m.V, m.T);
    EXPECT_EQ(c.holes, 1);
    EXPECT_TRUE(c.vertices == m.V);
    expect_closed(c.triangles, "box with an unused vertex");
}

TEST(HoleFilling, BadValuesAreInvalidInput) {
    const TriMesh m = test::cube_triangles(true);
    RowMatrixX3i bad = m.T;
    bad(3, 1) = static_cast<int>(m.V.rows());
    EXPECT_THROW(close_holes(m.V, bad), InvalidInput);
    bad(3, 1) = -1;
    EXPECT_THROW(close_holes(m.V, bad), InvalidInput);
    bad = m.T;
    bad(2, 2) = bad(2, 0);
    EXPECT_THROW(close_holes(m.V, bad), InvalidInput);
    RowMatrixX3d nan = m.V;
    nan(4, 1) = std::numeric_limits<double>::quiet_NaN();
    EXPECT_THROW(close_holes(nan, m.T), InvalidInput);
    EXPECT_THROW(close_holes(m.V, RowMatrixX3i(0, 3)), InvalidInput);
}

TEST(HoleFilling, NonManifoldInputIsUnsupported) {
    // Three triangles on edge 0-1.
    const TriMesh fin = from_lists({{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, -1, 0}, {0, 0, 1}},
                                   {{0, 1, 2}, {1, 0, 3}, {0, 1, 4}});
    try {
        close_holes(fin.V, fin.T);
        ADD_FAILURE() << "three triangles on one edge must be refused";
    } catch (const Unsupported& e) {
        EXPECT_NE(std::string(e.what()).find("non-manifold edge (0, 1)"), std::string::npos) << e.what();
    }
    // Two triangles touching at vertex 0 only (a bow tie).
    const TriMesh bowtie = from_lists({{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {-1, 0, 0}, {-1, -1, 0}},
                                      {{0, 1, 2}, {0, 3, 4}});
    try {
        close_holes(bowtie.V, bowtie.T);
        ADD_FAILURE() << "a non-manifold vertex must be refused";
    } catch (const Unsupported& e) {
        EXPECT_NE(std::string(e.what()).find("vertex 0 is non-manifold"), std::string::npos) << e.what();
    }
    // A flipped triangle: edge used twice in the same direction.
    TriMesh flipped = test::cube_triangles(true);
    std::swap(flipped.T(0, 1), flipped.T(0, 2));
    EXPECT_THROW(close_holes(flipped.V, flipped.T), Unsupported);
}

// ---- ../shared/data/organic/head.off: an open scan (skipped when absent) ----

TEST(HoleFilling, OrganicHeadIsClosed) {
    const std::string path = (std::filesystem::path(SHAPEBLEND_TEST_DATA_DIR) / "../../../../shared/data/organic/head.off")
                                 .lexically_normal()
                                 .string();
    if (!std::filesystem::exists(path)) GTEST_SKIP() << path << " not found";
    const MeshFile f = read_mesh_file(path);
    TriMesh m;
    m.V = f.vertices;
    m.T.resize(static_cast<Eigen::Index>(f.offsets.size()) - 1, 3);
    for (std::size_t i = 0; i + 1 < f.offsets.size(); ++i) {
        ASSERT_EQ(f.offsets[i + 1] - f.offsets[i], 3) << path;
        for (int k = 0; k < 3; ++k)
            m.T(static_cast<Eigen::Index>(i), k) =
                static_cast<int>(f.indices[static_cast<std::size_t>(f.offsets[i]) + static_cast<std::size_t>(k)]);
    }
    ASSERT_FALSE(boundary_vertices(m.T).empty()) << "head.off is expected to be open";
    const ClosedMesh c = close_holes(m.V, m.T);
    EXPECT_GE(c.holes, 1);
    EXPECT_TRUE(c.vertices == m.V);
    EXPECT_TRUE(c.triangles.topRows(m.T.rows()) == m.T);
    const int edges = expect_closed(c.triangles, "head");
    EXPECT_EQ(c.vertices.rows() - edges + c.triangles.rows(), 2) << "head: Euler characteristic";
    ASSERT_NO_THROW(check_closed_genus0(c.vertices, c.triangles));
    const SphericalEmbedding e = spherical_parameterization(c.vertices, c.triangles);  // what the fill is for
    EXPECT_EQ(e.inverted_triangles, 0);
    EXPECT_NEAR(e.total_area, 4 * kPi, 1e-6);
    std::printf("[hole filling] head V=%d T=%d holes=%d fill triangles=%d; spherical: paper=%d min_det=%.3g "
                "%.1f ms\n",
                static_cast<int>(m.V.rows()), static_cast<int>(m.T.rows()), c.holes,
                static_cast<int>(c.triangles.rows() - m.T.rows()), e.paper_method, e.min_orientation,
                e.timings.total_ms);
}

}  // namespace
}  // namespace shapeblend
