#include "spherical/part_normalization.h"

#include <Eigen/SVD>

#include <algorithm>

#include <cmath>
#include <exception>
#include <numbers>

#include "core/errors.h"
#include "core/geometry.h"
#include "core/spatial.h"
#include "matching/alignment.h"

namespace shapeblend {

PartMesh part_mesh(const RowMatrixX3d& V, const Triangulation& triangulation, const Part& part) {
    PartMesh m;
    m.vertices.resize(static_cast<Eigen::Index>(part.vertices.size()), 3);
    for (std::size_t i = 0; i < part.vertices.size(); ++i)
        m.vertices.row(static_cast<Eigen::Index>(i)) = V.row(part.vertices[i]);
    m.triangles.resize(static_cast<Eigen::Index>(part.triangles.size()), 3);
    for (std::size_t t = 0; t < part.triangles.size(); ++t)
        for (int k = 0; k < 3; ++k) {
            const int v = triangulation.triangles(part.triangles[t], k);
            m.triangles(static_cast<Eigen::Index>(t), k) =
                static_cast<int>(std::lower_bound(part.vertices.begin(), part.vertices.end(), v) - part.vertices.begin());
        }
    return m;
}

namespace {

/// Box centre and edge lengths of the rows of P.
void box_of(const RowMatrixX3d& P, Vector3& centre, Vector3& edges) {
    const Vector3 lower = P.colwise().minCoeff().transpose(), upper = P.colwise().maxCoeff().transpose();
    centre = 0.5 * (lower + upper);
    edges = upper - lower;
}

}  // namespace

RowMatrixX3d PartFrame::apply(const RowMatrixX3d& points) const {
    return (points.rowwise() - origin.transpose()) * linear.transpose();
}

PartPairNormalization normalize_part_pair(const RowMatrixX3d& Vo, const SurfaceMoments& mo, const RowMatrixX3d& Vr,
                                          const SurfaceMoments& mr, double max_rotation) {
    PartPairNormalization n;
    const Matrix3 Ao = principal_axes(mo.covariance).axes, Ar = principal_axes(mr.covariance).axes;
    double best = max_rotation;
    for (const Matrix3& P : cube_rotations()) {
        const Matrix3 M = Ao * P * Ar.transpose();
        const double angle = Eigen::AngleAxisd(M).angle();
        if (angle <= best) best = angle, n.rotation = M, n.rotation_degrees = angle * 180.0 / std::numbers::pi;
    }
    Vector3 centre_o, edges_o, centre_r, edges_r;
    const RowMatrixX3d Yo = (Vo.rowwise() - mo.centroid.transpose()) * Ao;  // o in its own axes
    const Matrix3 to_axes_r = Ao.transpose() * n.rotation;                 // r turned onto o, in o's axes
    const RowMatrixX3d Yr = (Vr.rowwise() - mr.centroid.transpose()) * to_axes_r.transpose();
    box_of(Yo, centre_o, edges_o);
    box_of(Yr, centre_r, edges_r);
    const double largest = std::max(edges_o.maxCoeff(), edges_r.maxCoeff());
    for (int k = 0; k < 3; ++k)
        if (edges_o[k] > 1e-9 * largest && edges_r[k] > 1e-9 * largest) n.scaling[k] = edges_o[k] / edges_r[k];
    n.original = {mo.centroid + Ao * centre_o, Ao.transpose()};
    n.reference = {mr.centroid + to_axes_r.transpose() * centre_r, n.scaling.asDiagonal() * to_axes_r};
    return n;
}

double winding_number(const RowMatrixX3d& V, const RowMatrixX3i& T, const Vector3& c) {
    double w = 0;
    for (Eigen::Index t = 0; t < T.rows(); ++t) {  // Van Oosterom–Strackee solid angle per triangle
        const Vector3 a = V.row(T(t, 0)).transpose() - c, b = V.row(T(t, 1)).transpose() - c,
                      d = V.row(T(t, 2)).transpose() - c;
        const double la = a.norm(), lb = b.norm(), ld = d.norm();
        w += 2.0 * std::atan2(a.dot(b.cross(d)), la * lb * ld + a.dot(b) * ld + b.dot(d) * la + d.dot(a) * lb);
    }
    return w / (4.0 * std::numbers::pi);
}

Vector3 projection_centre(const RowMatrixX3d& V, const RowMatrixX3i& T, const Vector3& c, bool* inside) {
    const bool in = std::abs(winding_number(V, T, c)) >= 0.5;
    if (inside) *inside = in;
    if (in) return c;
    const SurfaceIndex surface(V, T, false);
    const Vector3 q = surface.closest_point(c);
    const Vector3 u = (q - c).normalized();  // the ray enters the mesh at q
    const double size = bounding_box_diagonal(V);
    const double step = 1e-7 * size;
    const double chord = surface.ray_distance(q + step * u, u);
    if (!std::isfinite(chord) || !u.allFinite()) return q;  // c on the surface, or a grazing ray: q itself
    return q + (step + 0.5 * chord) * u;
}

Matrix3 sphere_rotation(const RowMatrixX3d& S, const RowMatrixX3d& V, const RowMatrixX3i& T, const Vector3& centre) {
    Eigen::VectorXd area = Eigen::VectorXd::Zero(V.rows());
    for (Eigen::Index t = 0; t < T.rows(); ++t) {
        const double third = triangle_area(V, T, t) / 3.0;
        for (int k = 0; k < 3; ++k) area[T(t, k)] += third;
    }
    Matrix3 H = Matrix3::Zero();  // Σ a_i d_i s_iᵀ: Q = argmax trace(Qᵀ H)
    for (Eigen::Index i = 0; i < V.rows(); ++i) {
        const Vector3 d = V.row(i).transpose() - centre;
        if (d.norm() > 0) H += area[i] * d.normalized() * S.row(i);
    }
    return procrustes_rotation(H);
}

Matrix3 procrustes_rotation(const Matrix3& H) {
    const Eigen::JacobiSVD<Matrix3> svd(H, Eigen::ComputeFullU | Eigen::ComputeFullV);
    Matrix3 fix = Matrix3::Identity();
    fix(2, 2) = (svd.matrixU() * svd.matrixV().transpose()).determinant() < 0 ? -1.0 : 1.0;
    return svd.matrixU() * fix * svd.matrixV().transpose();
}

SphericalPart embed_part(const RowMatrixX3d& V, const RowMatrixX3i& T, const PartFrame& frame, const Vector3& centroid,
                         const EmbeddingOptions& options, const std::string& who) {
    SphericalPart s;
    s.mesh.vertices = V, s.mesh.triangles = T;
    s.mesh.input_vertices = static_cast<int>(V.rows());
    s.mesh.input_triangles = static_cast<int>(T.rows());
    try {
        try {
            check_closed_genus0(s.mesh.vertices, s.mesh.triangles);
        } catch (const Unsupported&) {  // open? then closed and checked again; else this reason stands
            const std::exception_ptr reason = std::current_exception();
            if (!options.fill_holes) std::rethrow_exception(reason);
            try {
                s.mesh = close_holes(V, T, options.hole_filling);
            } catch (const InvalidInput&) {  // a degenerate triangle, say: the check said so first
                std::rethrow_exception(reason);
            }
            if (s.mesh.holes == 0) std::rethrow_exception(reason);
            check_closed_genus0(s.mesh.vertices, s.mesh.triangles);
        }
    } catch (const Unsupported& e) {
        throw Unsupported(who + ": " + e.what());
    }
    const RowMatrixX3d normalized = frame.apply(s.mesh.vertices);
    const Vector3 c = frame.linear * (centroid - frame.origin);
    SphericalOptions parameterization = options.parameterization;
    parameterization.centre = c;
    s.embedding = spherical_parameterization(normalized, s.mesh.triangles, parameterization);
    const Vector3 centre = projection_centre(normalized, s.mesh.triangles, c);
    const Matrix3 Q = sphere_rotation(s.embedding.positions, normalized, s.mesh.triangles, centre);
    s.sphere = s.embedding.positions * Q.transpose();
    return s;
}

}  // namespace shapeblend
