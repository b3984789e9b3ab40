#pragma once
/// Corner maps (MorphSequence::corner_maps) of meshes built from overlays: where every output
/// corner lies in an input shape's polygons, so that UVs and corner attributes carry over.
#include <vector>

#include "core/shape.h"
#include "morph/morph_sequence.h"
#include "spherical/spherical_overlay.h"

namespace shapeblend {

/// First triangle of every polygon of a fan triangulation (#F+1, the last = #T).
std::vector<int> first_triangles(const Triangulation& triangulation, int face_count);

/// Appends, for the corners of `combined` (#Tc×3, an overlay's triangles), where they lie in one
/// input shape: the polygon of the input triangle containing each combined triangle
/// (containing[f], a row of T, the closed part mesh; rows >= input_triangles are hole fills: no
/// polygon) and that polygon's corners with the barycentric weights of located[vertex].
/// part_triangles maps rows of T below input_triangles to rows of `triangulation`; first: first_triangles.
void append_corners(CornerMap& map, const RowMatrixX3i& combined, const std::vector<OverlayLocation>& located,
                    const std::vector<int>& containing, const RowMatrixX3i& T, int input_triangles,
                    const std::vector<int>& part_triangles, const Triangulation& triangulation,
                    const std::vector<int>& first);

/// The polygons of a part (ascending), from its triangles.
std::vector<int> faces_of(const Part& part, const Triangulation& triangulation);

/// Corners of polygons copied as they are (w = 1 on the corner itself).
void append_copied_corners(CornerMap& map, const Shape& shape, const std::vector<int>& faces);
/// `count` corners that lie in no polygon of the shape.
void append_no_corners(CornerMap& map, std::size_t count);

}  // namespace shapeblend
