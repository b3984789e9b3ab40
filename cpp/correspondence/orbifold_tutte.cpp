#include "correspondence/orbifold_tutte.h"

#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>

#include <Eigen/Sparse>
#include <Eigen/SparseLU>
#include <Eigen/SparseCholesky>

#include <algorithm>
#include <cmath>
#include <limits>

#include "core/errors.h"
#include "core/timing.h"
#include "correspondence/geodesics.h"

namespace shapeblend {

namespace {

using Kernel = CGAL::Exact_predicates_inexact_constructions_kernel;

/// The corner at a whose directed edge runs a → b, or −1.
int corner_of_edge(const OrbifoldEmbedding& e, int a, int b) {
    const int start = e.topology.vertex_corner[static_cast<std::size_t>(a)];
    int c = start;
    do {
        if (e.vertex(CornerTable::next(c)) == b) return c;
        c = e.topology.around(c);
    } while (c != start);
    return -1;
}

/// tan(θ/2) of the angle at corner c: |e1 × e2| / (|e1||e2| + e1·e2), without acos.
double tan_half_angle(const RowMatrixX3d& V, const RowMatrixX3i& T, int c) {
    const int t = c / 3, k = c % 3;
    const Vector3 p = V.row(T(t, k)).transpose();
    const Vector3 e1 = V.row(T(t, (k + 1) % 3)).transpose() - p, e2 = V.row(T(t, (k + 2) % 3)).transpose() - p;
    const double cross = e1.cross(e2).norm(), lengths = e1.norm() * e2.norm();
    const double denominator = std::max(lengths + e1.dot(e2), 1e-12 * lengths);
    return lengths > 0.0 ? cross / denominator : 0.0;
}

/// Assigns the corner transforms of the right side of the cut and the frame changes across it.
void mark_cut_sides(OrbifoldEmbedding& e) {
    const auto corners = static_cast<std::size_t>(3 * e.triangles.rows());
    e.corner_transform.assign(corners, OrbifoldTransform{});
    e.edge_transition.assign(corners, OrbifoldTransform{});
    const std::vector<int>& P = e.cut;
    const auto segment_of = [&](int k) {  // segment of path index k (edge k → k+1, or an interior vertex k)
        return k < e.cone_on_cut[1] ? 0 : (k < e.cone_on_cut[2] ? 1 : 2);
    };
    for (int k = 0; k + 1 < static_cast<int>(P.size()); ++k) {
        const int left = corner_of_edge(e, P[static_cast<std::size_t>(k)], P[static_cast<std::size_t>(k) + 1]);
        const int right = e.topology.twin[static_cast<std::size_t>(left)];
        const OrbifoldTransform g = cut_transform(segment_of(k));
        e.edge_transition[static_cast<std::size_t>(left)] = g;             // left frame → right frame
        e.edge_transition[static_cast<std::size_t>(right)] = g.inverse();  // right frame → left frame
    }
    for (int k = 1; k + 1 < static_cast<int>(P.size()); ++k) {
        const int v = P[static_cast<std::size_t>(k)], before = P[static_cast<std::size_t>(k) - 1];
        const OrbifoldTransform g = cut_transform(segment_of(k));
        // counter-clockwise around v from the outgoing path edge: left side until the incoming edge, then right side
        const int start = corner_of_edge(e, v, P[static_cast<std::size_t>(k) + 1]);
        bool right = false;
        int c = start;
        do {
            if (e.vertex(CornerTable::next(c)) == before) right = true;
            if (right) e.corner_transform[static_cast<std::size_t>(c)] = g;
            c = e.topology.around(c);
        } while (c != start);
    }
}

}  // namespace

Eigen::Matrix<double, Eigen::Dynamic, 6, Eigen::RowMajor> OrbifoldEmbedding::layout() const {
    Eigen::Matrix<double, Eigen::Dynamic, 6, Eigen::RowMajor> Y(triangles.rows(), 6);
    for (Eigen::Index t = 0; t < triangles.rows(); ++t)
        for (int k = 0; k < 3; ++k) {
            const Point2 p = corner_position(static_cast<int>(3 * t + k));
            Y(t, 2 * k) = p.x(), Y(t, 2 * k + 1) = p.y();
        }
    return Y;
}

std::vector<int> orbifold_cut(const EdgeGraph& graph, const std::array<int, 4>& cones) {
    const int n = graph.vertex_count();
    std::vector<char> blocked(static_cast<std::size_t>(n), 0);
    for (const int c : cones) blocked[static_cast<std::size_t>(c)] = 1;
    Dijkstra dijkstra(graph);
    std::vector<int> path{cones[0]};
    for (int leg = 0; leg < 3; ++leg) {
        const std::vector<int> p = shortest_path(dijkstra, cones[static_cast<std::size_t>(leg)],
                                                 cones[static_cast<std::size_t>(leg) + 1], &blocked);
        if (p.empty())
            throw Unsupported("the orbifold cut cannot route leg " + std::to_string(leg + 1) + " from cone vertex " +
                              std::to_string(cones[static_cast<std::size_t>(leg)]) + " to " +
                              std::to_string(cones[static_cast<std::size_t>(leg) + 1]) +
                              " around the earlier legs; choose other cones");
        for (std::size_t i = 1; i < p.size(); ++i) {
            path.push_back(p[i]);
            blocked[static_cast<std::size_t>(p[i])] = 1;
        }
    }
    return path;
}

LayoutCheck check_layout(const OrbifoldEmbedding& e) {
    LayoutCheck out;
    out.min_area = std::numeric_limits<double>::infinity();
    const Kernel::Orientation_2 orientation = Kernel().orientation_2_object();
    for (Eigen::Index t = 0; t < e.triangles.rows(); ++t) {
        const Point2 a = e.corner_position(static_cast<int>(3 * t)), b = e.corner_position(static_cast<int>(3 * t + 1)),
                     c = e.corner_position(static_cast<int>(3 * t + 2));
        if (orientation(Kernel::Point_2(a.x(), a.y()), Kernel::Point_2(b.x(), b.y()), Kernel::Point_2(c.x(), c.y())) !=
            CGAL::LEFT_TURN)
            ++out.inverted_triangles;
        // differences first: exact for nearby corners (Sterbenz), so tiny triangles keep their relative precision
        const Point2 u = b - a, v = c - a;
        const double area = 0.5 * (u.x() * v.y() - u.y() * v.x());
        out.min_area = std::min(out.min_area, area);
        out.total_area += area;
    }
    return out;
}

OrbifoldEmbedding orbifold_tutte_embedding(const RowMatrixX3d& V, const RowMatrixX3i& T, const std::array<int, 4>& cones,
                                           const OrbifoldOptions& options) {
    require_closed_genus0(V, T, "orbifold embedding");
    const bool flipped = orientation_sign(V, T) < 0;
    RowMatrixX3i outward = T;
    if (flipped) outward.col(1).swap(outward.col(2));
    const CornerTable topology = corner_table(outward, static_cast<int>(V.rows()));
    const EdgeGraph graph = edge_graph(V, outward, topology);
    return orbifold_tutte_embedding(V, outward, flipped, topology, graph, cones, options);
}

OrbifoldEmbedding orbifold_tutte_embedding(const RowMatrixX3d& V, const RowMatrixX3i& T_outward, bool flipped,
                                           const CornerTable& topology, const EdgeGraph& graph,
                                           const std::array<int, 4>& cones, const OrbifoldOptions& options) {
    const auto t_start = Clock::now();
    const int n = static_cast<int>(V.rows());
    for (int k = 0; k < 4; ++k) {
        if (cones[static_cast<std::size_t>(k)] < 0 || cones[static_cast<std::size_t>(k)] >= n)
            throw InvalidInput("cone vertex " + std::to_string(cones[static_cast<std::size_t>(k)]) + " is outside [0, " +
                               std::to_string(n) + ")");
        for (int l = 0; l < k; ++l)
            if (cones[static_cast<std::size_t>(k)] == cones[static_cast<std::size_t>(l)])
                throw Unsupported("the four orbifold cones must be distinct vertices (vertex " +
                                  std::to_string(cones[static_cast<std::size_t>(k)]) + " repeats)");
    }
    OrbifoldEmbedding e;
    e.triangles = T_outward;
    e.flipped = flipped;
    e.topology = topology;
    e.cones = cones;
    e.cut = orbifold_cut(graph, cones);
    for (int k = 0, i = 0; i < static_cast<int>(e.cut.size()); ++i)
        if (k < 4 && e.cut[static_cast<std::size_t>(i)] == cones[static_cast<std::size_t>(k)]) e.cone_on_cut[static_cast<std::size_t>(k++)] = i;
    mark_cut_sides(e);
    e.timings.cut_ms = ms_since(t_start);

    // the system: one row per free vertex, unknowns the free vertices' left-side positions
    auto t0 = Clock::now();
    std::vector<int> unknown(static_cast<std::size_t>(n), -1);
    std::vector<char> is_cone(static_cast<std::size_t>(n), 0);
    for (int k = 0; k < 4; ++k) is_cone[static_cast<std::size_t>(cones[static_cast<std::size_t>(k)])] = 1;
    int free_count = 0;
    for (int v = 0; v < n; ++v)
        if (!is_cone[static_cast<std::size_t>(v)]) unknown[static_cast<std::size_t>(v)] = free_count++;
    std::vector<Point2> fixed(static_cast<std::size_t>(n), Point2::Zero());
    for (int k = 0; k < 4; ++k) fixed[static_cast<std::size_t>(cones[static_cast<std::size_t>(k)])] = orbifold_cone(k);

    // one row per free vertex: Σ_j w_ij (g_j(x_j) − g_i(x_i)) = 0, pulled back to i's left frame by s_i, i.e.
    // Σ_j w_ij (s_i s_j x_j − x_i) = −Σ_j w_ij s_i (τ_j − τ_i); the cones' terms go to the right-hand side
    std::vector<double> tan_half(static_cast<std::size_t>(3 * T_outward.rows()));
    for (int c = 0; c < 3 * static_cast<int>(T_outward.rows()); ++c) tan_half[static_cast<std::size_t>(c)] = tan_half_angle(V, T_outward, c);
    const bool symmetric = options.weights != TutteWeights::MeanValue;
    std::vector<Eigen::Triplet<double>> entries;
    entries.reserve(graph.targets.size() + static_cast<std::size_t>(n));
    Eigen::MatrixXd rhs = Eigen::MatrixXd::Zero(free_count, 2);
    for (int i = 0; i < n; ++i) {
        const int row = unknown[static_cast<std::size_t>(i)];
        if (row < 0) continue;
        double diagonal = 0.0;
        const int start = topology.vertex_corner[static_cast<std::size_t>(i)];
        int c = start;
        do {
            const int cj = CornerTable::next(c);
            const int j = e.vertex(cj);
            double w = 1.0;
            if (options.weights != TutteWeights::Uniform) {
                const double length = std::max((V.row(j) - V.row(i)).norm(), 1e-300);
                const int tw = topology.twin[static_cast<std::size_t>(c)];
                // i's corners at edge ij: c and next(tw); j's: next(c) and tw
                w = (tan_half[static_cast<std::size_t>(c)] + tan_half[static_cast<std::size_t>(CornerTable::next(tw))]) / length;
                if (symmetric)
                    w = 0.5 * (w + (tan_half[static_cast<std::size_t>(cj)] + tan_half[static_cast<std::size_t>(tw)]) / length);
                w = std::max(w, 1e-12 / length);
            }
            const OrbifoldTransform gi = e.corner_transform[static_cast<std::size_t>(c)];
            const OrbifoldTransform gj = e.corner_transform[static_cast<std::size_t>(cj)];
            const double coefficient = w * gi.s * gj.s;
            const Point2 shift = w * gi.s * Point2(2.0 * (gj.m - gi.m), 2.0 * (gj.n - gi.n));
            if (is_cone[static_cast<std::size_t>(j)]) {
                rhs.row(row) -= (coefficient * fixed[static_cast<std::size_t>(j)] + shift).transpose();
            } else {
                entries.emplace_back(row, unknown[static_cast<std::size_t>(j)], coefficient);
                rhs.row(row) -= shift.transpose();
            }
            diagonal -= w;
            c = topology.around(c);
        } while (c != start);
        entries.emplace_back(row, row, diagonal);
    }
    Eigen::SparseMatrix<double> A(free_count, free_count);
    A.setFromTriplets(entries.begin(), entries.end());
    e.timings.assemble_ms = ms_since(t0);

    // mean-value weights: a general sparse LU (COLAMD); symmetric weights: −A is symmetric positive definite (a
    // Laplacian twisted by the signs s_i s_j = ±1 of a similarity transform, with the cones fixed): Cholesky
    t0 = Clock::now();
    Eigen::MatrixXd X;
    if (symmetric) {
        const Eigen::SparseMatrix<double> minus_A = -A;
        const Eigen::SimplicialLDLT<Eigen::SparseMatrix<double>> ldlt(minus_A);
        if (ldlt.info() != Eigen::Success)
            throw Unsupported("the orbifold Tutte system could not be factorized; the mesh may have degenerate triangles");
        e.timings.factor_ms = ms_since(t0);
        t0 = Clock::now();
        X = ldlt.solve(Eigen::MatrixXd(-rhs));
    } else {
        Eigen::SparseLU<Eigen::SparseMatrix<double>, Eigen::COLAMDOrdering<int>> lu;
        lu.compute(A);
        if (lu.info() != Eigen::Success)
            throw Unsupported("the orbifold Tutte system could not be factorized (" + lu.lastErrorMessage() +
                              "); the mesh may have degenerate triangles");
        e.timings.factor_ms = ms_since(t0);
        t0 = Clock::now();
        X = lu.solve(rhs);
    }
    e.positions.resize(n, 2);
    for (int v = 0; v < n; ++v) {
        if (unknown[static_cast<std::size_t>(v)] < 0) e.positions.row(v) = fixed[static_cast<std::size_t>(v)].transpose();
        else e.positions.row(v) = X.row(unknown[static_cast<std::size_t>(v)]);
    }
    e.timings.solve_ms = ms_since(t0);

    t0 = Clock::now();
    e.check = check_layout(e);
    e.timings.check_ms = ms_since(t0);
    e.timings.total_ms = ms_since(t_start);
    return e;
}

}  // namespace shapeblend
