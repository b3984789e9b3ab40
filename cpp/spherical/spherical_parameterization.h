#pragma once
/// Foldover-free spherical parameterization of a closed genus-0 triangle mesh (seed 000
/// §5.2.2, eq. 8–9), made safe with a coarse-to-fine embedding (../shared/NOTES.md,
/// "Spherical parameterization: what was measured"; Praun & Hoppe 2003 is the published form).
#include <optional>

#include "core/types.h"

namespace shapeblend {

/// Options of spherical_parameterization. Defaults: the paper's 50 relaxation sweeps; the
/// coarse-to-fine numbers are the ones NOTES.md recommends; the smoothing ones were measured on
/// ../shared/data/organic (area_floor 0: min det 4e-8 on man, 0.3: 1.5e-5, 1: 2e-5 with less area fidelity,
/// with 20 final sweeps).
struct SphericalOptions {
    int relaxation_sweeps = 50;    ///< sweeps of eq. 8–9 (uniform weights 1/|i*|, re-normalized; paper: 50) of the
                                   ///< paper path (and of coarse to fine with final_uniform_relaxation)
    bool try_paper_first = true;   ///< return the paper's own centre projection + relaxation when it is fold-free
    /// Centre of the paper's projection: this point when it is inside the mesh, else the interior
    /// point closest to it (projection_centre). Unset: the vertex centroid, and the paper's path is
    /// skipped when that lies outside.
    std::optional<Vector3> centre;
    int coarse_vertices = 1500;    ///< simplification target of the coarse mesh (NOTES.md: 1–3 k)
    double level_growth = 1.5;     ///< vertex-count ratio between two refinement levels (NOTES.md: 1.25–2)
    int level_sweeps = 4;          ///< safe smoothing sweeps after each refinement level
    bool area_weighted_levels = true;  ///< level sweeps are area-equalizing (else uniform eq. 8–9 moves)
    int final_area_sweeps = 10;    ///< safe area-equalizing sweeps on the full mesh at the end (measured on man:
                                   ///< 20 sweeps min det 1.5e-5 in 0.44 s, 10: 1.2e-5 in 0.26 s, 5: 2.8e-7)
    double area_floor = 0.3;       ///< target area of a face = its 3D area + area_floor × the mean face area
    bool final_uniform_relaxation = false;  ///< coarse-to-fine: also run `relaxation_sweeps` safe uniform sweeps
                                            ///< at the end, before the area sweeps (off: they shrink limbs)
    int centring_iterations = 100; ///< Möbius centring steps on the coarse embedding (each re-checked exactly)
    double min_coarse_orientation = 1e-9;  ///< thinnest det[a,b,c] accepted from the coarse Tutte embedding
};

/// Wall-clock times of the stages, in milliseconds.
struct SphericalTimings {
    double validate_ms = 0, paper_ms = 0, simplify_ms = 0, embed_ms = 0, refine_ms = 0, relax_ms = 0,
           check_ms = 0, total_ms = 0;
};

/// Validity of a spherical embedding of triangles T.
struct SphericalCheck {
    int inverted_triangles = 0;    ///< triangles with det[a,b,c] <= 0 (CGAL exact orientation predicate)
    double min_orientation = 0;    ///< smallest det[a,b,c] (double)
    double total_area = 0;         ///< sum of the spherical triangles' signed areas: 4π for a valid embedding
};

/// A spherical embedding: one unit vector per input vertex.
struct SphericalEmbedding {
    RowMatrixX3d positions;        ///< #V×3, unit vectors, same order as the input vertices
    int inverted_triangles = 0;    ///< 0 on success (reported, never hidden)
    double min_orientation = 0;    ///< smallest det[a,b,c] over the triangles
    double total_area = 0;         ///< 4π when the embedding covers the sphere once
    bool paper_method = false;     ///< true when the paper's centre projection + relaxation alone was fold-free
    int coarse_vertex_count = 0;   ///< vertices of the coarse mesh (0 with the paper's method)
    bool coarse_tutte = false;     ///< coarse mesh embedded by Tutte (else: simplified to a tetrahedron)
    int levels = 0;                ///< refinement levels
    int fallback_placements = 0;   ///< re-inserted vertices placed in the wedge next to the vertex they split from
    int repaired_placements = 0;   ///< re-inserted vertices whose kernel was numerically empty (then repaired locally)
    SphericalTimings timings;
};

/// Throws Unsupported unless T is a closed, edge- and vertex-manifold, consistently oriented,
/// connected triangle mesh of genus 0 (V − E + F = 2) using every vertex; InvalidInput for bad
/// values (indices out of range, NaN).
/// V: #V×3 float64, T: #T×3 int32 vertex indices.
void check_closed_genus0(const RowMatrixX3d& V, const RowMatrixX3i& T);

/// Exact orientation test of every triangle of the embedding S (#V×3 unit vectors) and the total
/// spherical area (Van Oosterom–Strackee per triangle).
SphericalCheck check_spherical_embedding(const RowMatrixX3d& S, const RowMatrixX3i& T);

/// Spherical parameterization of a closed genus-0 triangle mesh (seed 000 §5.2.2).
/// 1. (try_paper_first) the paper: centre projection around `centre` (see SphericalOptions), then
///    `relaxation_sweeps` Jacobi sweeps of eq. 9, v_i ← normalize(v_i + Σ_j w_ij (v_j − v_i)), w_ij = 1/|i*| (eq. 8); returned only if no
///    triangle is inverted and the area is 4π.
/// 2. otherwise coarse-to-fine: half-edge collapses with the link condition (OpenMesh
///    is_collapse_ok, shortest edge first) down to a tetrahedron, remembering the state at
///    `coarse_vertices`. That coarse mesh is embedded by uniform Tutte with its highest-degree vertex
///    at the north pole (SimplicialLDLT, inverse stereographic, Möbius centring) and kept only if
///    every triangle is positive and det >= min_coarse_orientation; else the hierarchy starts from a
///    regular tetrahedron. The collapses are undone one by one, each vertex placed inside the
///    spherical kernel of its one-ring (exact predicates), else just inside the wedge next to the
///    vertex it split from, else (kernel numerically empty) repaired by safe moves of its one-ring;
///    `level_sweeps` safe area-equalizing sweeps after each level (×level_growth vertices) and
///    `final_area_sweeps` on the full mesh at the end. An area-equalizing move of v minimizes
///    Σ_f c_f² / det_f(v) over its one-ring (det_f is linear in v: a damped Newton step in the tangent
///    plane), whose minimum makes the ring's spherical areas proportional to the target areas c_f =
///    3D area + area_floor × mean; every move is re-checked exactly (halved, then rejected), so a valid
///    state stays valid. The paper's uniform eq. 8–9 sweeps (`relaxation_sweeps`) are what the paper
///    path runs; after coarse to fine they run only with final_uniform_relaxation, because they shrink
///    long limbs geometrically (measured on man, 20 final sweeps: min det 1.5e-5 without them, 9e-8 with them; the
///    former all-uniform pipeline, uniform level and final sweeps, ended at ~1e-17 on camel and man).
///    Should the final check fail (a local repair around a numerically empty kernel can leave a
///    double cover), coarse to fine runs again with twice the sweeps (at most twice).
/// V: #V×3 float64; T: #T×3 int32 (a RowMatrixX3i, so numpy arrays map without copies),
/// consistently oriented either way. Deterministic (no randomness, fixed orders).
/// The result always passes the exact check or reports its inverted count; on the organic models
/// (up to man, 17 k vertices) the thinnest det[a,b,c] is >= 1e-5, safe for constructions in double.
/// \throws Unsupported for open, non-manifold or non-genus-0 meshes (see check_closed_genus0).
SphericalEmbedding spherical_parameterization(const RowMatrixX3d& V, const RowMatrixX3i& T,
                                              const SphericalOptions& options = {});

}  // namespace shapeblend
