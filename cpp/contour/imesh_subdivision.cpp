#include "contour/imesh_subdivision.h"

#include <algorithm>
#include <cstdint>
#include <unordered_map>

namespace shapeblend {

ContourIMesh subdivide(const ContourIMesh& mesh) {
    const auto key = [](int a, int b) {
        return (static_cast<std::uint64_t>(std::min(a, b)) << 32) | static_cast<std::uint32_t>(std::max(a, b));
    };
    const Eigen::Index F = mesh.triangles.rows();
    std::unordered_map<std::uint64_t, int> midpoint;
    midpoint.reserve(static_cast<std::size_t>(2 * F));
    std::vector<std::array<int, 2>> new_edges;  // the edge of each new vertex, in order
    const int N = mesh.vertex_count();
    for (Eigen::Index f = 0; f < F; ++f)
        for (int e = 0; e < 3; ++e) {
            const int a = mesh.triangles(f, e), b = mesh.triangles(f, (e + 1) % 3);
            if (midpoint.emplace(key(a, b), N + static_cast<int>(new_edges.size())).second) new_edges.push_back({a, b});
        }
    ContourIMesh out;
    const Eigen::Index M = N + static_cast<Eigen::Index>(new_edges.size());
    out.vertices.resize(M, 3);
    out.vertices.topRows(N) = mesh.vertices;
    out.key_of = mesh.key_of, out.t_fixed = mesh.t_fixed;
    out.key_of.resize(static_cast<std::size_t>(M), -1), out.t_fixed.resize(static_cast<std::size_t>(M), 0);
    for (Eigen::Index f = 0; f < F; ++f)  // a cap's new points keep their t, as do those on a branch's level
        for (int e = 0; e < 3 && mesh.in_cap[f]; ++e)
            out.t_fixed[midpoint.at(key(mesh.triangles(f, e), mesh.triangles(f, (e + 1) % 3)))] = 1;
    // A quad's diagonal (contour_imesh.h) splits at the quad's bilinear centre, the mean of its two
    // ends and the two opposite corners: the children are then the bilinear patch's four quarters,
    // whose slices pass through the patch's own points (1 − s) A(u) + s B(u).
    std::vector<std::array<int, 2>> opposite(mesh.diagonal.empty() ? 0 : new_edges.size(), {-1, -1});
    for (Eigen::Index f = 0; f < F && !opposite.empty(); ++f)
        if (const int e = mesh.diagonal[f]; e >= 0) {
            auto& o = opposite[midpoint.at(key(mesh.triangles(f, e), mesh.triangles(f, (e + 1) % 3))) - N];
            o[o[0] < 0 ? 0 : 1] = mesh.triangles(f, (e + 2) % 3);
        }
    for (std::size_t i = 0; i < new_edges.size(); ++i) {
        const auto [a, b] = new_edges[i];
        const Eigen::Index v = N + static_cast<Eigen::Index>(i);
        if (!opposite.empty() && opposite[i][1] >= 0)
            out.vertices.row(v) = 0.25 * (mesh.vertices.row(a) + mesh.vertices.row(b) + mesh.vertices.row(opposite[i][0]) +
                                          mesh.vertices.row(opposite[i][1]));
        else
            out.vertices.row(v) = 0.5 * (mesh.vertices.row(a) + mesh.vertices.row(b));
        if (mesh.key_of[a] >= 0 && mesh.key_of[a] == mesh.key_of[b]) out.key_of[v] = mesh.key_of[a];  // a contour edge
        if (mesh.t_fixed[a] && mesh.t_fixed[b] && mesh.vertices(a, 2) == mesh.vertices(b, 2)) out.t_fixed[v] = 1;
    }
    out.triangles.resize(4 * F, 3);
    out.in_cap.resize(static_cast<std::size_t>(4 * F));
    for (Eigen::Index f = 0; f < 4 * F; ++f) out.in_cap[f] = mesh.in_cap[f / 4];
    // The children's edges along a diagonal: the corners' edge e, the middle triangle's e + 1.
    if (!mesh.diagonal.empty()) {
        out.diagonal.resize(static_cast<std::size_t>(4 * F));
        for (Eigen::Index f = 0; f < F; ++f) {
            const std::int8_t d = mesh.diagonal[f];
            for (int c = 0; c < 3; ++c) out.diagonal[4 * f + c] = d;
            out.diagonal[4 * f + 3] = d < 0 ? d : static_cast<std::int8_t>((d + 1) % 3);
        }
    }
    for (Eigen::Index f = 0; f < F; ++f) {
        const int a = mesh.triangles(f, 0), b = mesh.triangles(f, 1), c = mesh.triangles(f, 2);
        const int ab = midpoint.at(key(a, b)), bc = midpoint.at(key(b, c)), ca = midpoint.at(key(c, a));
        out.triangles.row(4 * f) << a, ab, ca;
        out.triangles.row(4 * f + 1) << ab, b, bc;
        out.triangles.row(4 * f + 2) << ca, bc, c;
        out.triangles.row(4 * f + 3) << ab, bc, ca;
    }
    for (const auto& [a, b] : mesh.sharp_edges) {
        const int m = midpoint.at(key(a, b));
        out.sharp_edges.push_back({std::min(a, m), std::max(a, m)});
        out.sharp_edges.push_back({std::min(b, m), std::max(b, m)});
    }
    out.key_times = mesh.key_times;
    return out;
}

}  // namespace shapeblend
