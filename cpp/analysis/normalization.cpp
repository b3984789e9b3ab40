#include "analysis/normalization.h"

#include <algorithm>
#include <cmath>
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

    frame.size = surface_extent(shape.vertices, triangulation.triangles, all).size;
    if (!(frame.size > 0.0))
        throw InvalidInput(shape.name + ": all faces lie on one point (size 0); the mesh has nothing to morph");
    return frame;
}

}  // namespace shapeblend
