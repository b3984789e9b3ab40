#pragma once
/// The output of every morph method (DESIGN.md "one fixed topology per morph").
#include <vector>

#include "core/types.h"

namespace shapeblend {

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
};

}  // namespace shapeblend
