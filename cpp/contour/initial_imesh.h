#pragma once
/// The initial triangular I-mesh between consecutive key contours (seed 002 §2.1 step 1).
///
/// Per span (keys k, k+1) and per group of related loops (loop_pairing.h):
/// - 1 ↔ 1, a strip: the two loops are connected from their closest pair of vertices (Shinagawa
///   et al.'s closest-vertex pairing) on, rung by rung at common normalized arc length: each loop
///   gets vertices at the other's parameters, so every piece between two rungs is a quad of two
///   triangles with its diagonal flagged (ContourIMesh::diagonal), and a slice is the polyline of the
///   rung points (1 − s) A(u) + s B(u). Earlier quads on a refined loop are split along, so a middle
///   key's loop stays one to one with both spans (no fans, which the optimization shears).
/// - 1 ↔ 0 (or 0 ↔ 1), a cap: the loop closes off halfway between the keys, a strip to a ring (the
///   loop shrunk about its area centroid) and a flat fan in the ring; every cap vertex keeps its t
///   (the optimization moves x, y only), so the loop shrinks to a point at the span's middle.
/// - 1 ↔ q (a split; p ↔ 1, a join, is the same mirrored in t), the branching I-mesh: each of the
///   q loops is stitched to a copy of itself at the span's middle t_m (a plain strip above t_m),
///   and the q copies are joined into one composite loop by bridges along a minimum spanning tree
///   of their closest vertex pairs (u, v). Each bridge is a chain u → r_1 … r_s → v of new vertices
///   on the chord at t_m; the composite walks every copy once and each bridge twice (there and
///   back, an Euler tour), and the single loop is stitched to it as a strip below t_m (by arc
///   length with the bridges counting zero, so the loop's arc spreads over the copies only). The two passes
///   of a bridge are the same vertices, so the strip closes around each bridge into a saddle at t_m:
///   slices below t_m are one loop, pinched along the bridges as t → t_m, slices at and above t_m are
///   q loops. Every triangle spans at most two levels of t, so its slices stay simple.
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
