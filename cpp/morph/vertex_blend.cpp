#include "morph/vertex_blend.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <numeric>

#include "core/errors.h"
#include "core/geometry.h"
#include "core/timing.h"
#include "morph/key_placement.h"
#include "morph/vertex_correspondence.h"

namespace shapeblend {
namespace {

/// How close the w = 1 positions (v_ave) of a blended part come to its reference part, in world
/// units (PartCorrespondence::distance scaled by the target's placement).
PartDeviation deviation(const PartCorrespondence& correspondence, double scale) {
    PartDeviation result;
    for (const double d : correspondence.distance) {
        result.max_distance = std::max(result.max_distance, d);
        result.mean_distance += d;
    }
    result.max_distance *= scale;
    result.mean_distance *= scale / static_cast<double>(std::max<std::size_t>(1, correspondence.distance.size()));
    return result;
}

/// The union of parts `ids` as one part: their vertices (ascending, once each) and triangles.
Part union_part(const std::vector<Part>& parts, const std::vector<int>& ids) {
    if (ids.size() == 1) return parts[static_cast<std::size_t>(ids[0])];
    Part u;
    for (const int id : ids) {
        const Part& part = parts[static_cast<std::size_t>(id)];
        u.vertices.insert(u.vertices.end(), part.vertices.begin(), part.vertices.end());
        u.triangles.insert(u.triangles.end(), part.triangles.begin(), part.triangles.end());
    }
    std::sort(u.vertices.begin(), u.vertices.end());
    u.vertices.erase(std::unique(u.vertices.begin(), u.vertices.end()), u.vertices.end());
    return u;
}

/// The rows of `whole` (a correspondence of a union of parts) that belong to `part`'s vertices.
PartCorrespondence restrict_to(const PartCorrespondence& whole, const Part& part) {
    if (whole.vertices == part.vertices) return whole;
    PartCorrespondence r;
    r.original_axis = whole.original_axis, r.reference_axis = whole.reference_axis, r.rotation = whole.rotation;
    r.vertices = part.vertices;
    r.average.resize(static_cast<Eigen::Index>(part.vertices.size()), 3);
    r.distance.resize(part.vertices.size());
    for (std::size_t i = 0; i < part.vertices.size(); ++i) {
        const auto at = std::lower_bound(whole.vertices.begin(), whole.vertices.end(), part.vertices[i]) - whole.vertices.begin();
        r.average.row(static_cast<Eigen::Index>(i)) = whole.average.row(at);
        r.distance[i] = whole.distance[static_cast<std::size_t>(at)];
    }
    return r;
}

}  // namespace

void check_weights(const std::vector<double>& weights) {
    if (weights.empty()) throw InvalidInput("weights are empty; give at least one blend weight in [0, 1]");
    for (std::size_t i = 0; i < weights.size(); ++i) {
        if (!std::isfinite(weights[i]) || weights[i] < 0.0 || weights[i] > 1.0)
            throw InvalidInput("weight " + std::to_string(i) + " is " + std::to_string(weights[i]) +
                               "; weights must lie in [0, 1] (0 = source, 1 = target)");
        if (i > 0 && !(weights[i] > weights[i - 1]))
            throw InvalidInput("weights must be strictly ascending, but weight " + std::to_string(i) + " (" +
                               std::to_string(weights[i]) + ") does not exceed the one before it (" +
                               std::to_string(weights[i - 1]) + ")");
    }
}

void write_source_keys(const RowMatrixX3d& world, const RowMatrixX3d& Vs, const RowMatrixX3i& triangles,
                       const std::vector<Part>& parts, const PairReport& report, const std::vector<BlendedPart>& blended,
                       const std::vector<double>& weights, SizeMode size, MorphSequence& sequence, const Progress& progress) {
    const auto N = static_cast<int>(world.rows());
    const std::vector<int> uses = part_uses(parts, N);
    sequence.weights = weights;
    sequence.vertex_count = N;
    sequence.keys.resize(weights.size() * 3 * static_cast<std::size_t>(N));
    RowMatrixX3d positions(N, 3), moved(N, 3), placed(N, 3);
    // The source vertices at w (normalized space): eq. 7 per blended part, re-linked (§6).
    const auto blend_at = [&](double w) {
        blend_vertices(Vs, blended, uses, w, positions);
        if (report.relinking.connections.empty()) return;
        const std::vector<Vector3> t = relink_translations(report.relinking, positions, w, static_cast<int>(parts.size()));
        moved = positions;
        for (std::size_t p = 0; p < parts.size(); ++p)
            if (!t[p].isZero())
                for (const int v : parts[p].vertices) moved.row(v) += t[p].transpose() / uses[v];
        positions.swap(moved);
    };
    // SizeMode::Shape: the normalized sizes of the ends (the last key only approximates the target), the
    // in-betweens' size track between them, and eq. 7's straight path retimed so that its normalized form
    // moves evenly: D(u), the mean distance of the path's normalized form at u from the source's, sampled
    // at u = i/16, and w ↦ u with D(u)/D(1) = w (piecewise linear; D made non-decreasing).
    double first_size = 1.0, last_size = 1.0;
    constexpr int kTimes = 16;
    std::vector<double> times, distance;
    if (size == SizeMode::Shape) {
        const SurfaceExtent first = surface_extent(Vs, triangles);
        first_size = first.size;
        const RowMatrixX3d first_form = (Vs.rowwise() - first.centre.transpose()) / first.size;
        for (int i = 0; i <= kTimes; ++i) {
            const double u = static_cast<double>(i) / kTimes;
            blend_at(u);
            const SurfaceExtent e = surface_extent(positions, triangles);
            double sum = 0.0;
            int used = 0;
            for (Eigen::Index v = 0; v < N; ++v)
                if (uses[v] > 0)
                    sum += ((positions.row(v) - e.centre.transpose()) / e.size - first_form.row(v)).norm(), ++used;
            times.push_back(u);
            distance.push_back(std::max(distance.empty() ? 0.0 : distance.back(), used ? sum / used : 0.0));
            if (i == kTimes) last_size = e.size;
        }
    }
    const auto retimed = [&](double w) {
        if (times.empty() || w >= 1.0 || !(distance.back() > 0.0)) return w;
        const double goal = w * distance.back();
        const auto i = static_cast<std::size_t>(std::upper_bound(distance.begin(), distance.end(), goal) - distance.begin());
        if (i == 0) return 0.0;
        if (i >= distance.size()) return 1.0;
        const double span = distance[i] - distance[i - 1];
        return times[i - 1] + (span > 0.0 ? (goal - distance[i - 1]) / span : 0.0) * (times[i] - times[i - 1]);
    };
    for (std::size_t k = 0; k < weights.size(); ++k) {
        const double w = weights[k];
        Eigen::Map<RowMatrixX3f> key(sequence.keys.data() + 3 * static_cast<std::size_t>(N) * k, N, 3);
        key = world.cast<float>();  // w = 0, and vertices no face uses, stay as they are
        if (w > 0.0) {
            blend_at(retimed(w));
            KeyPlacement at = key_placement(report.alignment, size, w);
            at.unit = std::pow(first_size, 1.0 - w) * std::pow(last_size, w);
            place_positions(at, at.renormalize ? surface_extent(positions, triangles) : SurfaceExtent{},
                            positions, placed);
            for (Eigen::Index v = 0; v < N; ++v)
                if (uses[v] > 0) key.row(v) = placed.row(v).cast<float>();
        }
        progress.report(0.8 + 0.2 * static_cast<double>(k + 1) / static_cast<double>(weights.size()), "write keys");
    }
}

void copy_source_topology(const Shape& source, MorphSequence& sequence) {
    const int N = source.vertex_count();
    sequence.face_indices = source.face_indices;
    sequence.face_offsets = source.face_offsets;
    sequence.vertex_shape.assign(static_cast<std::size_t>(N), 0);
    sequence.vertex_index.resize(static_cast<std::size_t>(N));
    std::iota(sequence.vertex_index.begin(), sequence.vertex_index.end(), 0);
    sequence.face_shape.assign(static_cast<std::size_t>(source.face_count()), 0);
    sequence.face_index.resize(static_cast<std::size_t>(source.face_count()));
    std::iota(sequence.face_index.begin(), sequence.face_index.end(), 0);
}

VertexBlendResult morph_vertex_blend(const Shape& source, const Shape& target, const VertexBlendOptions& options,
                                     const Progress& progress) {
    const auto start = Clock::now();
    check_weights(options.weights);
    VertexBlendResult result;
    VertexBlendReport& report = result.report;
    const PreparedPair pair = prepare_pair(source, target, options, report, progress, 0.0, 0.1);
    const RowMatrixX3d& Vs = pair.source_vertices;
    const RowMatrixX3d& Vt = pair.target_vertices;
    const Triangulation& source_triangles = pair.source_triangles;
    const Triangulation& target_triangles = pair.target_triangles;
    const std::vector<Part>& source_parts = pair.source_parts;
    const std::vector<Part>& target_parts = pair.target_parts;
    const std::vector<SurfaceMoments>& source_moments = pair.source_moments;
    const std::vector<SurfaceMoments>& target_moments = pair.target_moments;

    // §5.1 correspondences of the blending groups: a group's parts are one original part and one
    // reference part (their unions), so a body corresponds to all the pieces it covers (issue 12 item 1).
    progress.report(0.3, "correspond vertices");
    auto t0 = Clock::now();
    std::vector<PartCorrespondence> correspondences(source_parts.size());
    std::vector<BlendedPart> blended(source_parts.size());
    // The reference parts: the target parts, then the union of each group with several target parts
    // (what re-linking reads as a blended part's target part).
    std::vector<Part> references = target_parts;
    std::vector<int> reference_of_group(report.matching.groups.size(), -1);
    std::vector<char> done(report.matching.groups.size(), 0);
    for (std::size_t i = 0; i < report.blended_parts.size(); ++i) {
        const int g = report.matching.group_of_source[static_cast<std::size_t>(report.blended_parts[i])];
        if (done[static_cast<std::size_t>(g)]++) continue;
        const PartGroup& group = report.matching.groups[static_cast<std::size_t>(g)];
        const Part original = union_part(source_parts, group.source);
        int reference = group.target[0];
        if (group.target.size() > 1) reference = static_cast<int>(references.size()), references.push_back(union_part(target_parts, group.target));
        reference_of_group[static_cast<std::size_t>(g)] = reference;
        const SurfaceMoments original_moments = group.source.size() == 1 ? source_moments[static_cast<std::size_t>(group.source[0])]
            : surface_moments(Vs, source_triangles.triangles, original.triangles);
        const SurfaceMoments reference_moments = group.target.size() == 1 ? target_moments[static_cast<std::size_t>(group.target[0])]
            : surface_moments(Vt, target_triangles.triangles, references[static_cast<std::size_t>(reference)].triangles);
        const PartCorrespondence whole = correspond_part(Vs, source_triangles.triangles, original, original_moments, Vt,
                                                         target_triangles.triangles, references[static_cast<std::size_t>(reference)],
                                                         reference_moments);
        for (const int p : group.source) correspondences[static_cast<std::size_t>(p)] = restrict_to(whole, source_parts[static_cast<std::size_t>(p)]);
        progress.report(0.3 + 0.4 * static_cast<double>(i + 1) / static_cast<double>(report.blended_parts.size()),
                        "correspond vertices");
    }
    for (const int p : report.blended_parts) {
        const int g = report.matching.group_of_source[static_cast<std::size_t>(p)];
        blended[static_cast<std::size_t>(p)] = {reference_of_group[static_cast<std::size_t>(g)], &correspondences[static_cast<std::size_t>(p)].vertices,
                                                &correspondences[static_cast<std::size_t>(p)].average};
        report.deviations.push_back(deviation(correspondences[static_cast<std::size_t>(p)], report.alignment.target.scale));
        report.deviations.back().source_part = p;
        report.deviations.back().group = g;
    }
    report.ms_correspond = ms_since(t0);

    // §6 re-linking plan.
    t0 = Clock::now();
    if (options.relink && source_parts.size() > 1)
        report.relinking = plan_relinking(Vs, source_parts, Vt, references, blended, options.relinking);
    report.ms_relink = ms_since(t0);

    // Keys: eq. 7 per blended part, mean over the parts sharing a vertex, re-linked, placed.
    progress.report(0.8, "write keys");
    t0 = Clock::now();
    write_source_keys(source.vertices, Vs, source_triangles.triangles, source_parts, report, blended, options.weights,
                      options.size, result.sequence, progress);
    report.ms_keys = ms_since(t0);
    copy_source_topology(source, result.sequence);
    report.ms_total = ms_since(start);
    progress.report(1.0, "done");
    return result;
}

}  // namespace shapeblend
