#include "contour/contour_blend.h"

#include <algorithm>
#include <string>
#include <utility>

#include "contour/imesh_slice.h"
#include "contour/imesh_subdivision.h"
#include "contour/initial_imesh.h"
#include "core/errors.h"
#include "core/timing.h"

namespace shapeblend {
namespace {

/// blend.warp = warp and, for a warp, its argument: (x̂, ŷ, 0) in the I-mesh's bounding box.
void set_warp(ContourBlend& blend, Warp warp) {
    blend.warp = std::move(warp);
    if (blend.warp.control.empty()) return;
    const RowMatrixX3d& X = blend.mesh.vertices;
    const Eigen::RowVector2d lo = X.leftCols<2>().colwise().minCoeff(), hi = X.leftCols<2>().colwise().maxCoeff();
    blend.normalized = RowMatrixX3d::Zero(X.rows(), 3);
    blend.normalized.leftCols<2>() = (X.leftCols<2>().rowwise() - lo).array().rowwise() / (hi - lo).array().max(1e-300);
}

}  // namespace

ContourBlend blend_contours(std::vector<ContourKey> keys, const std::vector<double>& key_times,
                            const ContourBlendOptions& options) {
    const auto start = Clock::now();
    const int K = static_cast<int>(keys.size());
    if (K < 2) throw InvalidInput("contour blending needs at least two key shapes, got " + std::to_string(K));
    if (static_cast<int>(key_times.size()) != K)
        throw InvalidInput("key_times has " + std::to_string(key_times.size()) + " values for " + std::to_string(K) + " keys");
    if (key_times.front() != 0.0 || key_times.back() != 1.0)
        throw InvalidInput("key_times must start at 0 and end at 1 (the first and the last key shape)");
    for (int k = 1; k < K; ++k)
        if (!(key_times[k] > key_times[k - 1]))
            throw InvalidInput("key_times must be strictly increasing, got " + std::to_string(key_times[k - 1]) + " then " +
                               std::to_string(key_times[k]) + " (keys " + std::to_string(k - 1) + " and " + std::to_string(k) + ")");
    if (options.subdivision < 0 || options.subdivision > 5)
        throw InvalidInput("subdivision must be 0 to 5 levels (each multiplies the triangles by 4), got " +
                           std::to_string(options.subdivision));
    check_warp(options.warp);
    if (options.loop_pairs && static_cast<int>(options.loop_pairs->size()) != K - 1)
        throw InvalidInput("loop_pairs needs one list per span between consecutive keys (" + std::to_string(K - 1) +
                           "), got " + std::to_string(options.loop_pairs->size()));
    for (int k = 0; k < K; ++k) {
        check_contour_key(keys[k], k);
        const std::vector<bool> reversed = orient_by_nesting(keys[k].loops);
        for (std::size_t l = 0; l < reversed.size() && l < keys[k].sharp.size(); ++l)
            if (reversed[l]) std::reverse(keys[k].sharp[l].begin(), keys[k].sharp[l].end());
    }
    ContourBlend blend;
    ContourBlendReport& r = blend.report;
    std::vector<std::vector<LoopGroup>> groups;
    for (int s = 0; s + 1 < K; ++s) {
        r.loop_pairs.push_back(options.loop_pairs ? (*options.loop_pairs)[s] : pair_loops(keys[s].loops, keys[s + 1].loops));
        groups.push_back(group_loops(static_cast<int>(keys[s].loops.size()), static_cast<int>(keys[s + 1].loops.size()),
                                     r.loop_pairs.back(), s));
    }
    auto t0 = Clock::now();
    ContourIMesh mesh = initial_imesh(keys, key_times, groups);
    r.initial_vertices = mesh.vertex_count();
    r.initial_triangles = static_cast<int>(mesh.triangles.rows());
    r.ms_initial = ms_since(t0);
    t0 = Clock::now();
    for (int level = 0; level < options.subdivision; ++level) mesh = subdivide(mesh);
    r.ms_subdivide = ms_since(t0);
    if (!options.optimize && !options.pulls.empty())
        throw InvalidInput("pulls (exaggerated shapes, §2.4.3) are constraints of the optimization: keep optimize on");
    if (options.optimize) optimize_imesh(mesh, &r.optimization, options.pulls);
    blend.mesh = std::move(mesh);
    set_warp(blend, options.warp);
    r.ms_total = ms_since(start);
    return blend;
}

ContourBlend sliceable_imesh(RowMatrixX3d vertices, RowMatrixX3i triangles, std::vector<double> key_times, Warp warp,
                             std::vector<std::int8_t> diagonal) {
    if (key_times.size() < 2 || key_times.front() != 0.0 || key_times.back() != 1.0 ||
        !std::is_sorted(key_times.begin(), key_times.end()))
        throw InvalidInput("an I-mesh's key times must ascend from 0 to 1 (at least two)");
    const Eigen::Index n = vertices.rows();
    if (triangles.size() && (triangles.minCoeff() < 0 || triangles.maxCoeff() >= n))
        throw InvalidInput("the I-mesh's triangles index vertices outside its " + std::to_string(n) + " vertices");
    if (n && (!vertices.allFinite() || vertices.col(2).minCoeff() < 0.0 || vertices.col(2).maxCoeff() > 1.0))
        throw InvalidInput("the I-mesh's t (third column) must be finite and in [0, 1]");
    if (!diagonal.empty() && (diagonal.size() != static_cast<std::size_t>(triangles.rows()) ||
                              std::any_of(diagonal.begin(), diagonal.end(), [](std::int8_t e) { return e < -1 || e > 2; })))
        throw InvalidInput("the I-mesh's diagonals must be one edge index (-1, 0, 1 or 2) per triangle");
    check_warp(warp);
    ContourBlend blend;
    blend.mesh.vertices = std::move(vertices);
    blend.mesh.triangles = std::move(triangles);
    blend.mesh.key_of.assign(static_cast<std::size_t>(n), -1);
    blend.mesh.t_fixed.assign(static_cast<std::size_t>(n), 0);
    blend.mesh.in_cap.assign(static_cast<std::size_t>(blend.mesh.triangles.rows()), 0);
    blend.mesh.diagonal = std::move(diagonal);
    blend.mesh.key_times = std::move(key_times);
    set_warp(blend, std::move(warp));
    return blend;
}

std::vector<Contour> ContourBlend::slice(double w) const {
    if (!(w >= 0.0 && w <= 1.0)) throw InvalidInput("the slice weight must be in [0, 1], got " + std::to_string(w));
    if (warp.control.empty()) return slice_imesh(mesh, w);
    return slice_imesh(mesh, w, vertex_progress(warp, normalized, w));
}

}  // namespace shapeblend
