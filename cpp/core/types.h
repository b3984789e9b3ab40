#pragma once
/// Array types shared by the whole engine. Row-major so that C-ordered numpy arrays map
/// onto them without copies (pybind11 `Eigen::Ref` with `noconvert`).
#include <Eigen/Core>
#include <Eigen/Geometry>

namespace shapeblend {

using RowMatrixX3d = Eigen::Matrix<double, Eigen::Dynamic, 3, Eigen::RowMajor>;  ///< #N×3 float64
using RowMatrixX3f = Eigen::Matrix<float, Eigen::Dynamic, 3, Eigen::RowMajor>;   ///< #N×3 float32
using RowMatrixX3i = Eigen::Matrix<int, Eigen::Dynamic, 3, Eigen::RowMajor>;     ///< #N×3 int32
using Vector3 = Eigen::Vector3d;
using Matrix3 = Eigen::Matrix3d;

}  // namespace shapeblend
