#include "analysis/normalization.h"

#include <algorithm>
#include <numeric>
#include <vector>

#include "core/errors.h"

namespace shapeblend {

ShapeFrame shape_frame(const Shape& shape, const Triangulation& triangulation) {
    std::vector<int> all(static_cast<std::size_t>(triangulation.triangles.rows()));
    std::iota(all.begin(), all.end(), 0);
    const SurfaceMoments moments = surface_moments(shape.vertices, triangulation.triangles, all);
    ShapeFrame frame;
    frame.centroid = moments.centroid;
    frame.axes = principal_axes(moments.covariance);

    std::vector<char> used(shape.vertices.rows(), 0);
    for (const int v : shape.face_indices) used[v] = 1;
    RowMatrixX3d corners(std::count(used.begin(), used.end(), 1), 3);
    for (Eigen::Index v = 0, r = 0; v < shape.vertices.rows(); ++v)
        if (used[v]) corners.row(r++) = shape.vertices.row(v);
    frame.size = diagonal_in_frame(corners, frame.axes.axes);
    if (!(frame.size > 0.0))
        throw InvalidInput(shape.name + ": all faces lie on one point (size 0); the mesh has nothing to morph");
    return frame;
}

}  // namespace shapeblend
