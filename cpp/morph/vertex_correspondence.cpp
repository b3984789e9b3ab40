#include "morph/vertex_correspondence.h"

#include <algorithm>
#include <array>
#include <limits>
#include <utility>

#include "core/geometry.h"
#include "core/spatial.h"

namespace shapeblend {
namespace {

Vector3 corner(const RowMatrixX3d& V, const RowMatrixX3i& T, int t, int k) { return V.row(T(t, k)); }

Vector3 triangle_centroid(const RowMatrixX3d& V, const RowMatrixX3i& T, int t) {
    return (corner(V, T, t, 0) + corner(V, T, t, 1) + corner(V, T, t, 2)) / 3.0;
}

}  // namespace

Matrix3 rotation_between(const Vector3& from, const Vector3& to) {
    const Vector3 cross = from.cross(to);
    if (cross.norm() < 1e-12) return Matrix3::Identity();
    const Vector3 n = cross.normalized();
    Matrix3 A, B;  // columns: (e, n, n × e) for e = from and e = to (rows of eq. 4)
    A << from, n, n.cross(from);
    B << to, n, n.cross(to);
    return B * A.transpose();
}

PartCorrespondence correspond_part(const RowMatrixX3d& Vo, const RowMatrixX3i& To, const Part& original,
                                   const RowMatrixX3d& Vr, const RowMatrixX3i& Tr, const Part& reference) {
    PartCorrespondence result;
    result.vertices = original.vertices;

    // §5.1.1: principal axes of both parts (area-weighted PCA of their surfaces).
    const SurfaceMoments mo = surface_moments(Vo, To, original.triangles);
    const SurfaceMoments mr = surface_moments(Vr, Tr, reference.triangles);
    const Matrix3 axes_o = principal_axes(mo.covariance).axes, axes_r = principal_axes(mr.covariance).axes;
    result.original_axis = axes_o.col(0);
    int closest = 0;
    for (int i = 1; i < 3; ++i)
        if (std::abs(axes_r.col(i).dot(result.original_axis)) > std::abs(axes_r.col(closest).dot(result.original_axis)))
            closest = i;
    result.reference_axis = axes_r.col(closest);
    if (result.reference_axis.dot(result.original_axis) < 0.0) result.reference_axis = -result.reference_axis;
    result.rotation = rotation_between(result.original_axis, result.reference_axis);
    const Matrix3& M = result.rotation;

    // Eq. 6: facet correspondence. Reference facets are indexed by p' − o'.
    RowMatrixX3d reference_offsets(static_cast<Eigen::Index>(reference.triangles.size()), 3);
    for (std::size_t i = 0; i < reference.triangles.size(); ++i)
        reference_offsets.row(static_cast<Eigen::Index>(i)) = triangle_centroid(Vr, Tr, reference.triangles[i]) - mr.centroid;
    const PointIndex reference_index(reference_offsets);

    // §5.1.2: vertex correspondence within each facet pair; collect (original vertex, reference vertex).
    std::vector<std::pair<int, int>> pairs;
    pairs.reserve(original.triangles.size() * 3);
    for (const int t : original.triangles) {
        const Vector3 p = triangle_centroid(Vo, To, t);
        const int r = reference.triangles[static_cast<std::size_t>(reference_index.nearest(M * (p - mo.centroid)).index)];
        const Vector3 q = triangle_centroid(Vr, Tr, r);
        std::array<Vector3, 3> a, b;
        for (int k = 0; k < 3; ++k) a[k] = M * (corner(Vo, To, t, k) - p), b[k] = corner(Vr, Tr, r, k) - q;
        int best_shift = 0;
        double best_sum = std::numeric_limits<double>::infinity();
        for (int s = 0; s < 3; ++s) {  // cyclic mating keeps the winding of both facets
            const double sum = (a[0] - b[s]).norm() + (a[1] - b[(s + 1) % 3]).norm() + (a[2] - b[(s + 2) % 3]).norm();
            if (sum < best_sum) best_sum = sum, best_shift = s;
        }
        for (int k = 0; k < 3; ++k) pairs.emplace_back(To(t, k), Tr(r, (k + best_shift) % 3));
    }
    std::sort(pairs.begin(), pairs.end());
    pairs.erase(std::unique(pairs.begin(), pairs.end()), pairs.end());  // a vertex set, not a multiset

    // Eq. 7's v_ave for every original vertex (ascending ids, like original.vertices).
    result.average = RowMatrixX3d::Zero(static_cast<Eigen::Index>(original.vertices.size()), 3);
    std::size_t i = 0;
    for (std::size_t row = 0; row < original.vertices.size(); ++row) {
        const int v = original.vertices[row];
        int count = 0;
        for (; i < pairs.size() && pairs[i].first == v; ++i, ++count)
            result.average.row(static_cast<Eigen::Index>(row)) += Vr.row(pairs[i].second);
        if (count > 0) result.average.row(static_cast<Eigen::Index>(row)) /= count;
    }
    return result;
}

}  // namespace shapeblend
