#include "spherical/source_topology.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <functional>
#include <limits>
#include <numeric>
#include <string>
#include <unordered_map>
#include <unordered_set>

#include "core/errors.h"
#include "core/geometry.h"
#include "core/timing.h"
#include "morph/key_placement.h"
#include "morph/vertex_blend.h"
#include "morph/vertex_correspondence.h"
#include "quality/morph_quality.h"
#include "spherical/corner_maps.h"
#include "spherical/part_normalization.h"

namespace shapeblend {
namespace {

std::int64_t edge_key(int a, int b) {
    return (static_cast<std::int64_t>(std::min(a, b)) << 32) | static_cast<std::uint32_t>(std::max(a, b));
}
std::int64_t directed_key(int a, int b) { return (static_cast<std::int64_t>(a) << 32) | static_cast<std::uint32_t>(b); }

/// One corner of a refined triangle: its vertex and its barycentric weights in the original triangle.
struct Corner {
    int vertex;
    Vector3 weights;
};

/// Triangles of the loop c0 (m01) c1 (m12) c2 (m20), the midpoints of split edges inserted: the four of the regular
/// split when all three edges split, else the fan from the first midpoint (1 split: 2 triangles, 2 splits: 3).
std::vector<std::array<Corner, 3>> split_triangle(const std::array<Corner, 3>& c, const std::array<int, 3>& midpoint) {
    std::array<Corner, 3> m;
    for (int k = 0; k < 3; ++k) m[k] = {midpoint[k], 0.5 * (c[k].weights + c[(k + 1) % 3].weights)};
    if (midpoint[0] >= 0 && midpoint[1] >= 0 && midpoint[2] >= 0)
        return {{c[0], m[0], m[2]}, {m[0], c[1], m[1]}, {m[2], m[1], c[2]}, {m[0], m[1], m[2]}};
    std::vector<Corner> loop;
    for (int k = 0; k < 3; ++k) {
        loop.push_back(c[k]);
        if (midpoint[k] >= 0) loop.push_back(m[k]);
    }
    const auto first = std::find_if(loop.begin(), loop.end(), [&](const Corner& x) {
        return x.vertex == midpoint[0] || x.vertex == midpoint[1] || x.vertex == midpoint[2];
    });
    std::rotate(loop.begin(), first, loop.end());
    std::vector<std::array<Corner, 3>> out;
    for (std::size_t i = 1; i + 1 < loop.size(); ++i) out.push_back({loop[0], loop[i], loop[i + 1]});
    return out;
}

}  // namespace

RefinedPart refine_part(const RowMatrixX3i& T, const std::vector<std::array<bool, 3>>& border, const RowMatrixX3d& image,
                        const CrossParameterization& correspondence, const RowMatrixX3d& VB, const RowMatrixX3i& TB,
                        double tolerance, int rounds, Eigen::Index max_vertices) {
    RefinedPart r;
    r.triangles = T;
    r.original.resize(static_cast<std::size_t>(T.rows()));
    std::iota(r.original.begin(), r.original.end(), 0);
    r.corners.assign(static_cast<std::size_t>(T.rows()), Eigen::Matrix3d::Identity());
    r.image = image;
    std::unordered_map<std::int64_t, bool> border_edges;  // undirected edges on the part's border
    for (Eigen::Index t = 0; t < T.rows(); ++t)
        for (int k = 0; k < 3; ++k)
            if (border[static_cast<std::size_t>(t)][k]) border_edges[edge_key(T(t, k), T(t, (k + 1) % 3))] = true;
    std::unordered_set<std::int64_t> settled;  // edges tested and found within the tolerance (their ends stay)
    const VertexMap& preimage = correspondence.b_to_a;  // where every target vertex lies on the source part
    // The refined triangle holding each target vertex's preimage (at first its part triangle), and per refined
    // triangle the range of the triangles it was split into by the last round.
    std::vector<int> owner(preimage.triangle.begin(), preimage.triangle.end());
    std::vector<std::pair<int, int>> split_into(static_cast<std::size_t>(T.rows()));
    for (Eigen::Index t = 0; t < T.rows(); ++t) split_into[static_cast<std::size_t>(t)] = {static_cast<int>(t), 1};
    for (int round = 0; round < rounds; ++round) {
        // Target vertices that the refined triangle holding their preimage misses by more than the tolerance (a
        // target feature squeezed into one source triangle, which no edge midpoint sees): its edges are split.
        std::unordered_map<std::int64_t, double> forced;  // edge -> the largest miss of a target vertex next to it
        for (Eigen::Index j = 0; j < VB.rows(); ++j) {
            const Vector3 beta = preimage.barycentric.row(j).transpose();
            int& best = owner[static_cast<std::size_t>(j)];
            const auto [begin, count] = split_into[static_cast<std::size_t>(best)];
            Vector3 lambda = Vector3::Zero();
            double inside = -std::numeric_limits<double>::infinity();
            for (int c = begin; c < begin + count; ++c) {  // the piece of the last owner that holds beta
                const Vector3 l = r.corners[static_cast<std::size_t>(c)].transpose().partialPivLu().solve(beta);
                if (l.minCoeff() > inside) inside = l.minCoeff(), best = c, lambda = l;
            }
            const Vector3 linear = lambda(0) * r.image.row(r.triangles(best, 0)).transpose() +
                                   lambda(1) * r.image.row(r.triangles(best, 1)).transpose() +
                                   lambda(2) * r.image.row(r.triangles(best, 2)).transpose();
            const double miss = (VB.row(j).transpose() - linear).norm();
            if (miss <= tolerance) continue;
            for (int k = 0; k < 3; ++k) {
                const std::int64_t key = edge_key(r.triangles(best, k), r.triangles(best, (k + 1) % 3));
                if (!border_edges.count(key)) forced[key] = std::max(forced[key], miss);
            }
        }
        // The midpoint of every inner edge not settled yet, as a point of the original triangle it lies in, and its image.
        std::unordered_map<std::int64_t, int> edge_of;
        std::vector<SurfacePoint> midpoints;
        std::vector<std::pair<int, int>> ends;
        for (Eigen::Index t = 0; t < r.triangles.rows(); ++t)
            for (int k = 0; k < 3; ++k) {
                const int a = r.triangles(t, k), b = r.triangles(t, (k + 1) % 3);
                const std::int64_t key = edge_key(a, b);
                if (border_edges.count(key) || (settled.count(key) && !forced.count(key)) || edge_of.count(key)) continue;
                edge_of[key] = static_cast<int>(midpoints.size());
                const Eigen::Matrix3d& w = r.corners[static_cast<std::size_t>(t)];
                midpoints.push_back({r.original[static_cast<std::size_t>(t)], 0.5 * (w.row(k) + w.row((k + 1) % 3)).transpose()});
                ends.emplace_back(a, b);
            }
        const std::vector<SurfacePoint> mapped = map_points(correspondence, true, midpoints);
        // Split the edges whose midpoint's image leaves the chord of its ends' images by more than the tolerance.
        std::vector<Vector3> position(midpoints.size());
        std::vector<std::pair<double, int>> deviating;  // (deviation, edge), the largest first within the budget
        for (std::size_t e = 0; e < midpoints.size(); ++e) {
            const SurfacePoint& q = mapped[e];
            position[e] = q.barycentric(0) * VB.row(TB(q.triangle, 0)).transpose() +
                          q.barycentric(1) * VB.row(TB(q.triangle, 1)).transpose() +
                          q.barycentric(2) * VB.row(TB(q.triangle, 2)).transpose();
            const Vector3 chord = 0.5 * (r.image.row(ends[e].first) + r.image.row(ends[e].second)).transpose();
            const auto f = forced.find(edge_key(ends[e].first, ends[e].second));
            const double deviation = std::max((position[e] - chord).norm(), f == forced.end() ? 0.0 : f->second);
            if (deviation > tolerance)
                deviating.emplace_back(deviation, static_cast<int>(e));
            else
                settled.insert(edge_key(ends[e].first, ends[e].second));
        }
        const auto budget = static_cast<std::size_t>(std::max<Eigen::Index>(0, max_vertices - r.image.rows()));
        if (deviating.size() > budget) {
            std::nth_element(deviating.begin(), deviating.begin() + static_cast<std::ptrdiff_t>(budget), deviating.end(),
                             std::greater<>());
            deviating.resize(budget);
            r.budget_reached = true;
        }
        std::sort(deviating.begin(), deviating.end(), [](const auto& x, const auto& y) { return x.second < y.second; });
        std::vector<int> new_vertex(midpoints.size(), -1);
        std::vector<SurfacePoint> added;
        std::vector<Vector3> added_image;
        for (const auto& [deviation, e] : deviating) {
            new_vertex[static_cast<std::size_t>(e)] = static_cast<int>(r.image.rows() + static_cast<Eigen::Index>(added.size()));
            added.push_back(midpoints[static_cast<std::size_t>(e)]);
            added_image.push_back(position[static_cast<std::size_t>(e)]);
            r.added_on_target.push_back(mapped[static_cast<std::size_t>(e)]);
        }
        if (added.empty()) break;  // (also when the budget is spent)
        r.rounds = round + 1;
        const Eigen::Index first = r.image.rows();
        r.image.conservativeResize(first + static_cast<Eigen::Index>(added.size()), 3);
        for (std::size_t i = 0; i < added.size(); ++i) r.image.row(first + static_cast<Eigen::Index>(i)) = added_image[i].transpose();
        r.added.insert(r.added.end(), added.begin(), added.end());
        // Re-triangulate: every triangle by the number of its split edges; sub-edges of a border edge stay border.
        std::vector<std::array<int, 3>> triangles;
        std::vector<int> original;
        std::vector<Eigen::Matrix3d> corners;
        split_into.resize(static_cast<std::size_t>(r.triangles.rows()));
        for (Eigen::Index t = 0; t < r.triangles.rows(); ++t) {
            std::array<Corner, 3> c;
            std::array<int, 3> midpoint{-1, -1, -1};
            for (int k = 0; k < 3; ++k) {
                c[k] = {r.triangles(t, k), r.corners[static_cast<std::size_t>(t)].row(k).transpose()};
                const auto e = edge_of.find(edge_key(r.triangles(t, k), r.triangles(t, (k + 1) % 3)));
                if (e != edge_of.end()) midpoint[k] = new_vertex[static_cast<std::size_t>(e->second)];
            }
            const std::vector<std::array<Corner, 3>> pieces =
                midpoint == std::array<int, 3>{-1, -1, -1} ? std::vector<std::array<Corner, 3>>{c} : split_triangle(c, midpoint);
            split_into[static_cast<std::size_t>(t)] = {static_cast<int>(triangles.size()), static_cast<int>(pieces.size())};
            for (const auto& piece : pieces) {
                Eigen::Matrix3d w;
                for (int k = 0; k < 3; ++k) w.row(k) = piece[k].weights.transpose();
                triangles.push_back({piece[0].vertex, piece[1].vertex, piece[2].vertex});
                original.push_back(r.original[static_cast<std::size_t>(t)]);
                corners.push_back(w);
            }
        }
        r.triangles.resize(static_cast<Eigen::Index>(triangles.size()), 3);
        for (std::size_t t = 0; t < triangles.size(); ++t)
            r.triangles.row(static_cast<Eigen::Index>(t)) << triangles[t][0], triangles[t][1], triangles[t][2];
        r.original = std::move(original);
        r.corners = std::move(corners);
    }
    return r;
}

void check_refinement_options(double tolerance, double growth, int rounds) {
    if (!(tolerance > 0.0) || !std::isfinite(tolerance))
        throw InvalidInput("refinement_tolerance must be a positive fraction of the diagonal (0.005: 0.5 %), got " +
                           std::to_string(tolerance));
    if (!(growth >= 1.0))
        throw InvalidInput("refinement_growth must be >= 1 (a refined part has at most that many times the pair's vertices), got " +
                           std::to_string(growth));
    if (rounds < 0) throw InvalidInput("refinement_rounds must be >= 0, got " + std::to_string(rounds));
}

void add_refined_pieces(const RefinedPart& refined, const std::vector<int>& vertices, const std::vector<int>& part_triangles,
                        int first_added, std::vector<std::vector<RefinedPiece>>& pieces) {
    const int local_vertices = static_cast<int>(vertices.size());
    for (Eigen::Index t = 0; t < refined.triangles.rows(); ++t) {
        std::array<int, 3> v;
        for (int k = 0; k < 3; ++k) {
            const int local = refined.triangles(t, k);
            v[k] = local < local_vertices ? vertices[static_cast<std::size_t>(local)] : first_added + local - local_vertices;
        }
        const int global = part_triangles[static_cast<std::size_t>(refined.original[static_cast<std::size_t>(t)])];
        pieces[static_cast<std::size_t>(global)].emplace_back(v, refined.corners[static_cast<std::size_t>(t)]);
    }
}

void write_refined_topology(const Shape& source, const Triangulation& triangulation,
                            const std::vector<std::vector<RefinedPiece>>& pieces, int vertex_count, MorphSequence& sequence) {
    const std::vector<int> first = first_triangles(triangulation, source.face_count());
    std::vector<bool> changed(static_cast<std::size_t>(source.face_count()), false);
    for (std::size_t t = 0; t < pieces.size(); ++t)
        if (pieces[t].size() > 1) changed[static_cast<std::size_t>(triangulation.face[t])] = true;
    sequence.face_indices.clear(), sequence.face_offsets.assign(1, 0), sequence.face_shape.clear(), sequence.face_index.clear();
    sequence.corner_maps.assign(2, CornerMap{});
    CornerMap& map = sequence.corner_maps[0];
    for (int f = 0; f < source.face_count(); ++f) {
        if (!changed[static_cast<std::size_t>(f)]) {
            for (int c = source.face_offsets[f]; c < source.face_offsets[f + 1]; ++c)
                sequence.face_indices.push_back(source.face_indices[c]);
            sequence.face_offsets.push_back(static_cast<int>(sequence.face_indices.size()));
            sequence.face_shape.push_back(0), sequence.face_index.push_back(f);
            append_copied_corners(map, source, {f});
            continue;
        }
        for (int t = first[f]; t < first[f + 1]; ++t) {
            const int fan = t - first[f];  // the fan triangle (0, fan + 1, fan + 2) of the polygon
            for (const auto& [v, w] : pieces[static_cast<std::size_t>(t)]) {
                for (int k = 0; k < 3; ++k) {
                    sequence.face_indices.push_back(v[k]);
                    map.face.push_back(f);
                    map.corners.insert(map.corners.end(), {0, fan + 1, fan + 2});
                    for (int j = 0; j < 3; ++j) map.weights.push_back(static_cast<float>(w(k, j)));
                }
                sequence.face_offsets.push_back(static_cast<int>(sequence.face_indices.size()));
                sequence.face_shape.push_back(0), sequence.face_index.push_back(f);
            }
        }
    }
    append_no_corners(sequence.corner_maps[1], sequence.face_indices.size());
    sequence.vertex_shape.assign(static_cast<std::size_t>(vertex_count), -1);
    sequence.vertex_index.assign(static_cast<std::size_t>(vertex_count), -1);
    std::fill_n(sequence.vertex_shape.begin(), source.vertex_count(), 0);
    std::iota(sequence.vertex_index.begin(), sequence.vertex_index.begin() + source.vertex_count(), 0);
}

namespace {

std::string part_name(const Shape& shape, const char* role, int p) {
    return std::string(role) + " part " + std::to_string(shape.part_labels[static_cast<std::size_t>(p)]) + " of '" +
           shape.name + "'";
}

/// Per triangle of the whole triangulation, whether its edge k (corner k to k+1) has no twin in the same part.
std::vector<std::array<bool, 3>> part_borders(const Shape& shape, const Triangulation& triangulation) {
    const RowMatrixX3i& T = triangulation.triangles;
    std::unordered_map<std::int64_t, int> part_of_edge;  // directed edge -> part of its triangle
    for (Eigen::Index t = 0; t < T.rows(); ++t)
        for (int k = 0; k < 3; ++k)
            part_of_edge[directed_key(T(t, k), T(t, (k + 1) % 3))] = shape.face_parts[triangulation.face[static_cast<std::size_t>(t)]];
    std::vector<std::array<bool, 3>> border(static_cast<std::size_t>(T.rows()));
    for (Eigen::Index t = 0; t < T.rows(); ++t)
        for (int k = 0; k < 3; ++k) {
            const auto twin = part_of_edge.find(directed_key(T(t, (k + 1) % 3), T(t, k)));
            border[static_cast<std::size_t>(t)][k] =
                twin == part_of_edge.end() || twin->second != shape.face_parts[triangulation.face[static_cast<std::size_t>(t)]];
        }
    return border;
}

/// The landmarks of pair (p, t) in the parts' local vertex ids.
std::vector<std::pair<int, int>> local_landmarks(const std::vector<std::pair<int, int>>& landmarks, const Part& a, const Part& b) {
    std::vector<std::pair<int, int>> out;
    for (const auto& [s, t] : landmarks) {
        const auto i = std::lower_bound(a.vertices.begin(), a.vertices.end(), s);
        const auto j = std::lower_bound(b.vertices.begin(), b.vertices.end(), t);
        if (i != a.vertices.end() && *i == s && j != b.vertices.end() && *j == t)
            out.emplace_back(static_cast<int>(i - a.vertices.begin()), static_cast<int>(j - b.vertices.begin()));
    }
    return out;
}

void check_source_topology_options(const Shape& source, const Shape& target, const SphericalBlendOptions& options) {
    check_refinement_options(options.refinement_tolerance, options.refinement_growth, options.refinement_rounds);
    for (const auto& [s, t] : options.landmarks)
        if (s < 0 || s >= source.vertex_count() || t < 0 || t >= target.vertex_count())
            throw InvalidInput("landmark (" + std::to_string(s) + ", " + std::to_string(t) + ") names a vertex outside '" +
                               source.name + "' (" + std::to_string(source.vertex_count()) + " vertices) or '" + target.name +
                               "' (" + std::to_string(target.vertex_count()) + "); give (source vertex, target vertex) pairs");
}

/// What one blending pair contributes to the output: the w = 1 positions of its vertices, refined or not.
struct PairCarry {
    int part = -1;
    PartCorrespondence fallback;  ///< on the vertex-blend fallback
    RefinedPart refined;          ///< else
    int first_added = 0;          ///< output id of the first appended vertex
};

}  // namespace

SphericalBlendResult morph_source_topology(const Shape& source, const Shape& target, const SphericalBlendOptions& options,
                                           const Progress& progress) {
    const auto start = Clock::now();
    check_weights(options.weights);
    check_source_topology_options(source, target, options);
    SphericalBlendResult result;
    SphericalBlendReport& report = result.report;
    report.topology = OutputTopology::Source;
    const PreparedPair pair = prepare_pair(source, target, options, report, progress, 0.0, 0.05, true);
    const double diagonal = bounding_box_diagonal(pair.target_vertices);
    const std::vector<std::array<bool, 3>> borders =
        options.refinement_rounds > 0 ? part_borders(source, pair.source_triangles) : std::vector<std::array<bool, 3>>{};

    // Per blending pair: the cross-parameterization, the images of the source part's vertices, the refinement.
    std::vector<PairCarry> carries(report.blended_parts.size());
    int vertex_count = source.vertex_count();
    for (std::size_t i = 0; i < carries.size(); ++i) {
        SphericalPairReport r;
        const int p = report.blended_parts[i], t = report.matching.target_of_source[p];
        const Part& source_part = pair.source_parts[static_cast<std::size_t>(p)];
        const Part& target_part = pair.target_parts[static_cast<std::size_t>(t)];
        r.source_part = p, r.target_part = t;
        r.source_vertices = static_cast<int>(source_part.vertices.size());
        r.target_vertices = static_cast<int>(target_part.vertices.size());
        PairCarry& carry = carries[i];
        carry.part = p;
        const PartMesh a = part_mesh(pair.source_vertices, pair.source_triangles, source_part);
        const PartMesh b = part_mesh(pair.target_vertices, pair.target_triangles, target_part);
        const double from = 0.05 + 0.75 * static_cast<double>(i) / static_cast<double>(carries.size());
        const double span = 0.75 / static_cast<double>(carries.size());
        SourceTopologyPair st;
        st.source_part = p, st.target_part = t;
        auto t0 = Clock::now();
        try {
            // (in the common aligned frame: §5.2.1's per-axis box scaling moved the features apart, measured)
            st.correspondence = cross_parameterize(
                a.vertices, a.triangles, b.vertices, b.triangles, local_landmarks(options.landmarks, source_part, target_part),
                options.correspondence, Progress([&](double fraction, const std::string& stage) {
                    progress.report(from + 0.8 * span * fraction, "correspond parts: " + stage);
                    return true;
                }));
        } catch (const Unsupported& e) {
            if (!options.vertex_blend_fallback)
                throw Unsupported("the spherical blend's source topology needs closed genus-0 parts, but " +
                                  part_name(source, "source", p) + " and " + part_name(target, "target", t) + ": " + e.what() +
                                  ". Allow the vertex-blend fallback for such pairs, or use the vertex blend");
            r.vertex_blend = true;
            r.reason = e.what();
        }
        st.ms_correspond = ms_since(t0);
        r.ms_parameterize = st.ms_correspond;
        report.ms_correspond += st.ms_correspond;
        if (r.vertex_blend) {
            carry.fallback = correspond_part(pair.source_vertices, pair.source_triangles.triangles, source_part,
                                             pair.source_moments[p], pair.target_vertices, pair.target_triangles.triangles,
                                             target_part, pair.target_moments[t]);
            report.pairs.push_back(std::move(r));
            continue;
        }
        t0 = Clock::now();
        const RowMatrixX3d image =
            surface_positions(b.vertices, b.triangles, st.correspondence.a_to_b.triangle, st.correspondence.a_to_b.barycentric);
        std::vector<std::array<bool, 3>> border;
        for (const int global : source_part.triangles)
            border.push_back(borders.empty() ? std::array<bool, 3>{} : borders[static_cast<std::size_t>(global)]);
        carry.refined = refine_part(a.triangles, border, image, st.correspondence, b.vertices, b.triangles,
                                    kRefinementSplitShare * options.refinement_tolerance * diagonal, options.refinement_rounds,
                                    static_cast<Eigen::Index>(options.refinement_growth *
                                                              static_cast<double>(image.rows() + b.vertices.rows())));
        carry.first_added = vertex_count;
        vertex_count += static_cast<int>(carry.refined.added.size());
        st.added_vertices = static_cast<int>(carry.refined.added.size());
        st.refinement_rounds = carry.refined.rounds;
        st.budget_reached = carry.refined.budget_reached;
        st.hausdorff = hausdorff_distance(carry.refined.image, carry.refined.triangles, b.vertices, b.triangles) / diagonal;
        st.ms_refine = ms_since(t0);
        report.ms_refine += st.ms_refine;
        report.hausdorff = std::max(report.hausdorff, st.hausdorff);
        r.combined_vertices = static_cast<int>(carry.refined.image.rows());
        r.combined_triangles = static_cast<int>(carry.refined.triangles.rows());
        report.pairs.push_back(std::move(r));
        report.correspondences.push_back(std::move(st));
        progress.report(from + span, "correspond parts");
    }

    // The source extended by the new vertices (on the source surface: key 0 keeps its shape), the parts over them,
    // and every blended part's w = 1 positions.
    auto t0 = Clock::now();
    RowMatrixX3d world(vertex_count, 3), normalized(vertex_count, 3);
    world.topRows(source.vertex_count()) = source.vertices;
    normalized.topRows(source.vertex_count()) = pair.source_vertices;
    std::vector<Part> parts = pair.source_parts;
    std::vector<RowMatrixX3d> averages(parts.size());
    std::vector<BlendedPart> blended(parts.size());
    const RowMatrixX3i& T = pair.source_triangles.triangles;
    for (const PairCarry& c : carries) {
        Part& part = parts[static_cast<std::size_t>(c.part)];
        const int t = report.matching.target_of_source[c.part];
        if (!c.fallback.vertices.empty()) {
            blended[static_cast<std::size_t>(c.part)] = {t, &part.vertices, &c.fallback.average};
            continue;
        }
        for (std::size_t j = 0; j < c.refined.added.size(); ++j) {
            const SurfacePoint& q = c.refined.added[j];
            const int global = part.triangles[static_cast<std::size_t>(q.triangle)];
            const int v = c.first_added + static_cast<int>(j);
            world.row(v).setZero(), normalized.row(v).setZero();
            for (int k = 0; k < 3; ++k) {
                world.row(v) += q.barycentric(k) * source.vertices.row(T(global, k));
                normalized.row(v) += q.barycentric(k) * pair.source_vertices.row(T(global, k));
            }
            part.vertices.push_back(v);
        }
        averages[static_cast<std::size_t>(c.part)] = c.refined.image;
        blended[static_cast<std::size_t>(c.part)] = {t, &part.vertices, &averages[static_cast<std::size_t>(c.part)]};
    }
    if (options.relink && parts.size() > 1)
        report.relinking = plan_relinking(normalized, parts, pair.target_vertices, pair.target_parts, blended, options.relinking);
    report.ms_relink = ms_since(t0);

    progress.report(0.8, "write keys");
    t0 = Clock::now();
    write_source_keys(world, normalized, T, parts, report, blended, options.weights, options.size, result.sequence,
                      progress);
    report.ms_keys = ms_since(t0);
    if (vertex_count == source.vertex_count()) {
        copy_source_topology(source, result.sequence);
    } else {
        std::vector<std::vector<RefinedPiece>> pieces(static_cast<std::size_t>(pair.source_triangles.triangles.rows()));
        for (const PairCarry& c : carries)
            if (c.part >= 0 && !c.refined.added.empty())
                add_refined_pieces(c.refined, pair.source_parts[static_cast<std::size_t>(c.part)].vertices,
                                   pair.source_parts[static_cast<std::size_t>(c.part)].triangles, c.first_added, pieces);
        write_refined_topology(source, pair.source_triangles, pieces, vertex_count, result.sequence);
    }
    report.ms_total = ms_since(start);
    progress.report(1.0, "done");
    return result;
}

}  // namespace shapeblend
