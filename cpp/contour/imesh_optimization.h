#pragma once
/// The variational optimization of the I-mesh (seed 002 §2.1 step 3, §2.3, Appendix A).
#include <vector>

#include "contour/contour_imesh.h"

namespace shapeblend {

/// A transiently exaggerated shape (seed 002 §2.4.3, Figs. 12–13): the in-between at blend value t is
/// pulled by `offset` where it passes nearest to `point` (the I-mesh vertex closest to (point, t)),
/// a point constraint attached at resolution `level`: the constraint's force is spread over a hat of
/// radius 2^−level times the I-mesh's extent about that vertex (in x, y and t scaled to the extent),
/// the support of a level-`level` basis function, so a coarse level drags a wide part of the I-mesh
/// along (Fig. 12d, a global deformation) and a fine one only the point's neighbourhood (Fig. 12f).
/// The pulled vertex lands exactly on its target; the keys stay fixed, so the exaggeration is
/// transient: it grows from the keys towards t and back.
struct ContourPull {
    double t = 0.5;
    Eigen::Vector2d point = Eigen::Vector2d::Zero();
    Eigen::Vector2d offset = Eigen::Vector2d::Zero();
    int level = 1;  ///< 0 (global) … 5 (local); Figs. 12–13 show levels 1, 2 and 3
};

struct ContourOptimizationReport {
    int free_vertices = 0;   ///< unknowns
    int energy_rows = 0;     ///< |R|
    double ms = 0.0;
};

/// Moves the vertices of the I-mesh that are not on a key to the minimum of
///   E(X) = Σ_{v ∈ R} |(U X)_v|²,
/// U the umbrella operator of smooth/interpolator.h (Taubin's local filter that Appendix A
/// smooths with; on sharp edges the crease rows of §2.4.2), R every vertex off the I-mesh's
/// boundary, with the key vertices held as point constraints (eq. 5); the quads' diagonals
/// (ContourIMesh::diagonal) are no neighbours in U. A cap (vertices whose triangles are all in_cap)
/// stays as built, the loop shrinking about its centroid. Vertices flagged t_fixed (a branch's level)
/// move in x, y only, so loops split and close off halfway between their keys instead of where the
/// membrane would flatten them; t is solved on the rows of its unknowns
/// only (discrete-harmonic, so it stays between the levels that hold it). Between two keys R is exactly the free
/// vertices and the minimum is U X = 0 there: the fixed point Appendix A's local smoothing
/// converges to (a discrete membrane); the rows of middle keys' vertices keep the I-mesh smooth
/// across them (the surface term of the 3D interpolator). The coordinates separate: one
/// factorization per set of unknowns (x, y, t together when no vertex is t_fixed): Eigen's
/// SimplicialLDLT of the graph Laplacian (two keys, no sharp edges), SparseLU of U_ff (two keys with
/// crease rows), or SimplicialLDLT of the normal equations.
/// pulls (§2.4.3): with them the minimum is taken under the pulls' point constraints, each one's
/// Lagrange force through its hat (X = X₀ + (U_fᵀU_f)⁻¹ Hᵀ α, α such that every pulled vertex
/// moves by its offset in x, y; the 3D interpolator's LayerConstraint force basis).
/// \throws Error if the system is singular (a free vertex without an energy row); InvalidInput for a
/// pull with t outside (0, 1), a level outside 0–5, a non-finite value, or two pulls on one vertex.
void optimize_imesh(ContourIMesh& mesh, ContourOptimizationReport* report = nullptr,
                    const std::vector<ContourPull>& pulls = {});

}  // namespace shapeblend
