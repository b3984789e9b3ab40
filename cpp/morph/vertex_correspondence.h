#pragma once
/// Facet and vertex correspondence of one matched part pair (seed 000 §5.1).
#include <vector>

#include "core/geometry.h"
#include "core/shape.h"
#include "core/types.h"

namespace shapeblend {

/// For every vertex v of the original part, v_ave: the average of its corresponding
/// reference vertex set (§5.1.2), so that eq. 7 gives v_new = w v_ave + (1 − w) v.
struct PartCorrespondence {
    std::vector<int> vertices;  ///< original-part vertex ids (= Part::vertices of the original part)
    RowMatrixX3d average;       ///< #vertices×3: v_ave of each, in the reference's coordinates
    /// #vertices: distance from v_ave to the nearest reference facet that one of the vertex's
    /// facets corresponds to — an upper bound of its distance to the reference surface (exact
    /// whenever the closest surface point lies on such a facet), in the input's units.
    std::vector<double> distance;
    Vector3 original_axis, reference_axis;  ///< e_orig and e_ref of §5.1.1
    Matrix3 rotation;           ///< Mᵀ of eq. 4–5 (column vectors): rotates e_orig onto e_ref
};

/// Principal-axis choice and alignment (§5.1.1, eq. 4–5), facet correspondence by minimum
/// Dist(f, f') = |(p − o) M − (p' − o')| (eq. 6, a kd-tree over the reference facet centroids),
/// vertex correspondence by the minimum cyclic sum of vector differences (§5.1.2).
/// e_ref is the reference principal component closest to e_orig; this is the first component
/// whenever it lies within 45° of e_orig, as the paper's "in general" case, and the closest other
/// component when the first ones "vary dramatically" (Fig. 3). When either axis is not defined
/// (its variance within 5 % of another's, as for a cube), M is the identity.
/// Vertices: #V×3 of each whole shape (already in the common normalized space); triangles:
/// each shape's triangulation; parts: the two matched parts with their surface moments in those
/// coordinates (centroid o, o' and the covariance the principal axes come from).
PartCorrespondence correspond_part(const RowMatrixX3d& original_vertices, const RowMatrixX3i& original_triangles,
                                   const Part& original, const SurfaceMoments& original_moments,
                                   const RowMatrixX3d& reference_vertices, const RowMatrixX3i& reference_triangles,
                                   const Part& reference, const SurfaceMoments& reference_moments);

/// The rotation of eq. 4–5 (column-vector form) that turns unit vector `from` onto unit vector
/// `to` in the plane they span; the identity when they are parallel.
Matrix3 rotation_between(const Vector3& from, const Vector3& to);

}  // namespace shapeblend
