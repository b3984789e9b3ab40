#pragma once
/// Closing the open parts of a triangle mesh before spherical parameterization (seed 000 §5.2:
/// "open parts (boundary loops) are closed with CGAL hole filling before parameterization").
/// CGAL's Polygon_mesh_processing::triangulate_hole: minimum-weight triangulation of each
/// boundary loop (Liepa 2003, "Filling holes in meshes"), optionally refined.
#include "core/types.h"

namespace shapeblend {

/// Options of close_holes. The default adds no vertex: the fill only connects boundary vertices.
struct HoleFillingOptions {
    bool refine = false;  ///< also refine each fill (CGAL triangulate_and_refine_hole: new interior
                          ///< vertices at the density of the hole's boundary; no fairing)
};

/// Result of close_holes: the input vertices and triangles, plus the triangles (and, with
/// refinement, vertices) that close every boundary loop.
struct ClosedMesh {
    RowMatrixX3d vertices;     ///< #V'×3: the input's #V vertices first, in order, then added ones
    RowMatrixX3i triangles;    ///< #T'×3: the input's #T triangles first, in order, then the fill
    int input_vertices = 0;    ///< #V
    int input_triangles = 0;   ///< #T
    int holes = 0;             ///< boundary loops closed
};

/// Closes every boundary loop of an oriented, edge-manifold triangle mesh with CGAL's
/// Polygon_mesh_processing::triangulate_hole (minimum-weight triangulation, Liepa 2003).
/// The input's triangles keep their orientation (and their rows, exactly); fill triangles are
/// oriented consistently with them and appended after them, loop by loop. A closed mesh comes
/// back unchanged (holes = 0). Vertices no triangle uses are kept as they are.
/// V: #V×3 float64, T: #T×3 int32 vertex indices. Deterministic.
/// \throws InvalidInput for bad values: no triangles, indices out of range, a triangle repeating a
///         vertex, NaN or infinite coordinates.
/// \throws Unsupported for a non-manifold edge (three or more triangles), inconsistent orientation
///         (an edge used twice in the same direction), a non-manifold vertex (two fans touching at
///         one vertex), or a hole CGAL cannot fill (the message names the loop, its length and a
///         vertex on it).
ClosedMesh close_holes(const RowMatrixX3d& V, const RowMatrixX3i& T, const HoleFillingOptions& options = {});

}  // namespace shapeblend
