#include "smooth/shared_surface.h"

#include <chrono>
#include <string>

#include "core/errors.h"

namespace shapeblend {

RowMatrixX3d SharedSurface::positions_on(int key, const RowMatrixX3d& X, const RowMatrixX3i& T) const {
    return location_points(located[static_cast<std::size_t>(key)], T, X);
}

namespace {

/// Location of a point given by weights on the corners of shared triangle f, in key mesh T whose
/// triangle g holds f: each corner's own key location re-expressed on g's corners.
OverlayLocation compose(const SharedSurface& s, int key, int f, const std::array<double, 3>& weights, const RowMatrixX3i& T) {
    const std::size_t j = static_cast<std::size_t>(key);
    OverlayLocation out;
    out.triangle = s.containing[j][static_cast<std::size_t>(f)];
    for (int i = 0; i < 3; ++i) {
        if (weights[i] == 0.0) continue;
        const OverlayLocation& corner = s.located[j][static_cast<std::size_t>(s.triangles(f, i))];
        const std::array<double, 3> on_triangle = weights_in_triangle(corner, T, out.triangle);
        for (int b = 0; b < 3; ++b) out.bary[b] += weights[i] * on_triangle[b];
    }
    return out;
}

}  // namespace

SharedSurface share_surface(const std::vector<KeySphere>& keys, const OverlayOptions& options) {
    if (keys.empty()) throw InvalidInput("share_surface needs at least one key shape");
    const auto start = std::chrono::steady_clock::now();
    SharedSurface s;
    const std::size_t n = keys.size();
    s.located.resize(n), s.containing.resize(n);
    // key 0 alone: its own mesh
    s.sphere = keys[0].sphere, s.triangles = keys[0].triangles;
    const int v0 = static_cast<int>(s.sphere.rows());
    s.located[0].resize(static_cast<std::size_t>(v0));
    for (Eigen::Index t = 0; t < s.triangles.rows(); ++t)
        for (int k = 0; k < 3; ++k) {
            OverlayLocation& at = s.located[0][static_cast<std::size_t>(s.triangles(t, k))];
            at.triangle = static_cast<int>(t), at.bary = {0, 0, 0}, at.bary[k] = 1.0;
        }
    s.containing[0].resize(static_cast<std::size_t>(s.triangles.rows()));
    for (std::size_t t = 0; t < s.containing[0].size(); ++t) s.containing[0][t] = static_cast<int>(t);
    s.origin_key.assign(static_cast<std::size_t>(v0), 0);
    s.origin_vertex.resize(static_cast<std::size_t>(v0));
    for (int v = 0; v < v0; ++v) s.origin_vertex[static_cast<std::size_t>(v)] = v;

    for (std::size_t k = 1; k < n; ++k) {
        if (keys[k].same_as >= 0) {
            if (keys[k].same_as >= static_cast<int>(k)) throw InvalidInput("share_surface: same_as must name an earlier key");
            s.located[k] = s.located[keys[k].same_as], s.containing[k] = s.containing[keys[k].same_as];
            continue;
        }
        const SphericalOverlay o = spherical_overlay(s.sphere, s.triangles, keys[k].sphere, keys[k].triangles, options);
        s.crossings += o.crossings;
        s.inverted_triangles += o.inverted_triangles;
        s.rotated = s.rotated || o.rotated;
        SharedSurface next;
        next.located.resize(n), next.containing.resize(n);
        const std::size_t vc = static_cast<std::size_t>(o.positions.rows()), tc = static_cast<std::size_t>(o.triangles.rows());
        for (std::size_t j = 0; j < k; ++j) {
            next.located[j].resize(vc);
            for (std::size_t v = 0; v < vc; ++v)
                next.located[j][v] = compose(s, static_cast<int>(j), o.in_a[v].triangle, o.in_a[v].bary, keys[j].triangles);
            next.containing[j].resize(tc);
            for (std::size_t t = 0; t < tc; ++t)
                next.containing[j][t] = s.containing[j][static_cast<std::size_t>(o.triangle_in_a[t])];
        }
        next.located[k].resize(vc);
        for (std::size_t v = 0; v < vc; ++v) next.located[k][v] = o.in_b[v];
        next.containing[k] = o.triangle_in_b;
        next.origin_key.assign(vc, -1), next.origin_vertex.assign(vc, -1);
        for (int v = 0; v < o.a_vertices; ++v)
            next.origin_key[v] = s.origin_key[v], next.origin_vertex[v] = s.origin_vertex[v];
        for (int v = 0; v < o.b_vertices; ++v)
            next.origin_key[o.a_vertices + v] = static_cast<int>(k), next.origin_vertex[o.a_vertices + v] = v;
        s.sphere = o.positions, s.triangles = o.triangles;
        s.located = std::move(next.located), s.containing = std::move(next.containing);
        s.origin_key = std::move(next.origin_key), s.origin_vertex = std::move(next.origin_vertex);
    }
    s.overlay_ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
    return s;
}

}  // namespace shapeblend
