#include "spherical/hole_filling.h"

#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Polygon_mesh_processing/triangulate_hole.h>
#include <CGAL/Surface_mesh.h>
#include <CGAL/exceptions.h>
#include <CGAL/version.h>

#include <algorithm>
#include <array>
#include <cstdint>
#include <iterator>
#include <string>
#include <vector>

#include "core/errors.h"
#include "core/mesh_topology.h"

namespace shapeblend {
namespace {

using Kernel = CGAL::Exact_predicates_inexact_constructions_kernel;
using Point = Kernel::Point_3;
using Mesh = CGAL::Surface_mesh<Point>;
using VertexIndex = Mesh::Vertex_index;
using FaceIndex = Mesh::Face_index;
using HalfedgeIndex = Mesh::Halfedge_index;
namespace PMP = CGAL::Polygon_mesh_processing;

std::string triangle_text(const RowMatrixX3i& T, Eigen::Index f) {
    return "triangle " + std::to_string(f) + " (" + std::to_string(T(f, 0)) + ", " + std::to_string(T(f, 1)) + ", " +
           std::to_string(T(f, 2)) + ")";
}

std::string edge_text(std::int64_t a, std::int64_t b) {
    return "edge (" + std::to_string(a) + ", " + std::to_string(b) + ")";
}

/// Values: at least one triangle, indices in range, three distinct vertices per triangle, finite coordinates.
void check_values(const RowMatrixX3d& V, const RowMatrixX3i& T) {
    if (T.rows() == 0)
        throw InvalidInput("close_holes received no triangles (" + std::to_string(V.rows()) +
                           " vertices); pass a non-empty #T×3 triangle array");
    for (Eigen::Index i = 0; i < V.rows(); ++i)
        if (!V.row(i).allFinite())
            throw InvalidInput("vertices contain NaN or infinity (first bad row: " + std::to_string(i) +
                               "); fix or delete those vertices before closing holes");
    for (Eigen::Index f = 0; f < T.rows(); ++f) {
        for (int k = 0; k < 3; ++k)
            if (T(f, k) < 0 || T(f, k) >= V.rows())
                throw InvalidInput(triangle_text(T, f) + " has a vertex index outside [0, " + std::to_string(V.rows()) +
                                   "); every index must name one of the " + std::to_string(V.rows()) + " vertices");
        if (T(f, 0) == T(f, 1) || T(f, 1) == T(f, 2) || T(f, 2) == T(f, 0))
            throw InvalidInput(triangle_text(T, f) + " repeats a vertex; delete degenerate triangles first");
    }
}

/// Throws Unsupported unless the triangles are an oriented 2-manifold (with boundary unless `closed`);
/// `what` names the mesh in the message.
void check_manifold(const RowMatrixX3i& T, Eigen::Index vertex_count, bool closed, const char* what) {
    const ManifoldDefect d = find_manifold_defect(T, static_cast<int>(vertex_count), closed);
    switch (d.kind) {
        case ManifoldDefect::Kind::None: return;
        case ManifoldDefect::Kind::NonManifoldEdge:
            throw Unsupported(std::string(what) + " has a non-manifold " + edge_text(d.a, d.b) + " shared by " +
                              std::to_string(d.uses) + " triangles (one of them: " + triangle_text(T, d.triangle) +
                              "); split the mesh there or delete the extra triangles before closing holes");
        case ManifoldDefect::Kind::Misoriented:
            throw Unsupported(std::string(what) + " is not consistently oriented: " + edge_text(d.a, d.b) +
                              " is used twice in the same direction (the second time by " + triangle_text(T, d.triangle) +
                              "); recalculate the normals (Blender: Mesh ▸ Normals ▸ Recalculate Outside) or delete "
                              "duplicate triangles");
        case ManifoldDefect::Kind::Boundary:
            throw Unsupported(std::string(what) + ": " + edge_text(d.a, d.b) + " of " + triangle_text(T, d.triangle) +
                              " has no triangle on its other side; repair the mesh around it before closing holes");
        case ManifoldDefect::Kind::NonManifoldVertex:
            throw Unsupported(std::string(what) + ": vertex " + std::to_string(d.a) + " is non-manifold: " +
                              std::to_string(d.uses) + " separate fans of triangles meet there (one of them has " +
                              triangle_text(T, d.triangle) + "); split the vertex (Blender: Mesh ▸ Split ▸ Faces by "
                              "Edges) or delete one fan before closing holes");
    }
}

/// One boundary loop of the Surface_mesh: a border halfedge on it, its length, a vertex on it.
struct Loop {
    HalfedgeIndex halfedge;
    int length = 0;
    int vertex = 0;
};

std::vector<Loop> boundary_loops(const Mesh& mesh) {
    std::vector<Loop> loops;
    std::vector<char> seen(mesh.number_of_halfedges(), 0);
    for (const HalfedgeIndex h : mesh.halfedges()) {
        if (!mesh.is_border(h) || seen[h.idx()]) continue;
        Loop loop{h, 0, static_cast<int>(mesh.target(h).idx())};
        HalfedgeIndex g = h;
        do {
            seen[g.idx()] = 1;
            ++loop.length;
            g = mesh.next(g);
        } while (g != h);
        loops.push_back(loop);
    }
    return loops;
}

std::array<int, 3> face_vertices(const Mesh& mesh, FaceIndex f) {
    std::array<int, 3> ids{};
    int count = 0;
    for (const VertexIndex v : mesh.vertices_around_face(mesh.halfedge(f))) {
        if (count < 3) ids[static_cast<std::size_t>(count)] = static_cast<int>(v.idx());
        ++count;
    }
    if (count != 3)
        throw Error("close_holes: face " + std::to_string(f.idx()) + " of the filled mesh has " +
                    std::to_string(count) + " vertices instead of 3 (internal error)");
    return ids;
}

}  // namespace

ClosedMesh close_holes(const RowMatrixX3d& V, const RowMatrixX3i& T, const HoleFillingOptions& options) {
    check_values(V, T);
    check_manifold(T, V.rows(), false, "the mesh");

    // Vertices and faces in input order: Surface_mesh indices are insertion indices while nothing is removed.
    Mesh mesh;
    mesh.reserve(static_cast<Mesh::size_type>(V.rows()), static_cast<Mesh::size_type>(3 * T.rows()),
                 static_cast<Mesh::size_type>(T.rows()));
    for (Eigen::Index i = 0; i < V.rows(); ++i) mesh.add_vertex(Point(V(i, 0), V(i, 1), V(i, 2)));
    for (Eigen::Index f = 0; f < T.rows(); ++f) {
        const FaceIndex face = mesh.add_face(VertexIndex(static_cast<Mesh::size_type>(T(f, 0))),
                                             VertexIndex(static_cast<Mesh::size_type>(T(f, 1))),
                                             VertexIndex(static_cast<Mesh::size_type>(T(f, 2))));
        if (face == Mesh::null_face())
            throw Unsupported(triangle_text(T, f) +
                              " could not be added to a half-edge mesh (CGAL Surface_mesh::add_face): the mesh is "
                              "not an oriented 2-manifold there; repair it (merge by distance, delete loose "
                              "triangles, recalculate normals) before closing holes");
    }

    ClosedMesh out;
    out.input_vertices = static_cast<int>(V.rows());
    out.input_triangles = static_cast<int>(T.rows());
    const std::vector<Loop> loops = boundary_loops(mesh);
    for (std::size_t l = 0; l < loops.size(); ++l) {
        const Loop& loop = loops[l];
        const std::string which = "boundary loop " + std::to_string(l) + " of " + std::to_string(loops.size()) + " (" +
                                  std::to_string(loop.length) + " edges, through vertex " +
                                  std::to_string(loop.vertex) + ")";
        std::vector<FaceIndex> patch;
        std::vector<VertexIndex> added;
        try {
#if CGAL_VERSION_MAJOR >= 6  // the output iterators became named parameters (the old overloads are deprecated)
            const auto outputs = PMP::parameters::face_output_iterator(std::back_inserter(patch));
            if (options.refine)
                PMP::triangulate_and_refine_hole(mesh, loop.halfedge, outputs.vertex_output_iterator(std::back_inserter(added)));
            else
                PMP::triangulate_hole(mesh, loop.halfedge, outputs);
#else
            if (options.refine)
                PMP::triangulate_and_refine_hole(mesh, loop.halfedge, std::back_inserter(patch),
                                                 std::back_inserter(added));
            else
                PMP::triangulate_hole(mesh, loop.halfedge, std::back_inserter(patch));
#endif
        } catch (const CGAL::Failure_exception& e) {
            throw Unsupported(which + ": CGAL's triangulate_hole failed (" + e.message() +
                              "); fill that hole by hand (Blender: select its edges, Face ▸ Fill) or remove "
                              "self-intersections around it");
        }
        if (patch.empty() || mesh.is_border(loop.halfedge))
            throw Unsupported(which + " could not be triangulated by CGAL's triangulate_hole (no valid patch without "
                              "non-manifold edges); fill that hole by hand (Blender: select its edges, Face ▸ Fill) "
                              "or simplify its boundary before closing holes");
        ++out.holes;
    }

    if (mesh.has_garbage() || mesh.number_of_faces() < static_cast<Mesh::size_type>(T.rows()) ||
        mesh.number_of_vertices() < static_cast<Mesh::size_type>(V.rows()))
        throw Error("close_holes: the half-edge mesh lost elements while filling (internal error)");
    for (const HalfedgeIndex h : mesh.halfedges())
        if (mesh.is_border(h))
            throw Unsupported("after filling " + std::to_string(loops.size()) +
                              " boundary loops the mesh still has a border at vertex " +
                              std::to_string(mesh.target(h).idx()) + "; repair the mesh around it before closing holes");

    out.vertices.resize(static_cast<Eigen::Index>(mesh.number_of_vertices()), 3);
    out.vertices.topRows(V.rows()) = V;
    for (Eigen::Index i = V.rows(); i < out.vertices.rows(); ++i) {
        const Point& p = mesh.point(VertexIndex(static_cast<Mesh::size_type>(i)));
        out.vertices.row(i) << p.x(), p.y(), p.z();
    }
    out.triangles.resize(static_cast<Eigen::Index>(mesh.number_of_faces()), 3);
    out.triangles.topRows(T.rows()) = T;
    for (Eigen::Index f = 0; f < out.triangles.rows(); ++f) {
        const std::array<int, 3> ids = face_vertices(mesh, FaceIndex(static_cast<Mesh::size_type>(f)));
        if (f < T.rows()) {  // an input triangle: the same cycle, whichever corner CGAL starts it at
            bool same = false;
            for (int r = 0; r < 3; ++r)
                same = same || (ids[0] == T(f, r) && ids[1] == T(f, (r + 1) % 3) && ids[2] == T(f, (r + 2) % 3));
            if (!same)
                throw Error("close_holes: input " + triangle_text(T, f) +
                            " changed while filling (internal error)");
        } else {
            out.triangles.row(f) << ids[0], ids[1], ids[2];
        }
    }
    check_manifold(out.triangles, out.vertices.rows(), true, "after filling, the mesh");  // closed now
    return out;
}

}  // namespace shapeblend
