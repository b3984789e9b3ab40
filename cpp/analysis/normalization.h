#pragma once
/// Size unitization and the PCA frame of a whole shape (seed 000 §3 "Preprocessing").
#include "core/geometry.h"
#include "core/shape.h"

namespace shapeblend {

/// Where a shape stands and how large it is.
struct ShapeFrame {
    Vector3 centroid = Vector3::Zero();  ///< area-weighted surface centroid
    PrincipalAxes axes;                  ///< PCA of the surface (area-weighted)
    /// surface_extent's size: the diameter of the smallest sphere about the centroid that holds every
    /// corner of a face of positive area — rotation invariant and continuous (a bounding box in the PCA
    /// frame jumps when variances are equal), and for a box it equals the bounding-box diagonal.
    double size = 1.0;
};

/// Frame of the faces of `shape` (loose vertices ignored).
/// \throws InvalidInput if all faces are collapsed to one point (size 0).
ShapeFrame shape_frame(const Shape& shape, const Triangulation& triangulation);

}  // namespace shapeblend
