#include "analysis/eigen_transform.h"

#include <algorithm>
#include <cmath>

#include "core/errors.h"
#include "core/geometry.h"

namespace shapeblend {

EigenTransform eigen_transform(const RowMatrixX3d& points) {
    if (points.rows() == 0) throw InvalidInput("eigen_transform needs at least one point");
    EigenTransform t;
    t.centre = points.colwise().mean();
    const RowMatrixX3d centred = points.rowwise() - t.centre.transpose();
    // Singular values of the centred points over sqrt(N) = sqrt of the covariance's eigenvalues.
    const Matrix3 covariance = centred.transpose() * centred / static_cast<double>(points.rows());
    const PrincipalAxes pca = principal_axes(covariance);
    t.rotation = pca.axes.transpose();
    t.singular_values = pca.variances.cwiseSqrt();
    const double floor = std::max(1e-12, EigenTransform::kSingularValueFloor * t.singular_values(0));
    t.singular_values = t.singular_values.cwiseMax(floor);
    return t;
}

}  // namespace shapeblend
