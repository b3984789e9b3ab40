#include "correspondence/corner_table.h"

#include <algorithm>

#include "core/errors.h"
#include "core/mesh_topology.h"
#include "spherical/spherical_parameterization.h"  // check_closed_genus0

namespace shapeblend {

void require_closed_genus0(const RowMatrixX3d& V, const RowMatrixX3i& T, const std::string& name) {
    try {
        check_closed_genus0(V, T);
    } catch (const Unsupported& e) {
        throw Unsupported(name + ": " + e.what());
    } catch (const InvalidInput& e) {
        throw InvalidInput(name + ": " + e.what());
    }
}

CornerTable corner_table(const RowMatrixX3i& T, int vertex_count) {
    CornerTable c;
    c.vertex_count = vertex_count;
    c.triangle_count = static_cast<int>(T.rows());
    const DirectedEdges edges(T, vertex_count);
    c.twin.assign(static_cast<std::size_t>(3 * c.triangle_count), -1);
    c.vertex_corner.assign(static_cast<std::size_t>(vertex_count), -1);
    for (int corner = 0; corner < 3 * c.triangle_count; ++corner) {
        const int a = T(corner / 3, corner % 3), b = T(CornerTable::next(corner) / 3, CornerTable::next(corner) % 3);
        c.vertex_corner[static_cast<std::size_t>(a)] = corner;
        c.twin[static_cast<std::size_t>(corner)] = edges.corner(b, a);
        if (c.twin[static_cast<std::size_t>(corner)] < 0)
            throw Unsupported("the triangle mesh is open or not consistently oriented at edge (" + std::to_string(a) +
                              ", " + std::to_string(b) + "); the correspondence needs a closed oriented surface");
    }
    return c;
}

EdgeGraph edge_graph(const RowMatrixX3d& V, const RowMatrixX3i& T, const CornerTable& topology) {
    EdgeGraph g;
    const int n = topology.vertex_count;
    g.offsets.assign(static_cast<std::size_t>(n) + 1, 0);
    for (int t = 0; t < topology.triangle_count; ++t)
        for (int k = 0; k < 3; ++k) ++g.offsets[static_cast<std::size_t>(T(t, k)) + 1];
    for (int v = 0; v < n; ++v) g.offsets[static_cast<std::size_t>(v) + 1] += g.offsets[static_cast<std::size_t>(v)];
    g.targets.resize(static_cast<std::size_t>(g.offsets.back()));
    g.lengths.resize(g.targets.size());
    for (int v = 0; v < n; ++v) {
        // one directed edge per corner at v in a closed mesh: walk the fan counter-clockwise
        const int start = topology.vertex_corner[static_cast<std::size_t>(v)];
        int slot = g.offsets[static_cast<std::size_t>(v)];
        int c = start;
        do {
            const int w = T(CornerTable::next(c) / 3, CornerTable::next(c) % 3);
            g.targets[static_cast<std::size_t>(slot)] = w;
            g.lengths[static_cast<std::size_t>(slot)] = (V.row(w) - V.row(v)).norm();
            ++slot;
            c = topology.around(c);
        } while (c != start && slot < g.offsets[static_cast<std::size_t>(v) + 1]);
        if (c != start || slot != g.offsets[static_cast<std::size_t>(v) + 1])
            throw Unsupported("vertex " + std::to_string(v) +
                              " is not a manifold vertex (its triangles form more than one fan); the correspondence "
                              "needs a closed manifold surface");
    }
    return g;
}

int orientation_sign(const RowMatrixX3d& V, const RowMatrixX3i& T) {
    const Vector3 o = V.colwise().mean().transpose();
    double volume = 0.0;
    for (Eigen::Index t = 0; t < T.rows(); ++t) {
        const Vector3 a = V.row(T(t, 0)).transpose() - o, b = V.row(T(t, 1)).transpose() - o,
                      c = V.row(T(t, 2)).transpose() - o;
        volume += a.dot(b.cross(c));
    }
    return volume >= 0.0 ? 1 : -1;
}

}  // namespace shapeblend
