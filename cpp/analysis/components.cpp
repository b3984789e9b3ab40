#include "analysis/components.h"

#include "core/disjoint_sets.h"

namespace shapeblend {

std::vector<std::int64_t> connected_components(const Shape& shape) {
    DisjointSets sets(static_cast<std::size_t>(shape.vertex_count()));
    for (int f = 0; f < shape.face_count(); ++f)
        for (int i = shape.face_offsets[f] + 1; i < shape.face_offsets[f + 1]; ++i)
            sets.unite(shape.face_indices[shape.face_offsets[f]], shape.face_indices[i]);
    std::vector<int> label_of_root(shape.vertex_count(), -1);
    std::vector<std::int64_t> labels(shape.face_count());
    int next = 0;
    for (int f = 0; f < shape.face_count(); ++f) {
        const int root = sets.find(shape.face_indices[shape.face_offsets[f]]);
        int& label = label_of_root[root];
        if (label < 0) label = next++;
        labels[f] = label;
    }
    return labels;
}

}  // namespace shapeblend
