#include "morph/vertex_correspondence.h"

#include <algorithm>
#include <array>
#include <limits>

#include "core/geometry.h"
#include "core/spatial.h"

namespace shapeblend {
namespace {

Vector3 corner(const RowMatrixX3d& V, const RowMatrixX3i& T, int t, int k) { return V.row(T(t, k)); }

Vector3 triangle_centroid(const RowMatrixX3d& V, const RowMatrixX3i& T, int t) {
    return (corner(V, T, t, 0) + corner(V, T, t, 1) + corner(V, T, t, 2)) / 3.0;
}

/// Whether principal component i stands apart: its variance differs from the others by more than
/// kAxisSeparation of the largest variance.
constexpr double kAxisSeparation = 0.05;
bool axis_is_defined(const Vector3& variances, int i) {
    for (int j = 0; j < 3; ++j)
        if (j != i && std::abs(variances(i) - variances(j)) <= kAxisSeparation * variances(0)) return false;
    return true;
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
                                   const SurfaceMoments& mo, const RowMatrixX3d& Vr, const RowMatrixX3i& Tr,
                                   const Part& reference, const SurfaceMoments& mr) {
    PartCorrespondence result;
    result.vertices = original.vertices;

    // §5.1.1: principal axes of both parts (area-weighted PCA of their surfaces).
    const PrincipalAxes pca_o = principal_axes(mo.covariance), pca_r = principal_axes(mr.covariance);
    result.original_axis = pca_o.axes.col(0);
    int closest = 0;
    for (int i = 1; i < 3; ++i)
        if (std::abs(pca_r.axes.col(i).dot(result.original_axis)) >
            std::abs(pca_r.axes.col(closest).dot(result.original_axis)))
            closest = i;
    result.reference_axis = pca_r.axes.col(closest);
    if (result.reference_axis.dot(result.original_axis) < 0.0) result.reference_axis = -result.reference_axis;
    // An axis whose variance (nearly) equals another's is not defined by PCA (a cube, a disc): then
    // there is nothing to align and M is the identity (the shapes are already aligned as wholes).
    const bool defined = axis_is_defined(pca_o.variances, 0) && axis_is_defined(pca_r.variances, closest);
    result.rotation = defined ? rotation_between(result.original_axis, result.reference_axis) : Matrix3::Identity();
    const Matrix3& M = result.rotation;

    // Eq. 6: facet correspondence. Reference facets are indexed by p' − o'.
    RowMatrixX3d reference_offsets(static_cast<Eigen::Index>(reference.triangles.size()), 3);
    for (std::size_t i = 0; i < reference.triangles.size(); ++i)
        reference_offsets.row(static_cast<Eigen::Index>(i)) = triangle_centroid(Vr, Tr, reference.triangles[i]) - mr.centroid;
    const PointIndex reference_index(reference_offsets);

    // Eq. 6 and §5.1.2 per original facet: the corresponding reference facet and the cyclic shift
    // that mates their vertices with the minimum sum of vector differences (winding kept).
    const std::size_t n = original.triangles.size();
    std::vector<int> facet(n), shift(n);
    for (std::size_t i = 0; i < n; ++i) {
        const int t = original.triangles[i];
        const Vector3 p = triangle_centroid(Vo, To, t);
        const int r = reference.triangles[static_cast<std::size_t>(reference_index.nearest(M * (p - mo.centroid)).index)];
        const Vector3 q = triangle_centroid(Vr, Tr, r);
        std::array<Vector3, 3> a, b;
        for (int k = 0; k < 3; ++k) a[k] = M * (corner(Vo, To, t, k) - p), b[k] = corner(Vr, Tr, r, k) - q;
        double best_sum = std::numeric_limits<double>::infinity();
        for (int s = 0; s < 3; ++s) {
            const double sum = (a[0] - b[s]).norm() + (a[1] - b[(s + 1) % 3]).norm() + (a[2] - b[(s + 2) % 3]).norm();
            if (sum < best_sum) best_sum = sum, shift[i] = s;
        }
        facet[i] = r;
    }

    // The corners of each original vertex (grouped by its row in original.vertices, CSR).
    const std::size_t rows = original.vertices.size();
    std::vector<int> row_of(static_cast<std::size_t>(Vo.rows()), -1);
    for (std::size_t r = 0; r < rows; ++r) row_of[original.vertices[r]] = static_cast<int>(r);
    std::vector<int> begin(rows + 1, 0), corners(3 * n);
    for (std::size_t i = 0; i < n; ++i)
        for (int k = 0; k < 3; ++k) ++begin[row_of[To(original.triangles[i], k)] + 1];
    for (std::size_t r = 0; r < rows; ++r) begin[r + 1] += begin[r];
    std::vector<int> fill(begin.begin(), begin.end() - 1);
    for (std::size_t i = 0; i < n; ++i)
        for (int k = 0; k < 3; ++k) corners[fill[row_of[To(original.triangles[i], k)]]++] = static_cast<int>(3 * i) + k;

    // Eq. 7's v_ave: the mean of each vertex's corresponding vertex *set* (duplicates removed), and
    // its distance to the nearest of the reference facets its own facets correspond to.
    result.average.resize(static_cast<Eigen::Index>(rows), 3);
    result.distance.assign(rows, std::numeric_limits<double>::infinity());
    std::vector<int> set, facets;
    for (std::size_t r = 0; r < rows; ++r) {
        set.clear(), facets.clear();
        for (int c = begin[r]; c < begin[r + 1]; ++c) {
            const int i = corners[c] / 3, k = corners[c] % 3;
            set.push_back(Tr(facet[i], (k + shift[i]) % 3));
            facets.push_back(facet[i]);
        }
        for (auto* list : {&set, &facets}) {
            std::sort(list->begin(), list->end());
            list->erase(std::unique(list->begin(), list->end()), list->end());
        }
        Vector3 average = Vector3::Zero();
        for (const int v : set) average += Vr.row(v).transpose();
        average /= static_cast<double>(set.size());
        result.average.row(static_cast<Eigen::Index>(r)) = average;
        for (const int f : facets)
            result.distance[r] = std::min(result.distance[r], squared_distance_to_triangle(
                                                                  average, corner(Vr, Tr, f, 0), corner(Vr, Tr, f, 1),
                                                                  corner(Vr, Tr, f, 2)));
        result.distance[r] = std::sqrt(result.distance[r]);
    }
    return result;
}

}  // namespace shapeblend
