#pragma once
/// Mesh combination of two spherical embeddings (seed 000 §5.2.2–§5.2.3): the overlay M_c of two
/// fold-free spherical triangulations A and B, with every vertex of M_c located in A and in B by
/// barycentric coordinates (what the blend needs for V_c-o and V_c-r). Walk-based, as measured in
/// ../shared/NOTES.md ("Spherical overlay (mesh combination)").
#include <array>
#include <cstdint>
#include <vector>

#include "core/types.h"

namespace shapeblend {

/// Options of spherical_overlay.
struct OverlayOptions {
    /// When an exact predicate meets a coincidence (a B vertex on an A edge or vertex, collinear
    /// arcs), B is rotated by a deterministic pseudo-random small rotation and the overlay redone.
    int max_rotation_attempts = 8;
    double rotation_angle = 1e-3;   ///< radians of the first rotation (doubled at each further attempt)
    std::uint64_t seed = 0x5eed;    ///< seed of the rotation axes
};

/// Where an M_c vertex lies in one input mesh.
struct OverlayLocation {
    enum Kind : std::int8_t { Vertex = 0, Edge = 1, Face = 2 };
    Kind kind = Face;
    int triangle = -1;                       ///< a triangle of that mesh containing the point
    std::array<double, 3> bary{0, 0, 0};     ///< weights of T(triangle, 0..2); sum 1; zeros off the edge/vertex
};

/// Σ_k bary_k X_{T(triangle, k)}: the point of a location on the mesh with vertex positions X
/// (#v×3) and triangles T (barycentric reconstruction; normalize it for the point on the sphere).
Vector3 location_point(const OverlayLocation& at, const RowMatrixX3i& T, const RowMatrixX3d& X);
/// location_point of every location: #locations×3.
RowMatrixX3d location_points(const std::vector<OverlayLocation>& at, const RowMatrixX3i& T, const RowMatrixX3d& X);
/// The location's weights on the corners of triangle t of T instead of its own triangle's: weights of
/// T(t, 0..2). \throws Error if a vertex with a non-zero weight is no corner of t (an inconsistent overlay).
std::array<double, 3> weights_in_triangle(const OverlayLocation& at, const RowMatrixX3i& T, int t);

/// The combined mesh M_c.
struct SphericalOverlay {
    RowMatrixX3d positions;                  ///< #Vc×3 unit vectors: A's vertices, then B's (rotated if `rotated`), then crossings
    RowMatrixX3i triangles;                  ///< #Tc×3, counter-clockwise seen from outside (det > 0)
    std::vector<OverlayLocation> in_a;       ///< #Vc: location in A (reconstruct: normalize(Σ bary_k · A_k))
    std::vector<OverlayLocation> in_b;       ///< #Vc: location in B (with B's input positions, rotation undone)
    std::vector<int> triangle_in_a;          ///< #Tc: the A triangle containing each M_c triangle
    std::vector<int> triangle_in_b;          ///< #Tc: the B triangle containing each M_c triangle
    int a_vertices = 0, b_vertices = 0, crossings = 0;  ///< #Vc = a_vertices + b_vertices + crossings
    int cells = 0;                           ///< faces of the overlay before triangulation
    int overlay_edges = 0;                   ///< edges of the overlay before triangulation
    bool rotated = false;                    ///< B was rotated to escape a degeneracy
    Matrix3 rotation = Matrix3::Identity();  ///< rotation applied to B (positions rows of B = rotation · B_k)
    int inverted_triangles = 0;              ///< M_c triangles with det <= 0 on the rounded crossings (exact check; 0 expected,
                                             ///< reported, never hidden: a very thin cell could flip)
    int attempts = 1;                        ///< overlays tried (1 = no degeneracy)
    double total_ms = 0;
};

/// Overlay of two spherical triangle meshes. A: Va (#Va×3 unit vectors) with Ta (#Ta×3), B likewise;
/// each must be a closed, consistently counter-clockwise, fold-free embedding covering the sphere
/// once (every triangle det > 0, e.g. spherical_parameterization output). All combinatorial
/// decisions are CGAL EPICK exact orientation predicates on input points (sign det[a,b,c]);
/// crossings are constructed in double. Cells (intersections of an A and a B triangle: convex,
/// ≤ 6 sides) are fan-triangulated.
/// \throws InvalidInput for bad shapes, indices, open or non-manifold meshes, unreferenced vertices
/// or inverted triangles; Error if the degeneracy escape fails `max_rotation_attempts` times.
SphericalOverlay spherical_overlay(const RowMatrixX3d& Va, const RowMatrixX3i& Ta, const RowMatrixX3d& Vb,
                                   const RowMatrixX3i& Tb, const OverlayOptions& options = {});

}  // namespace shapeblend
