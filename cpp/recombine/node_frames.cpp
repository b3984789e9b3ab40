#include "recombine/node_frames.h"

#include <algorithm>
#include <array>
#include <cmath>

#include "core/errors.h"
#include "core/geometry.h"

namespace shapeblend {

PointMoments point_moments(const RowMatrixX3d& points, const Vector3& origin) {
    PointMoments m;
    m.count = static_cast<double>(points.rows());
    for (Eigen::Index i = 0; i < points.rows(); ++i) {
        const Vector3 d = points.row(i).transpose() - origin;
        m.sum += d;
        m.outer.noalias() += d * d.transpose();
    }
    return m;
}

EigenTransform frame_from_moments(const PointMoments& moments, const Vector3& origin, FrameAxes axes) {
    if (!(moments.count > 0.0)) throw InvalidInput("a node frame needs at least one sample point");
    EigenTransform t;
    const Vector3 mean = moments.sum / moments.count;
    t.centre = origin + mean;
    Matrix3 covariance = moments.outer / moments.count - mean * mean.transpose();
    covariance = 0.5 * (covariance + covariance.transpose());
    const PrincipalAxes pca = principal_axes(covariance);
    if (axes == FrameAxes::World) {
        // Greedy assignment on |R_ij|: the largest entry fixes one (axis, world axis) pair, then the
        // largest among the remaining rows and columns, and so on.
        std::array<int, 3> world_of{-1, -1, -1};
        std::array<bool, 3> row_used{}, col_used{};
        for (int round = 0; round < 3; ++round) {
            double best = -1.0;
            int bi = 0, bj = 0;
            for (int i = 0; i < 3; ++i)
                for (int j = 0; j < 3; ++j)
                    if (!row_used[static_cast<std::size_t>(i)] && !col_used[static_cast<std::size_t>(j)] &&
                        std::abs(pca.axes(j, i)) > best)
                        best = std::abs(pca.axes(j, i)), bi = i, bj = j;
            row_used[static_cast<std::size_t>(bi)] = col_used[static_cast<std::size_t>(bj)] = true;
            world_of[static_cast<std::size_t>(bi)] = bj;
        }
        for (int i = 0; i < 3; ++i) {
            const int j = world_of[static_cast<std::size_t>(i)];
            Vector3 d = pca.axes.col(i);
            if (d(j) < 0.0) d = -d;
            t.rotation.row(j) = d.transpose();
            t.singular_values(j) = std::sqrt(pca.variances(i));
        }
        // Right-handed: should the signs give a reflection, the row least aligned with its world axis
        // (whose sign says least) turns round.
        if (t.rotation.determinant() < 0.0) {
            Eigen::Index weakest = 0;
            t.rotation.diagonal().minCoeff(&weakest);
            t.rotation.row(weakest) *= -1.0;
        }
    } else {
        for (int i = 0; i < 2; ++i) {
            Vector3 d = pca.axes.col(i);
            Eigen::Index largest = 0;
            d.cwiseAbs().maxCoeff(&largest);
            if (d(largest) < 0.0) d = -d;
            t.rotation.row(i) = d.transpose();
        }
        t.rotation.row(2) = t.rotation.row(0).cross(t.rotation.row(1));  // right-handed
        t.singular_values = pca.variances.cwiseSqrt();
    }
    const double floor = std::max(1e-12, EigenTransform::kSingularValueFloor * t.singular_values.maxCoeff());
    t.singular_values = t.singular_values.cwiseMax(floor);
    return t;
}

}  // namespace shapeblend
