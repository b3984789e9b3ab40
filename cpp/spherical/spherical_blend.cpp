#include "spherical/spherical_blend.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <exception>
#include <future>
#include <limits>
#include <numeric>

#include "core/errors.h"
#include "core/spatial.h"
#include "core/timing.h"
#include "morph/key_placement.h"
#include "morph/vertex_blend.h"
#include "morph/vertex_correspondence.h"
#include "spherical/corner_maps.h"
#include "spherical/part_normalization.h"

namespace shapeblend {
namespace {

/// One part as a mesh of its own: local vertices (Part::vertices order) and triangles.
struct PartMesh {
    RowMatrixX3d vertices;        ///< #v×3 (common normalized space)
    RowMatrixX3i triangles;       ///< #t×3 local ids (Part::triangles order)
};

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

/// The mean of the vertices of `ids` within (closest distance + tolerance) of the vertices
/// `other`: where a one-to-null part attaches to its neighbour (the nearest vertex set of §6).
Vector3 attachment_point(const RowMatrixX3d& V, const std::vector<int>& ids, const std::vector<int>& other,
                         double tolerance, double* gap = nullptr) {
    RowMatrixX3d points(static_cast<Eigen::Index>(other.size()), 3);
    for (std::size_t i = 0; i < other.size(); ++i) points.row(static_cast<Eigen::Index>(i)) = V.row(other[i]);
    const PointIndex index(points);
    std::vector<double> d(ids.size());
    for (std::size_t i = 0; i < ids.size(); ++i) d[i] = std::sqrt(index.nearest(V.row(ids[i])).squared_distance);
    const double closest = *std::min_element(d.begin(), d.end());
    if (gap) *gap = closest;
    Vector3 sum = Vector3::Zero();
    int n = 0;
    for (std::size_t i = 0; i < ids.size(); ++i)
        if (d[i] <= closest + tolerance) sum += V.row(ids[i]).transpose(), ++n;
    return sum / n;
}

Vector3 centroid_of(const RowMatrixX3d& V, const std::vector<int>& ids) {
    Vector3 sum = Vector3::Zero();
    for (const int v : ids) sum += V.row(v).transpose();
    return sum / static_cast<double>(std::max<std::size_t>(1, ids.size()));
}

/// What one block of output vertices is and how it moves.
struct Block {
    enum Kind { Combined, SourcePart, SourceOnly, TargetOnly } kind;
    int part = -1;           ///< source part (target part for TargetOnly)
    int pair = -1;           ///< index into the pairs (Combined, or SourcePart on the fallback)
    int first = 0, count = 0;  ///< output vertices [first, first + count)
    int mover = -1;          ///< source part whose re-linking translation moves the block (-1: none)
    Vector3 attachment = Vector3::Zero();  ///< one-to-null parts collapse here (normalized space)
};

/// A pair's data for the keys.
struct PairGeometry {
    RowMatrixX3d source_world;      ///< #Vc×3 V_c-o in the source's world coordinates (key 0 exactly)
    RowMatrixX3d source, target;    ///< #Vc×3 V_c-o and V_c-r, normalized space
    PartCorrespondence fallback;    ///< the vertex blend's v_ave (fallback pairs)
    RowMatrixX3d source_average;    ///< #(part vertices)×3 w = 1 positions of the source part's vertices (re-linking)
};

}  // namespace

SphericalBlendResult morph_spherical(const Shape& source, const Shape& target, const SphericalBlendOptions& options,
                                     const Progress& progress) {
    const auto start = Clock::now();
    check_weights(options.weights);
    SphericalBlendResult result;
    SphericalBlendReport& report = result.report;
    const PreparedPair pair = prepare_pair(source, target, options, report, progress, 0.0, 0.05);
    const RowMatrixX3d& Vs = pair.source_vertices;
    const RowMatrixX3d& Vt = pair.target_vertices;
    const std::vector<Part>& source_parts = pair.source_parts;
    const std::vector<Part>& target_parts = pair.target_parts;
    const std::vector<int> source_first = first_triangles(pair.source_triangles, source.face_count());
    const std::vector<int> target_first = first_triangles(pair.target_triangles, target.face_count());
    const auto part_name = [](const Shape& shape, const char* role, int p) {
        return std::string(role) + " part " + std::to_string(shape.part_labels[p]) + " of '" + shape.name + "'";
    };

    // §5.2.1–§5.2.2 per blending pair: normalize, close, parameterize, combine into M_c.
    MorphSequence& sequence = result.sequence;
    sequence.corner_maps.resize(2);
    std::vector<PairGeometry> geometry(report.blended_parts.size());
    std::vector<int> pair_of(source_parts.size(), -1);
    std::vector<SphericalOverlay> overlays(report.blended_parts.size());
    std::vector<std::array<SphericalPart, 2>> embedded(report.blended_parts.size());
    for (std::size_t i = 0; i < report.blended_parts.size(); ++i) {
        const int p = report.blended_parts[i], t = report.matching.target_of_source[p];
        pair_of[p] = static_cast<int>(i);
        SphericalPairReport r;
        r.source_part = p, r.target_part = t;
        r.source_vertices = static_cast<int>(source_parts[p].vertices.size());
        r.target_vertices = static_cast<int>(target_parts[t].vertices.size());
        const PartMesh a = part_mesh(Vs, pair.source_triangles, source_parts[p]);
        const PartMesh b = part_mesh(Vt, pair.target_triangles, target_parts[t]);
        PartPairNormalization n;
        if (options.normalize_parts)
            n = normalize_part_pair(a.vertices, pair.source_moments[p], b.vertices, pair.target_moments[t],
                                    options.alignment.max_rotation);
        r.normalization_degrees = n.rotation_degrees;
        auto t0 = Clock::now();
        try {
            // (one after the other: on this project's 2-core machines a second thread made the
            // parameterizations no faster and the overlay after them slower, measured)
            const EmbeddingOptions embedding{options.fill_holes, options.hole_filling, options.parameterization};
            SphericalPart sa = embed_part(a.vertices, a.triangles, n.original, pair.source_moments[p].centroid, embedding,
                                          part_name(source, "source", p));
            SphericalPart sb = embed_part(b.vertices, b.triangles, n.reference, pair.target_moments[t].centroid, embedding,
                                          part_name(target, "target", t));
            embedded[i] = {std::move(sa), std::move(sb)};
        } catch (const Unsupported& e) {
            if (!options.vertex_blend_fallback)
                throw Unsupported(std::string("the spherical blend needs closed genus-0 parts, but ") + e.what() +
                                  ". Allow the vertex-blend fallback for such pairs, or use the vertex blend");
            r.vertex_blend = true;
            r.reason = e.what();
        }
        r.ms_parameterize = ms_since(t0);
        report.ms_parameterize += r.ms_parameterize;
        PairGeometry& g = geometry[i];
        if (r.vertex_blend) {
            g.fallback = correspond_part(Vs, pair.source_triangles.triangles, source_parts[p], pair.source_moments[p], Vt,
                                         pair.target_triangles.triangles, target_parts[t], pair.target_moments[t]);
            g.source_average = g.fallback.average;
        } else {
            const SphericalPart& sa = embedded[i][0];
            const SphericalPart& sb = embedded[i][1];
            r.source_holes = sa.mesh.holes, r.target_holes = sb.mesh.holes;
            r.source_inverted = sa.embedding.inverted_triangles, r.target_inverted = sb.embedding.inverted_triangles;
            r.source_paper_method = sa.embedding.paper_method, r.target_paper_method = sb.embedding.paper_method;
            t0 = Clock::now();
            overlays[i] = spherical_overlay(sa.sphere, sa.mesh.triangles, sb.sphere, sb.mesh.triangles, options.overlay);
            r.ms_overlay = ms_since(t0);
            report.ms_overlay += r.ms_overlay;
            const SphericalOverlay& o = overlays[i];
            r.combined_vertices = static_cast<int>(o.positions.rows());
            r.combined_triangles = static_cast<int>(o.triangles.rows());
            r.crossings = o.crossings;
            r.combined_inverted = o.inverted_triangles;
            r.overlay_rotated = o.rotated;
            // §5.2.3: V_c-o and V_c-r by barycentric coordinates in the containing triangles / edges
            const int nc = r.combined_vertices;
            RowMatrixX3d a_world(sa.mesh.vertices.rows(), 3);
            for (int v = 0; v < sa.mesh.input_vertices; ++v) a_world.row(v) = source.vertices.row(source_parts[p].vertices[v]);
            for (Eigen::Index v = sa.mesh.input_vertices; v < a_world.rows(); ++v)  // hole-filling vertices
                a_world.row(v) = sa.mesh.vertices.row(v) * report.alignment.source.scale + report.alignment.source.centre.transpose();
            g.source_world.resize(nc, 3), g.source.resize(nc, 3), g.target.resize(nc, 3);
            for (int v = 0; v < nc; ++v) {
                g.source_world.row(v) = location_point(o.in_a[v], sa.mesh.triangles, a_world).transpose();
                g.source.row(v) = location_point(o.in_a[v], sa.mesh.triangles, sa.mesh.vertices).transpose();
                g.target.row(v) = location_point(o.in_b[v], sb.mesh.triangles, sb.mesh.vertices).transpose();
            }
            for (int v = 0; v < sa.mesh.input_vertices; ++v) g.source_world.row(v) = source.vertices.row(source_parts[p].vertices[v]);
            g.source_average = g.target.topRows(sa.mesh.input_vertices);
        }
        report.pairs.push_back(std::move(r));
        progress.report(0.1 + 0.7 * static_cast<double>(i + 1) / static_cast<double>(report.blended_parts.size()),
                        "parameterize and combine parts");
    }

    // §6 re-linking plan, with each blending pair's w = 1 positions of its source vertices.
    auto t0 = Clock::now();
    std::vector<BlendedPart> blended(source_parts.size());
    for (std::size_t i = 0; i < report.blended_parts.size(); ++i) {
        const int p = report.blended_parts[i];
        blended[p] = {report.matching.target_of_source[p], &source_parts[p].vertices, &geometry[i].source_average};
    }
    if (options.relink && source_parts.size() > 1)
        report.relinking = plan_relinking(Vs, source_parts, Vt, target_parts, blended, options.relinking);
    report.ms_relink = ms_since(t0);

    // The output topology: one block per source part, then the target-only parts.
    std::vector<Block> blocks;
    int vertex_count = 0;
    const auto add_polygons = [&](const Shape& shape, int shape_id, const std::vector<int>& faces, const std::vector<int>& local_of,
                                  int first) {
        for (const int f : faces) {
            for (int c = shape.face_offsets[f]; c < shape.face_offsets[f + 1]; ++c)
                sequence.face_indices.push_back(first + local_of[static_cast<std::size_t>(shape.face_indices[c])]);
            sequence.face_offsets.push_back(static_cast<int>(sequence.face_indices.size()));
            sequence.face_shape.push_back(shape_id);
            sequence.face_index.push_back(f);
        }
        append_copied_corners(sequence.corner_maps[shape_id], shape, faces);
        const std::size_t corners = static_cast<std::size_t>(sequence.face_offsets.back()) -
                                    sequence.corner_maps[1 - shape_id].face.size();
        append_no_corners(sequence.corner_maps[1 - shape_id], corners);
    };
    const auto add_part_vertices = [&](int shape_id, const Part& part) {
        for (const int v : part.vertices) sequence.vertex_shape.push_back(shape_id), sequence.vertex_index.push_back(v);
    };
    std::vector<int> local_of_source(static_cast<std::size_t>(source.vertex_count()), -1),
        local_of_target(static_cast<std::size_t>(target.vertex_count()), -1);
    {  // reserve the output: M_c of every blending pair, the polygons of every other part
        std::size_t vertices = 0, faces = 0, corners = 0;
        for (std::size_t p = 0; p < source_parts.size(); ++p) {
            const int i = pair_of[p];
            if (i >= 0 && !report.pairs[static_cast<std::size_t>(i)].vertex_blend) {
                const SphericalOverlay& o = overlays[static_cast<std::size_t>(i)];
                vertices += static_cast<std::size_t>(o.positions.rows());
                faces += static_cast<std::size_t>(o.triangles.rows());
                corners += 3 * static_cast<std::size_t>(o.triangles.rows());
            } else {
                vertices += source_parts[p].vertices.size();
                faces += source_parts[p].triangles.size();  // at least the polygons
                corners += 3 * source_parts[p].triangles.size();
            }
        }
        for (const Part& part : target_parts)
            vertices += part.vertices.size(), faces += part.triangles.size(), corners += 3 * part.triangles.size();
        sequence.vertex_shape.reserve(vertices), sequence.vertex_index.reserve(vertices);
        sequence.face_offsets.reserve(faces + 1), sequence.face_shape.reserve(faces), sequence.face_index.reserve(faces);
        sequence.face_indices.reserve(corners);
        for (CornerMap& map : sequence.corner_maps) {
            map.face.reserve(corners), map.corners.reserve(3 * corners), map.weights.reserve(3 * corners);
        }
    }
    sequence.face_offsets.push_back(0);
    for (std::size_t p = 0; p < source_parts.size(); ++p) {
        const int i = pair_of[p];
        Block block;
        block.part = static_cast<int>(p), block.pair = i, block.first = vertex_count, block.mover = static_cast<int>(p);
        if (i >= 0 && !report.pairs[static_cast<std::size_t>(i)].vertex_blend) {
            block.kind = Block::Combined;
            const SphericalOverlay& o = overlays[static_cast<std::size_t>(i)];
            const SphericalPart& sa = embedded[static_cast<std::size_t>(i)][0];
            const SphericalPart& sb = embedded[static_cast<std::size_t>(i)][1];
            const int t = report.matching.target_of_source[p];
            block.count = static_cast<int>(o.positions.rows());
            for (int v = 0; v < block.count; ++v) {
                const bool in_a = v < o.a_vertices, in_b = !in_a && v < o.a_vertices + o.b_vertices;
                const int local = in_a ? v : v - o.a_vertices;
                const bool real = in_a ? local < sa.mesh.input_vertices : in_b && local < sb.mesh.input_vertices;
                sequence.vertex_shape.push_back(real ? (in_a ? 0 : 1) : -1);
                sequence.vertex_index.push_back(!real ? -1 : in_a ? source_parts[p].vertices[local] : target_parts[t].vertices[local]);
            }
            for (Eigen::Index f = 0; f < o.triangles.rows(); ++f) {
                for (int k = 0; k < 3; ++k) sequence.face_indices.push_back(vertex_count + o.triangles(f, k));
                sequence.face_offsets.push_back(static_cast<int>(sequence.face_indices.size()));
                const int ta = o.triangle_in_a[static_cast<std::size_t>(f)];
                sequence.face_shape.push_back(0);
                sequence.face_index.push_back(ta < sa.mesh.input_triangles
                                                  ? pair.source_triangles.face[static_cast<std::size_t>(source_parts[p].triangles[ta])]
                                                  : -1);
            }
            auto in_target = std::async(std::launch::async, [&] {  // the two maps are independent
                append_corners(sequence.corner_maps[1], o.triangles, o.in_b, o.triangle_in_b, sb.mesh.triangles,
                               sb.mesh.input_triangles, target_parts[t].triangles, pair.target_triangles, target_first);
            });
            append_corners(sequence.corner_maps[0], o.triangles, o.in_a, o.triangle_in_a, sa.mesh.triangles,
                           sa.mesh.input_triangles, source_parts[p].triangles, pair.source_triangles, source_first);
            in_target.get();
        } else {
            block.kind = i >= 0 ? Block::SourcePart : report.matching.target_of_source[p] >= 0 ? Block::SourcePart : Block::SourceOnly;
            const Part& part = source_parts[p];
            block.count = static_cast<int>(part.vertices.size());
            for (std::size_t v = 0; v < part.vertices.size(); ++v) local_of_source[part.vertices[v]] = static_cast<int>(v);
            add_part_vertices(0, part);
            add_polygons(source, 0, faces_of(part, pair.source_triangles), local_of_source, vertex_count);
            if (block.kind == Block::SourceOnly) {
                report.source_only.push_back(static_cast<int>(p));
                block.attachment = centroid_of(Vs, part.vertices);  // where it touches its §6 neighbour, if any
                for (const Connection& c : report.relinking.connections)
                    if (c.child == static_cast<int>(p) || c.parent == static_cast<int>(p)) {
                        const std::vector<int>& set = c.child == static_cast<int>(p) ? c.child_set : c.parent_set;
                        if (!set.empty()) block.attachment = centroid_of(Vs, set);
                        break;
                    }
            }
        }
        vertex_count += block.count;
        blocks.push_back(block);
    }
    for (std::size_t q = 0; q < target_parts.size(); ++q) {
        if (report.matching.source_of_target[q] >= 0) continue;
        report.target_only.push_back(static_cast<int>(q));
        Block block;
        block.kind = Block::TargetOnly, block.part = static_cast<int>(q), block.first = vertex_count;
        const Part& part = target_parts[q];
        block.count = static_cast<int>(part.vertices.size());
        // it moves with the nearest matched target part's source counterpart, and attaches to it
        double best = std::numeric_limits<double>::infinity();
        block.attachment = centroid_of(Vt, part.vertices);
        for (std::size_t m = 0; m < target_parts.size(); ++m) {
            if (report.matching.source_of_target[m] < 0 || target_parts[m].vertices.empty()) continue;
            double gap = 0;
            const Vector3 at = attachment_point(Vt, part.vertices, target_parts[m].vertices, options.relinking.set_tolerance, &gap);
            if (gap < best) best = gap, block.attachment = at, block.mover = report.matching.source_of_target[m];
        }
        for (std::size_t v = 0; v < part.vertices.size(); ++v) local_of_target[part.vertices[v]] = static_cast<int>(v);
        add_part_vertices(1, part);
        add_polygons(target, 1, faces_of(part, pair.target_triangles), local_of_target, vertex_count);
        vertex_count += block.count;
        blocks.push_back(block);
    }

    // Keys.
    progress.report(0.8, "write keys");
    t0 = Clock::now();
    const std::vector<int> uses = part_uses(source_parts, source.vertex_count());
    sequence.weights = options.weights;
    sequence.vertex_count = vertex_count;
    sequence.keys.resize(options.weights.size() * 3 * static_cast<std::size_t>(vertex_count));
    RowMatrixX3d moved(Vs.rows(), 3), positions;
    for (std::size_t k = 0; k < options.weights.size(); ++k) {
        const double w = options.weights[k];
        Eigen::Map<RowMatrixX3f> key(sequence.keys.data() + 3 * static_cast<std::size_t>(vertex_count) * k, vertex_count, 3);
        std::vector<Vector3> translation(source_parts.size(), Vector3::Zero());
        if (!report.relinking.connections.empty() && w > 0.0) {
            blend_vertices(Vs, blended, uses, w, moved);  // the source vertices at w, for the re-linking
            translation = relink_translations(report.relinking, moved, w, source.part_count());
        }
        const KeyPlacement at = key_placement(report.alignment, w);
        const double scale = at.scale;
        const Vector3& centre = at.centre;
        for (const Block& block : blocks) {
            auto out = key.middleRows(block.first, block.count);
            const Part& part = block.kind == Block::TargetOnly ? target_parts[block.part] : source_parts[block.part];
            if (w == 0.0 && block.kind == Block::Combined) {  // key 0: the source surface, in its own coordinates
                out = geometry[block.pair].source_world.cast<float>();
                continue;
            }
            if (w == 0.0 && (block.kind == Block::SourcePart || block.kind == Block::SourceOnly)) {  // likewise
                for (int j = 0; j < block.count; ++j) out.row(j) = source.vertices.row(part.vertices[j]).cast<float>();
                continue;
            }
            const Vector3 moved_by = block.mover >= 0 ? translation[block.mover] : Vector3::Zero();
            if (block.kind == Block::Combined) {  // eq. 10 (w = 0 the source), moved and placed in one pass
                const PairGeometry& g = geometry[block.pair];
                out = ((g.source * ((1.0 - w) * scale) + g.target * (w * scale)).rowwise() +
                       (centre + scale * moved_by).transpose()).cast<float>();
                continue;
            }
            positions.resize(block.count, 3);
            switch (block.kind) {
                case Block::Combined:  // written above
                    break;
                case Block::SourcePart:
                    for (int j = 0; j < block.count; ++j) {
                        const int v = part.vertices[j];
                        positions.row(j) = Vs.row(v);
                        if (block.pair >= 0)  // the vertex blend's eq. 7 on the fallback
                            positions.row(j) += w * (geometry[block.pair].source_average.row(j) - Vs.row(v));
                    }
                    break;
                case Block::SourceOnly:
                case Block::TargetOnly: {
                    const bool shown = (block.kind == Block::SourceOnly) == (w <= 0.5);  // §7
                    const RowMatrixX3d& V = block.kind == Block::SourceOnly ? Vs : Vt;
                    for (int j = 0; j < block.count; ++j)
                        positions.row(j) = shown ? Eigen::RowVector3d(V.row(part.vertices[j])) : block.attachment.transpose();
                    break;
                }
            }
            positions.rowwise() += moved_by.transpose();
            out = ((positions * scale).rowwise() + centre.transpose()).cast<float>();
        }
        progress.report(0.8 + 0.2 * static_cast<double>(k + 1) / static_cast<double>(options.weights.size()), "write keys");
    }
    report.ms_keys = ms_since(t0);
    report.ms_total = ms_since(start);
    progress.report(1.0, "done");
    return result;
}

}  // namespace shapeblend
