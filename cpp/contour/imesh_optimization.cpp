#include "contour/imesh_optimization.h"

#include <Eigen/SparseCholesky>
#include <Eigen/SparseLU>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <string>
#include <vector>

#include "core/errors.h"
#include "core/timing.h"
#include "smooth/interpolator.h"

namespace shapeblend {

namespace {

/// A pull found on the I-mesh: its vertex, the hat weights of its force (per vertex, 0 outside).
struct PlacedPull {
    int vertex = -1;
    Eigen::Vector2d offset;
    Eigen::VectorXd hat;
};

/// Minimizes Σ_{v ∈ R} |(U X)_v|² for the columns `cols` of the vertices (x, y: 0, 1; t: 2) over
/// the vertices not `fixed`; R: the rows of row_of ≥ 0. With pulls (on free vertices), columns 0
/// and 1 take them as point constraints through their hats (imesh_optimization.h). Returns the
/// unknowns' count.
int solve_columns(ContourIMesh& mesh, const SparseMatrix& U, const std::vector<int>& row_of, int rows,
                  const std::vector<bool>& fixed, const std::vector<int>& cols,
                  const std::vector<PlacedPull>& pulls = {}) {
    const int N = mesh.vertex_count();
    std::vector<int> free_of(static_cast<std::size_t>(N), -1);
    int free_count = 0;
    for (int v = 0; v < N; ++v)
        if (!fixed[v]) free_of[v] = free_count++;
    if (free_count == 0) return 0;
    const Eigen::Index C = static_cast<Eigen::Index>(cols.size());
    std::vector<Eigen::Triplet<double>> entries;
    entries.reserve(static_cast<std::size_t>(U.nonZeros()));
    Eigen::MatrixXd B = Eigen::MatrixXd::Zero(rows, C);  // −(U X)_R of the fixed vertices
    for (Eigen::Index c = 0; c < U.outerSize(); ++c)
        for (SparseMatrix::InnerIterator it(U, c); it; ++it) {
            const int r = row_of[it.row()];
            if (r < 0) continue;
            if (free_of[c] >= 0) entries.emplace_back(r, free_of[c], it.value());
            else
                for (Eigen::Index j = 0; j < C; ++j) B(r, j) -= it.value() * mesh.vertices(c, cols[j]);
        }
    SparseMatrix Uf(rows, free_count);
    Uf.setFromTriplets(entries.begin(), entries.end());
    // Rows and unknowns are the same vertices (two keys): the minimum is U_ff X = B itself. Without
    // crease rows, the degree times U is the symmetric graph Laplacian (a sparse Cholesky factor of
    // the Laplacian instead of its square); with them the square system is solved by sparse LU.
    bool square = rows == free_count;
    for (int v = 0; v < N && square; ++v) square = row_of[v] == free_of[v];
    const auto singular = [] {
        return Error("the I-mesh optimization is singular (a free vertex has no smoothing row); this is a bug, please "
                     "report it with the contours");
    };
    // The pulls' hats on the unknowns (columns of H) and, after the solve, G = (U_fᵀU_f)⁻¹ H.
    const Eigen::Index P = static_cast<Eigen::Index>(pulls.size());
    Eigen::MatrixXd H = Eigen::MatrixXd::Zero(free_count, P), G;
    for (Eigen::Index p = 0; p < P; ++p)
        for (int v = 0; v < N; ++v)
            if (free_of[v] >= 0) H(free_of[v], p) = pulls[p].hat(v);
    Eigen::MatrixXd X;
    if (square && mesh.sharp_edges.empty()) {
        Eigen::VectorXd degree = Eigen::VectorXd::Zero(free_count);
        for (Eigen::Index c = 0; c < U.outerSize(); ++c)
            for (SparseMatrix::InnerIterator it(U, c); it; ++it)
                if (it.row() != c && row_of[it.row()] >= 0) degree(row_of[it.row()]) += 1.0;
        const SparseMatrix L = degree.asDiagonal() * Uf;  // symmetric: U_fᵀU_f = L D⁻² L
        Eigen::SimplicialLDLT<SparseMatrix> solver(L);
        if (solver.info() != Eigen::Success) throw singular();
        X = solver.solve(Eigen::MatrixXd(degree.asDiagonal() * B));
        if (P) G = solver.solve(Eigen::MatrixXd(degree.array().square().matrix().asDiagonal() * solver.solve(H)));
    } else if (square) {
        Eigen::SparseLU<SparseMatrix> solver;
        Uf.makeCompressed();
        solver.compute(Uf);
        if (solver.info() != Eigen::Success) throw singular();
        X = solver.solve(B);
        if (P) G = solver.solve(Eigen::MatrixXd(solver.transpose().solve(H)));
    } else {
        const SparseMatrix Uft = Uf.transpose();
        Eigen::SimplicialLDLT<SparseMatrix> solver(Uft * Uf);
        if (solver.info() != Eigen::Success || (solver.vectorD().array() <= 1e-14 * solver.vectorD().cwiseAbs().maxCoeff()).any())
            throw singular();
        X = solver.solve(Eigen::MatrixXd(Uft * B));
        if (P) G = solver.solve(H);
    }
    if (P) {  // α: every pulled vertex moves by its offset, X += G α (columns x and y)
        Eigen::MatrixXd M(P, P), offsets = Eigen::MatrixXd::Zero(P, C);
        for (Eigen::Index p = 0; p < P; ++p) {
            M.row(p) = G.row(free_of[pulls[p].vertex]);
            for (Eigen::Index j = 0; j < C; ++j)
                if (cols[j] < 2) offsets(p, j) = pulls[p].offset(cols[j]);
        }
        X += G * M.fullPivLu().solve(offsets);
    }
    for (int v = 0; v < N; ++v)
        if (free_of[v] >= 0)
            for (Eigen::Index j = 0; j < C; ++j) mesh.vertices(v, cols[j]) = X(free_of[v], j);
    return free_count;
}

}  // namespace

/// Each pull's vertex (the free vertex nearest to (point, t), t scaled by the I-mesh's extent s) and
/// its hat max(0, 1 − d / r), d the distance in (x, y, s·t), r = s · 2^−level.
std::vector<PlacedPull> place_pulls(const ContourIMesh& mesh, const std::vector<bool>& fixed_xy,
                                    const std::vector<ContourPull>& pulls) {
    const int N = mesh.vertex_count();
    const RowMatrixX3d& X = mesh.vertices;
    const double s = (X.leftCols<2>().colwise().maxCoeff() - X.leftCols<2>().colwise().minCoeff()).norm();
    const auto at = [&](int v) { return Eigen::Vector3d(X(v, 0), X(v, 1), s * X(v, 2)); };
    std::vector<PlacedPull> placed;
    for (std::size_t p = 0; p < pulls.size(); ++p) {
        const ContourPull& pull = pulls[p];
        const std::string which = "pulls[" + std::to_string(p) + "]";
        if (!(pull.t > 0.0 && pull.t < 1.0)) throw InvalidInput(which + ": t must be inside (0, 1), between the first and last key");
        if (pull.level < 0 || pull.level > 5) throw InvalidInput(which + ": level must be 0 (global) to 5 (local)");
        if (!pull.point.allFinite() || !pull.offset.allFinite()) throw InvalidInput(which + " has a NaN or infinite value");
        const Eigen::Vector3d q(pull.point.x(), pull.point.y(), s * pull.t);
        PlacedPull out;
        double best = 1e300;
        for (int v = 0; v < N; ++v)
            if (!fixed_xy[v] && (at(v) - q).squaredNorm() < best) best = (at(v) - q).squaredNorm(), out.vertex = v;
        if (out.vertex < 0) throw InvalidInput(which + ": the I-mesh has no free vertex to pull (subdivide it)");
        for (const PlacedPull& other : placed)
            if (other.vertex == out.vertex)
                throw InvalidInput(which + " falls on the vertex of an earlier pull: pull points further apart");
        const double r = s * std::ldexp(1.0, -pull.level);
        out.offset = pull.offset;
        out.hat = Eigen::VectorXd::Zero(N);
        for (int v = 0; v < N; ++v) out.hat(v) = std::max(0.0, 1.0 - (at(v) - at(out.vertex)).norm() / r);
        placed.push_back(std::move(out));
    }
    return placed;
}

void optimize_imesh(ContourIMesh& mesh, ContourOptimizationReport* report, const std::vector<ContourPull>& pulls) {
    const auto t0 = Clock::now();
    const int N = mesh.vertex_count();
    const Eigen::Index F = mesh.triangles.rows();
    // Boundary vertices: on an edge of one triangle (the sorted edge list's runs of length one).
    std::vector<std::uint64_t> edges;
    edges.reserve(static_cast<std::size_t>(3 * F));
    for (Eigen::Index f = 0; f < F; ++f)
        for (int e = 0; e < 3; ++e) {
            const int a = mesh.triangles(f, e), b = mesh.triangles(f, (e + 1) % 3);
            edges.push_back((static_cast<std::uint64_t>(std::min(a, b)) << 32) | static_cast<std::uint32_t>(std::max(a, b)));
        }
    std::sort(edges.begin(), edges.end());
    std::vector<bool> boundary(static_cast<std::size_t>(N), false);
    for (std::size_t i = 0; i < edges.size();) {
        std::size_t j = i;
        while (j < edges.size() && edges[j] == edges[i]) ++j;
        if (j - i == 1) boundary[edges[i] >> 32] = boundary[edges[i] & 0xffffffffu] = true;
        i = j;
    }
    std::vector<bool> fixed_xy(static_cast<std::size_t>(N)), fixed_t(static_cast<std::size_t>(N));
    for (int v = 0; v < N; ++v) fixed_xy[v] = mesh.key_of[v] >= 0, fixed_t[v] = fixed_xy[v] || mesh.t_fixed[v];
    // A cap stays as built, the loop shrinking about its centroid to the ring (initial_imesh.h): the
    // membrane would spread the ring's flat fan (the loop would stay large and vanish at once), and a
    // fixed ring alone makes the shrinking loop scalloped.
    {
        std::vector<int> in_cap(static_cast<std::size_t>(N), 0), all(static_cast<std::size_t>(N), 0);
        for (Eigen::Index f = 0; f < F; ++f)
            for (int e = 0; e < 3; ++e) ++all[mesh.triangles(f, e)], in_cap[mesh.triangles(f, e)] += mesh.in_cap[f];
        for (int v = 0; v < N; ++v)
            if (all[v] > 0 && in_cap[v] == all[v]) fixed_xy[v] = fixed_t[v] = true;
    }
    // x, y: every interior vertex's row (smooth across middle keys); t: only the rows of its unknowns,
    // so t is discrete-harmonic between the levels that hold it and stays within them.
    std::vector<int> rows_xy(static_cast<std::size_t>(N), -1), rows_t(static_cast<std::size_t>(N), -1);
    int count_xy = 0, count_t = 0;
    for (int v = 0; v < N; ++v) {
        if (!boundary[v]) rows_xy[v] = count_xy++;
        if (!boundary[v] && !fixed_t[v]) rows_t[v] = count_t++;
    }
    // The quads' diagonals (contour_imesh.h) are no neighbours: a quad vertex averages its rung and
    // loop neighbours, so the membrane does not shear the quads along their diagonals (which would
    // bring back the staircase in the slices).
    std::vector<std::array<int, 2>> diagonals;
    for (std::size_t f = 0; f < mesh.diagonal.size(); ++f)
        if (const int e = mesh.diagonal[f]; e >= 0)
            diagonals.push_back({mesh.triangles(static_cast<Eigen::Index>(f), e),
                                 mesh.triangles(static_cast<Eigen::Index>(f), (e + 1) % 3)});
    const SparseMatrix U = umbrella_operator(N, mesh.triangles, mesh.sharp_edges, diagonals);
    const std::vector<PlacedPull> placed = place_pulls(mesh, fixed_xy, pulls);  // (on the unoptimized I-mesh)
    int unknowns = 0;
    if (rows_xy == rows_t && fixed_xy == fixed_t && placed.empty()) {
        unknowns = solve_columns(mesh, U, rows_xy, count_xy, fixed_xy, {0, 1, 2});
    } else {
        solve_columns(mesh, U, rows_t, count_t, fixed_t, {2});  // t first: the pulls move x, y only
        unknowns = solve_columns(mesh, U, rows_xy, count_xy, fixed_xy, {0, 1}, placed);
    }
    if (report) {
        report->free_vertices = unknowns;
        report->energy_rows = count_xy;
        report->ms = ms_since(t0);
    }
}

}  // namespace shapeblend
