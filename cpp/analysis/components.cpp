#include "analysis/components.h"

#include <numeric>

namespace shapeblend {
namespace {

/// Union-find with path halving over #n elements.
struct DisjointSets {
    std::vector<int> parent;
    explicit DisjointSets(int n) : parent(n) { std::iota(parent.begin(), parent.end(), 0); }
    int find(int x) {
        while (parent[x] != x)
            x = parent[x] = parent[parent[x]];
        return x;
    }
    void unite(int a, int b) {
        a = find(a), b = find(b);
        if (a != b) parent[std::max(a, b)] = std::min(a, b);
    }
};

}  // namespace

std::vector<std::int64_t> connected_components(const Shape& shape) {
    DisjointSets sets(shape.vertex_count());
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
