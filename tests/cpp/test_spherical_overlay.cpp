// Mesh combination: overlay of two spherical embeddings (spherical/spherical_overlay.h, seed 000 §5.2.2–§5.2.3).
#include <gtest/gtest.h>

#include <CGAL/Arr_geodesic_arc_on_sphere_traits_2.h>
#include <CGAL/Arr_spherical_topology_traits_2.h>
#include <CGAL/Arrangement_on_surface_2.h>
#include <CGAL/Exact_predicates_exact_constructions_kernel.h>
#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <map>
#include <numbers>
#include <random>
#include <string>
#include <utility>
#include <vector>

#include "core/errors.h"
#include "core/mesh_file.h"
#include "spherical/spherical_overlay.h"
#include "spherical/spherical_parameterization.h"

namespace shapeblend {
namespace {

struct SMesh {
    RowMatrixX3d V;
    RowMatrixX3i T;
};

/// Platonic solid (0: octahedron, 1: icosahedron) with `levels` midpoint subdivisions, projected.
SMesh subdivided(int kind, int levels) {
    std::vector<Vector3> P;
    std::vector<std::array<int, 3>> F;
    if (kind == 0) {
        P = {{1, 0, 0}, {-1, 0, 0}, {0, 1, 0}, {0, -1, 0}, {0, 0, 1}, {0, 0, -1}};
        F = {{0, 2, 4}, {2, 1, 4}, {1, 3, 4}, {3, 0, 4}, {2, 0, 5}, {1, 2, 5}, {3, 1, 5}, {0, 3, 5}};
    } else {
        const double t = (1 + std::sqrt(5.0)) / 2;
        P = {{-1, t, 0}, {1, t, 0}, {-1, -t, 0}, {1, -t, 0}, {0, -1, t}, {0, 1, t},
             {0, -1, -t}, {0, 1, -t}, {t, 0, -1}, {t, 0, 1}, {-t, 0, -1}, {-t, 0, 1}};
        F = {{0, 11, 5}, {0, 5, 1}, {0, 1, 7}, {0, 7, 10}, {0, 10, 11}, {1, 5, 9}, {5, 11, 4},
             {11, 10, 2}, {10, 7, 6}, {7, 1, 8}, {3, 9, 4}, {3, 4, 2}, {3, 2, 6}, {3, 6, 8},
             {3, 8, 9}, {4, 9, 5}, {2, 4, 11}, {6, 2, 10}, {8, 6, 7}, {9, 8, 1}};
    }
    for (auto& p : P) p.normalize();
    for (int l = 0; l < levels; ++l) {
        std::map<std::pair<int, int>, int> mid;
        auto m = [&](int a, int b) {
            const auto key = std::minmax(a, b);
            const auto it = mid.find(key);
            if (it != mid.end()) return it->second;
            P.push_back((P[static_cast<std::size_t>(a)] + P[static_cast<std::size_t>(b)]).normalized());
            return mid[key] = static_cast<int>(P.size()) - 1;
        };
        std::vector<std::array<int, 3>> G;
        for (const auto& f : F) {
            const int a = m(f[0], f[1]), b = m(f[1], f[2]), c = m(f[2], f[0]);
            G.push_back({f[0], a, c});
            G.push_back({a, f[1], b});
            G.push_back({c, b, f[2]});
            G.push_back({a, b, c});
        }
        F = std::move(G);
    }
    SMesh s;
    s.V.resize(static_cast<Eigen::Index>(P.size()), 3);
    for (std::size_t i = 0; i < P.size(); ++i) s.V.row(static_cast<Eigen::Index>(i)) = P[i].transpose();
    s.T.resize(static_cast<Eigen::Index>(F.size()), 3);
    for (std::size_t i = 0; i < F.size(); ++i)
        s.T.row(static_cast<Eigen::Index>(i)) << F[i][0], F[i][1], F[i][2];
    return s;
}

Matrix3 random_rotation(std::uint64_t seed) {
    std::mt19937_64 rng(seed);
    std::normal_distribution<double> g;
    Eigen::Quaterniond q(g(rng), g(rng), g(rng), g(rng));
    return q.normalized().toRotationMatrix();
}

SMesh rotated(const SMesh& m, const Matrix3& R) {
    SMesh r = m;
    r.V = m.V * R.transpose();
    for (Eigen::Index i = 0; i < r.V.rows(); ++i) r.V.row(i).normalize();
    return r;
}

int orient(const Vector3& a, const Vector3& b, const Vector3& c) {
    using K = CGAL::Exact_predicates_inexact_constructions_kernel;
    static const K::Point_3 o(0, 0, 0);
    return static_cast<int>(CGAL::orientation(o, K::Point_3(a.x(), a.y(), a.z()), K::Point_3(b.x(), b.y(), b.z()),
                                              K::Point_3(c.x(), c.y(), c.z())));
}

Vector3 reconstruct(const OverlayLocation& l, const RowMatrixX3d& V, const RowMatrixX3i& T) {
    Vector3 x = Vector3::Zero();
    for (int k = 0; k < 3; ++k) x += l.bary[static_cast<std::size_t>(k)] * V.row(T(l.triangle, k)).transpose();
    return x.normalized();
}

/// Every check of the brief: counts, closed 2-manifold with χ = 2, all triangles positive
/// (exact), area 4π, barycentric round trip ≤ 1e-12 in A and in B.
void expect_valid(const SphericalOverlay& o, const SMesh& A, const SMesh& B) {
    const int Va = static_cast<int>(A.V.rows()), Vb = static_cast<int>(B.V.rows());
    ASSERT_EQ(o.a_vertices, Va);
    ASSERT_EQ(o.b_vertices, Vb);
    const int nv = static_cast<int>(o.positions.rows());
    ASSERT_EQ(nv, Va + Vb + o.crossings);
    ASSERT_EQ(o.in_a.size(), static_cast<std::size_t>(nv));
    ASSERT_EQ(o.in_b.size(), static_cast<std::size_t>(nv));
    EXPECT_EQ((o.positions.topRows(Va) - A.V).cwiseAbs().maxCoeff(), 0.0);  // A's vertices, each exactly once
    // B's vertices: B itself, or rotation · B (normalized) after the degeneracy escape
    const RowMatrixX3d Brot = o.positions.middleRows(Va, Vb);
    EXPECT_LE((Brot - B.V * o.rotation.transpose()).cwiseAbs().maxCoeff(), 1e-15);
    if (!o.rotated) {
        EXPECT_EQ((Brot - B.V).cwiseAbs().maxCoeff(), 0.0);
    }
    // closed 2-manifold, consistently oriented
    const Eigen::Index nt = o.triangles.rows();
    std::vector<std::uint64_t> directed;
    directed.reserve(static_cast<std::size_t>(3 * nt));
    std::vector<char> used(static_cast<std::size_t>(nv), 0);
    int non_positive = 0;
    double area = 0;
    for (Eigen::Index t = 0; t < nt; ++t) {
        for (int k = 0; k < 3; ++k) {
            const int a = o.triangles(t, k), b = o.triangles(t, (k + 1) % 3);
            ASSERT_TRUE(a >= 0 && a < nv && b >= 0 && b < nv);
            directed.push_back((static_cast<std::uint64_t>(a) << 32) | static_cast<std::uint64_t>(b));
            used[static_cast<std::size_t>(a)] = 1;
        }
        const Vector3 a = o.positions.row(o.triangles(t, 0)), b = o.positions.row(o.triangles(t, 1)),
                      c = o.positions.row(o.triangles(t, 2));
        if (orient(a, b, c) <= 0) ++non_positive;
        area += 2 * std::atan2(a.dot(b.cross(c)), 1 + a.dot(b) + b.dot(c) + c.dot(a));
    }
    EXPECT_EQ(non_positive, 0);
    EXPECT_EQ(o.inverted_triangles, non_positive);
    EXPECT_NEAR(area, 4 * std::numbers::pi, 1e-9);
    std::sort(directed.begin(), directed.end());
    EXPECT_EQ(std::adjacent_find(directed.begin(), directed.end()), directed.end()) << "a directed edge twice";
    int unmatched = 0;
    for (const std::uint64_t d : directed)
        if (!std::binary_search(directed.begin(), directed.end(), (d << 32) | (d >> 32))) ++unmatched;
    EXPECT_EQ(unmatched, 0);
    EXPECT_EQ(std::count(used.begin(), used.end(), 0), 0) << "vertices in no triangle";
    const long long E = static_cast<long long>(directed.size()) / 2;
    EXPECT_EQ(nv - E + nt, 2);
    EXPECT_EQ(o.triangle_in_a.size(), static_cast<std::size_t>(nt));
    // cells and edges before triangulation obey Euler too
    EXPECT_EQ(nv - o.overlay_edges + o.cells, 2);
    // barycentric round trip
    double err_a = 0, err_b = 0, min_bary = 1;
    for (int v = 0; v < nv; ++v) {
        const Vector3 x = o.positions.row(v).transpose();
        const OverlayLocation& la = o.in_a[static_cast<std::size_t>(v)];
        const OverlayLocation& lb = o.in_b[static_cast<std::size_t>(v)];
        err_a = std::max(err_a, (reconstruct(la, A.V, A.T) - x).norm());
        err_b = std::max(err_b, (reconstruct(lb, Brot, B.T) - x).norm());
        for (int k = 0; k < 3; ++k)
            min_bary = std::min({min_bary, la.bary[static_cast<std::size_t>(k)], lb.bary[static_cast<std::size_t>(k)]});
        const auto want_a = v < Va ? OverlayLocation::Vertex : v < Va + Vb ? OverlayLocation::Face : OverlayLocation::Edge;
        const auto want_b = v < Va ? OverlayLocation::Face : v < Va + Vb ? OverlayLocation::Vertex : OverlayLocation::Edge;
        EXPECT_EQ(la.kind, want_a) << v;
        EXPECT_EQ(lb.kind, want_b) << v;
    }
    EXPECT_LE(err_a, 1e-12);
    EXPECT_LE(err_b, 1e-12);
    EXPECT_GE(min_bary, 0.0);
    // each M_c triangle lies in the A and B triangles it names (centroid test, double)
    int outside = 0;
    for (Eigen::Index t = 0; t < nt; ++t) {
        const Vector3 g = (o.positions.row(o.triangles(t, 0)) + o.positions.row(o.triangles(t, 1)) +
                           o.positions.row(o.triangles(t, 2))).transpose();
        for (int which = 0; which < 2; ++which) {
            const RowMatrixX3d& V = which == 0 ? A.V : Brot;
            const RowMatrixX3i& T = which == 0 ? A.T : B.T;
            const int f = which == 0 ? o.triangle_in_a[static_cast<std::size_t>(t)] : o.triangle_in_b[static_cast<std::size_t>(t)];
            for (int k = 0; k < 3; ++k) {
                const Vector3 p = V.row(T(f, k)), q = V.row(T(f, (k + 1) % 3));
                if (p.cross(q).dot(g) < -1e-12) ++outside;
            }
        }
    }
    EXPECT_EQ(outside, 0);
}

TEST(SphericalOverlay, IcosphereAgainstRotatedOctasphere) {
    const SMesh A = subdivided(1, 3), B = rotated(subdivided(0, 4), random_rotation(7));
    const SphericalOverlay o = spherical_overlay(A.V, A.T, B.V, B.T);
    EXPECT_FALSE(o.rotated);
    EXPECT_GT(o.crossings, 1000);
    expect_valid(o, A, B);
}

TEST(SphericalOverlay, RandomRotationsBothWays) {
    for (std::uint64_t seed = 1; seed <= 6; ++seed) {
        const SMesh A = rotated(subdivided(static_cast<int>(seed % 2), 2), random_rotation(100 + seed));
        const SMesh B = rotated(subdivided(1, 2), random_rotation(200 + seed));
        const SphericalOverlay o = spherical_overlay(A.V, A.T, B.V, B.T);
        expect_valid(o, A, B);
        const SphericalOverlay r = spherical_overlay(B.V, B.T, A.V, A.T);
        EXPECT_EQ(r.crossings, o.crossings);
        EXPECT_EQ(r.triangles.rows(), o.triangles.rows());
    }
}

TEST(SphericalOverlay, SelfTinyRotation) {
    const SMesh A = subdivided(1, 3);
    const Matrix3 R = Eigen::AngleAxisd(1e-3, Vector3(0.3, -0.5, 0.8).normalized()).toRotationMatrix();
    const SMesh B = rotated(A, R);
    const SphericalOverlay o = spherical_overlay(A.V, A.T, B.V, B.T);
    EXPECT_FALSE(o.rotated);
    EXPECT_GT(o.crossings, 0);
    expect_valid(o, A, B);
}

TEST(SphericalOverlay, SelfExactlyCoincident) {
    const SMesh A = subdivided(1, 2);
    const SphericalOverlay o = spherical_overlay(A.V, A.T, A.V, A.T);
    EXPECT_TRUE(o.rotated);  // every vertex and edge coincides: the rotation escape
    expect_valid(o, A, A);
}

TEST(SphericalOverlay, SharedVerticesAndCollinearEdges) {
    // nested octahedral subdivisions share all coarse vertices and lie along the same arcs
    const SMesh A = subdivided(0, 2), B = subdivided(0, 3);
    const SphericalOverlay nested = spherical_overlay(A.V, A.T, B.V, B.T);
    EXPECT_TRUE(nested.rotated);
    expect_valid(nested, A, B);
    // the octahedron's symmetry: a quarter turn about z keeps the 6 axis vertices in place
    const SMesh C = rotated(subdivided(1, 2), Eigen::AngleAxisd(std::numbers::pi / 2, Vector3::UnitZ()).toRotationMatrix());
    const SMesh D = subdivided(0, 3);
    expect_valid(spherical_overlay(C.V, C.T, D.V, D.T), C, D);
    const SMesh E = subdivided(0, 3), F = rotated(E, Eigen::AngleAxisd(std::numbers::pi / 2, Vector3::UnitZ()).toRotationMatrix());
    expect_valid(spherical_overlay(E.V, E.T, F.V, F.T), E, F);
}

TEST(SphericalOverlay, RejectsInvertedOrOpenInput) {
    SMesh A = subdivided(0, 1);
    const SMesh B = subdivided(1, 1);
    SMesh flipped = A;
    std::swap(flipped.T(0, 1), flipped.T(0, 2));
    EXPECT_THROW(spherical_overlay(flipped.V, flipped.T, B.V, B.T), InvalidInput);
    SMesh open = A;
    open.T.conservativeResize(open.T.rows() - 1, 3);
    EXPECT_THROW(spherical_overlay(B.V, B.T, open.V, open.T), InvalidInput);
}

// ---- oracle: CGAL's geodesic arrangement on the sphere, counts before triangulation ----

void expect_matches_cgal(const SMesh& A, const SMesh& B) {
    using Kernel = CGAL::Exact_predicates_exact_constructions_kernel;
    using Traits = CGAL::Arr_geodesic_arc_on_sphere_traits_2<Kernel>;
    using Topology = CGAL::Arr_spherical_topology_traits_2<Traits>;
    using Arrangement = CGAL::Arrangement_on_surface_2<Traits, Topology>;
    Traits traits;
    auto point = traits.construct_point_2_object();
    auto curve = traits.construct_curve_2_object();
    std::vector<Traits::Curve_2> arcs;
    for (const SMesh* m : {&A, &B})
        for (Eigen::Index t = 0; t < m->T.rows(); ++t)
            for (int k = 0; k < 3; ++k) {
                const int a = m->T(t, k), b = m->T(t, (k + 1) % 3);
                if (a > b) continue;  // each edge once
                arcs.push_back(curve(point(m->V(a, 0), m->V(a, 1), m->V(a, 2)), point(m->V(b, 0), m->V(b, 1), m->V(b, 2))));
            }
    Arrangement arr(&traits);
    CGAL::insert(arr, arcs.begin(), arcs.end());
    // CGAL splits arcs on its identification meridian: degree-2 vertices that are no input point
    std::vector<Kernel::Direction_3> inputs;
    for (const SMesh* m : {&A, &B})
        for (Eigen::Index i = 0; i < m->V.rows(); ++i) inputs.emplace_back(m->V(i, 0), m->V(i, 1), m->V(i, 2));
    long long split = 0;
    for (auto v = arr.vertices_begin(); v != arr.vertices_end(); ++v) {
        if (v->degree() != 2) continue;
        const auto& p = v->point();
        const Kernel::Direction_3 d(p.dx(), p.dy(), p.dz());
        if (std::find(inputs.begin(), inputs.end(), d) == inputs.end()) ++split;
    }
    const SphericalOverlay o = spherical_overlay(A.V, A.T, B.V, B.T);
    std::printf("CGAL V/E/F %zu/%zu/%zu (%lld meridian splits); overlay %lld/%d/%d\n",
                static_cast<std::size_t>(arr.number_of_vertices()), static_cast<std::size_t>(arr.number_of_edges()),
                static_cast<std::size_t>(arr.number_of_faces()), split, static_cast<long long>(o.positions.rows()),
                o.overlay_edges, o.cells);
    EXPECT_EQ(static_cast<long long>(arr.number_of_vertices()) - split, o.positions.rows());
    EXPECT_EQ(static_cast<long long>(arr.number_of_edges()) - split, o.overlay_edges);
    EXPECT_EQ(static_cast<long long>(arr.number_of_faces()), o.cells);
}

TEST(SphericalOverlay, MatchesCgalArrangement) {
    for (std::uint64_t seed = 1; seed <= 3; ++seed) {
        const SMesh A = rotated(subdivided(0, 1 + static_cast<int>(seed % 2)), random_rotation(300 + seed));
        const SMesh B = rotated(subdivided(1, 1), random_rotation(400 + seed));
        expect_matches_cgal(A, B);
    }
}

// ---- the spherical parameterizations of two organic models (skipped when absent) ----

SMesh organic_embedding(const std::string& name) {
    const std::string path = (std::filesystem::path(SHAPEBLEND_TEST_DATA_DIR) / "../../../../shared/data/organic" / name)
                                 .lexically_normal()
                                 .string();
    SMesh m;
    if (!std::filesystem::exists(path)) return m;
    const MeshFile f = read_mesh_file(path);
    m.T.resize(static_cast<Eigen::Index>(f.offsets.size()) - 1, 3);
    for (std::size_t i = 0; i + 1 < f.offsets.size(); ++i)
        for (int k = 0; k < 3; ++k)
            m.T(static_cast<Eigen::Index>(i), k) =
                static_cast<int>(f.indices[static_cast<std::size_t>(f.offsets[i]) + static_cast<std::size_t>(k)]);
    const SphericalEmbedding e = spherical_parameterization(f.vertices, m.T);
    EXPECT_EQ(e.inverted_triangles, 0) << name;
    m.V = e.positions;
    return m;
}

TEST(SphericalOverlay, OrganicHandAgainstSpool) {
    const SMesh A = organic_embedding("hand.off"), B = organic_embedding("spool.off");
    if (A.V.rows() == 0 || B.V.rows() == 0) GTEST_SKIP() << "hand.off or spool.off not found";
    const SphericalOverlay o = spherical_overlay(A.V, A.T, B.V, B.T);
    std::printf("hand %d + spool %d vertices: %d crossings, %lld triangles, %.2f ms%s\n", o.a_vertices, o.b_vertices,
                o.crossings, static_cast<long long>(o.triangles.rows()), o.total_ms, o.rotated ? " (rotated)" : "");
    expect_valid(o, A, B);
}

/// Meshes of the size users give (16 386 against 10 242 and 16 386 vertices, random turns): a valid overlay.
/// Its speed is bench/bench_spherical's (a benchmark, not a timed test). Release builds only: under the
/// sanitizers it takes minutes.
#ifdef NDEBUG
TEST(SphericalOverlay, TwentyThousandVertices) {
    const SMesh A = subdivided(0, 6);  // 16 386 vertices
    const SMesh B = rotated(subdivided(1, 5), random_rotation(11));  // 10 242 vertices
    const SMesh C = rotated(subdivided(0, 6), random_rotation(12));
    for (const SMesh* other : {&B, &C}) {
        const SphericalOverlay o = spherical_overlay(A.V, A.T, other->V, other->T);
        std::printf("%d + %d vertices: %d crossings, %lld triangles, %.1f ms\n", o.a_vertices, o.b_vertices,
                    o.crossings, static_cast<long long>(o.triangles.rows()), o.total_ms);
        expect_valid(o, A, *other);
    }
}
#endif

}  // namespace
}  // namespace shapeblend
