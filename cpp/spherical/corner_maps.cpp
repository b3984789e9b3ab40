#include "spherical/corner_maps.h"

#include <algorithm>
#include <array>

namespace shapeblend {

std::vector<int> first_triangles(const Triangulation& triangulation, int face_count) {
    std::vector<int> first(static_cast<std::size_t>(face_count) + 1, static_cast<int>(triangulation.face.size()));
    for (int t = static_cast<int>(triangulation.face.size()) - 1; t >= 0; --t) first[triangulation.face[t]] = t;
    for (int f = face_count - 1; f >= 0; --f) first[f] = std::min(first[f], first[f + 1]);
    return first;
}

void append_corners(CornerMap& map, const RowMatrixX3i& combined, const std::vector<OverlayLocation>& located,
                    const std::vector<int>& containing, const RowMatrixX3i& T, int input_triangles,
                    const std::vector<int>& part_triangles, const Triangulation& triangulation,
                    const std::vector<int>& first) {
    const std::size_t base = map.face.size(), count = 3 * static_cast<std::size_t>(combined.rows());
    map.face.resize(base + count), map.corners.resize(3 * (base + count)), map.weights.resize(3 * (base + count));
    int* face_out = map.face.data() + base;
    int* corner_out = map.corners.data() + 3 * base;
    float* weight_out = map.weights.data() + 3 * base;
    for (Eigen::Index f = 0; f < combined.rows(); ++f) {
        const int t = containing[static_cast<std::size_t>(f)];
        const bool real = t < input_triangles;  // else a hole's fill: no polygon, no UVs
        const int global = real ? part_triangles[static_cast<std::size_t>(t)] : -1;
        const int face = real ? triangulation.face[static_cast<std::size_t>(global)] : -1;
        const int j = real ? global - first[static_cast<std::size_t>(face)] : 0;  // the fan (0, j+1, j+2)
        for (int k = 0; k < 3; ++k, ++face_out, corner_out += 3, weight_out += 3) {
            const OverlayLocation& at = located[static_cast<std::size_t>(combined(f, k))];
            *face_out = face;
            corner_out[0] = 0, corner_out[1] = j + 1, corner_out[2] = j + 2;
            const std::array<double, 3> w = weights_in_triangle(at, T, t);
            for (int b = 0; b < 3; ++b) weight_out[b] = static_cast<float>(w[static_cast<std::size_t>(b)]);
        }
    }
}

std::vector<int> faces_of(const Part& part, const Triangulation& triangulation) {
    std::vector<int> faces;
    for (const int t : part.triangles) faces.push_back(triangulation.face[static_cast<std::size_t>(t)]);
    faces.erase(std::unique(faces.begin(), faces.end()), faces.end());
    return faces;
}

void append_copied_corners(CornerMap& map, const Shape& shape, const std::vector<int>& faces) {
    for (const int f : faces)
        for (int c = 0; c < shape.face_offsets[f + 1] - shape.face_offsets[f]; ++c) {
            map.face.push_back(f);
            map.corners.insert(map.corners.end(), {c, c, c});
            map.weights.insert(map.weights.end(), {1.0f, 0.0f, 0.0f});
        }
}
void append_no_corners(CornerMap& map, std::size_t count) {
    map.face.insert(map.face.end(), count, -1);
    map.corners.insert(map.corners.end(), 3 * count, 0);
    map.weights.insert(map.weights.end(), 3 * count, 0.0f);
}

}  // namespace shapeblend
