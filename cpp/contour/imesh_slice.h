#pragma once
/// Shape extraction (seed 002 §2.1 step 4): the I-mesh intersected with t = T, or with a warped
/// surface (§2.4.4), chained into closed contours.
#include <vector>

#include "contour/contour_imesh.h"
#include "contour/contour_set.h"

namespace shapeblend {

/// The closed contours where the I-mesh crosses level T: vertex v counts as above when
/// t_v > level_v (level_v = T, or per vertex the t where its warped trajectory meets T: see
/// smooth/interpolator.h vertex_progress); at T ≥ the last key time "above" includes equality,
/// so the slice at every key time is that key's polygon. Crossing points are interpolated
/// linearly along the edges (within 10⁻⁶ of an edge's end: at the end), chained through shared
/// edges, repeated points removed, a chain that touches itself (exactly at a branch's level) split
/// there, loops of fewer than three points (a loop vanishing at its apex) dropped, and the loops
/// oriented by orient_by_nesting. level: empty or #N values.
std::vector<Contour> slice_imesh(const ContourIMesh& mesh, double T, const std::vector<double>& level = {});

}  // namespace shapeblend
