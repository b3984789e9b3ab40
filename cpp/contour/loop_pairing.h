#pragma once
/// Which loops of two consecutive keys the I-mesh connects (seed 002 §2.1: "the key-shape guides
/// the topological evolution by relating A1 with B1, …").
#include <array>
#include <vector>

#include "contour/contour_set.h"

namespace shapeblend {

/// A pair (loop of the lower key, loop of the upper key).
using LoopPair = std::array<int, 2>;

/// The automatic relation of §2.1: loops of the same kind (outer boundary or hole, by nesting
/// parity) are related when their regions overlap (a vertex of one lies inside the other, CGAL's
/// exact test); loops still without partner on both sides are then related by the closest-vertex
/// pairing of Shinagawa et al. (each other's loop holding the closest vertex, mutually).
/// A loop left unrelated ends (or starts) between the keys.
std::vector<LoopPair> pair_loops(const std::vector<Contour>& lower, const std::vector<Contour>& upper);

/// The loops one piece of I-mesh connects: a connected component of the pairs.
struct LoopGroup {
    std::vector<int> lower, upper;
};

/// The components of `pairs`, each one of: 1 ↔ 1 (a strip), 1 ↔ 0 or 0 ↔ 1 (a cap), 1 ↔ q
/// (a split) or p ↔ 1 (a join). span: the lower key's index, for messages.
/// \throws InvalidInput for a pair out of range or repeated; Unsupported for a component where
/// loops both split and join (p, q ≥ 2), with the advice to insert a topological key-shape.
std::vector<LoopGroup> group_loops(int lower_count, int upper_count, const std::vector<LoopPair>& pairs, int span);

}  // namespace shapeblend
