#include "morph/pair_preparation.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <string>
#include <tuple>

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

std::string labels(const Shape& shape, const std::vector<int>& ids) {
    std::string out = "[";
    for (const int id : ids) out += (out.size() > 1 ? ", " : "") + std::to_string(shape.part_labels[static_cast<std::size_t>(id)]);
    return out + "]";
}

/// Explicit groups name existing parts, each at most once, and have parts on both sides.
void check_groups(const std::vector<PartGroup>& groups, int source_parts, int target_parts) {
    std::vector<char> used_source(static_cast<std::size_t>(source_parts), 0), used_target(static_cast<std::size_t>(target_parts), 0);
    for (std::size_t g = 0; g < groups.size(); ++g) {
        const std::string which = "pairs[" + std::to_string(g) + "]";
        if (groups[g].source.empty() || groups[g].target.empty())
            throw InvalidInput(which + " needs at least one source part and one target part");
        for (const auto& [ids, used, side, count] :
             {std::tuple{&groups[g].source, &used_source, "source", source_parts},
              std::tuple{&groups[g].target, &used_target, "target", target_parts}})
            for (const int id : *ids) {
                if (id < 0 || id >= count)
                    throw InvalidInput(which + " names " + side + " part " + std::to_string(id) + " of " + std::to_string(count));
                if ((*used)[static_cast<std::size_t>(id)]++)
                    throw InvalidInput(which + " names a " + std::string(side) +
                                       " part that an earlier pair already names; each part belongs to one pair at most");
            }
    }
}

}  // namespace

PreparedPair prepare_pair(const Shape& source, const Shape& target, const PairOptions& options, PairReport& report,
                          const Progress& progress, double preprocess_at, double match_at, bool single_parts) {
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
    check_groups(options.matching.explicit_groups, source.part_count(), target.part_count());
    if (single_parts)
        for (const PartGroup& group : options.matching.explicit_groups)
            if (group.source.size() > 1 || group.target.size() > 1)
                throw Unsupported("the pair of source parts " + labels(source, group.source) + " and target parts " +
                                  labels(target, group.target) +
                                  " is a group of several parts, whose union is not one closed genus-0 surface this "
                                  "method can map onto the sphere; pair single parts, or use the vertex blend");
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
    MatchingOptions matching = options.matching;
    if (single_parts) matching.rule = MatchingRule::OneToOne;
    report.matching = match_part_groups(
        part_points(pair.source_vertices, pair.source_triangles, pair.source_parts, pair.source_moments, options,
                    options.seed),
        part_points(pair.target_vertices, pair.target_triangles, pair.target_parts, pair.target_moments, options,
                    options.seed + 0x9e3779b97f4a7c15ULL),
        matching);
    report.ms_match = ms_since(t0);

    // §7: which matched pairs blend.
    std::vector<char> selected(pair.source_parts.size(), options.blend_parts.empty() ? 1 : 0);
    for (const int p : options.blend_parts) selected[p] = 1;
    for (std::size_t p = 0; p < pair.source_parts.size(); ++p)
        if (selected[p] && report.matching.group_of_source[p] >= 0) report.blended_parts.push_back(static_cast<int>(p));
    return pair;
}

}  // namespace shapeblend
