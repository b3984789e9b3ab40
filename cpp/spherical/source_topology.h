#pragma once
/// The spherical blend's source-topology option (issue 13 item 2): the output is the source's own mesh, each matched
/// pair of closed genus-0 parts carried onto the target part through the feature-aligned orbifold cross-
/// parameterization (correspondence/cross_parameterization.h), refined where the source is too coarse to carry it.
#include <array>
#include <vector>

#include "core/progress.h"
#include "core/shape.h"
#include "morph/morph_sequence.h"
#include "correspondence/cross_parameterization.h"
#include "spherical/spherical_blend.h"

namespace shapeblend {

/// A part mesh refined by edge splits, every vertex a point of the original part (its new vertices appended).
struct RefinedPart {
    RowMatrixX3i triangles;               ///< #t'×3 local ids over the part's vertices and then the new ones
    std::vector<int> original;            ///< #t': the part triangle each refined triangle lies in
    std::vector<Eigen::Matrix3d> corners; ///< #t': row k = barycentric weights of corner k in that triangle
    std::vector<SurfacePoint> added;      ///< the new vertices, as points of the part's triangles
    std::vector<SurfacePoint> added_on_target;  ///< the same, as points of the target part's triangles (their images)
    RowMatrixX3d image;                   ///< #(v + added)×3: where every vertex lands on the target part
    int rounds = 0;                       ///< rounds that split edges
    bool budget_reached = false;          ///< max_vertices stopped the splits (the largest deviations went first)
};

/// Splits the edges of the part mesh (A's triangles of `correspondence`, T #t×3) whose midpoint's image deviates from
/// the midpoint of its ends' images by more than `tolerance` (absolute, the target part's units), and the edges of a
/// triangle that misses a target vertex mapped into it (correspondence.b_to_a) by more than that, each split edge at
/// its middle (1→2, 3 or 4 triangles by the number of split edges, so the mesh stays conforming), until none deviates
/// or after `rounds` rounds, or when the part has max_vertices vertices (the most deviating edges split first). Edges
/// with a triangle of another part (`border`: #t×3, true for the edge from corner k to k+1 on the part's border) are
/// never split. image: #v×3 the images of the part's vertices; VB, TB the target part.
RefinedPart refine_part(const RowMatrixX3i& T, const std::vector<std::array<bool, 3>>& border, const RowMatrixX3d& image,
                        const CrossParameterization& correspondence, const RowMatrixX3d& VB, const RowMatrixX3i& TB,
                        double tolerance, int rounds, Eigen::Index max_vertices);

/// Edges are split at this share of the tolerance: the tests sample edge midpoints and target vertices, the
/// Hausdorff distance the whole surface (at the full tolerance the cases measured came out up to 1.02× it).
inline constexpr double kRefinementSplitShare = 0.8;

/// \throws InvalidInput for a tolerance that is not a positive fraction, growth < 1 or rounds < 0 (options named as
/// the spherical and smooth blends name them).
void check_refinement_options(double tolerance, double growth, int rounds);

/// A refined triangle in the output: its output vertices, and row k the barycentric weights of corner k in the
/// source triangle holding it.
using RefinedPiece = std::pair<std::array<int, 3>, Eigen::Matrix3d>;

/// Adds the refined triangles of one part to `pieces` (one list per triangle of the source's triangulation):
/// `vertices` maps the part's local vertex ids to output ids, the appended ones are numbered from first_added on;
/// part_triangles maps its local triangles to rows of the triangulation.
void add_refined_pieces(const RefinedPart& refined, const std::vector<int>& vertices, const std::vector<int>& part_triangles,
                        int first_added, std::vector<std::vector<RefinedPiece>>& pieces);

/// The output topology of a refined source (vertex_count output vertices: the source's, then the appended ones): the
/// source's polygons, except that a polygon holding a triangle of more than one piece becomes its refined triangles;
/// two corner maps: the source's (every output corner in a source polygon) and the target's (none: a refined
/// triangle does not lie inside one target triangle). Vertex origins: the source's vertices, the appended none.
void write_refined_topology(const Shape& source, const Triangulation& triangulation,
                            const std::vector<std::vector<RefinedPiece>>& pieces, int vertex_count, MorphSequence& sequence);

/// The spherical blend with options.topology == Source. The output mesh is the source's: its vertices in order, its
/// polygons (a polygon holding a refined triangle is replaced by its refined triangles), the new vertices of the
/// refinement appended after the source's. Per blending pair (both parts closed genus 0, otherwise the vertex blend's
/// eq. 7 with vertex_blend_fallback, else Unsupported naming the part): the part meshes cross-parameterized in the
/// common normalized space (options.landmarks restricted to the pair), each source vertex's w = 1 position its image
/// on the target part (barycentric on the target's triangles).
/// The keys are then the vertex blend's (write_source_keys): eq. 7 between the source and those images, re-linked
/// and placed, so key 0 is the source bit for bit and the last key the target sampled on the source's mesh.
/// corner_maps: empty without refinement; else the source's map (every output corner in a source polygon) and the
/// target's (no corners).
SphericalBlendResult morph_source_topology(const Shape& source, const Shape& target, const SphericalBlendOptions& options,
                                           const Progress& progress);

}  // namespace shapeblend
