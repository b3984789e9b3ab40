#include "smooth/detail_transfer.h"

#include <Eigen/IterativeLinearSolvers>

#include <cmath>
#include <string>

#include "core/errors.h"

namespace shapeblend {

SurfaceFrames::SurfaceFrames(const RowMatrixX3i& triangles, int vertex_count)
    : triangles_(triangles), neighbour_(static_cast<std::size_t>(vertex_count), -1) {
    for (Eigen::Index t = 0; t < triangles.rows(); ++t)
        for (int k = 0; k < 3; ++k)
            if (neighbour_[triangles(t, k)] < 0) neighbour_[triangles(t, k)] = triangles(t, (k + 1) % 3);
}

void SurfaceFrames::compute(const RowMatrixX3d& X, std::vector<Matrix3>& frames) const {
    const Eigen::Index V = X.rows();
    RowMatrixX3d normals = RowMatrixX3d::Zero(V, 3);
    for (Eigen::Index t = 0; t < triangles_.rows(); ++t) {
        const Eigen::RowVector3d a = X.row(triangles_(t, 0)), b = X.row(triangles_(t, 1)), c = X.row(triangles_(t, 2));
        const Eigen::RowVector3d n = (b - a).cross(c - a);  // twice the area along the normal
        for (int k = 0; k < 3; ++k) normals.row(triangles_(t, k)) += n;
    }
    frames.resize(static_cast<std::size_t>(V));
    for (Eigen::Index v = 0; v < V; ++v) {
        Vector3 n = normals.row(v).transpose();
        n = n.norm() > 0 ? Vector3(n.normalized()) : Vector3::UnitZ();
        const int u = neighbour_[v];
        Vector3 e = u >= 0 ? Vector3((X.row(u) - X.row(v)).transpose()) : Vector3::UnitX();
        e -= n * n.dot(e);
        if (!(e.norm() > 1e-300)) {  // the neighbour straight above: any perpendicular
            e = std::abs(n.x()) < 0.9 ? Vector3::UnitX() : Vector3::UnitY();
            e -= n * n.dot(e);
        }
        e.normalize();
        Matrix3& f = frames[static_cast<std::size_t>(v)];
        f.col(0) = e, f.col(1) = n.cross(e), f.col(2) = n;
    }
}

RowMatrixX3d smooth_base(const SparseMatrix& U, const RowMatrixX3d& X, double mu, const InterpolatorOptions& options) {
    if (!(mu >= 0.0) || !std::isfinite(mu))
        throw InvalidInput("detail_smoothing must be a finite number >= 0, got " + std::to_string(mu));
    if (mu == 0.0) return X;
    SparseMatrix identity(U.rows(), U.cols());
    identity.setIdentity();
    const SparseMatrix A = identity + mu * SparseMatrix(U.transpose() * U);
    Eigen::ConjugateGradient<SparseMatrix, Eigen::Lower | Eigen::Upper> cg;
    cg.setTolerance(options.tolerance);
    cg.setMaxIterations(options.max_iterations);
    cg.compute(A);
    RowMatrixX3d S(X.rows(), 3);
    for (int c = 0; c < 3; ++c) {
        S.col(c) = cg.solveWithGuess(X.col(c), X.col(c));
        if (cg.info() != Eigen::Success)
            throw Error("the detail base solve did not converge; lower detail_smoothing (now " + std::to_string(mu) + ")");
    }
    return S;
}

RowMatrixX3d detail_coefficients(const SurfaceFrames& frames, const RowMatrixX3d& X, const RowMatrixX3d& S) {
    std::vector<Matrix3> f;
    frames.compute(S, f);
    RowMatrixX3d D(X.rows(), 3);
    for (Eigen::Index v = 0; v < X.rows(); ++v)
        D.row(v) = (f[static_cast<std::size_t>(v)].transpose() * (X.row(v) - S.row(v)).transpose()).transpose();
    return D;
}

void add_detail(const SurfaceFrames& frames, const RowMatrixX3d& base, const RowMatrixX3d& detail, RowMatrixX3d& out) {
    std::vector<Matrix3> f;
    frames.compute(base, f);
    out.resize(base.rows(), 3);
    for (Eigen::Index v = 0; v < base.rows(); ++v)
        out.row(v) = base.row(v) + (f[static_cast<std::size_t>(v)] * detail.row(v).transpose()).transpose();
}

}  // namespace shapeblend
