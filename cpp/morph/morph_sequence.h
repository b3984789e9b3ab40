#pragma once
/// The output of every morph method (DESIGN.md "one fixed topology per morph").
#include <vector>

#include "core/types.h"

namespace shapeblend {

/// Where each output corner lies in one input shape, for methods that build new faces (spherical).
struct CornerMap {
    std::vector<int> face;       ///< #C (the output corners, in face_indices order): the input polygon, or -1
    std::vector<int> corners;    ///< #C×3: three corners of that polygon (positions 0.. within it)
    std::vector<float> weights;  ///< #C×3: their barycentric weights (sum 1); UVs interpolate with them
};

struct MorphSequence {
    std::vector<double> weights;     ///< K ascending blend weights (0 = source, 1 = target)
    int vertex_count = 0;            ///< N
    std::vector<float> keys;         ///< K×N×3 positions, key k at offset 3·N·k (world units)
    std::vector<int> face_indices;   ///< output polygons, flat
    std::vector<int> face_offsets;   ///< #F+1
    std::vector<int> vertex_shape;   ///< #N: which input each output vertex comes from (0 = source, 1 = target)
    std::vector<int> vertex_index;   ///< #N: the vertex it comes from in that input
    std::vector<int> face_shape;     ///< #F: which input each output face comes from
    std::vector<int> face_index;     ///< #F: the face it comes from in that input
    /// Empty when every output face copies the input face face_shape/face_index name; else one per
    /// input shape (0 = source, 1 = target): how the new faces' corners sit in that shape's faces.
    std::vector<CornerMap> corner_maps;
};

}  // namespace shapeblend
