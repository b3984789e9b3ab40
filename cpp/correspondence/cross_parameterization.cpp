#include "correspondence/cross_parameterization.h"

#include <algorithm>
#include <cmath>
#include <exception>
#include <limits>
#include <set>
#include <string>
#include <thread>

#include "core/errors.h"
#include "core/geometry.h"
#include "core/timing.h"

namespace shapeblend {

namespace {

/// One input surface, validated, oriented outwards, with its connectivity.
struct Surface {
    const RowMatrixX3d* V = nullptr;
    const RowMatrixX3i* T = nullptr;
    RowMatrixX3i outward;
    bool flipped = false;
    CornerTable topology;
    EdgeGraph graph;
    RowMatrixX3d normalized;
    double diagonal = 1.0;
};

Surface prepare(const RowMatrixX3d& V, const RowMatrixX3i& T, const char* name) {
    require_closed_genus0(V, T, name);
    Surface s;
    s.V = &V, s.T = &T;
    s.flipped = orientation_sign(V, T) < 0;
    s.outward = T;
    if (s.flipped) s.outward.col(1).swap(s.outward.col(2));
    s.topology = corner_table(s.outward, static_cast<int>(V.rows()));
    s.graph = edge_graph(V, s.outward, s.topology);
    s.diagonal = bounding_box_diagonal(V);
    s.normalized = normalized_positions(V, T);
    return s;
}

FeatureSet feature_set(const Extremities& x, const RowMatrixX3d& normalized) {
    FeatureSet f;
    f.vertices = x.vertices;
    f.protrusion = x.protrusion;
    f.positions.resize(static_cast<Eigen::Index>(x.vertices.size()), 3);
    for (std::size_t i = 0; i < x.vertices.size(); ++i) f.positions.row(static_cast<Eigen::Index>(i)) = normalized.row(x.vertices[i]);
    return f;
}

Vector3 mapped_position(const Surface& to, const VertexMap& map, int v) {
    const int t = map.triangle[static_cast<std::size_t>(v)];
    const RowMatrixX3d& V = *to.V;
    const RowMatrixX3i& T = *to.T;
    return (map.barycentric(v, 0) * V.row(T(t, 0)) + map.barycentric(v, 1) * V.row(T(t, 1)) +
            map.barycentric(v, 2) * V.row(T(t, 2))).transpose();
}

/// Runs the flow of A's layout for every pair that is not a cone: targets the nearest images of B's positions.
FlowReport align_features(CrossParameterization& r, const FlowOptions& options, int& moved) {
    std::vector<int> features;
    std::vector<Point2> targets;
    for (std::size_t i = 0; i < r.pairs.size(); ++i) {
        if (r.pairs[i].cone) continue;
        const int a = r.pairs[i].pair.a, b = r.pairs[i].pair.b;
        features.push_back(a);
        targets.push_back(nearest_image(r.layout_a.positions.row(a).transpose(), r.layout_b.positions.row(b).transpose()));
    }
    RowMatrixX2d goal(static_cast<Eigen::Index>(targets.size()), 2);
    for (std::size_t i = 0; i < targets.size(); ++i) goal.row(static_cast<Eigen::Index>(i)) = targets[i].transpose();
    moved = static_cast<int>(features.size());
    return orbifold_flow(r.layout_a, features, goal, options);
}

/// The geodesic signature distance of features fa (on A) and fb (on B) relative to the matched pairs so far
/// (pose invariant, unlike positions): cost(i, j) = RMS_k (d_A(fa_i, a_k) / D_A − d_B(fb_j, b_k) / D_B), with d the
/// edge-graph distance and D = 2·max AGD, about the geodesic diameter.
Eigen::MatrixXd signature_costs(const Surface& A, const Surface& B, const CrossParameterization& r,
                                const std::vector<int>& fa, const std::vector<int>& fb) {
    Dijkstra da(A.graph), db(B.graph);
    Eigen::MatrixXd sa(static_cast<Eigen::Index>(fa.size()), static_cast<Eigen::Index>(r.pairs.size())),
        sb(static_cast<Eigen::Index>(fb.size()), static_cast<Eigen::Index>(r.pairs.size()));
    // each run stops once every feature asked about is settled
    std::vector<char> wanted_a(static_cast<std::size_t>(A.graph.vertex_count()), 0), wanted_b(static_cast<std::size_t>(B.graph.vertex_count()), 0);
    for (const int v : fa) wanted_a[static_cast<std::size_t>(v)] = 1;
    for (const int v : fb) wanted_b[static_cast<std::size_t>(v)] = 1;
    const auto until_all = [](const std::vector<char>& wanted, std::size_t count) {
        return [&wanted, count, seen = std::size_t{0}](int v) mutable { return (seen += wanted[static_cast<std::size_t>(v)]) == count; };
    };
    for (std::size_t k = 0; k < r.pairs.size(); ++k) {
        const int source_a[1] = {r.pairs[k].pair.a}, source_b[1] = {r.pairs[k].pair.b};
        da.run(source_a, std::numeric_limits<double>::infinity(), nullptr, -1, until_all(wanted_a, fa.size()));
        db.run(source_b, std::numeric_limits<double>::infinity(), nullptr, -1, until_all(wanted_b, fb.size()));
        for (std::size_t i = 0; i < fa.size(); ++i)
            sa(static_cast<Eigen::Index>(i), static_cast<Eigen::Index>(k)) = da.distance(fa[i]) / (2.0 * r.features_a.max_agd);
        for (std::size_t j = 0; j < fb.size(); ++j)
            sb(static_cast<Eigen::Index>(j), static_cast<Eigen::Index>(k)) = db.distance(fb[j]) / (2.0 * r.features_b.max_agd);
    }
    Eigen::MatrixXd cost(sa.rows(), sb.rows());
    for (Eigen::Index i = 0; i < sa.rows(); ++i)
        for (Eigen::Index j = 0; j < sb.rows(); ++j)
            cost(i, j) = std::sqrt((sa.row(i) - sb.row(j)).squaredNorm() / static_cast<double>(sa.cols()));
    return cost;
}

/// Pass 1 (landmarks, then the automatic features by position) and pass 2 (the automatic features left over, not
/// near a landmark, by their geodesic signature) into r.pairs.
void match_all(const Surface& A, const Surface& B, const std::vector<std::pair<int, int>>& landmarks,
               const CrossParameterizationOptions& options, CrossParameterization& r) {
    const std::vector<FeaturePair> first = match_features(feature_set(r.features_a, A.normalized),
                                                          feature_set(r.features_b, B.normalized), landmarks,
                                                          A.normalized, B.normalized, options.matching);
    for (const FeaturePair& p : first) r.pairs.push_back({p, p.landmark ? 0 : 1});
    if (!options.second_pass || r.pairs.empty()) return;
    std::set<int> used_a, used_b;
    for (const MatchedFeature& m : r.pairs) used_a.insert(m.pair.a), used_b.insert(m.pair.b);
    const auto left_over = [&](const Extremities& x, const Surface& s, const std::set<int>& used, bool side_a) {
        std::vector<int> out;
        for (const int v : x.vertices) {
            bool near = used.count(v) > 0;
            for (const auto& [la, lb] : landmarks)
                near = near || (s.normalized.row(side_a ? la : lb) - s.normalized.row(v)).norm() < options.matching.landmark_exclusion;
            if (!near) out.push_back(v);
        }
        return out;
    };
    const std::vector<int> fa = left_over(r.features_a, A, used_a, true), fb = left_over(r.features_b, B, used_b, false);
    if (fa.empty() || fb.empty()) return;
    const Eigen::MatrixXd cost = signature_costs(A, B, r, fa, fb);
    const std::vector<int> assigned = minimum_cost_assignment(cost);
    std::vector<MatchedFeature> second;
    for (std::size_t i = 0; i < fa.size(); ++i) {
        const int j = assigned[i];
        if (j >= 0 && cost(static_cast<Eigen::Index>(i), j) < options.second_pass_threshold)
            second.push_back({FeaturePair{fa[i], fb[static_cast<std::size_t>(j)], cost(static_cast<Eigen::Index>(i), j), false}, 2});
    }
    std::stable_sort(second.begin(), second.end(),
                     [](const MatchedFeature& x, const MatchedFeature& y) { return x.pair.cost < y.pair.cost; });
    r.pairs.insert(r.pairs.end(), second.begin(), second.end());
}

/// Runs a() and b(), on two threads when `parallel` (the surfaces A and B are independent until the flow); an
/// exception of either is rethrown here.
template <class FA, class FB>
void both(bool parallel, FA&& a, FB&& b) {
    if (!parallel) {
        a();
        b();
        return;
    }
    std::exception_ptr failure;
    std::thread worker([&] {
        try {
            b();
        } catch (...) {
            failure = std::current_exception();
        }
    });
    try {
        a();
    } catch (...) {
        worker.join();
        throw;
    }
    worker.join();
    if (failure) std::rethrow_exception(failure);
}

void map_both(CrossParameterization& r, bool parallel) {
    both(parallel, [&] { r.a_to_b = map_vertices(r.layout_a, r.layout_b); },
         [&] { r.b_to_a = map_vertices(r.layout_b, r.layout_a); });
}

}  // namespace

CrossParameterization cross_parameterize(const RowMatrixX3d& VA, const RowMatrixX3i& TA, const RowMatrixX3d& VB,
                                         const RowMatrixX3i& TB, const std::vector<std::pair<int, int>>& landmarks,
                                         const CrossParameterizationOptions& options, const Progress& progress) {
    const auto t_start = Clock::now();
    CrossParameterization r;
    progress.report(0.0, "correspondence: validating");
    const bool parallel = options.threads > 1;
    Surface A, B;
    both(parallel, [&] { A = prepare(VA, TA, "surface A"); }, [&] { B = prepare(VB, TB, "surface B"); });
    {
        std::set<int> seen_a, seen_b;
        for (const auto& [a, b] : landmarks) {
            if (a < 0 || a >= VA.rows() || b < 0 || b >= VB.rows())
                throw InvalidInput("landmark (" + std::to_string(a) + ", " + std::to_string(b) +
                                   ") names a vertex outside the surfaces (A has " + std::to_string(VA.rows()) + ", B " +
                                   std::to_string(VB.rows()) + " vertices)");
            if (!seen_a.insert(a).second || !seen_b.insert(b).second)
                throw InvalidInput("landmark (" + std::to_string(a) + ", " + std::to_string(b) +
                                   ") uses a vertex that another landmark uses already; each vertex may pair once");
        }
    }
    r.timings.validate_ms = ms_since(t_start);

    auto t0 = Clock::now();
    progress.report(0.05, "correspondence: features");
    both(parallel, [&] { r.features_a = find_extremities(VA, TA, A.graph, options.features); },
         [&] { r.features_b = find_extremities(VB, TB, B.graph, options.features); });
    r.timings.features_ms = ms_since(t0);

    t0 = Clock::now();
    progress.report(0.3, "correspondence: matching");
    match_all(A, B, landmarks, options, r);
    std::vector<FeaturePair> all;
    for (const MatchedFeature& m : r.pairs) all.push_back(m.pair);
    const std::vector<std::array<int, 4>> cone_sets =
        ranked_cone_sets(all, A.normalized, B.normalized, std::max(1, options.cone_candidates));
    r.timings.matching_ms = ms_since(t0);

    t0 = Clock::now();
    progress.report(0.35, "correspondence: orbifold embeddings");
    double best_score = -1.0;
    std::string failure;
    for (const auto& set : cone_sets) {
        std::array<int, 4> ca{}, cb{};
        for (int k = 0; k < 4; ++k)
            ca[static_cast<std::size_t>(k)] = all[static_cast<std::size_t>(set[static_cast<std::size_t>(k)])].a,
            cb[static_cast<std::size_t>(k)] = all[static_cast<std::size_t>(set[static_cast<std::size_t>(k)])].b;
        ++r.diagnostics.cone_sets_tried;
        try {
            OrbifoldEmbedding ea, eb;
            both(parallel, [&] { ea = orbifold_tutte_embedding(VA, A.outward, A.flipped, A.topology, A.graph, ca, options.orbifold); },
                 [&] { eb = orbifold_tutte_embedding(VB, B.outward, B.flipped, B.topology, B.graph, cb, options.orbifold); });
            const bool valid = ea.check.inverted_triangles == 0 && eb.check.inverted_triangles == 0;
            const double score = valid ? std::min(ea.check.min_area, eb.check.min_area) : -1.0 + 1e-9;
            if (score > best_score) {
                best_score = score;
                r.layout_a = std::move(ea), r.layout_b = std::move(eb);
                r.cones = set;
            }
        } catch (const Unsupported& e) {
            failure = e.what();
        }
        progress.report(0.35 + 0.3 * r.diagnostics.cone_sets_tried / static_cast<double>(cone_sets.size()),
                        "correspondence: orbifold embeddings");
    }
    if (best_score < -0.5) throw Unsupported("no orbifold embedding could be built: " + failure);
    for (const int i : r.cones) r.pairs[static_cast<std::size_t>(i)].cone = true;
    r.timings.embed_ms = ms_since(t0);

    t0 = Clock::now();
    progress.report(0.65, "correspondence: aligning features");
    r.diagnostics.flow = align_features(r, options.flow, r.diagnostics.flow_features);
    r.timings.flow_ms = ms_since(t0);
    t0 = Clock::now();
    progress.report(0.8, "correspondence: maps");
    map_both(r, parallel);
    r.timings.map_ms = ms_since(t0);

    r.diagnostics.layout_a = r.layout_a.check;
    r.diagnostics.layout_b = r.layout_b.check;
    r.diagnostics.fallbacks = r.a_to_b.fallbacks + r.b_to_a.fallbacks;
    r.diagnostics.mean_walk_steps = 0.5 * (r.a_to_b.mean_steps + r.b_to_a.mean_steps);
    for (MatchedFeature& m : r.pairs) {
        m.residual_ab = (mapped_position(B, r.a_to_b, m.pair.a) - VB.row(m.pair.b).transpose()).norm() / B.diagonal;
        m.residual_ba = (mapped_position(A, r.b_to_a, m.pair.b) - VA.row(m.pair.a).transpose()).norm() / A.diagonal;
        r.diagnostics.max_residual = std::max({r.diagnostics.max_residual, m.residual_ab, m.residual_ba});
    }
    r.timings.total_ms = ms_since(t_start);
    progress.report(1.0, "correspondence: done");
    return r;
}

std::vector<SurfacePoint> map_points(const CrossParameterization& r, bool a_to_b, const std::vector<SurfacePoint>& points) {
    const OrbifoldEmbedding& from = a_to_b ? r.layout_a : r.layout_b;
    const OrbifoldEmbedding& to = a_to_b ? r.layout_b : r.layout_a;
    const VertexMap& map = a_to_b ? r.a_to_b : r.b_to_a;
    const OrbifoldLocator locator(to);
    std::vector<SurfacePoint> out;
    out.reserve(points.size());
    for (const SurfacePoint& p : points) {
        if (p.triangle < 0 || p.triangle >= from.triangles.rows())
            throw InvalidInput("surface point on triangle " + std::to_string(p.triangle) + ", which the surface does not have");
        if (!p.barycentric.allFinite() || (p.barycentric.array() < 0.0).any() || std::abs(p.barycentric.sum() - 1.0) > 1e-6)
            throw InvalidInput("barycentric weights must be non-negative and sum to 1");
        out.push_back(map_point(from, to, map, locator, p));
    }
    return out;
}

}  // namespace shapeblend
