#pragma once
/// The I-mesh of 2D contour blending (seed 002 §2.1): a triangle mesh in (x, y, t) whose slice
/// at t = const is the blended contour set.
#include <array>
#include <cstdint>
#include <vector>

#include "core/types.h"

namespace shapeblend {

struct ContourIMesh {
    RowMatrixX3d vertices;             ///< #N×3: x, y and the blending axis t
    RowMatrixX3i triangles;            ///< #F×3
    /// Per vertex: the key whose contour it lies on (a source vertex or a point of a source edge,
    /// fixed by the optimization as eq. 5's point constraints), or −1.
    std::vector<int> key_of;
    /// Per vertex: its t stays as built (a branch's level t_m, and every vertex of a cap), so the
    /// optimization moves it in x, y only and a loop closes off (or splits) halfway between its keys.
    std::vector<std::uint8_t> t_fixed;
    /// Per triangle: part of a cap (where a loop closes off); subdivision passes it on.
    std::vector<std::uint8_t> in_cap;
    /// Per triangle: its edge (e, e + 1) that is the diagonal of a strip's quad (two triangles between
    /// two rungs), or −1. A slice passes over a diagonal without a point there, so a quad's slice is
    /// the straight segment between its rungs' points, as a bilinear patch's is (initial_imesh.h);
    /// subdivision passes it on to the children's edges along it. Empty: none.
    std::vector<std::int8_t> diagonal;
    /// Sharp edges (§2.4.2): vertex pairs whose chain carries a sharp source corner along t.
    std::vector<std::array<int, 2>> sharp_edges;
    /// The key times t_0 < … < t_{K−1} (t_0 = 0, t_{K−1} = 1).
    std::vector<double> key_times;

    int vertex_count() const { return static_cast<int>(vertices.rows()); }
    bool fixed(int v) const { return key_of[v] >= 0; }
};

}  // namespace shapeblend
