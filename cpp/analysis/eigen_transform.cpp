#include "analysis/eigen_transform.h"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>

#include "core/errors.h"

namespace shapeblend {

EigenTransform eigen_transform(const RowMatrixX3d& points) {
    if (points.rows() == 0) throw InvalidInput("eigen_transform needs at least one point");
    EigenTransform t;
    t.centre = points.colwise().mean();
    const RowMatrixX3d centred = points.rowwise() - t.centre.transpose();
    // Singular values of the centred points over sqrt(N) = sqrt of the covariance's eigenvalues.
    const Matrix3 covariance = centred.transpose() * centred / static_cast<double>(points.rows());
    Eigen::SelfAdjointEigenSolver<Matrix3> solver;
    solver.computeDirect(covariance);  // ascending
    for (int i = 0; i < 3; ++i) {
        t.rotation.row(i) = solver.eigenvectors().col(2 - i).transpose();
        t.singular_values(i) = std::sqrt(std::max(0.0, solver.eigenvalues()(2 - i)));
    }
    if (t.rotation.determinant() < 0.0) t.rotation.row(2) *= -1.0;
    const double floor = std::max(1e-12, EigenTransform::kSingularValueFloor * t.singular_values(0));
    t.singular_values = t.singular_values.cwiseMax(floor);
    return t;
}

}  // namespace shapeblend
