#include "contour/imesh_optimization.h"

#include <Eigen/SparseCholesky>
#include <Eigen/SparseLU>

#include <algorithm>
#include <cstdint>
#include <unordered_map>

#include "core/errors.h"
#include "core/timing.h"
#include "smooth/interpolator.h"

namespace shapeblend {

void optimize_imesh(ContourIMesh& mesh, ContourOptimizationReport* report) {
    const auto t0 = Clock::now();
    const int N = mesh.vertex_count();
    const Eigen::Index F = mesh.triangles.rows();
    // Boundary vertices: on an edge of one triangle.
    std::unordered_map<std::uint64_t, int> uses;
    uses.reserve(static_cast<std::size_t>(3 * F));
    for (Eigen::Index f = 0; f < F; ++f)
        for (int e = 0; e < 3; ++e) {
            const int a = mesh.triangles(f, e), b = mesh.triangles(f, (e + 1) % 3);
            ++uses[(static_cast<std::uint64_t>(std::min(a, b)) << 32) | static_cast<std::uint32_t>(std::max(a, b))];
        }
    std::vector<bool> boundary(static_cast<std::size_t>(N), false);
    for (const auto& [k, n] : uses)
        if (n == 1) boundary[k >> 32] = boundary[k & 0xffffffffu] = true;
    std::vector<int> free_of(static_cast<std::size_t>(N), -1), row_of(static_cast<std::size_t>(N), -1);
    int free_count = 0, rows = 0;
    for (int v = 0; v < N; ++v) {
        if (!mesh.fixed(v)) free_of[v] = free_count++;
        if (!boundary[v] && !mesh.pinned[v]) row_of[v] = rows++;
    }
    if (free_count == 0) return;
    const SparseMatrix U = umbrella_operator(N, mesh.triangles, mesh.sharp_edges);
    std::vector<Eigen::Triplet<double>> entries;
    entries.reserve(static_cast<std::size_t>(U.nonZeros()));
    Eigen::MatrixXd B = Eigen::MatrixXd::Zero(rows, 3);  // −(U X)_R of the fixed vertices
    for (Eigen::Index c = 0; c < U.outerSize(); ++c)
        for (SparseMatrix::InnerIterator it(U, c); it; ++it) {
            const int r = row_of[it.row()];
            if (r < 0) continue;
            if (free_of[c] >= 0) entries.emplace_back(r, free_of[c], it.value());
            else B.row(r) -= it.value() * mesh.vertices.row(c);
        }
    SparseMatrix Uf(rows, free_count);
    Uf.setFromTriplets(entries.begin(), entries.end());
    // Rows and unknowns are the same vertices (two keys): the minimum is U_ff X = B itself. Without
    // crease rows, the degree times U is the symmetric graph Laplacian (a sparse Cholesky factor of
    // the Laplacian instead of its square); with them the square system is solved by sparse LU.
    bool square = rows == free_count;
    for (int v = 0; v < N && square; ++v) square = (row_of[v] >= 0) == (free_of[v] >= 0) && row_of[v] == free_of[v];
    const auto singular = [] {
        return Error("the I-mesh optimization is singular (a free vertex has no smoothing row); this is a bug, please "
                     "report it with the contours");
    };
    Eigen::MatrixXd X;
    if (square && mesh.sharp_edges.empty()) {
        Eigen::VectorXd degree(free_count);
        std::vector<int> ring(static_cast<std::size_t>(free_count), 0);
        for (Eigen::Index c = 0; c < U.outerSize(); ++c)
            for (SparseMatrix::InnerIterator it(U, c); it; ++it)
                if (it.row() != c && row_of[it.row()] >= 0) ++ring[row_of[it.row()]];
        for (int r = 0; r < free_count; ++r) degree(r) = ring[r];
        const SparseMatrix L = degree.asDiagonal() * Uf;
        Eigen::SimplicialLDLT<SparseMatrix> solver(L);
        if (solver.info() != Eigen::Success) throw singular();
        X = solver.solve(Eigen::MatrixXd(degree.asDiagonal() * B));
    } else if (square) {
        Eigen::SparseLU<SparseMatrix> solver;
        Uf.makeCompressed();
        solver.compute(Uf);
        if (solver.info() != Eigen::Success) throw singular();
        X = solver.solve(B);
    } else {
        const SparseMatrix Uft = Uf.transpose();
        Eigen::SimplicialLDLT<SparseMatrix> solver(Uft * Uf);
        if (solver.info() != Eigen::Success || (solver.vectorD().array() <= 1e-14 * solver.vectorD().cwiseAbs().maxCoeff()).any())
            throw singular();
        X = solver.solve(Eigen::MatrixXd(Uft * B));
    }
    for (int v = 0; v < N; ++v)
        if (free_of[v] >= 0) mesh.vertices.row(v) = X.row(free_of[v]);
    if (report) {
        report->free_vertices = free_count;
        report->energy_rows = rows;
        report->ms = ms_since(t0);
    }
}

}  // namespace shapeblend
