#pragma once
/// The variational optimization of the I-mesh (seed 002 §2.1 step 3, §2.3, Appendix A).
#include "contour/contour_imesh.h"

namespace shapeblend {

struct ContourOptimizationReport {
    int free_vertices = 0;   ///< unknowns
    int energy_rows = 0;     ///< |R|
    double ms = 0.0;
};

/// Moves the free vertices (x, y and t) of the I-mesh to the minimum of
///   E(X) = Σ_{v ∈ R} |(U X)_v|²,
/// U the umbrella operator of smooth/interpolator.h (Taubin's local filter that Appendix A
/// smooths with; on sharp edges the crease rows of §2.4.2), R every vertex off the I-mesh's
/// boundary except the pinned apexes, with the key vertices and the apexes held as point
/// constraints (eq. 5). Between two keys R is exactly the free vertices and the minimum is U X = 0
/// there: the fixed point Appendix A's local smoothing converges to (a discrete membrane, whose
/// t stays between the keys); the rows of middle keys' vertices keep the I-mesh smooth across
/// them (the surface term of the 3D interpolator). The coordinates separate, so one factorization
/// solves x, y and t: Eigen's SimplicialLDLT of the graph Laplacian (two keys, no sharp edges),
/// SparseLU of U_ff (two keys with crease rows), or SimplicialLDLT of the normal equations.
/// \throws Error if the system is singular (a free vertex without an energy row).
void optimize_imesh(ContourIMesh& mesh, ContourOptimizationReport* report = nullptr);

}  // namespace shapeblend
