#pragma once
/// The variational optimization of the I-mesh (seed 002 §2.1 step 3, §2.3, Appendix A).
#include "contour/contour_imesh.h"

namespace shapeblend {

struct ContourOptimizationReport {
    int free_vertices = 0;   ///< unknowns
    int energy_rows = 0;     ///< |R|
    double ms = 0.0;
};

/// Moves the vertices of the I-mesh that are not on a key to the minimum of
///   E(X) = Σ_{v ∈ R} |(U X)_v|²,
/// U the umbrella operator of smooth/interpolator.h (Taubin's local filter that Appendix A
/// smooths with; on sharp edges the crease rows of §2.4.2), R every vertex off the I-mesh's
/// boundary, with the key vertices held as point constraints (eq. 5). Vertices flagged t_fixed (a
/// branch's level, caps) move in x, y only, so loops split and close off halfway between their
/// keys instead of where the membrane would flatten them; t is solved on the rows of its unknowns
/// only (discrete-harmonic, so it stays between the levels that hold it). Between two keys R is exactly the free
/// vertices and the minimum is U X = 0 there: the fixed point Appendix A's local smoothing
/// converges to (a discrete membrane); the rows of middle keys' vertices keep the I-mesh smooth
/// across them (the surface term of the 3D interpolator). The coordinates separate: one
/// factorization per set of unknowns (x, y, t together when no vertex is t_fixed): Eigen's
/// SimplicialLDLT of the graph Laplacian (two keys, no sharp edges), SparseLU of U_ff (two keys with
/// crease rows), or SimplicialLDLT of the normal equations.
/// \throws Error if the system is singular (a free vertex without an energy row).
void optimize_imesh(ContourIMesh& mesh, ContourOptimizationReport* report = nullptr);

}  // namespace shapeblend
