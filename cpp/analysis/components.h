#pragma once
/// Loose parts: the default segmentation (DESIGN.md "parts=None").
#include <cstdint>
#include <vector>

#include "core/shape.h"

namespace shapeblend {

/// Connected components of the faces, two faces being connected when they share a vertex
/// (Blender's "loose parts"). Returns #F labels 0..C-1, numbered in order of first face.
std::vector<std::int64_t> connected_components(const Shape& shape);

}  // namespace shapeblend
