#pragma once
/// The initial triangular I-mesh between consecutive key contours (seed 002 §2.1 step 1).
///
/// Per span (keys k, k+1) and per group of related loops (loop_pairing.h):
/// - 1 ↔ 1, a strip: the two loops are connected from their closest pair of vertices (Shinagawa
///   et al.'s closest-vertex pairing) on, walking both by normalized arc length and adding the
///   triangle whose next vertex comes first, so every vertex connects to the other loop.
/// - 1 ↔ 0 (or 0 ↔ 1), a cap: the loop closes off at an apex above its area centroid, halfway
///   between the keys, a fan; the apex is a point constraint (eq. 5) so the loop shrinks to it.
/// - 1 ↔ q (a split; p ↔ 1, a join, is the same mirrored in t), the branching I-mesh: the q loops
///   are joined into one composite loop by bridges along a minimum spanning tree of their closest
///   vertex pairs (u, v). Each bridge is an arch u → r_1 … r_s → v whose inner vertices lie on the
///   chord at the span's middle t; the composite walks every loop once and each arch twice (there
///   and back, an Euler tour), and the single loop is stitched to it as a strip. The two passes of
///   an arch are the same vertices, so the strip closes around each arch into a saddle: slices
///   below the arch's middle t cross one loop, slices above cross the q loops.
/// All vertices of the keys are fixed (key_of), everything else is free for the optimization.
#include <vector>

#include "contour/contour_imesh.h"
#include "contour/contour_set.h"
#include "contour/loop_pairing.h"

namespace shapeblend {

/// keys: checked and oriented by orient_by_nesting; key_times: one per key, ascending;
/// groups: per span (#keys − 1) its loop groups. Sharp key vertices (§2.4.2) mark the rung to their
/// nearest neighbour on each adjacent span as a sharp edge.
/// \throws Unsupported when a span's I-mesh would not be a manifold (loops with very few vertices
/// against a composite loop); the message asks for more vertices or a key-shape in between.
ContourIMesh initial_imesh(const std::vector<ContourKey>& keys, const std::vector<double>& key_times,
                           const std::vector<std::vector<LoopGroup>>& groups);

}  // namespace shapeblend
