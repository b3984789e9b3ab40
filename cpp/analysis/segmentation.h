#pragma once
/// Automatic segmentation of single-piece meshes (characters, animals) into meaningful parts, for
/// the "limbs, head, body": CGAL's shape-diameter-function segmentation.
#include <cstdint>
#include <vector>

#include "core/shape.h"

namespace shapeblend {

struct SdfSegmentationOptions {
    int part_count = 6;             ///< SDF clusters (CGAL's `number_of_clusters`), and the parts it aims at
    double smoothing_lambda = 0.26; ///< CGAL's default smoothness of the graph cut
};

/// Face labels (#F, 0..) of `shape` by CGAL::segmentation_via_sdf_values on its triangulation (a
/// polygon takes the label most of its triangles get). Labels are connected regions: a cluster falls
/// apart into several, and then the smallest region joins the neighbour it shares the longest
/// boundary with until `part_count` remain (more only where the surface itself is in pieces).
/// \throws Unsupported if the mesh is not a 2-manifold CGAL can build (non-manifold edges or vertices),
/// naming the problem.
std::vector<std::int64_t> sdf_segmentation(const Shape& shape, const SdfSegmentationOptions& options = {});

}  // namespace shapeblend
