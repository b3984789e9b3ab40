// The correspondence engine (cpp/correspondence/): geodesics, extremities, feature matching, the (2,2,2,2) orbifold
// Tutte embedding, the equivariant flow, the cross maps and the whole cross-parameterization (issue 13 item 1).
#include <gtest/gtest.h>

#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <numeric>
#include <random>
#include <set>
#include <string>
#include <vector>

#include "core/errors.h"
#include "core/mesh_file.h"
#include "correspondence/cross_parameterization.h"
#include "creature_generators.h"
#include "generators.h"

namespace shapeblend {
namespace {

using test::TriMesh;

TriMesh triangles_of(const Shape& shape) {
    const Triangulation t = triangulate(shape);
    return {shape.vertices, t.triangles};
}

TriMesh ellipsoid(int n = 12, const Vector3& radii = Vector3(1.0, 0.6, 0.4)) {
    return triangles_of(test::make_ellipsoid(n, radii));
}

double diagonal(const RowMatrixX3d& V) { return (V.colwise().maxCoeff() - V.colwise().minCoeff()).norm(); }

/// A torus (genus 1), nu × nv quads split into triangles, outward.
TriMesh torus(int nu = 16, int nv = 8) {
    std::vector<Vector3> p;
    std::vector<std::array<int, 3>> t;
    for (int i = 0; i < nu; ++i)
        for (int j = 0; j < nv; ++j) {
            const double u = 2 * std::numbers::pi * i / nu, v = 2 * std::numbers::pi * j / nv;
            p.emplace_back((1 + 0.3 * std::cos(v)) * std::cos(u), (1 + 0.3 * std::cos(v)) * std::sin(u), 0.3 * std::sin(v));
        }
    const auto at = [&](int i, int j) { return (i % nu) * nv + (j % nv); };
    for (int i = 0; i < nu; ++i)
        for (int j = 0; j < nv; ++j) {
            t.push_back({at(i, j), at(i + 1, j), at(i + 1, j + 1)});
            t.push_back({at(i, j), at(i + 1, j + 1), at(i, j + 1)});
        }
    return test::from_lists(p, t);
}

struct Prepared {
    CornerTable topology;
    EdgeGraph graph;
};
Prepared prepare(const TriMesh& m) {
    Prepared p{corner_table(m.T, static_cast<int>(m.V.rows())), {}};
    p.graph = edge_graph(m.V, m.T, p.topology);
    return p;
}

/// The re-posed, remeshed creature pair of the feature test (built once: CGAL's remeshing is the slow part):
/// A a remeshed quadruped, B another remeshing of it (another icosphere turn, another edge length) with every limb
/// bent by 45° at its knee; B0 = B before the bend, so B0's vertices are the true points of A's surface.
struct CreaturePair {
    std::vector<test::Limb> limbs = test::quadruped();
    TriMesh A, B0;
    RowMatrixX3d B;
    CreaturePair() {
        A = test::isotropic_remesh(test::creature(limbs, 5), 0.05);
        B0 = test::isotropic_remesh(test::creature(limbs, 5, test::rotation_deg(37, Vector3(1, 2, 3))), 0.06);
        B = test::bend_limbs(B0.V, limbs, 45.0);
    }
};
const CreaturePair& creature_pair() {
    static const CreaturePair pair;
    return pair;
}

// ---- geodesics ----

TEST(Geodesics, EdgeGraphDistancesOnACubeGridAreManhattanDistances) {
    const TriMesh cube = triangles_of(test::make_subdivided_box(4));  // unit cube, edges 1/4, quads split once
    const Prepared p = prepare(cube);
    Dijkstra dijkstra(p.graph);
    int origin = 0, far = 0;
    for (int v = 0; v < cube.V.rows(); ++v) {
        if (cube.V.row(v).norm() < 1e-12) origin = v;
        if ((cube.V.row(v) - Eigen::RowVector3d(1, 1, 1)).norm() < 1e-12) far = v;
    }
    const int source[1] = {origin};
    dijkstra.run(source);
    // the diagonals of the split quads are shorter than two sides, so the distance is at most Manhattan's 3 and at
    // least the straight line
    EXPECT_LE(dijkstra.distance(far), 3.0 + 1e-12);
    EXPECT_GE(dijkstra.distance(far), std::sqrt(3.0));
    // a path's length is the distance; it starts and ends where it should and follows edges
    const std::vector<int> path = shortest_path(dijkstra, origin, far);
    ASSERT_GE(path.size(), 2u);
    EXPECT_EQ(path.front(), origin);
    EXPECT_EQ(path.back(), far);
    double length = 0.0;
    for (std::size_t i = 1; i < path.size(); ++i) length += (cube.V.row(path[i]) - cube.V.row(path[i - 1])).norm();
    EXPECT_NEAR(length, dijkstra.distance(far), 1e-12);
    // a limit stops the run: nothing beyond it is reached
    dijkstra.run(source, 0.5);
    for (const int v : dijkstra.settled()) EXPECT_LE(dijkstra.distance(v), 0.5);
    EXPECT_EQ(dijkstra.distance(far), std::numeric_limits<double>::infinity());
}

TEST(Geodesics, BlockedVerticesAreRoutedAroundAndMultipleSourcesTakeTheNearest) {
    const TriMesh m = ellipsoid(8);
    const Prepared p = prepare(m);
    Dijkstra dijkstra(p.graph);
    const int a = 0, b = static_cast<int>(m.V.rows()) - 1;
    const std::vector<int> free_path = shortest_path(dijkstra, a, b);
    std::vector<char> blocked(static_cast<std::size_t>(m.V.rows()), 0);
    for (std::size_t i = 1; i + 1 < free_path.size(); ++i) blocked[static_cast<std::size_t>(free_path[i])] = 1;
    const std::vector<int> detour = shortest_path(dijkstra, a, b, &blocked);
    ASSERT_FALSE(detour.empty());
    for (std::size_t i = 1; i + 1 < detour.size(); ++i) EXPECT_FALSE(blocked[static_cast<std::size_t>(detour[i])]);
    // two sources: every distance is the smaller of the single-source ones
    const int sa[1] = {a}, sb[1] = {b}, both[2] = {a, b};
    dijkstra.run(sa);
    const std::vector<double> da = dijkstra.distances();
    dijkstra.run(sb);
    const std::vector<double> db = dijkstra.distances();
    dijkstra.run(both);
    for (int v = 0; v < m.V.rows(); ++v)
        EXPECT_DOUBLE_EQ(dijkstra.distance(v), std::min(da[static_cast<std::size_t>(v)], db[static_cast<std::size_t>(v)]));
}

// ---- extremities ----

TEST(Extremities, TheQuadrupedsSixLimbTipsAreItsFeatures) {
    const auto& limbs = creature_pair().limbs;
    const TriMesh& m = creature_pair().A;
    const Prepared p = prepare(m);
    const Extremities x = find_extremities(m.V, m.T, p.graph);
    ASSERT_EQ(x.vertices.size(), 6u);
    for (const char t : x.top_up) EXPECT_EQ(t, 0);
    // every limb's tip (its direction at the full radius) has a feature within 3 % of the diagonal
    const double d = diagonal(m.V);
    for (const test::Limb& l : limbs) {
        const Vector3 tip = l.direction * test::creature_radius(l.direction, limbs);
        double nearest = 1e9;
        for (const int v : x.vertices) nearest = std::min(nearest, (m.V.row(v).transpose() - tip).norm());
        EXPECT_LT(nearest / d, 0.03) << "limb " << l.direction.transpose();
    }
    for (std::size_t i = 0; i < x.vertices.size(); ++i) {
        EXPECT_GT(x.protrusion[i], 0.0);
        EXPECT_LE(x.protrusion[i], 1.0);
        if (i > 0) {
            EXPECT_LE(x.protrusion[i], x.protrusion[i - 1]);  // ordered by AGD
        }
    }
}

TEST(Extremities, ABlobIsToppedUpToFourFeaturesThatSpanATetrahedron) {
    TriMesh m = test::icosphere(4);  // an ellipsoid of radii 1, 0.6, 0.4 on an even triangulation
    m.V = m.V * Vector3(1.0, 0.6, 0.4).asDiagonal();
    const Prepared p = prepare(m);
    const Extremities x = find_extremities(m.V, m.T, p.graph);
    ASSERT_EQ(x.vertices.size(), 4u);
    EXPECT_EQ(std::count(x.top_up.begin(), x.top_up.end(), 0), 2);  // the two tips of the long axis
    EXPECT_GT(std::abs(m.V(x.vertices[0], 0)), 0.97);
    EXPECT_GT(std::abs(m.V(x.vertices[1], 0)), 0.97);
    EXPECT_LT(m.V(x.vertices[0], 0) * m.V(x.vertices[1], 0), 0.0);
    Matrix3 e;
    for (int k = 0; k < 3; ++k) e.col(k) = (m.V.row(x.vertices[static_cast<std::size_t>(k) + 1]) - m.V.row(x.vertices[0])).transpose();
    EXPECT_GT(std::abs(e.determinant()) / 6.0, 0.05);
}

// ---- matching ----

TEST(FeatureMatching, TheAssignmentIsOptimalAgainstBruteForce) {
    std::mt19937_64 rng(7);
    std::uniform_real_distribution<double> u(0.0, 1.0);
    for (int trial = 0; trial < 20; ++trial) {
        const int rows = 2 + trial % 4, cols = 2 + (trial / 4) % 4;
        Eigen::MatrixXd cost(rows, cols);
        for (int i = 0; i < rows; ++i)
            for (int j = 0; j < cols; ++j) cost(i, j) = u(rng);
        const std::vector<int> a = minimum_cost_assignment(cost);
        double total = 0.0;
        std::set<int> used;
        int assigned = 0;
        for (int i = 0; i < rows; ++i)
            if (a[static_cast<std::size_t>(i)] >= 0) total += cost(i, a[static_cast<std::size_t>(i)]), used.insert(a[static_cast<std::size_t>(i)]), ++assigned;
        EXPECT_EQ(assigned, std::min(rows, cols));
        EXPECT_EQ(static_cast<int>(used.size()), assigned);
        // brute force over injections of the smaller side
        const int small = std::min(rows, cols), large = std::max(rows, cols);
        std::vector<int> perm(static_cast<std::size_t>(large));
        std::iota(perm.begin(), perm.end(), 0);
        double best = 1e9;
        do {
            double c = 0.0;
            for (int k = 0; k < small; ++k) c += rows <= cols ? cost(k, perm[static_cast<std::size_t>(k)]) : cost(perm[static_cast<std::size_t>(k)], k);
            best = std::min(best, c);
        } while (std::next_permutation(perm.begin(), perm.end()));
        EXPECT_NEAR(total, best, 1e-12);
    }
}

TEST(FeatureMatching, LandmarksComeFirstAndThresholdKeepsAtLeastFour) {
    FeatureSet a, b;
    a.vertices = {10, 11, 12, 13, 14};
    b.vertices = {20, 21, 22, 23, 24};
    a.positions.resize(5, 3), b.positions.resize(5, 3);
    for (int i = 0; i < 5; ++i) {
        a.positions.row(i) = Eigen::RowVector3d(0.2 * i, 0, 0);
        b.positions.row(i) = Eigen::RowVector3d(0.2 * i, 0.05 * i, 0);  // pair i costs 0.05 i
    }
    a.protrusion = b.protrusion = {1, 1, 1, 1, 1};
    RowMatrixX3d Na = RowMatrixX3d::Zero(30, 3), Nb = RowMatrixX3d::Zero(30, 3);
    for (int i = 0; i < 5; ++i) Na.row(10 + i) = a.positions.row(i), Nb.row(20 + i) = b.positions.row(i);
    FeatureMatchingOptions o;
    o.threshold = 0.12;  // pairs 0, 1, 2 pass (0, 0.05, 0.1); pair 3 (0.15) only to reach four
    std::vector<FeaturePair> pairs = match_features(a, b, {}, Na, Nb, o);
    ASSERT_EQ(pairs.size(), 4u);
    for (int i = 0; i < 4; ++i) {
        EXPECT_EQ(pairs[static_cast<std::size_t>(i)].a, 10 + i);
        EXPECT_EQ(pairs[static_cast<std::size_t>(i)].b, 20 + i);
        EXPECT_NEAR(pairs[static_cast<std::size_t>(i)].cost, 0.05 * i, 1e-12);
    }
    // a landmark (0, 1) comes first; the automatic feature near vertex 0 of A (feature 10 at the origin) is dropped
    Na.row(0) = Eigen::RowVector3d(0.01, 0, 0);
    pairs = match_features(a, b, {{0, 1}}, Na, Nb, o);
    ASSERT_GE(pairs.size(), 4u);
    EXPECT_TRUE(pairs[0].landmark);
    EXPECT_EQ(pairs[0].a, 0);
    for (std::size_t i = 1; i < pairs.size(); ++i) EXPECT_NE(pairs[i].a, 10);
}

// ---- the orbifold Tutte embedding ----

/// Every layout check of Aigerman & Lipman's Theorem 1, asserted: exact orientation, area 2, cones in place, and the
/// cut's two sides related by the cut's transform.
void expect_bijective_layout(const OrbifoldEmbedding& e) {
    EXPECT_EQ(e.check.inverted_triangles, 0);
    EXPECT_GT(e.check.min_area, 0.0);
    EXPECT_NEAR(e.check.total_area, 2.0, 1e-9);
    for (int k = 0; k < 4; ++k) EXPECT_EQ(Point2(e.positions.row(e.cones[static_cast<std::size_t>(k)]).transpose()), orbifold_cone(k));
    for (int c = 0; c < 3 * static_cast<int>(e.triangles.rows()); ++c) {
        const int twin = e.topology.twin[static_cast<std::size_t>(c)];
        // the edge's two corners seen from the twin triangle = the frame change applied to them in this one
        const OrbifoldTransform g = e.edge_transition[static_cast<std::size_t>(c)];
        EXPECT_EQ(g.then(e.edge_transition[static_cast<std::size_t>(twin)]), OrbifoldTransform{});
        const Point2 here = e.corner_position(c), there = e.corner_position(CornerTable::next(twin));
        EXPECT_LT((g.apply(here) - there).norm(), 1e-12);
    }
}

TEST(OrbifoldTutte, AnEllipsoidIsLaidOutBijectivelyWithAreaTwo) {
    const TriMesh m = ellipsoid(12);
    const OrbifoldEmbedding e = orbifold_tutte_embedding(m.V, m.T, {0, 300, 500, 700});
    expect_bijective_layout(e);
    // the cut: a simple path through the four cones in order
    EXPECT_EQ(e.cut.front(), 0);
    EXPECT_EQ(e.cut.back(), 700);
    EXPECT_EQ(std::set<int>(e.cut.begin(), e.cut.end()).size(), e.cut.size());
    for (int k = 0; k < 4; ++k) EXPECT_EQ(e.cut[static_cast<std::size_t>(e.cone_on_cut[static_cast<std::size_t>(k)])], e.cones[static_cast<std::size_t>(k)]);
}

TEST(OrbifoldTutte, EveryFreeVertexIsTheWeightedAverageOfItsNeighboursThroughTheGroup) {
    const TriMesh m = ellipsoid(10);
    const OrbifoldEmbedding e = orbifold_tutte_embedding(m.V, m.T, {3, 200, 400, 590}, {TutteWeights::Uniform});
    expect_bijective_layout(e);
    for (int v = 0; v < m.V.rows(); ++v) {
        if (std::find(e.cones.begin(), e.cones.end(), v) != e.cones.end()) continue;
        // uniform weights: the mean of the neighbours' positions in v's frame is v
        Point2 sum = Point2::Zero();
        int count = 0;
        const int first = e.topology.vertex_corner[static_cast<std::size_t>(v)];
        int c = first;
        do {
            const OrbifoldTransform back = e.corner_transform[static_cast<std::size_t>(c)].inverse();
            sum += back.apply(e.corner_position(CornerTable::next(c)));
            ++count;
            c = e.topology.around(c);
        } while (c != first);
        EXPECT_LT((sum / count - Point2(e.positions.row(v).transpose())).norm(), 1e-12) << "vertex " << v;
    }
}

TEST(OrbifoldTutte, GeneratedCreaturesAreLaidOutBijectively) {
    const TriMesh bent{creature_pair().B, creature_pair().B0.T};
    for (const TriMesh* mesh : {&creature_pair().A, &bent})
    for (const auto& weights : {TutteWeights::MeanValue, TutteWeights::SymmetricMeanValue}) {
        const TriMesh& m = *mesh;
        const Prepared p = prepare(m);
        const Extremities x = find_extremities(m.V, m.T, p.graph);
        const OrbifoldEmbedding e = orbifold_tutte_embedding(m.V, m.T, {x.vertices[0], x.vertices[1], x.vertices[2], x.vertices[4]}, {weights});
        expect_bijective_layout(e);
    }
}

TEST(OrbifoldTutte, TheLayoutCheckCountsAnInvertedTriangle) {
    const TriMesh m = ellipsoid(8);
    OrbifoldEmbedding e = orbifold_tutte_embedding(m.V, m.T, {0, 100, 200, 300});
    ASSERT_EQ(e.check.inverted_triangles, 0);
    // push a free vertex far across its ring
    int v = 1;
    while (std::find(e.cones.begin(), e.cones.end(), v) != e.cones.end()) ++v;
    e.positions.row(v) += Eigen::RowVector2d(0.5, 0.5);
    EXPECT_GT(check_layout(e).inverted_triangles, 0);
}

TEST(OrbifoldTutte, RefusesOpenAndHigherGenusSurfacesAndBadCones) {
    const TriMesh m = ellipsoid(6);
    TriMesh open = m;
    open.T.conservativeResize(m.T.rows() - 1, 3);
    EXPECT_THROW(orbifold_tutte_embedding(open.V, open.T, {0, 1, 2, 3}), Unsupported);
    const TriMesh t = torus();
    try {
        orbifold_tutte_embedding(t.V, t.T, {0, 10, 20, 30});
        ADD_FAILURE() << "a torus was embedded";
    } catch (const Unsupported& e) {
        EXPECT_NE(std::string(e.what()).find("genus 1"), std::string::npos) << e.what();
    }
    EXPECT_THROW(orbifold_tutte_embedding(m.V, m.T, {0, 1, 2, static_cast<int>(m.V.rows())}), InvalidInput);
    EXPECT_THROW(orbifold_tutte_embedding(m.V, m.T, {0, 1, 2, 1}), Unsupported);
}

// ---- the flow ----

TEST(OrbifoldFlow, MovesFeaturesOntoTheirTargetsWithoutInvertingATriangle) {
    const TriMesh m = ellipsoid(14);
    OrbifoldEmbedding e = orbifold_tutte_embedding(m.V, m.T, {0, 400, 800, 1100});
    const RowMatrixX2d before = e.positions;
    // two free vertices, each sent 0.1 away
    std::vector<int> features;
    for (int v = 50; features.size() < 2; v += 333)
        if (std::find(e.cones.begin(), e.cones.end(), v) == e.cones.end()) features.push_back(v);
    RowMatrixX2d targets(2, 2);
    targets.row(0) = e.positions.row(features[0]) + Eigen::RowVector2d(0.1, 0.0);
    targets.row(1) = e.positions.row(features[1]) + Eigen::RowVector2d(0.0, -0.08);
    const FlowReport r = orbifold_flow(e, features, targets);
    EXPECT_EQ(r.progress, 1.0);
    EXPECT_EQ(r.snapped, 2);
    for (int i = 0; i < 2; ++i) EXPECT_EQ(Point2(e.positions.row(features[static_cast<std::size_t>(i)]).transpose()), Point2(targets.row(i).transpose()));
    EXPECT_EQ(e.check.inverted_triangles, 0);
    EXPECT_NEAR(e.check.total_area, 2.0, 1e-9);
    for (int k = 0; k < 4; ++k) EXPECT_EQ(e.positions.row(e.cones[static_cast<std::size_t>(k)]), before.row(e.cones[static_cast<std::size_t>(k)]));
    // the field decays: a vertex far (in the plane) from both features barely moves
    double far_move = 0.0;
    int far_count = 0;
    for (int v = 0; v < m.V.rows(); ++v) {
        const Point2 x = before.row(v).transpose();
        double d = 1e9;  // to the nearest group image of either feature
        for (const int f : features) d = std::min(d, (nearest_image(x, before.row(f).transpose()) - x).norm());
        if (d > 0.9) far_move = std::max(far_move, (e.positions.row(v) - before.row(v)).norm()), ++far_count;
    }
    EXPECT_GT(far_count, 0);
    EXPECT_LT(far_move, 1e-6);
}

TEST(OrbifoldFlow, NeverInvertsATriangleEvenWhenItCannotArrive) {
    const TriMesh m = ellipsoid(10);
    std::mt19937_64 rng(3);
    std::uniform_real_distribution<double> u(-1.5, 1.5);
    for (int trial = 0; trial < 4; ++trial) {
        OrbifoldEmbedding e = orbifold_tutte_embedding(m.V, m.T, {0, 150, 300, 450});
        const std::vector<int> features{20 + trial, 220 + trial, 380 + trial};
        RowMatrixX2d targets(3, 2);
        for (int i = 0; i < 3; ++i) targets.row(i) << u(rng), u(rng);  // far, arbitrary targets
        FlowOptions o;
        o.max_steps = 60;
        const FlowReport r = orbifold_flow(e, features, targets, o);
        EXPECT_GE(r.progress, 0.0);
        EXPECT_LE(r.progress, 1.0);
        EXPECT_EQ(e.check.inverted_triangles, 0) << "trial " << trial;
        EXPECT_NEAR(e.check.total_area, 2.0, 1e-9);
    }
}

TEST(OrbifoldFlow, MovesASliversApexIntoItsKernelInsteadOfStalling) {
    // a layout sliver (height 1e-9 over a 0.03 long edge, as input slivers give) inverts under any non-affine step:
    // its free vertex goes into the kernel of its ring and the flow goes on
    const TriMesh m = ellipsoid(14);
    OrbifoldEmbedding e = orbifold_tutte_embedding(m.V, m.T, {0, 400, 800, 1100});
    const std::set<int> cut(e.cut.begin(), e.cut.end());
    int t = 700;  // a triangle off the cut
    while (cut.count(e.vertex(3 * t)) || cut.count(e.vertex(3 * t + 1)) || cut.count(e.vertex(3 * t + 2))) ++t;
    const int a = e.vertex(3 * t), b = e.vertex(3 * t + 1), c = e.vertex(3 * t + 2);
    const Point2 mid = 0.5 * (Point2(e.positions.row(a).transpose()) + Point2(e.positions.row(b).transpose()));
    e.positions.row(c) = (mid + (Point2(e.positions.row(c).transpose()) - mid).normalized() * 1e-9).transpose();
    ASSERT_EQ(check_layout(e).inverted_triangles, 0);
    int feature = -1;
    double nearest = 1e9;
    for (int v = 0; v < m.V.rows(); ++v) {
        const double d = (Point2(e.positions.row(v).transpose()) - mid).norm();
        if (v != a && v != b && v != c && std::find(e.cones.begin(), e.cones.end(), v) == e.cones.end() && d > 0.01 && d < nearest)
            nearest = d, feature = v;
    }
    RowMatrixX2d target(1, 2);
    target.row(0) = e.positions.row(feature) + Eigen::RowVector2d(0.05, 0.03);
    const int features[1] = {feature};
    const FlowReport r = orbifold_flow(e, features, target);
    EXPECT_EQ(r.progress, 1.0);
    EXPECT_GT(r.repaired_vertices, 0);
    EXPECT_EQ(r.snapped, 1);
    EXPECT_EQ(e.check.inverted_triangles, 0);
    EXPECT_NEAR(e.check.total_area, 2.0, 1e-9);
}

TEST(OrbifoldFlow, RefusesToMoveACone) {
    const TriMesh m = ellipsoid(6);
    OrbifoldEmbedding e = orbifold_tutte_embedding(m.V, m.T, {0, 20, 40, 60});
    const int cone[1] = {20};
    EXPECT_THROW(orbifold_flow(e, cone, RowMatrixX2d::Zero(1, 2)), InvalidInput);
}

// ---- cross maps and the whole pipeline ----

void expect_identity(const CrossParameterization& r, const RowMatrixX3d& VB, const RowMatrixX3i& TB,
                     const RowMatrixX3d& expected, double tolerance) {
    const RowMatrixX3d P = surface_positions(VB, TB, r.a_to_b.triangle, r.a_to_b.barycentric);
    EXPECT_LT((P - expected).cwiseAbs().maxCoeff(), tolerance);
    EXPECT_EQ(r.diagnostics.fallbacks, 0);
}

TEST(CrossParameterization, AnEllipsoidAgainstItselfIsTheIdentity) {
    const TriMesh m = ellipsoid(12);
    const CrossParameterization r = cross_parameterize(m.V, m.T, m.V, m.T);
    expect_identity(r, m.V, m.T, m.V, 1e-9);
    const RowMatrixX3d back = surface_positions(m.V, m.T, r.b_to_a.triangle, r.b_to_a.barycentric);
    EXPECT_LT((back - m.V).cwiseAbs().maxCoeff(), 1e-9);
    for (const MatchedFeature& p : r.pairs) EXPECT_EQ(p.pair.a, p.pair.b);
    // any surface point maps to itself
    std::mt19937_64 rng(5);
    std::uniform_real_distribution<double> u(0.0, 1.0);
    std::vector<SurfacePoint> points;
    for (int i = 0; i < 200; ++i) {
        Vector3 w(u(rng), u(rng), u(rng));
        points.push_back({static_cast<int>(rng() % static_cast<std::uint64_t>(m.T.rows())), w / w.sum()});
    }
    const std::vector<SurfacePoint> mapped = map_points(r, true, points);
    for (std::size_t i = 0; i < points.size(); ++i) {
        const auto position = [&](const SurfacePoint& p) {
            return Vector3(p.barycentric(0) * m.V.row(m.T(p.triangle, 0)) + p.barycentric(1) * m.V.row(m.T(p.triangle, 1)) +
                           p.barycentric(2) * m.V.row(m.T(p.triangle, 2)));
        };
        EXPECT_LT((position(mapped[i]) - position(points[i])).norm(), 1e-9);
    }
}

TEST(CrossParameterization, ARigidlyMovedCopyCorrespondsVertexByVertex) {
    const TriMesh m = ellipsoid(12);
    // a small turn: the automatic features still match by position
    const Matrix3 R = test::rotation_deg(10, Vector3(1, 1, 0));
    const RowMatrixX3d moved = (m.V * R.transpose()).rowwise() + Eigen::RowVector3d(3, -1, 2);
    expect_identity(cross_parameterize(m.V, m.T, moved, m.T), moved, m.T, moved, 1e-9);
    // any turn with landmarks (the features then follow the landmarks)
    // (positions alone would pair the wrong tips: only the landmarks count as the first pass, the second pass
    // pairs the features left over by their geodesic distances to them)
    const Matrix3 R2 = test::rotation_deg(130, Vector3(0.3, -1, 0.5));
    const RowMatrixX3d turned = m.V * R2.transpose();
    CrossParameterizationOptions o;
    o.matching.threshold = 0.0;
    const CrossParameterization r = cross_parameterize(m.V, m.T, turned, m.T, {{0, 0}, {300, 300}, {500, 500}, {700, 700}}, o);
    expect_identity(r, turned, m.T, turned, 1e-9);
    EXPECT_TRUE(r.pairs[0].pair.landmark);
}

TEST(CrossParameterization, AnInwardOrientedCopyGivesTheSameCorrespondence) {
    const TriMesh m = ellipsoid(10);
    TriMesh inward = m;
    inward.T.col(1).swap(inward.T.col(2));
    const CrossParameterization r = cross_parameterize(m.V, m.T, m.V, inward.T);
    EXPECT_TRUE(r.layout_b.flipped);
    expect_identity(r, m.V, inward.T, m.V, 1e-9);
}

TEST(CrossParameterization, ARePosedRemeshedCreatureFindsEveryFeatureWithinTwoPercent) {
    const CreaturePair& c = creature_pair();
    const CrossParameterization r = cross_parameterize(c.A.V, c.A.T, c.B, c.B0.T);
    ASSERT_EQ(r.features_a.vertices.size(), 6u);
    ASSERT_EQ(r.features_b.vertices.size(), 6u);
    ASSERT_EQ(r.pairs.size(), 6u);  // every limb matched
    EXPECT_EQ(r.diagnostics.layout_a.inverted_triangles, 0);
    EXPECT_EQ(r.diagnostics.layout_b.inverted_triangles, 0);
    EXPECT_NEAR(r.diagnostics.layout_a.total_area, 2.0, 1e-9);
    EXPECT_NEAR(r.diagnostics.layout_b.total_area, 2.0, 1e-9);
    EXPECT_EQ(r.diagnostics.flow.progress, 1.0);
    EXPECT_LT(r.diagnostics.max_residual, 1e-6);
    const RowMatrixX3d bent_a = test::bend_limbs(c.A.V, c.limbs, 45.0);
    const RowMatrixX3d PAB = surface_positions(c.B, c.B0.T, r.a_to_b.triangle, r.a_to_b.barycentric);
    const RowMatrixX3d PBA = surface_positions(c.A.V, c.A.T, r.b_to_a.triangle, r.b_to_a.barycentric);
    const double dA = diagonal(c.A.V), dB = diagonal(c.B);
    for (const MatchedFeature& m : r.pairs) {
        // A's feature lands where its point truly went, B's where its point truly came from
        EXPECT_LT((PAB.row(m.pair.a) - bent_a.row(m.pair.a)).norm() / dB, 0.02) << "feature " << m.pair.a;
        EXPECT_LT((PBA.row(m.pair.b) - c.B0.V.row(m.pair.b)).norm() / dA, 0.02) << "feature " << m.pair.b;
    }
    // and the whole map stays near the truth
    double mean = 0.0;
    for (int v = 0; v < c.A.V.rows(); ++v) mean += (PAB.row(v) - bent_a.row(v)).norm() / dB;
    EXPECT_LT(mean / static_cast<double>(c.A.V.rows()), 0.02);
}

TEST(CrossParameterization, TheSecondPassMatchesWhatPositionsLeaveOver) {
    // positions keep only the four cheapest pairs; the geodesic signature must match the other two limbs correctly
    const CreaturePair& c = creature_pair();
    CrossParameterizationOptions o;
    o.matching.threshold = 0.0;
    const CrossParameterization r = cross_parameterize(c.A.V, c.A.T, c.B, c.B0.T, {}, o);
    ASSERT_EQ(r.pairs.size(), 6u);
    EXPECT_EQ(std::count_if(r.pairs.begin(), r.pairs.end(), [](const MatchedFeature& m) { return m.pass == 2; }), 2);
    const double dA = diagonal(c.A.V);
    for (const MatchedFeature& m : r.pairs) {
        EXPECT_LT((c.B0.V.row(m.pair.b) - c.A.V.row(m.pair.a)).norm() / dA, 0.02) << "pair " << m.pair.a << "-" << m.pair.b;
        if (m.pass == 2) {
            EXPECT_LT(m.pair.cost, 0.05);
        }
    }
}

TEST(CrossParameterization, MapsAreNearlyInverseAndPointsMapLikeVertices) {
    const CreaturePair& c = creature_pair();
    const CrossParameterization r = cross_parameterize(c.A.V, c.A.T, c.B, c.B0.T);
    // A → B → A through map_points: back within a small fraction of the diagonal
    std::vector<SurfacePoint> on_b(static_cast<std::size_t>(c.A.V.rows()));
    for (int v = 0; v < c.A.V.rows(); ++v) on_b[static_cast<std::size_t>(v)] = {r.a_to_b.triangle[static_cast<std::size_t>(v)], r.a_to_b.barycentric.row(v).transpose()};
    const std::vector<SurfacePoint> back = map_points(r, false, on_b);
    const double dA = diagonal(c.A.V);
    double worst = 0.0;
    for (int v = 0; v < c.A.V.rows(); ++v) {
        const SurfacePoint& p = back[static_cast<std::size_t>(v)];
        const Vector3 q = p.barycentric(0) * c.A.V.row(c.A.T(p.triangle, 0)) + p.barycentric(1) * c.A.V.row(c.A.T(p.triangle, 1)) +
                          p.barycentric(2) * c.A.V.row(c.A.T(p.triangle, 2));
        worst = std::max(worst, (q - c.A.V.row(v).transpose()).norm() / dA);
    }
    EXPECT_LT(worst, 1e-7);  // the walk finds A's vertex again where its layout point went (rounding only)
}

TEST(CrossParameterization, RefusesBadLandmarksAndCancels) {
    const TriMesh m = ellipsoid(8);
    EXPECT_THROW(cross_parameterize(m.V, m.T, m.V, m.T, {{0, static_cast<int>(m.V.rows())}}), InvalidInput);
    EXPECT_THROW(cross_parameterize(m.V, m.T, m.V, m.T, {{0, 1}, {0, 2}}), InvalidInput);
    const TriMesh t = torus();
    EXPECT_THROW(cross_parameterize(m.V, m.T, t.V, t.T), Unsupported);
    int calls = 0;
    const Progress stop([&](double, const std::string&) { return ++calls < 3; });
    EXPECT_THROW(cross_parameterize(m.V, m.T, m.V, m.T, {}, {}, stop), Cancelled);
}

// ---- CGAL's organic models (skipped without ../shared/data) ----

std::string organic(const std::string& name) {
    const char* root = std::getenv("SHAPEBLEND_DATA");
    const std::filesystem::path base = root ? std::filesystem::path(root)
                                            : std::filesystem::path(SHAPEBLEND_TEST_DATA_DIR) / "../../../../shared/data";
    return (base / "organic" / name).lexically_normal().string();
}

TriMesh read_triangles(const std::string& path, const Matrix3& R) {
    const MeshFile f = read_mesh_file(path);
    const Shape s = make_shape("model", f.vertices, f.indices, f.offsets, {});
    TriMesh m = triangles_of(s);
    m.V = m.V * R.transpose();
    return m;
}

TEST(CrossParameterization, CowToCamelIsFoldFreeWithEveryFeatureAligned) {
    const std::string cow = organic("cow.off"), camel = organic("camel.off");
    if (!std::filesystem::exists(cow) || !std::filesystem::exists(camel)) GTEST_SKIP() << "no " << cow;
    Matrix3 y_up, camel_frame;
    y_up << 1, 0, 0, 0, 0, -1, 0, 1, 0;         // the cow is Y-up
    camel_frame << 0, 0, 1, 1, 0, 0, 0, 1, 0;   // the camel: Y up, Z along the body
    const TriMesh A = read_triangles(cow, y_up), B = read_triangles(camel, camel_frame);
    const CrossParameterization r = cross_parameterize(A.V, A.T, B.V, B.T);
    EXPECT_EQ(r.diagnostics.layout_a.inverted_triangles, 0);
    EXPECT_EQ(r.diagnostics.layout_b.inverted_triangles, 0);
    EXPECT_NEAR(r.diagnostics.layout_a.total_area, 2.0, 1e-9);
    EXPECT_NEAR(r.diagnostics.layout_b.total_area, 2.0, 1e-9);
    EXPECT_GE(r.pairs.size(), 6u);  // legs, head, tail
    EXPECT_EQ(r.diagnostics.flow.progress, 1.0);
    EXPECT_LT(r.diagnostics.max_residual, 1e-6);
    EXPECT_EQ(r.diagnostics.fallbacks, 0);
}

}  // namespace
}  // namespace shapeblend
