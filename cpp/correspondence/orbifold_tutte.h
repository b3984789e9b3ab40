#pragma once
/// Euclidean orbifold Tutte embedding of type (2,2,2,2) (Aigerman & Lipman 2015, "Orbifold Tutte embeddings",
/// ACM TOG 34(6)): a closed genus-0 surface with four cone vertices is cut along a path c1 → c2 → c3 → c4 into a
/// disk and mapped to the plane by one sparse linear solve such that every vertex is the weighted average of its
/// neighbours as seen through the orbifold's group (§4, eq. 4–6), the cones fixed at (0,0), (1,0), (1,1), (0,1)
/// and the two sides of each cut segment related by a group element (orbifold_group.h). With positive weights
/// (mean-value, Floater 2003, here symmetrized by default) the result is a bijection onto the orbifold (§5,
/// Theorem 1): no triangle inverted and the layout's area is exactly that of a fundamental domain, 2.
#include <array>
#include <vector>

#include "correspondence/corner_table.h"
#include "correspondence/orbifold_group.h"

namespace shapeblend {

/// Weights of the embedding's convex combinations.
enum class TutteWeights {
    MeanValue,  ///< w_ij = (tan(α_ij/2) + tan(β_ij/2)) / |v_i − v_j| (Floater 2003): positive, near-conformal, not
                ///< symmetric: a general sparse LU (Eigen SparseLU, COLAMD)
    SymmetricMeanValue,  ///< (w_ij + w_ji) / 2 of the mean-value weights: positive and symmetric, so −A is symmetric
                         ///< positive definite and a sparse Cholesky factorization (Eigen SimplicialLDLT, AMD) solves
                         ///< it in 2–2.5× less time than the LU (man, blob/box 25 k); the draped in-betweens of
                         ///< CGAL's organic pairs intersect themselves as often (±1 point either way)
    Uniform,    ///< w_ij = 1 (Tutte 1963): positive, ignores the geometry (Cholesky)
};

struct OrbifoldOptions {
    TutteWeights weights = TutteWeights::SymmetricMeanValue;
};

/// Stage times (milliseconds).
struct OrbifoldTimings {
    double cut_ms = 0, assemble_ms = 0, factor_ms = 0, solve_ms = 0, check_ms = 0, total_ms = 0;
};

/// Validity of a layout: exact orientation of every triangle and its area.
struct LayoutCheck {
    int inverted_triangles = 0;   ///< triangles whose corners are not strictly counter-clockwise (CGAL exact predicate)
    double min_area = 0.0;        ///< smallest signed triangle area (double)
    double total_area = 0.0;      ///< sum of the signed areas: 2 for a bijective embedding
};

/// A surface laid out on the (2,2,2,2) orbifold.
struct OrbifoldEmbedding {
    RowMatrixX3i triangles;       ///< #T×3, the layout's triangles (the input's, rows 1 and 2 swapped when the input was
                                  ///< oriented inwards, so that every layout triangle is counter-clockwise)
    bool flipped = false;         ///< the input was oriented inwards (corner k of the input = corner flip(k) here)
    CornerTable topology;         ///< of `triangles`
    RowMatrixX2d positions;       ///< #V×2: each vertex in the disk's frame (the left side of the cut)
    std::vector<OrbifoldTransform> corner_transform;  ///< #3T: corner c lies at corner_transform[c](positions[v])
    std::vector<OrbifoldTransform> edge_transition;   ///< #3T: the frame change from corner c's triangle to the triangle
                                                      ///< across c's edge (the identity except on the cut)
    std::array<int, 4> cones{};   ///< cone vertices c1..c4, at orbifold_cone(0..3)
    std::vector<int> cut;         ///< the cut path's vertices, c1 first, c4 last
    std::array<int, 4> cone_on_cut{};  ///< index of each cone in `cut`
    LayoutCheck check;
    OrbifoldTimings timings;

    int vertex(int corner) const { return triangles(corner / 3, corner % 3); }
    /// Where corner c (= 3 t + k) lies in its triangle's frame.
    Point2 corner_position(int corner) const {
        return corner_transform[static_cast<std::size_t>(corner)].apply(positions.row(vertex(corner)).transpose());
    }
    /// Per-corner layout: #T×6 (x0, y0, x1, y1, x2, y2) in the layout's corner order.
    Eigen::Matrix<double, Eigen::Dynamic, 6, Eigen::RowMajor> layout() const;
};

/// The cut c1 → c2 → c3 → c4 along mesh edges: each leg a shortest edge path (Dijkstra) that avoids the earlier
/// legs and the other cones, so the path is simple and the surface cut along it is a disk.
/// \throws Unsupported when a leg cannot be routed (the earlier legs wall the next cone off).
std::vector<int> orbifold_cut(const EdgeGraph& graph, const std::array<int, 4>& cones);

/// Exact orientation (CGAL Exact_predicates_inexact_constructions_kernel::Orientation_2) of every triangle
/// of the layout, its smallest and total area.
LayoutCheck check_layout(const OrbifoldEmbedding& embedding);

/// The (2,2,2,2) orbifold Tutte embedding of a closed genus-0 triangle mesh with the four given cone vertices.
/// V: #V×3, T: #T×3 (either orientation; the layout is counter-clockwise for the outward orientation).
/// The linear system (§4): for every vertex i that is not a cone, Σ_j w_ij (g_j(x_j) − g_i(x_i)) = 0 in the frame of
/// i's copy, where g is the group element of each corner (the identity off the cut, the cut segment's transform on its
/// right side); the x and y coordinates decouple (the group's linear parts are ±I), so one sparse factorization
/// (TutteWeights says which) solves both. The result's `check` reports the exact orientation test.
/// \throws Unsupported for a mesh that is not closed genus 0 (require_closed_genus0), repeated cones, or a cut that
/// cannot be routed; InvalidInput for cone ids out of range.
OrbifoldEmbedding orbifold_tutte_embedding(const RowMatrixX3d& V, const RowMatrixX3i& T, const std::array<int, 4>& cones,
                                           const OrbifoldOptions& options = {});

/// The same on a validated mesh (T oriented outwards, `graph` its edge graph), for callers that embed a surface with
/// several cone sets.
OrbifoldEmbedding orbifold_tutte_embedding(const RowMatrixX3d& V, const RowMatrixX3i& T_outward, bool flipped,
                                           const CornerTable& topology, const EdgeGraph& graph,
                                           const std::array<int, 4>& cones, const OrbifoldOptions& options = {});

}  // namespace shapeblend
