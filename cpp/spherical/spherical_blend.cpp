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
#include "spherical/source_topology.h"

namespace shapeblend {
namespace {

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

/// One matched pair through §5.2.1–§5.2.3: both parts on the sphere, M_c, and where M_c's vertices
/// lie on each part (embedded and overlay stay empty on the vertex-blend fallback).
struct PairBlend {
    std::array<SphericalPart, 2> embedded;  ///< the source part, the target part
    SphericalOverlay overlay;               ///< M_c
    RowMatrixX3d source_world;              ///< #Vc×3 V_c-o in the source's world coordinates (key 0 exactly)
    RowMatrixX3d source, target;            ///< #Vc×3 V_c-o and V_c-r, normalized space
    PartCorrespondence fallback;            ///< the vertex blend's v_ave (fallback pairs)
    RowMatrixX3d source_average;            ///< #(part vertices)×3 w = 1 positions of the source part's vertices (re-linking)
};

std::string part_name(const Shape& shape, const char* role, int p) {
    return std::string(role) + " part " + std::to_string(shape.part_labels[static_cast<std::size_t>(p)]) + " of '" +
           shape.name + "'";
}

/// §5.2.1 and §5.2.2 for pair (p, t): both parts normalized into corresponding frames, closed and
/// embedded on the sphere; a part that is not closed genus 0 puts the pair on the vertex blend's
/// eq. 7 (options.vertex_blend_fallback) or is an Unsupported error.
void embed_pair(const Shape& source, const Shape& target, const PreparedPair& pair, const SphericalBlendOptions& options,
                PairBlend& blend, SphericalPairReport& r) {
    const int p = r.source_part, t = r.target_part;
    const PartMesh a = part_mesh(pair.source_vertices, pair.source_triangles, pair.source_parts[p]);
    const PartMesh b = part_mesh(pair.target_vertices, pair.target_triangles, pair.target_parts[t]);
    PartPairNormalization n;
    if (options.normalize_parts)
        n = normalize_part_pair(a.vertices, pair.source_moments[p], b.vertices, pair.target_moments[t],
                                options.alignment.max_rotation);
    r.normalization_degrees = n.rotation_degrees;
    const auto t0 = Clock::now();
    try {
        // (one after the other: on this project's 2-core machines a second thread made the
        // parameterizations no faster and the overlay after them slower, measured)
        const EmbeddingOptions embedding{options.fill_holes, options.hole_filling, options.parameterization};
        SphericalPart sa = embed_part(a.vertices, a.triangles, n.original, pair.source_moments[p].centroid, embedding,
                                      part_name(source, "source", p));
        SphericalPart sb = embed_part(b.vertices, b.triangles, n.reference, pair.target_moments[t].centroid, embedding,
                                      part_name(target, "target", t));
        blend.embedded = {std::move(sa), std::move(sb)};
    } catch (const Unsupported& e) {
        if (!options.vertex_blend_fallback)
            throw Unsupported(std::string("the spherical blend needs closed genus-0 parts, but ") + e.what() +
                              ". Allow the vertex-blend fallback for such pairs, or use the vertex blend");
        r.vertex_blend = true;
        r.reason = e.what();
    }
    r.ms_parameterize = ms_since(t0);
    if (r.vertex_blend) {
        blend.fallback = correspond_part(pair.source_vertices, pair.source_triangles.triangles, pair.source_parts[p],
                                         pair.source_moments[p], pair.target_vertices, pair.target_triangles.triangles,
                                         pair.target_parts[t], pair.target_moments[t]);
        blend.source_average = blend.fallback.average;
        return;
    }
    const SphericalPart& sa = blend.embedded[0];
    const SphericalPart& sb = blend.embedded[1];
    r.source_holes = sa.mesh.holes, r.target_holes = sb.mesh.holes;
    r.source_inverted = sa.embedding.inverted_triangles, r.target_inverted = sb.embedding.inverted_triangles;
    r.source_paper_method = sa.embedding.paper_method, r.target_paper_method = sb.embedding.paper_method;
}

/// §5.2.2 mesh combination and §5.2.3's V_c-o and V_c-r: the overlay M_c of the pair's embeddings,
/// each of its vertices reconstructed by barycentric coordinates on both parts.
void combine_pair(const Shape& source, const PreparedPair& pair, const PairAlignment& alignment,
                  const OverlayOptions& options, PairBlend& blend, SphericalPairReport& r) {
    const SphericalPart& sa = blend.embedded[0];
    const SphericalPart& sb = blend.embedded[1];
    const std::vector<int>& ids = pair.source_parts[r.source_part].vertices;
    const auto t0 = Clock::now();
    blend.overlay = spherical_overlay(sa.sphere, sa.mesh.triangles, sb.sphere, sb.mesh.triangles, options);
    r.ms_overlay = ms_since(t0);
    const SphericalOverlay& o = blend.overlay;
    r.combined_vertices = static_cast<int>(o.positions.rows());
    r.combined_triangles = static_cast<int>(o.triangles.rows());
    r.crossings = o.crossings;
    r.combined_inverted = o.inverted_triangles;
    r.overlay_rotated = o.rotated;
    RowMatrixX3d a_world(sa.mesh.vertices.rows(), 3);
    for (int v = 0; v < sa.mesh.input_vertices; ++v) a_world.row(v) = source.vertices.row(ids[v]);
    for (Eigen::Index v = sa.mesh.input_vertices; v < a_world.rows(); ++v)  // hole-filling vertices
        a_world.row(v) = sa.mesh.vertices.row(v) * alignment.source.scale + alignment.source.centre.transpose();
    blend.source_world = location_points(o.in_a, sa.mesh.triangles, a_world);
    blend.source = location_points(o.in_a, sa.mesh.triangles, sa.mesh.vertices);
    blend.target = location_points(o.in_b, sb.mesh.triangles, sb.mesh.vertices);
    for (int v = 0; v < sa.mesh.input_vertices; ++v) blend.source_world.row(v) = source.vertices.row(ids[v]);
    blend.source_average = blend.target.topRows(sa.mesh.input_vertices);
}

/// §5.2.1–§5.2.3 for every blending pair, in the order of report.blended_parts.
std::vector<PairBlend> blend_pairs(const Shape& source, const Shape& target, const PreparedPair& pair,
                                   const SphericalBlendOptions& options, SphericalBlendReport& report,
                                   const Progress& progress) {
    std::vector<PairBlend> blends(report.blended_parts.size());
    for (std::size_t i = 0; i < blends.size(); ++i) {
        SphericalPairReport r;
        r.source_part = report.blended_parts[i], r.target_part = report.matching.target_of_source[r.source_part];
        r.source_vertices = static_cast<int>(pair.source_parts[r.source_part].vertices.size());
        r.target_vertices = static_cast<int>(pair.target_parts[r.target_part].vertices.size());
        embed_pair(source, target, pair, options, blends[i], r);
        if (!r.vertex_blend) combine_pair(source, pair, report.alignment, options.overlay, blends[i], r);
        report.ms_parameterize += r.ms_parameterize;
        report.ms_overlay += r.ms_overlay;
        report.pairs.push_back(std::move(r));
        progress.report(0.1 + 0.7 * static_cast<double>(i + 1) / static_cast<double>(blends.size()),
                        "parameterize and combine parts");
    }
    return blends;
}

/// Writes the output topology into `sequence`, one block per source part (M_c of a blending pair,
/// else the part's own polygons), then the target-only parts; returns the blocks.
class TopologyWriter {
public:
    TopologyWriter(const Shape& source, const Shape& target, const PreparedPair& pair, MorphSequence& sequence)
        : source_(source), target_(target), pair_(pair), sequence_(sequence),
          source_first_(first_triangles(pair.source_triangles, source.face_count())),
          target_first_(first_triangles(pair.target_triangles, target.face_count())),
          local_of_source_(static_cast<std::size_t>(source.vertex_count()), -1),
          local_of_target_(static_cast<std::size_t>(target.vertex_count()), -1) {
        sequence_.corner_maps.resize(2);
    }

    /// Room for M_c of every blending pair and the polygons of every other part.
    void reserve(const std::vector<PairBlend>& blends, const SphericalBlendReport& report, const std::vector<int>& pair_of) {
        std::size_t vertices = 0, faces = 0, corners = 0;
        for (std::size_t p = 0; p < pair_.source_parts.size(); ++p) {
            const int i = pair_of[p];
            if (i >= 0 && !report.pairs[static_cast<std::size_t>(i)].vertex_blend) {
                const SphericalOverlay& o = blends[static_cast<std::size_t>(i)].overlay;
                vertices += static_cast<std::size_t>(o.positions.rows());
                faces += static_cast<std::size_t>(o.triangles.rows());
                corners += 3 * static_cast<std::size_t>(o.triangles.rows());
            } else {
                vertices += pair_.source_parts[p].vertices.size();
                faces += pair_.source_parts[p].triangles.size();  // at least the polygons
                corners += 3 * pair_.source_parts[p].triangles.size();
            }
        }
        for (const Part& part : pair_.target_parts)
            vertices += part.vertices.size(), faces += part.triangles.size(), corners += 3 * part.triangles.size();
        sequence_.vertex_shape.reserve(vertices), sequence_.vertex_index.reserve(vertices);
        sequence_.face_offsets.reserve(faces + 1), sequence_.face_shape.reserve(faces), sequence_.face_index.reserve(faces);
        sequence_.face_indices.reserve(corners);
        for (CornerMap& map : sequence_.corner_maps) {
            map.face.reserve(corners), map.corners.reserve(3 * corners), map.weights.reserve(3 * corners);
        }
        sequence_.face_offsets.push_back(0);
    }

    /// M_c of source part p and target part t: its vertices (input vertices name their origin),
    /// triangles (each in the source polygon holding it) and both corner maps.
    void add_combined(int p, int t, const PairBlend& blend) {
        const SphericalOverlay& o = blend.overlay;
        const SphericalPart& sa = blend.embedded[0];
        const SphericalPart& sb = blend.embedded[1];
        const int first = vertex_count();
        for (int v = 0; v < static_cast<int>(o.positions.rows()); ++v) {
            const bool in_a = v < o.a_vertices, in_b = !in_a && v < o.a_vertices + o.b_vertices;
            const int local = in_a ? v : v - o.a_vertices;
            const bool real = in_a ? local < sa.mesh.input_vertices : in_b && local < sb.mesh.input_vertices;
            sequence_.vertex_shape.push_back(real ? (in_a ? 0 : 1) : -1);
            sequence_.vertex_index.push_back(!real ? -1
                                             : in_a ? pair_.source_parts[p].vertices[local]
                                                    : pair_.target_parts[t].vertices[local]);
        }
        for (Eigen::Index f = 0; f < o.triangles.rows(); ++f) {
            for (int k = 0; k < 3; ++k) sequence_.face_indices.push_back(first + o.triangles(f, k));
            sequence_.face_offsets.push_back(static_cast<int>(sequence_.face_indices.size()));
            const int ta = o.triangle_in_a[static_cast<std::size_t>(f)];
            sequence_.face_shape.push_back(0);
            sequence_.face_index.push_back(
                ta < sa.mesh.input_triangles
                    ? pair_.source_triangles.face[static_cast<std::size_t>(pair_.source_parts[p].triangles[ta])]
                    : -1);
        }
        auto in_target = std::async(std::launch::async, [&] {  // the two maps are independent
            append_corners(sequence_.corner_maps[1], o.triangles, o.in_b, o.triangle_in_b, sb.mesh.triangles,
                           sb.mesh.input_triangles, pair_.target_parts[t].triangles, pair_.target_triangles, target_first_);
        });
        append_corners(sequence_.corner_maps[0], o.triangles, o.in_a, o.triangle_in_a, sa.mesh.triangles,
                       sa.mesh.input_triangles, pair_.source_parts[p].triangles, pair_.source_triangles, source_first_);
        in_target.get();
    }

    /// A part of one shape (0 source, 1 target) with its own polygons and vertices.
    void add_part(int shape_id, const Part& part) {
        const Shape& shape = shape_id == 0 ? source_ : target_;
        std::vector<int>& local_of = shape_id == 0 ? local_of_source_ : local_of_target_;
        const int first = vertex_count();
        for (std::size_t v = 0; v < part.vertices.size(); ++v) local_of[part.vertices[v]] = static_cast<int>(v);
        for (const int v : part.vertices) sequence_.vertex_shape.push_back(shape_id), sequence_.vertex_index.push_back(v);
        const std::vector<int> faces = faces_of(part, shape_id == 0 ? pair_.source_triangles : pair_.target_triangles);
        for (const int f : faces) {
            for (int c = shape.face_offsets[f]; c < shape.face_offsets[f + 1]; ++c)
                sequence_.face_indices.push_back(first + local_of[static_cast<std::size_t>(shape.face_indices[c])]);
            sequence_.face_offsets.push_back(static_cast<int>(sequence_.face_indices.size()));
            sequence_.face_shape.push_back(shape_id);
            sequence_.face_index.push_back(f);
        }
        append_copied_corners(sequence_.corner_maps[shape_id], shape, faces);
        const std::size_t corners =
            static_cast<std::size_t>(sequence_.face_offsets.back()) - sequence_.corner_maps[1 - shape_id].face.size();
        append_no_corners(sequence_.corner_maps[1 - shape_id], corners);
    }

    int vertex_count() const { return static_cast<int>(sequence_.vertex_shape.size()); }

private:
    const Shape& source_;
    const Shape& target_;
    const PreparedPair& pair_;
    MorphSequence& sequence_;
    std::vector<int> source_first_, target_first_, local_of_source_, local_of_target_;
};

/// Where a source-only part collapses: where it touches its §6 neighbour, else its centroid.
Vector3 source_only_attachment(const RowMatrixX3d& Vs, int p, const Part& part, const RelinkPlan& relinking) {
    for (const Connection& c : relinking.connections)
        if (c.child == p || c.parent == p) {
            const std::vector<int>& set = c.child == p ? c.child_set : c.parent_set;
            return set.empty() ? centroid_of(Vs, part.vertices) : centroid_of(Vs, set);
        }
    return centroid_of(Vs, part.vertices);
}

/// A target-only part moves with the nearest matched target part's source counterpart and collapses
/// where it attaches to that part (its centroid when no part is matched).
void attach_target_only(Block& block, const PreparedPair& pair, const PartMatching& matching, double tolerance) {
    const RowMatrixX3d& Vt = pair.target_vertices;
    const Part& part = pair.target_parts[block.part];
    double best = std::numeric_limits<double>::infinity();
    block.attachment = centroid_of(Vt, part.vertices);
    for (std::size_t m = 0; m < pair.target_parts.size(); ++m) {
        if (matching.source_of_target[m] < 0 || pair.target_parts[m].vertices.empty()) continue;
        double gap = 0;
        const Vector3 at = attachment_point(Vt, part.vertices, pair.target_parts[m].vertices, tolerance, &gap);
        if (gap < best) best = gap, block.attachment = at, block.mover = matching.source_of_target[m];
    }
}

/// The combination step: the output topology of every block, in the order the header states.
std::vector<Block> write_topology(const Shape& source, const Shape& target, const PreparedPair& pair,
                                  const std::vector<PairBlend>& blends, SphericalBlendReport& report,
                                  const SphericalBlendOptions& options, MorphSequence& sequence) {
    std::vector<int> pair_of(pair.source_parts.size(), -1);
    for (std::size_t i = 0; i < report.blended_parts.size(); ++i) pair_of[report.blended_parts[i]] = static_cast<int>(i);
    TopologyWriter writer(source, target, pair, sequence);
    writer.reserve(blends, report, pair_of);
    std::vector<Block> blocks;
    for (std::size_t p = 0; p < pair.source_parts.size(); ++p) {
        const int i = pair_of[p];
        Block block;
        block.part = static_cast<int>(p), block.pair = i, block.first = writer.vertex_count(), block.mover = static_cast<int>(p);
        if (i >= 0 && !report.pairs[static_cast<std::size_t>(i)].vertex_blend) {
            block.kind = Block::Combined;
            writer.add_combined(static_cast<int>(p), report.matching.target_of_source[p], blends[static_cast<std::size_t>(i)]);
        } else {
            block.kind = i >= 0 || report.matching.target_of_source[p] >= 0 ? Block::SourcePart : Block::SourceOnly;
            writer.add_part(0, pair.source_parts[p]);
            if (block.kind == Block::SourceOnly) {
                report.source_only.push_back(static_cast<int>(p));
                block.attachment = source_only_attachment(pair.source_vertices, static_cast<int>(p), pair.source_parts[p],
                                                          report.relinking);
            }
        }
        block.count = writer.vertex_count() - block.first;
        blocks.push_back(block);
    }
    for (std::size_t q = 0; q < pair.target_parts.size(); ++q) {
        if (report.matching.source_of_target[q] >= 0) continue;
        report.target_only.push_back(static_cast<int>(q));
        Block block;
        block.kind = Block::TargetOnly, block.part = static_cast<int>(q), block.first = writer.vertex_count();
        attach_target_only(block, pair, report.matching, options.relinking.set_tolerance);
        writer.add_part(1, pair.target_parts[q]);
        block.count = writer.vertex_count() - block.first;
        blocks.push_back(block);
    }
    sequence.vertex_count = writer.vertex_count();
    return blocks;
}

/// One block of the key at w: eq. 10 on M_c, eq. 7 on a fallback pair, the part as it is, or §7's
/// one-to-null parts shown on their side of w = 0.5 and collapsed on the other; moved by the block's
/// re-linking translation. Writes its normalized positions into `positions` (the block's rows), or, at
/// w = 0 for the source's own blocks, the source's world positions into `out` and returns true.
bool write_block(const Block& block, const PreparedPair& pair, const std::vector<PairBlend>& blends, const Shape& source,
                 double w, const Vector3& moved_by, Eigen::Ref<RowMatrixX3f> out, Eigen::Ref<RowMatrixX3d> positions) {
    const RowMatrixX3d& Vs = pair.source_vertices;
    const Part& part = block.kind == Block::TargetOnly ? pair.target_parts[block.part] : pair.source_parts[block.part];
    if (w == 0.0 && block.kind == Block::Combined) {  // key 0: the source surface, in its own coordinates
        out = blends[static_cast<std::size_t>(block.pair)].source_world.cast<float>();
        return true;
    }
    if (w == 0.0 && (block.kind == Block::SourcePart || block.kind == Block::SourceOnly)) {  // likewise
        for (int j = 0; j < block.count; ++j) out.row(j) = source.vertices.row(part.vertices[j]).cast<float>();
        return true;
    }
    if (block.kind == Block::Combined) {  // eq. 10 (w = 0 the source), moved
        const PairBlend& b = blends[static_cast<std::size_t>(block.pair)];
        positions = (b.source * (1.0 - w) + b.target * w).rowwise() + moved_by.transpose();
        return false;
    }
    if (block.kind == Block::SourcePart) {
        for (int j = 0; j < block.count; ++j) {
            const int v = part.vertices[j];
            positions.row(j) = Vs.row(v);
            if (block.pair >= 0)  // the vertex blend's eq. 7 on the fallback
                positions.row(j) += w * (blends[static_cast<std::size_t>(block.pair)].source_average.row(j) - Vs.row(v));
        }
    } else {
        const bool shown = (block.kind == Block::SourceOnly) == (w <= 0.5);  // §7
        const RowMatrixX3d& V = block.kind == Block::SourceOnly ? Vs : pair.target_vertices;
        for (int j = 0; j < block.count; ++j)
            positions.row(j) = shown ? Eigen::RowVector3d(V.row(part.vertices[j])) : block.attachment.transpose();
    }
    positions.rowwise() += moved_by.transpose();
    return false;
}

/// Every key: the re-linking translations at w (§6, from the blended source vertices), then each block,
/// then the key placed as a whole (key_placement over the output's triangles).
void write_keys(const std::vector<Block>& blocks, const PreparedPair& pair, const std::vector<PairBlend>& blends,
                const std::vector<BlendedPart>& blended, const Shape& source, const SphericalBlendReport& report,
                const SphericalBlendOptions& options, MorphSequence& sequence, const Progress& progress) {
    const std::vector<double>& weights = options.weights;
    const int vertex_count = sequence.vertex_count;
    const std::vector<int> uses = part_uses(pair.source_parts, source.vertex_count());
    const RowMatrixX3i triangles = output_triangles(sequence);
    sequence.weights = weights;
    sequence.keys.resize(weights.size() * 3 * static_cast<std::size_t>(vertex_count));
    RowMatrixX3d moved(pair.source_vertices.rows(), 3), normalized = RowMatrixX3d::Zero(vertex_count, 3), placed;
    std::vector<char> exact(blocks.size());
    for (std::size_t k = 0; k < weights.size(); ++k) {
        const double w = weights[k];
        Eigen::Map<RowMatrixX3f> key(sequence.keys.data() + 3 * static_cast<std::size_t>(vertex_count) * k, vertex_count, 3);
        std::vector<Vector3> translation(pair.source_parts.size(), Vector3::Zero());
        if (!report.relinking.connections.empty() && w > 0.0) {
            blend_vertices(pair.source_vertices, blended, uses, w, moved);  // the source vertices at w, for the re-linking
            translation = relink_translations(report.relinking, moved, w, source.part_count());
        }
        for (std::size_t b = 0; b < blocks.size(); ++b) {
            const Block& block = blocks[b];
            exact[b] = write_block(block, pair, blends, source, w, block.mover >= 0 ? translation[block.mover] : Vector3::Zero(),
                                   key.middleRows(block.first, block.count), normalized.middleRows(block.first, block.count));
        }
        const KeyPlacement at = key_placement(report.alignment, options.size, w);
        place_positions(at, at.renormalize ? surface_extent(normalized, triangles) : SurfaceExtent{}, normalized, placed);
        for (std::size_t b = 0; b < blocks.size(); ++b)
            if (!exact[b]) key.middleRows(blocks[b].first, blocks[b].count) = placed.middleRows(blocks[b].first, blocks[b].count).cast<float>();
        progress.report(0.8 + 0.2 * static_cast<double>(k + 1) / static_cast<double>(weights.size()), "write keys");
    }
}

}  // namespace

SphericalBlendResult morph_spherical(const Shape& source, const Shape& target, const SphericalBlendOptions& options,
                                     const Progress& progress) {
    if (options.topology == OutputTopology::Source) return morph_source_topology(source, target, options, progress);
    const auto start = Clock::now();
    check_weights(options.weights);
    SphericalBlendResult result;
    SphericalBlendReport& report = result.report;
    // §3–§4: normalization and part matching.
    const PreparedPair pair = prepare_pair(source, target, options, report, progress, 0.0, 0.05, true);
    // §5.2.1–§5.2.3 per blending pair: normalize, close, parameterize, combine into M_c.
    const std::vector<PairBlend> blends = blend_pairs(source, target, pair, options, report, progress);
    // §6 re-linking plan, with each blending pair's w = 1 positions of its source vertices.
    auto t0 = Clock::now();
    std::vector<BlendedPart> blended(pair.source_parts.size());
    for (std::size_t i = 0; i < report.blended_parts.size(); ++i) {
        const int p = report.blended_parts[i];
        blended[p] = {report.matching.target_of_source[p], &pair.source_parts[p].vertices, &blends[i].source_average};
    }
    if (options.relink && pair.source_parts.size() > 1)
        report.relinking = plan_relinking(pair.source_vertices, pair.source_parts, pair.target_vertices, pair.target_parts,
                                          blended, options.relinking);
    report.ms_relink = ms_since(t0);
    // The output topology: the M_c of the pairs and the other parts' own polygons (§7).
    const std::vector<Block> blocks = write_topology(source, target, pair, blends, report, options, result.sequence);
    // The keys: eq. 10 (w = 0 the source), re-linked and placed.
    progress.report(0.8, "write keys");
    t0 = Clock::now();
    write_keys(blocks, pair, blends, blended, source, report, options, result.sequence, progress);
    report.ms_keys = ms_since(t0);
    report.ms_total = ms_since(start);
    progress.report(1.0, "done");
    return result;
}

}  // namespace shapeblend
