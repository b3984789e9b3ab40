#include "morph/pair_preparation.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <string>

#include "analysis/normalization.h"
#include "core/errors.h"
#include "core/timing.h"

namespace shapeblend {
namespace {

std::vector<SurfaceMoments> part_moments(const RowMatrixX3d& V, const Triangulation& triangulation,
                                         const std::vector<Part>& parts) {
    std::vector<SurfaceMoments> result(parts.size());
    for (std::size_t p = 0; p < parts.size(); ++p)
        result[p] = surface_moments(V, triangulation.triangles, parts[p].triangles);
    return result;
}

std::vector<PartPoints> part_points(const RowMatrixX3d& V, const Triangulation& triangulation,
                                    const std::vector<Part>& parts, const std::vector<SurfaceMoments>& moments,
                                    const PairOptions& options, std::uint64_t seed) {
    constexpr int kMinimumSamples = 16;
    std::vector<PartPoints> result;
    result.reserve(parts.size());
    for (std::size_t p = 0; p < parts.size(); ++p) {
        const double wanted = std::ceil(moments[p].area / (options.sample_spacing * options.sample_spacing));
        const int count = static_cast<int>(
            std::clamp(wanted, static_cast<double>(std::min(kMinimumSamples, options.samples_per_part)),
                       static_cast<double>(options.samples_per_part)));
        result.emplace_back(sample_surface(V, triangulation.triangles, parts[p].triangles, count, seed + p));
    }
    return result;
}

}  // namespace

PreparedPair prepare_pair(const Shape& source, const Shape& target, const PairOptions& options, PairReport& report,
                          const Progress& progress, double preprocess_at, double match_at) {
    if (options.samples_per_part < 1)
        throw InvalidInput("samples_per_part is " + std::to_string(options.samples_per_part) + "; it must be at least 1");
    if (!(options.sample_spacing > 0.0) || !std::isfinite(options.sample_spacing))
        throw InvalidInput("sample_spacing must be a positive number (a fraction of the shape size, e.g. 0.01)");
    if (!(options.matching.similarity_threshold > 0.0))
        throw InvalidInput("similarity_threshold must be positive (a fraction of the shape size, e.g. 0.25)");
    for (const int p : options.blend_parts)
        if (p < 0 || p >= source.part_count())
            throw InvalidInput("blend_parts names part " + std::to_string(p) + " but the source has " +
                               std::to_string(source.part_count()) + " parts");
    PreparedPair pair;

    // §3 preprocessing: size unitization and orientation normalization.
    progress.report(preprocess_at, "preprocess");
    auto t0 = Clock::now();
    pair.source_triangles = triangulate(source);
    pair.target_triangles = triangulate(target);
    const ShapeFrame source_frame = shape_frame(source, pair.source_triangles);
    const ShapeFrame target_frame = shape_frame(target, pair.target_triangles);
    report.alignment = align_pair(source, pair.source_triangles, source_frame, target, pair.target_triangles,
                                target_frame, options.alignment);
    pair.source_vertices = report.alignment.source.apply(source.vertices);
    pair.target_vertices = report.alignment.target.apply(target.vertices);
    pair.source_parts = split_parts(source, pair.source_triangles);
    pair.target_parts = split_parts(target, pair.target_triangles);
    pair.source_moments = part_moments(pair.source_vertices, pair.source_triangles, pair.source_parts);
    pair.target_moments = part_moments(pair.target_vertices, pair.target_triangles, pair.target_parts);
    report.ms_preprocess = ms_since(t0);

    // §4 part matching.
    progress.report(match_at, "match parts");
    t0 = Clock::now();
    report.matching = match_parts(
        part_points(pair.source_vertices, pair.source_triangles, pair.source_parts, pair.source_moments, options,
                    options.seed),
        part_points(pair.target_vertices, pair.target_triangles, pair.target_parts, pair.target_moments, options,
                    options.seed + 0x9e3779b97f4a7c15ULL),
        options.matching);
    report.ms_match = ms_since(t0);

    // §7: which matched pairs blend.
    std::vector<char> selected(pair.source_parts.size(), options.blend_parts.empty() ? 1 : 0);
    for (const int p : options.blend_parts) selected[p] = 1;
    for (std::size_t p = 0; p < pair.source_parts.size(); ++p)
        if (selected[p] && report.matching.target_of_source[p] >= 0) report.blended_parts.push_back(static_cast<int>(p));
    return pair;
}

}  // namespace shapeblend
