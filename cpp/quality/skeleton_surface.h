#pragma once
/// Closed one-piece test creatures for the quality benchmark's failure-mode pairs (issue 13 items 1
/// and 3): a smooth union of capsules along a skeleton meshed by CGAL's Mesh_3 (surface facets only,
/// which CGAL 5.5 and 6 both offer, unlike the Surface_mesher CGAL 6 removed), CGAL's isotropic
/// remeshing for a second triangulation of the same surface, and point location on a surface for
/// ground-truth correspondences.
#include <cstdint>
#include <span>
#include <vector>

#include "core/types.h"

namespace shapeblend {

/// A bone's solid: the points within radius(t) = (1 − t)·radius_a + t·radius_b of the segment a–b.
struct Capsule {
    Vector3 a = Vector3::Zero(), b = Vector3::Zero();
    double radius_a = 0.0, radius_b = 0.0;
};

struct CapsuleSurfaceOptions {
    double edge_length = 0.05;  ///< Mesh_3 facet size (world units): the triangles' circumradius bound
    double blend = 0.05;        ///< radius of the smooth union (world units): quadratic smooth minimum
    double facet_angle = 25.0;  ///< Mesh_3's lower bound on triangle angles (degrees)
    std::uint64_t seed = 0;     ///< of Mesh_3's initial points
};

/// A triangle mesh: vertices #V×3, triangles #T×3 (counter-clockwise seen from outside).
struct TriangleSurface {
    RowMatrixX3d vertices;
    RowMatrixX3i triangles;
};

/// The boundary of the smooth union of `capsules` (f(p) = smin over the capsules of |p − segment| − radius,
/// negative inside), meshed by CGAL::make_mesh_3 with facet criteria only (no cell refinement, no
/// optimizers) and the manifold option: a closed oriented manifold; genus 0 when the capsules form a tree
/// whose non-adjacent limbs stay more than `blend` apart. Deterministic for a seed.
/// \throws InvalidInput for no capsules, a non-finite or negative radius or size, or an empty surface.
TriangleSurface mesh_capsule_union(std::span<const Capsule> capsules, const CapsuleSurfaceOptions& options = {});

/// CGAL::Polygon_mesh_processing::isotropic_remeshing of a closed manifold triangle mesh towards
/// `edge_length` (world units), `iterations` rounds (vertices projected back onto the input surface):
/// the same surface with another triangulation. \throws InvalidInput when the input is not a manifold
/// triangle mesh.
TriangleSurface remesh_isotropic(const RowMatrixX3d& vertices, const RowMatrixX3i& triangles, double edge_length,
                                 int iterations = 3);

/// Where points lie on a surface: per point the closest triangle and the barycentric coordinates of the
/// closest point in it (CGAL AABB tree).
struct SurfaceLocation {
    std::vector<int> triangle;  ///< #P
    RowMatrixX3d barycentric;   ///< #P×3, non-negative, summing to 1
    std::vector<double> distance;  ///< #P: from the point to the surface (world units)
};
SurfaceLocation locate_on_surface(const RowMatrixX3d& vertices, const RowMatrixX3i& triangles, const RowMatrixX3d& points);

}  // namespace shapeblend
