#pragma once
/// The I-mesh of seed 002 (§2.2–§2.3) over a shared surface: the surface × L layers along the
/// blending axis t, its positions the minimizer of a smoothness energy with the key shapes as
/// hard point constraints (eq. 5), plus the linear constraints of the controls (§2.4; eq. 6–7
/// sampled at the layers). Solved directly instead of by Appendix A's local filtering: the energy
/// separates into t-modes (a generalized eigenproblem of the L×L blending-axis operator, Eigen),
/// each an SPD system of the surface operator solved by Eigen's conjugate gradients.
#include <vector>

#include <Eigen/SparseCore>

#include "core/types.h"

namespace shapeblend {

using SparseMatrix = Eigen::SparseMatrix<double>;

/// The umbrella operator of the shared surface (Taubin's local filter, which Appendix A uses):
/// row v = x_v − mean of its neighbours; with source sharpness flags (§2.4.2) the rule changes as
/// subdivision crease rules do: a vertex on exactly two sharp edges averages only its two crease
/// neighbours, a vertex on one or on three or more sharp edges (a corner) has no row (stays as the
/// keys make it). triangles: #T×3; sharp_edges: pairs (a, b) of shared vertices; ignored_edges: pairs
/// left out of the rings (the 2D I-mesh's quad diagonals, so its quads average their 4 neighbours). #V×#V.
SparseMatrix umbrella_operator(int vertex_count, const RowMatrixX3i& triangles,
                               const std::vector<std::array<int, 2>>& sharp_edges = {},
                               const std::vector<std::array<int, 2>>& ignored_edges = {});

/// The blending-axis layers: L values t_0 = 0 < … < t_{L−1} = 1, evenly spaced except that every
/// key value lands on a layer (the nearest one is moved onto it).
struct Layers {
    std::vector<double> t;        ///< L
    std::vector<int> key_layer;   ///< per key: its layer
};
/// key_t: ascending, first 0 and last 1. \throws InvalidInput when two keys would share a layer.
Layers make_layers(const std::vector<double>& key_t, int layer_count);

/// A linear constraint on one free layer: c·X = target (eq. 5, c = (vertices, weights) a point's
/// barycentric basis values), or c·X = c·X₀ + target with `displacement` (X₀: the I-mesh without
/// constraints). Its force acts through the basis f = (force_vertices, force_weights), c when empty:
/// X = X₀ + A⁻¹ Fᵀ α. With f = c that is the exact constrained minimum (Lagrange multipliers); with
/// f a broad kernel the point still lands exactly but drags a region of that size along, the effect
/// of attaching the constraint at a coarse level (§2.3.2).
struct LayerConstraint {
    int layer = -1;
    std::vector<int> vertices;
    std::vector<double> weights;
    Vector3 target = Vector3::Zero();
    bool displacement = false;
    std::vector<int> force_vertices;
    std::vector<double> force_weights;
};

struct InterpolatorOptions {
    /// λ of E = Σ_v ∫ |∂²x/∂t²|² dt + λ Σ_layers ∫ Σ_v |(U x)_v|² dt (U: umbrella_operator): how much the
    /// in-betweens are smoothed over the surface against how straight the trajectories stay.
    double surface_smoothness = 200.0;
    double tolerance = 1e-10;      ///< relative residual of every conjugate-gradient solve
    int max_iterations = 2000;     ///< per solve
};

/// \throws InvalidInput for a negative or non-finite surface_smoothness, a bad tolerance or limit.
void check_interpolator_options(const InterpolatorOptions& options);

struct InterpolatorReport {
    int free_layers = 0, constraints = 0;
    int iterations = 0;            ///< conjugate-gradient iterations, summed over modes and columns
    double ms_modes = 0, ms_solve = 0, ms_constraints = 0;
};

/// The I-mesh: positions of every layer.
struct IMesh {
    Layers layers;
    std::vector<RowMatrixX3d> X;   ///< L × (#V×3)
};

/// Minimizes the energy of InterpolatorOptions with layer key_layer[k] fixed to keys[k] (#V×3 each),
/// then meets the constraints exactly (each constraint costs one solve per mode).
/// U: umbrella_operator. \throws InvalidInput for a constraint on a key layer or out of range.
IMesh solve_imesh(const SparseMatrix& U, const Layers& layers, const std::vector<RowMatrixX3d>& keys,
                  const std::vector<LayerConstraint>& constraints, const InterpolatorOptions& options,
                  InterpolatorReport* report = nullptr);

/// Seed 002 eq. 9's warp: P(x̂, t) = Σ B_a(x̂) B_b(ŷ) B_c(ẑ) P_abc(t), cubic Bernstein in the
/// normalized coordinates, each P_abc(t) the cardinal (Catmull-Rom) spline through its values at
/// t = 0, 1/3, 2/3, 1. control: 4·4·4·4 values, index ((a·4 + b)·4 + c)·4 + m; empty = no warp.
struct Warp {
    std::vector<double> control;
    /// The uniform warp P = t, and the preset sweeping along `axis` (0, 1, 2): the low end of the
    /// axis runs ahead by up to strength/3 in t, the high end behind (−1 < strength < 1; negative:
    /// the high end leads).
    static Warp uniform();
    static Warp sweep(int axis, double strength);
};
/// \throws InvalidInput unless control has 256 finite values with P_abc(0) = 0 and P_abc(1) = 1.
void check_warp(const Warp& warp);

/// Progress of every vertex at slice T (§2.2 step 4 after the §2.4.4 warp): the t where its warped
/// trajectory meets T, the first such t (T itself without a warp). normalized: #V×3 in [0, 1]³.
std::vector<double> vertex_progress(const Warp& warp, const RowMatrixX3d& normalized, double T);

/// Linear weights of the layers at t per vertex (the slice of the I-mesh's t-edges): positions
/// (1 − u) X_l + u X_{l+1}. Writes #V×3.
void slice(const IMesh& mesh, const std::vector<double>& progress, RowMatrixX3d& out);

}  // namespace shapeblend
