// Foldover-free spherical parameterization (spherical/spherical_parameterization.h, seed 000 §5.2.2).
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <numbers>
#include <string>
#include <vector>

#include "core/errors.h"
#include "core/mesh_file.h"
#include "generators.h"
#include "spherical/spherical_parameterization.h"

namespace shapeblend {
namespace {

constexpr double kPi = std::numbers::pi;

using test::from_lists;
using test::TriMesh;

/// Surface of revolution about z of the profile (r_i, z_i), poles first and last (r = 0),
/// `segments` around; outward triangles.
TriMesh revolve(const std::vector<std::pair<double, double>>& profile, int segments) {
    std::vector<Vector3> pts{{0, 0, profile.front().second}};
    const int rings = static_cast<int>(profile.size()) - 2;
    for (int i = 1; i <= rings; ++i)
        for (int j = 0; j < segments; ++j) {
            const double a = 2 * kPi * j / segments, r = profile[static_cast<std::size_t>(i)].first;
            pts.emplace_back(r * std::cos(a), r * std::sin(a), profile[static_cast<std::size_t>(i)].second);
        }
    const int bottom = static_cast<int>(pts.size());
    pts.emplace_back(0, 0, profile.back().second);
    const auto at = [&](int ring, int j) { return 1 + ring * segments + (j % segments); };
    std::vector<std::array<int, 3>> tris;
    for (int j = 0; j < segments; ++j) tris.push_back({0, at(0, j), at(0, j + 1)});
    for (int i = 0; i + 1 < rings; ++i)
        for (int j = 0; j < segments; ++j) {
            tris.push_back({at(i, j), at(i + 1, j), at(i + 1, j + 1)});
            tris.push_back({at(i, j), at(i + 1, j + 1), at(i, j + 1)});
        }
    for (int j = 0; j < segments; ++j) tris.push_back({bottom, at(rings - 1, j + 1), at(rings - 1, j)});
    return from_lists(pts, tris);
}

TriMesh uv_sphere(int rings = 24, int segments = 32) {
    std::vector<std::pair<double, double>> profile;
    for (int i = 0; i <= rings; ++i) {
        const double t = kPi * i / rings;
        profile.emplace_back(std::sin(t), std::cos(t));
    }
    profile.front().first = profile.back().first = 0;
    return revolve(profile, segments);
}

/// Capsule of radius r and cylinder length L along z.
TriMesh capsule(double r, double L, int cap_rings, int body_rings, int segments) {
    std::vector<std::pair<double, double>> profile;
    for (int i = 0; i <= cap_rings; ++i) {
        const double t = 0.5 * kPi * i / cap_rings;
        profile.emplace_back(r * std::sin(t), L / 2 + r * std::cos(t));
    }
    for (int i = 1; i < body_rings; ++i) profile.emplace_back(r, L / 2 - L * i / body_rings);
    for (int i = 0; i <= cap_rings; ++i) {
        const double t = 0.5 * kPi + 0.5 * kPi * i / cap_rings;
        profile.emplace_back(r * std::sin(t), -L / 2 + r * std::cos(t));
    }
    profile.front().first = profile.back().first = 0;
    return revolve(profile, segments);
}

/// A capsule bent around the y axis through `angle` radians: nonconvex, centroid outside.
TriMesh bent_capsule(double angle = 5.0) {
    TriMesh m = capsule(0.4, 10.0, 6, 60, 16);
    const double bend = 10.0 / angle;
    for (Eigen::Index i = 0; i < m.V.rows(); ++i) {
        const double x = m.V(i, 0), z = m.V(i, 2), a = z / bend;
        m.V(i, 0) = (bend + x) * std::cos(a);
        m.V(i, 2) = (bend + x) * std::sin(a);
    }
    return m;
}

/// Star-shaped nonconvex blob: a UV sphere with radius 1 + 0.6 sin(5φ) sin²(3θ).
TriMesh star_blob() {
    TriMesh m = uv_sphere(40, 48);
    for (Eigen::Index i = 0; i < m.V.rows(); ++i) {
        const Vector3 p = m.V.row(i).transpose();
        const double th = std::acos(std::clamp(p.z(), -1.0, 1.0)), ph = std::atan2(p.y(), p.x());
        m.V.row(i) *= 1 + 0.6 * std::sin(5 * ph) * std::pow(std::sin(3 * th), 2);
    }
    return m;
}

/// The generators' subdivided cube (n×n quads per side), each quad split in two triangles.
TriMesh subdivided_cube(int n) {
    test::MeshBuilder b;
    b.add_subdivided_box(Vector3::Zero(), Vector3::Ones(), n, 0);
    std::vector<Vector3> pts;
    for (int i = 0; i < b.vertex_count(); ++i)
        pts.emplace_back(b.xyz[3 * static_cast<std::size_t>(i)], b.xyz[3 * static_cast<std::size_t>(i) + 1],
                         b.xyz[3 * static_cast<std::size_t>(i) + 2]);
    std::vector<std::array<int, 3>> tris;
    for (std::size_t f = 0; f + 1 < b.offsets.size(); ++f) {
        const auto o = static_cast<std::size_t>(b.offsets[f]);
        const auto q = [&](std::size_t k) { return static_cast<int>(b.indices[o + k]); };
        tris.push_back({q(0), q(1), q(2)});
        tris.push_back({q(0), q(2), q(3)});
    }
    return from_lists(pts, tris);
}

TriMesh torus(int nu = 24, int nv = 12) {
    std::vector<Vector3> pts;
    for (int i = 0; i < nu; ++i)
        for (int j = 0; j < nv; ++j) {
            const double u = 2 * kPi * i / nu, v = 2 * kPi * j / nv;
            pts.emplace_back((2 + 0.5 * std::cos(v)) * std::cos(u), (2 + 0.5 * std::cos(v)) * std::sin(u), 0.5 * std::sin(v));
        }
    const auto at = [&](int i, int j) { return (i % nu) * nv + (j % nv); };
    std::vector<std::array<int, 3>> tris;
    for (int i = 0; i < nu; ++i)
        for (int j = 0; j < nv; ++j) {
            tris.push_back({at(i, j), at(i + 1, j), at(i + 1, j + 1)});
            tris.push_back({at(i, j), at(i + 1, j + 1), at(i, j + 1)});
        }
    return from_lists(pts, tris);
}

/// The thinnest det[a,b,c] the overlay (intersection points constructed in double) can rely on.
constexpr double kMinDet = 1e-12;
/// What spherical_parameterization.h promises on the organic models (man: 1.2e-5; the paper's uniform
/// sweeps left camel and man at ~1e-17).
constexpr double kOrganicMinDet = 1e-5;

/// Asserts what the issue asks of an embedding: unit vectors, every det[a,b,c] > 0 (exact), area 4π,
/// and every det >= `min_det` in double (not only positive by the exact predicate).
void expect_valid(const TriMesh& m, const SphericalEmbedding& e, const std::string& name, double min_det = kMinDet) {
    ASSERT_EQ(e.positions.rows(), m.V.rows()) << name;
    EXPECT_LT((e.positions.rowwise().norm().array() - 1.0).abs().maxCoeff(), 1e-12) << name;
    const SphericalCheck c = check_spherical_embedding(e.positions, m.T);
    EXPECT_EQ(c.inverted_triangles, 0) << name;
    EXPECT_EQ(e.inverted_triangles, c.inverted_triangles) << name;
    EXPECT_GE(c.min_orientation, min_det) << name;
    EXPECT_EQ(e.min_orientation, c.min_orientation) << name;
    EXPECT_NEAR(c.total_area, 4 * kPi, 1e-8) << name;
}

SphericalOptions coarse_to_fine(int coarse = 60) {
    SphericalOptions o;
    o.try_paper_first = false;
    o.coarse_vertices = coarse;
    return o;
}

TEST(SphericalParameterization, CheckCountsInversionsAndDoubleCover) {
    const TriMesh m = uv_sphere(8, 10);
    RowMatrixX3d S = m.V.rowwise().normalized();
    SphericalCheck c = check_spherical_embedding(S, m.T);
    EXPECT_EQ(c.inverted_triangles, 0);
    EXPECT_NEAR(c.total_area, 4 * kPi, 1e-9);
    S.col(0) = -S.col(0);  // mirrored: every triangle inverted
    c = check_spherical_embedding(S, m.T);
    EXPECT_EQ(c.inverted_triangles, m.T.rows());
    EXPECT_NEAR(c.total_area, -4 * kPi, 1e-9);
}

TEST(SphericalParameterization, GeneratedShapesCoarseToFineHaveNoInversion) {
    const std::vector<std::pair<std::string, TriMesh>> shapes = {
        {"subdivided cube", subdivided_cube(8)},   {"uv sphere", uv_sphere()},
        {"thin capsule", capsule(0.1, 12.0, 6, 80, 12)}, {"star blob", star_blob()},
        {"bent capsule", bent_capsule()}};
    for (const auto& [name, m] : shapes) {
        const SphericalEmbedding e = spherical_parameterization(m.V, m.T, coarse_to_fine());
        EXPECT_FALSE(e.paper_method) << name;
        EXPECT_GT(e.levels, 3) << name;  // really refined from a coarse mesh
        expect_valid(m, e, name);
    }
}

TEST(SphericalParameterization, GeneratedShapesWithDefaultsHaveNoInversion) {
    for (const auto& [name, m] : std::vector<std::pair<std::string, TriMesh>>{
             {"subdivided cube", subdivided_cube(8)}, {"uv sphere", uv_sphere()},
             {"thin capsule", capsule(0.1, 12.0, 6, 80, 12)}, {"star blob", star_blob()},
             {"bent capsule", bent_capsule()}})
        expect_valid(m, spherical_parameterization(m.V, m.T), name);
}

TEST(SphericalParameterization, AreaEqualizingSmootherKeepsLimbsWellConditioned) {
    // a long thin limb: uniform (eq. 8–9) smoothing shrinks its triangles geometrically, the default
    // area-equalizing sweeps give them room; the old pipeline (uniform level and final sweeps) stays
    // available and exact
    const TriMesh m = capsule(0.05, 20.0, 6, 200, 10);
    SphericalOptions uniform = coarse_to_fine();
    uniform.area_weighted_levels = false;
    uniform.final_area_sweeps = 0;
    uniform.final_uniform_relaxation = true;
    const SphericalEmbedding u = spherical_parameterization(m.V, m.T, uniform);
    expect_valid(m, u, "thin limb, uniform sweeps", /*min_det=*/-1.0);  // exact positivity only
    const SphericalEmbedding a = spherical_parameterization(m.V, m.T, coarse_to_fine());
    expect_valid(m, a, "thin limb, area-equalizing sweeps");
    std::printf("[spherical] thin limb min det: uniform %.3g, area-equalizing %.3g\n", u.min_orientation, a.min_orientation);
    EXPECT_GT(a.min_orientation, 1e3 * std::max(u.min_orientation, 1e-300));
    SphericalOptions no_sweeps = coarse_to_fine();
    no_sweeps.level_sweeps = 0;
    no_sweeps.final_area_sweeps = 0;
    expect_valid(m, spherical_parameterization(m.V, m.T, no_sweeps), "thin limb, no sweeps", -1.0);
}

TEST(SphericalParameterization, PaperMethodIsUsedOnAConvexSphere) {
    const TriMesh m = uv_sphere();
    const SphericalEmbedding e = spherical_parameterization(m.V, m.T);
    EXPECT_TRUE(e.paper_method);
    expect_valid(m, e, "uv sphere");
}

TEST(SphericalParameterization, InwardOrientedMeshIsMirrored) {
    TriMesh m = star_blob();
    m.T.col(1).swap(m.T.col(2));
    expect_valid(m, spherical_parameterization(m.V, m.T, coarse_to_fine()), "inward star blob");
}

TEST(SphericalParameterization, Deterministic) {
    const TriMesh m = bent_capsule();
    const SphericalEmbedding a = spherical_parameterization(m.V, m.T, coarse_to_fine());
    const SphericalEmbedding b = spherical_parameterization(m.V, m.T, coarse_to_fine());
    EXPECT_TRUE(a.positions == b.positions);
}

TEST(SphericalParameterization, RefusesTorusOpenAndNonManifoldMeshes) {
    const TriMesh t = torus();
    EXPECT_THROW(spherical_parameterization(t.V, t.T), Unsupported);
    try {
        spherical_parameterization(t.V, t.T);
    } catch (const Unsupported& e) {
        EXPECT_NE(std::string(e.what()).find("genus 1"), std::string::npos) << e.what();
    }
    TriMesh open = uv_sphere(8, 10);
    open.T.conservativeResize(open.T.rows() - 1, 3);
    try {
        spherical_parameterization(open.V, open.T);
        ADD_FAILURE() << "open mesh accepted";
    } catch (const Unsupported& e) {
        EXPECT_NE(std::string(e.what()).find("not closed"), std::string::npos) << e.what();
    }
    // two spheres sharing one vertex: non-manifold vertex
    const TriMesh s = uv_sphere(6, 8);
    TriMesh two;
    two.V.resize(2 * s.V.rows() - 1, 3);
    two.V.topRows(s.V.rows()) = s.V;
    two.V.bottomRows(s.V.rows() - 1) = s.V.bottomRows(s.V.rows() - 1).rowwise() + Eigen::RowVector3d(0, 0, 2);
    two.T.resize(2 * s.T.rows(), 3);
    two.T.topRows(s.T.rows()) = s.T;
    for (Eigen::Index f = 0; f < s.T.rows(); ++f)
        for (int k = 0; k < 3; ++k)
            two.T(s.T.rows() + f, k) = s.T(f, k) == 0 ? static_cast<int>(s.V.rows()) - 1  // glued to the south pole
                                                      : s.T(f, k) + static_cast<int>(s.V.rows()) - 1;
    EXPECT_THROW(spherical_parameterization(two.V, two.T), Unsupported);
    RowMatrixX3i bad = s.T;
    bad(0, 0) = static_cast<int>(s.V.rows());
    EXPECT_THROW(spherical_parameterization(s.V, bad), InvalidInput);
}

// ---- the organic models of ../shared/data/organic (skipped when absent) ----

std::string organic(const std::string& name) {
    return (std::filesystem::path(SHAPEBLEND_TEST_DATA_DIR) / "../../../../shared/data/organic" / name)
        .lexically_normal()
        .string();
}

TriMesh read_triangles(const std::string& path) {
    const MeshFile f = read_mesh_file(path);
    TriMesh m;
    m.V = f.vertices;
    m.T.resize(static_cast<Eigen::Index>(f.offsets.size()) - 1, 3);
    for (std::size_t i = 0; i + 1 < f.offsets.size(); ++i) {
        EXPECT_EQ(f.offsets[i + 1] - f.offsets[i], 3) << path;
        for (int k = 0; k < 3; ++k)
            m.T(static_cast<Eigen::Index>(i), k) = static_cast<int>(f.indices[static_cast<std::size_t>(f.offsets[i]) + static_cast<std::size_t>(k)]);
    }
    return m;
}

void expect_organic_valid(const std::string& name) {
    const std::string path = organic(name);
    if (!std::filesystem::exists(path)) GTEST_SKIP() << path << " not found";
    const TriMesh m = read_triangles(path);
    bool paper_used = true;
    for (const bool paper_first : {true, false}) {
        if (!paper_used) break;  // the defaults already ran the coarse-to-fine path
        SphericalOptions o;
        o.try_paper_first = paper_first;
        const SphericalEmbedding e = spherical_parameterization(m.V, m.T, o);
        expect_valid(m, e, name, kOrganicMinDet);
        paper_used = e.paper_method;
        std::printf("[spherical] %s V=%d paper_first=%d paper=%d inverted=%d min_det=%.3g area-4pi=%.2g coarse=%d "
                    "levels=%d fallback=%d | total %.1f ms (paper %.1f, simplify %.1f, embed %.1f, refine %.1f, "
                    "relax %.1f, check %.1f)\n",
                    name.c_str(), static_cast<int>(m.V.rows()), paper_first, e.paper_method, e.inverted_triangles,
                    e.min_orientation, e.total_area - 4 * kPi, e.coarse_vertex_count, e.levels, e.fallback_placements,
                    e.timings.total_ms, e.timings.paper_ms, e.timings.simplify_ms, e.timings.embed_ms,
                    e.timings.refine_ms, e.timings.relax_ms, e.timings.check_ms);
    }
}

TEST(SphericalParameterization, OrganicSpool) { expect_organic_valid("spool.off"); }
TEST(SphericalParameterization, OrganicHand) { expect_organic_valid("hand.off"); }
TEST(SphericalParameterization, OrganicCow) { expect_organic_valid("cow.off"); }
#if defined(NDEBUG) && !defined(__SANITIZE_ADDRESS__)
TEST(SphericalParameterization, OrganicCamel) { expect_organic_valid("camel.off"); }
TEST(SphericalParameterization, OrganicMan) { expect_organic_valid("man.off"); }
#endif

TEST(SphericalParameterization, OrganicElkIsGenusOneAndHeadIsOpen) {
    for (const auto& [name, what] : {std::pair{"elk.off", "genus 1"}, std::pair{"head.off", "not closed"}}) {
        const std::string path = organic(name);
        if (!std::filesystem::exists(path)) GTEST_SKIP() << path << " not found";
        const TriMesh m = read_triangles(path);
        try {
            spherical_parameterization(m.V, m.T);
            ADD_FAILURE() << name << " accepted";
        } catch (const Unsupported& e) {
            EXPECT_NE(std::string(e.what()).find(what), std::string::npos) << e.what();
        }
    }
}

}  // namespace
}  // namespace shapeblend
