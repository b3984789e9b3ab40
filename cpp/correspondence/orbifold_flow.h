#pragma once
/// Aligning the features beyond the four cones: a group-equivariant Gaussian RBF flow in the orbifold plane
/// that moves chosen vertices of a layout onto target points while every triangle stays counter-clockwise
/// (exact predicates after every step), then snaps them exactly onto their targets.
///
/// The displacement field (one step): d(x) = Σ_i Σ_{g∈G} K(|x − g a_i|) R_g c_i, K(r) = exp(−r²/2σ²), R_g = ±I the
/// linear part of g (orbifold_group.h), so d(g x) = R_g d(x) for every g: the field is a vector field on the
/// orbifold itself, the cones (fixed points of rotations) do not move, and the two sides of the cut move alike.
/// The coefficients c_i interpolate the wanted step at the feature points a_i exactly ((K + λI) c = u, λ = 1e-9:
/// with 1e-3 crowded regions never reached their targets). A step is a fraction of the straight way to the targets,
/// adapted: halved when a triangle would invert (the step is then rejected), grown by 1.5 after a success. Slivers of
/// the input (height/length ~1e-6) invert under any smooth non-affine step; their free vertices are first moved into
/// the kernel of their one-ring (exact check), and only when that fails is the step rejected.
#include <span>
#include <vector>

#include "correspondence/orbifold_tutte.h"

namespace shapeblend {

struct FlowOptions {
    double sigma = 0.1;             ///< kernel width in orbifold units (the square's side is 1)
    double regularization = 1e-9;   ///< λ of the interpolation system
    double first_fraction = 0.1;    ///< first step: this fraction of the way
    double max_fraction = 0.25;     ///< largest step
    double min_fraction = 1e-6;     ///< the flow stops (stalls) when a step this small still inverts a triangle
    int max_steps = 400;            ///< accepted + rejected steps
};

struct FlowReport {
    double progress = 1.0;          ///< fraction of the way reached (1: every feature reached its target)
    int steps = 0;                  ///< accepted steps
    int rejected_steps = 0;         ///< steps halved because a triangle would have inverted
    int snapped = 0;                ///< features placed exactly onto their targets at the end
    int repaired_vertices = 0;      ///< vertices of steps' inverted triangles moved into their ring's kernel instead
    std::vector<double> residual;   ///< #F: planar distance of each feature from its target at the end
    double ms = 0.0;
};

/// Moves `features` (vertex ids of the embedding, not cones, distinct) of `embedding` towards `targets`
/// (#F×2, in the frame of `embedding.positions`, the nearest group images of the wanted points) by the flow
/// above; `embedding.positions` is updated, its `check` recomputed. The layout never gains an inverted triangle:
/// when the flow stalls, the report says how far it got.
FlowReport orbifold_flow(OrbifoldEmbedding& embedding, std::span<const int> features, const RowMatrixX2d& targets,
                         const FlowOptions& options = {});

}  // namespace shapeblend
