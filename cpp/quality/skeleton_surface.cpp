#include "quality/skeleton_surface.h"

#include <CGAL/config.h>  // CGAL_VERSION_NR, CGAL_VERSION_NUMBER
#if CGAL_VERSION_NR >= CGAL_VERSION_NUMBER(6, 0, 0)  // CGAL 6 (Debian 13) renamed the 3D AABB traits
#include <CGAL/AABB_traits_3.h>
#include <CGAL/AABB_triangle_primitive_3.h>
#else
#include <CGAL/AABB_traits.h>
#include <CGAL/AABB_triangle_primitive.h>
#endif
#include <CGAL/AABB_tree.h>
#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Labeled_mesh_domain_3.h>
#include <CGAL/Mesh_complex_3_in_triangulation_3.h>
#include <CGAL/Mesh_criteria_3.h>
#include <CGAL/Mesh_triangulation_3.h>
#include <CGAL/Polygon_mesh_processing/orientation.h>
#include <CGAL/Polygon_mesh_processing/polygon_soup_to_polygon_mesh.h>
#include <CGAL/Polygon_mesh_processing/remesh.h>
#include <CGAL/Surface_mesh.h>
#include <CGAL/facets_in_complex_3_to_triangle_mesh.h>
#include <CGAL/make_mesh_3.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <functional>
#include <string>

#include "core/errors.h"

namespace shapeblend {
namespace {

using Kernel = CGAL::Exact_predicates_inexact_constructions_kernel;
using Point = Kernel::Point_3;
using Mesh = CGAL::Surface_mesh<Point>;

/// Signed distance-like value of a capsule with linearly varying radius (exact for constant radius).
double capsule_value(const Capsule& c, const Vector3& p) {
    const Vector3 ab = c.b - c.a;
    const double length2 = ab.squaredNorm();
    const double t = length2 > 0.0 ? std::clamp((p - c.a).dot(ab) / length2, 0.0, 1.0) : 0.0;
    return (p - (c.a + t * ab)).norm() - ((1.0 - t) * c.radius_a + t * c.radius_b);
}

/// Quadratic smooth minimum of radius k (Quílez): min(a, b) lowered by at most k/4 where |a − b| < k.
double smooth_min(double a, double b, double k) {
    if (k <= 0.0) return std::min(a, b);
    const double h = std::max(k - std::abs(a - b), 0.0) / k;
    return std::min(a, b) - h * h * k * 0.25;
}

void check_capsules(std::span<const Capsule> capsules, const CapsuleSurfaceOptions& o) {
    if (capsules.empty()) throw InvalidInput("mesh_capsule_union: no capsules; give at least one bone");
    for (std::size_t i = 0; i < capsules.size(); ++i) {
        const Capsule& c = capsules[i];
        if (!c.a.allFinite() || !c.b.allFinite() || !(c.radius_a > 0.0) || !(c.radius_b > 0.0) ||
            !std::isfinite(c.radius_a) || !std::isfinite(c.radius_b))
            throw InvalidInput("mesh_capsule_union: capsule " + std::to_string(i) +
                               " needs finite end points and finite radii > 0");
    }
    if (!(o.edge_length > 0.0) || !std::isfinite(o.edge_length) || !(o.blend >= 0.0) || !std::isfinite(o.blend) ||
        !(o.facet_angle > 0.0 && o.facet_angle <= 30.0))
        throw InvalidInput("mesh_capsule_union: edge_length must be > 0, blend >= 0 and facet_angle in (0, 30] degrees "
                           "(Mesh_3 terminates up to 30)");
}

TriangleSurface to_surface(const Mesh& mesh) {
    TriangleSurface s;
    s.vertices.resize(static_cast<Eigen::Index>(mesh.number_of_vertices()), 3);
    std::vector<int> index(mesh.num_vertices(), -1);
    int next = 0;
    for (const auto v : mesh.vertices()) {
        const Point& p = mesh.point(v);
        s.vertices.row(next) << p.x(), p.y(), p.z();
        index[v.idx()] = next++;
    }
    s.triangles.resize(static_cast<Eigen::Index>(mesh.number_of_faces()), 3);
    int f = 0;
    for (const auto face : mesh.faces()) {
        int k = 0;
        for (const auto v : CGAL::vertices_around_face(mesh.halfedge(face), mesh)) s.triangles(f, k++) = index[v.idx()];
        ++f;
    }
    return s;
}

}  // namespace

TriangleSurface mesh_capsule_union(std::span<const Capsule> capsules, const CapsuleSurfaceOptions& options) {
    check_capsules(capsules, options);
    using Domain = CGAL::Labeled_mesh_domain_3<Kernel>;
    using Triangulation = CGAL::Mesh_triangulation_3<Domain, CGAL::Default, CGAL::Sequential_tag>::type;
    using Complex = CGAL::Mesh_complex_3_in_triangulation_3<Triangulation>;
    using Criteria = CGAL::Mesh_criteria_3<Triangulation>;

    Vector3 lo = Vector3::Constant(1e300), hi = -lo;
    double largest_radius = 0.0;
    for (const Capsule& c : capsules) {
        lo = lo.cwiseMin(c.a).cwiseMin(c.b), hi = hi.cwiseMax(c.a).cwiseMax(c.b);
        largest_radius = std::max({largest_radius, c.radius_a, c.radius_b});
    }
    const Vector3 centre = (lo + hi) / 2.0;
    const double radius = 1.1 * ((hi - lo).norm() / 2.0 + largest_radius + options.blend);
    const std::vector<Capsule> bones(capsules.begin(), capsules.end());
    const double blend = options.blend;
    const std::function<double(const Point&)> value = [bones, blend](const Point& p) {
        const Vector3 q(p.x(), p.y(), p.z());
        double v = capsule_value(bones[0], q);
        for (std::size_t i = 1; i < bones.size(); ++i) v = smooth_min(v, capsule_value(bones[i], q), blend);
        return v;
    };
    CGAL::Random rng(static_cast<unsigned int>(options.seed));
    const Kernel::Sphere_3 bounds(Point(centre.x(), centre.y(), centre.z()), radius * radius);
    const CGAL::Mesh_facet_criteria_3<Triangulation> facets(options.facet_angle, options.edge_length,
                                                           0.1 * options.edge_length,
                                                           CGAL::FACET_VERTICES_ON_SAME_SURFACE_PATCH);
    const CGAL::Mesh_cell_criteria_3<Triangulation> cells(0.0, 0.0);  // no cell refinement: the surface only
    const Criteria criteria(facets, cells);
#if CGAL_VERSION_NR >= CGAL_VERSION_NUMBER(6, 0, 0)
    namespace params = CGAL::parameters;
    const Domain domain = Domain::create_implicit_mesh_domain(value, bounds, params::relative_error_bound(1e-5).p_rng(&rng));
    const Complex complex = CGAL::make_mesh_3<Complex>(domain, criteria, params::no_perturb().no_exude().manifold());
#else
    namespace params = CGAL::parameters;
    const Domain domain = Domain::create_implicit_mesh_domain(value, bounds, params::relative_error_bound = 1e-5,
                                                              params::p_rng = &rng);
    const Complex complex = CGAL::make_mesh_3<Complex>(domain, criteria, params::no_perturb(), params::no_exude(),
                                                       params::manifold());
#endif
    Mesh mesh;
    CGAL::facets_in_complex_3_to_triangle_mesh(complex, mesh);
    if (mesh.is_empty())
        throw InvalidInput("mesh_capsule_union: the surface came out empty (edge_length too large for the capsules?)");
    if (CGAL::is_closed(mesh) && !CGAL::Polygon_mesh_processing::is_outward_oriented(mesh))
        CGAL::Polygon_mesh_processing::reverse_face_orientations(mesh);
    return to_surface(mesh);
}

TriangleSurface remesh_isotropic(const RowMatrixX3d& V, const RowMatrixX3i& T, double edge_length, int iterations) {
    if (!(edge_length > 0.0) || !std::isfinite(edge_length) || iterations < 1)
        throw InvalidInput("remesh_isotropic: edge_length must be finite and > 0 and iterations >= 1");
    std::vector<Point> points;
    points.reserve(static_cast<std::size_t>(V.rows()));
    for (Eigen::Index v = 0; v < V.rows(); ++v) points.emplace_back(V(v, 0), V(v, 1), V(v, 2));
    std::vector<std::array<std::size_t, 3>> faces;
    for (Eigen::Index t = 0; t < T.rows(); ++t) {
        std::array<std::size_t, 3> f{};
        for (int k = 0; k < 3; ++k) {
            if (T(t, k) < 0 || T(t, k) >= V.rows())
                throw InvalidInput("remesh_isotropic: triangle " + std::to_string(t) + " uses a vertex out of range");
            f[k] = static_cast<std::size_t>(T(t, k));
        }
        faces.push_back(f);
    }
    namespace PMP = CGAL::Polygon_mesh_processing;
    if (!PMP::is_polygon_soup_a_polygon_mesh(faces))
        throw InvalidInput("remesh_isotropic: the triangles are not a manifold mesh (non-manifold edges or vertices)");
    Mesh mesh;
    PMP::polygon_soup_to_polygon_mesh(points, faces, mesh);
    PMP::isotropic_remeshing(mesh.faces(), edge_length, mesh, CGAL::parameters::number_of_iterations(iterations));
    mesh.collect_garbage();
    return to_surface(mesh);
}

SurfaceLocation locate_on_surface(const RowMatrixX3d& V, const RowMatrixX3i& T, const RowMatrixX3d& points) {
    using Triangle = Kernel::Triangle_3;
#if CGAL_VERSION_NR >= CGAL_VERSION_NUMBER(6, 0, 0)
    using Primitive = CGAL::AABB_triangle_primitive_3<Kernel, std::vector<Triangle>::const_iterator>;
    using Tree = CGAL::AABB_tree<CGAL::AABB_traits_3<Kernel, Primitive>>;
#else
    using Primitive = CGAL::AABB_triangle_primitive<Kernel, std::vector<Triangle>::const_iterator>;
    using Tree = CGAL::AABB_tree<CGAL::AABB_traits<Kernel, Primitive>>;
#endif
    if (T.rows() == 0) throw InvalidInput("locate_on_surface: the surface has no triangles");
    std::vector<Triangle> triangles;
    triangles.reserve(static_cast<std::size_t>(T.rows()));
    for (Eigen::Index t = 0; t < T.rows(); ++t) {
        std::array<Point, 3> p;
        for (int k = 0; k < 3; ++k) {
            if (T(t, k) < 0 || T(t, k) >= V.rows())
                throw InvalidInput("locate_on_surface: triangle " + std::to_string(t) + " uses a vertex out of range");
            p[k] = Point(V(T(t, k), 0), V(T(t, k), 1), V(T(t, k), 2));
        }
        triangles.emplace_back(p[0], p[1], p[2]);
    }
    Tree tree(triangles.cbegin(), triangles.cend());
    tree.accelerate_distance_queries();
    SurfaceLocation located;
    located.triangle.resize(static_cast<std::size_t>(points.rows()));
    located.barycentric.resize(points.rows(), 3);
    located.distance.resize(static_cast<std::size_t>(points.rows()));
    for (Eigen::Index i = 0; i < points.rows(); ++i) {
        const Point query(points(i, 0), points(i, 1), points(i, 2));
        const auto [closest, primitive] = tree.closest_point_and_primitive(query);
        const int t = static_cast<int>(primitive - triangles.cbegin());
        const Vector3 a = V.row(T(t, 0)), b = V.row(T(t, 1)), c = V.row(T(t, 2));
        const Vector3 p(closest.x(), closest.y(), closest.z());
        // barycentric coordinates of p in (a, b, c) by areas (p lies in the triangle's plane)
        const Vector3 n = (b - a).cross(c - a);
        const double n2 = n.squaredNorm();
        Vector3 w(1.0 / 3.0, 1.0 / 3.0, 1.0 / 3.0);
        if (n2 > 0.0) {
            w << (c - b).cross(p - b).dot(n) / n2, (a - c).cross(p - c).dot(n) / n2, 0.0;
            w = w.cwiseMax(0.0);
            w(2) = std::max(0.0, 1.0 - w(0) - w(1));
            w /= w.sum();
        }
        located.triangle[static_cast<std::size_t>(i)] = t;
        located.barycentric.row(i) = w.transpose();
        located.distance[static_cast<std::size_t>(i)] = std::sqrt(CGAL::to_double(CGAL::squared_distance(query, closest)));
    }
    return located;
}

}  // namespace shapeblend
