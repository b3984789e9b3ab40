#include "recombine/recombine.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstring>
#include <numeric>
#include <string>

#include "analysis/normalization.h"
#include "core/errors.h"
#include "core/timing.h"
#include "morph/vertex_blend.h"

namespace shapeblend {
namespace {

void check_analysis(const Shape& shape, const ShapeAnalysis& a, const std::string& name) {
    const auto P = static_cast<std::size_t>(a.part_count());
    const auto fail = [&](const std::string& what) {
        throw InvalidInput("the analysis of " + name + " ('" + shape.name + "') does not fit it: " + what +
                           "; analyse the shape again (or clear its cached analysis)");
    };
    if (P == 0) fail("it has no parts");
    if (a.face_parts.size() != static_cast<std::size_t>(shape.face_count()))
        fail(std::to_string(a.face_parts.size()) + " face labels for " + std::to_string(shape.face_count()) + " faces");
    if (a.samples.size() != P || a.frames.size() != P || a.areas.size() != P || a.adjacency.size() != P)
        fail("per-part arrays of different lengths");
    for (const int p : a.face_parts)
        if (p < 0 || static_cast<std::size_t>(p) >= P) fail("a face has part " + std::to_string(p));
    for (std::size_t p = 0; p < P; ++p)
        if (a.samples[p].points.rows() == 0) fail("part " + std::to_string(p) + " has no samples");
    if (a.hierarchy.levels.empty()) fail("it has no hierarchy");
    if (!(a.diagonal > 0.0) || !std::isfinite(a.diagonal)) fail("its diagonal is not positive");
}

std::vector<PointMoments> placed_moments(const ShapeAnalysis& a, const RigidPlacement& x, const Vector3& raw_origin) {
    std::vector<PointMoments> result;
    result.reserve(a.samples.size());
    for (const PartSamples& s : a.samples) result.push_back(point_moments(s.points, raw_origin).rotated(x.rotation));
    return result;
}

}  // namespace

PartFaces faces_by_part(std::span<const int> face_part, int part_count) {
    PartFaces result;
    result.begin.assign(static_cast<std::size_t>(part_count) + 1, 0);
    for (const int p : face_part)
        if (p >= 0) ++result.begin[static_cast<std::size_t>(p) + 1];
    for (int p = 0; p < part_count; ++p) result.begin[static_cast<std::size_t>(p) + 1] += result.begin[static_cast<std::size_t>(p)];
    result.faces.resize(static_cast<std::size_t>(result.begin.back()));
    if (result.faces.size() == face_part.size() && std::is_sorted(face_part.begin(), face_part.end())) {
        std::iota(result.faces.begin(), result.faces.end(), 0);  // (the labels already ascend)
        return result;
    }
    std::vector<int> next(result.begin.begin(), result.begin.end() - 1);
    for (std::size_t f = 0; f < face_part.size(); ++f)
        if (face_part[f] >= 0) result.faces[static_cast<std::size_t>(next[static_cast<std::size_t>(face_part[f])]++)] = static_cast<int>(f);
    return result;
}

namespace {

ShapeLayout build_layout(const Shape& shape, const ShapeAnalysis& a, const RigidPlacement& x) {
    ShapeLayout layout;
    layout.placement = x;
    const int P = a.part_count();
    const PartFaces grouped = faces_by_part(a.face_parts, P);  // faces grouped by part
    const std::vector<int>& face_begin = grouped.begin;
    const std::vector<int>& faces = grouped.faces;
    // Per input vertex: the last part that used it and its output id there.
    struct Stamp {
        int part = -1, id = -1;
    };
    std::vector<Stamp> stamp(static_cast<std::size_t>(shape.vertex_count()));
    layout.part_begin.assign(static_cast<std::size_t>(P) + 1, 0);
    layout.corner.resize(shape.face_indices.size());
    layout.vertex.reserve(std::min<std::size_t>(shape.face_indices.size(), 2 * static_cast<std::size_t>(shape.vertex_count())));
    for (int p = 0; p < P; ++p) {
        for (int i = face_begin[static_cast<std::size_t>(p)]; i < face_begin[static_cast<std::size_t>(p) + 1]; ++i) {
            const int f = faces[static_cast<std::size_t>(i)];
            for (int c = shape.face_offsets[static_cast<std::size_t>(f)]; c < shape.face_offsets[static_cast<std::size_t>(f) + 1]; ++c) {
                const int v = shape.face_indices[static_cast<std::size_t>(c)];
                Stamp& st = stamp[static_cast<std::size_t>(v)];
                if (st.part != p) {
                    st.part = p, st.id = static_cast<int>(layout.vertex.size());
                    layout.vertex.push_back(v);
                }
                layout.corner[static_cast<std::size_t>(c)] = st.id;
            }
        }
        layout.part_begin[static_cast<std::size_t>(p) + 1] = static_cast<int>(layout.vertex.size());
    }
    layout.rest.resize(3 * layout.vertex.size());
    const bool identity = x.rotation == Matrix3::Identity() && x.translation.isZero();
    for (std::size_t i = 0; i < layout.vertex.size(); ++i) {
        const auto row = shape.vertices.row(layout.vertex[i]);
        float* out = layout.rest.data() + 3 * i;
        if (identity) {
            out[0] = static_cast<float>(row(0)), out[1] = static_cast<float>(row(1)), out[2] = static_cast<float>(row(2));
        } else {
            const Vector3 placed = x.apply(row.transpose());
            out[0] = static_cast<float>(placed(0)), out[1] = static_cast<float>(placed(1)), out[2] = static_cast<float>(placed(2));
        }
    }
    return layout;
}

/// The slots of the brush's source parts.
std::vector<int> brush_slots(const RecombinePlan& plan, const std::vector<int>& brush) {
    std::vector<int> slots;
    const auto& part_slot = plan.part_slot[0];
    for (const int p : brush) {
        if (p < 0 || static_cast<std::size_t>(p) >= part_slot.size())
            throw InvalidInput("the object brush names source part " + std::to_string(p) + " but the source has " +
                               std::to_string(part_slot.size()) + " parts (ids 0.." + std::to_string(part_slot.size()) +
                               "−1 of its analysis)");
        slots.push_back(part_slot[static_cast<std::size_t>(p)]);
    }
    std::sort(slots.begin(), slots.end());
    slots.erase(std::unique(slots.begin(), slots.end()), slots.end());
    return slots;
}

void check_options(const RecombineOptions& o) {
    if (!(o.contact_distance >= 0.0) || !std::isfinite(o.contact_distance))
        throw InvalidInput("contact_distance is " + std::to_string(o.contact_distance) +
                           "; it must be a non-negative fraction of the source's diagonal (default 0.001)");
    if (!(o.enforcement.omega > 0.0 && o.enforcement.omega < 2.0))
        throw InvalidInput("enforcement.omega is " + std::to_string(o.enforcement.omega) + "; it must lie in (0, 2) (default 1.5)");
    if (o.enforcement.max_iterations < 0)
        throw InvalidInput("enforcement.max_iterations is " + std::to_string(o.enforcement.max_iterations) + "; it must be ≥ 0");
    if (!(o.enforcement.relative_tolerance >= 0.0))
        throw InvalidInput("enforcement.relative_tolerance must be non-negative (default 1e-4)");
    if (!(o.node_contacts.relative_link_distance >= 0.0) || !std::isfinite(o.node_contacts.relative_link_distance))
        throw InvalidInput("node_contacts.relative_link_distance is " + std::to_string(o.node_contacts.relative_link_distance) +
                           "; give a finite multiple of the contact distance >= 0 (0: no proximity links)");
    if (o.node_contacts.stand_in_samples < 1)
        throw InvalidInput("node_contacts.stand_in_samples is " + std::to_string(o.node_contacts.stand_in_samples) +
                           "; it must be at least 1");
}

/// Each part's area and placed area centroid, and the whole shape's extent at rest (its layout's rest
/// positions: the placed input).
void measure_parts(const Shape& shape, const ShapeAnalysis& a, ShapeLayout& layout) {
    const Triangulation T = triangulate(shape);
    const int P = a.part_count();
    std::vector<std::vector<int>> of_part(static_cast<std::size_t>(P));
    for (Eigen::Index t = 0; t < T.triangles.rows(); ++t)
        of_part[static_cast<std::size_t>(a.face_parts[static_cast<std::size_t>(T.face[static_cast<std::size_t>(t)])])].push_back(static_cast<int>(t));
    layout.part_area.resize(static_cast<std::size_t>(P));
    layout.part_centre.resize(static_cast<std::size_t>(P));
    for (int p = 0; p < P; ++p) {
        const SurfaceMoments m = surface_moments(shape.vertices, T.triangles, of_part[static_cast<std::size_t>(p)]);
        layout.part_area[static_cast<std::size_t>(p)] = m.area;
        layout.part_centre[static_cast<std::size_t>(p)] = layout.placement.apply(m.centroid);
    }
    const SurfaceExtent e = surface_extent(shape.vertices, T.triangles);
    layout.extent = {layout.placement.apply(e.centre), e.size, e.area};
}

/// Plans the blend of `source` (standing at `source_placement`) into `target`.
RecombinePlan plan_impl(const Shape& source, const ShapeAnalysis& sa, const RigidPlacement& source_placement,
                        const Shape& target, const ShapeAnalysis& ta, const RecombineOptions& options,
                        const Progress& progress) {
    const auto start = Clock::now();
    check_options(options);
    check_analysis(source, sa, "the source");
    check_analysis(target, ta, "the target");
    RecombinePlan plan;
    plan.enforcement = options.enforcement;

    // DESIGN.md Placement: the target aligned to the (placed) source, its own size kept.
    progress.report(0.0, "place");
    auto t0 = Clock::now();
    if (options.placement) {
        plan.alignment = *options.placement;
    } else {
        const Triangulation st = triangulate(source), tt = triangulate(target);
        plan.alignment = align_pair(source, st, shape_frame(source, st), target, tt, shape_frame(target, tt), options.alignment);
    }
    // x ↦ X_s(R (x − c_t) + c_s): R the matching rotation for Algorithm 1, the placement rotation for the output.
    const auto placed_by = [&](const Matrix3& R) {
        RigidPlacement placement = source_placement;
        if (plan.alignment.mode == AlignmentMode::World) return placement;
        placement.rotation = source_placement.rotation * R;
        placement.translation = source_placement.apply(plan.alignment.source.centre - R * plan.alignment.target.centre);
        return placement;
    };
    const RigidPlacement target_matching = placed_by(plan.alignment.target.rotation);
    const RigidPlacement target_placement = placed_by(plan.alignment.placement_rotation);
    plan.ms_align = ms_since(t0);

    // §3.2.1 Algorithm 1.
    progress.report(0.2, "match hierarchies");
    t0 = Clock::now();
    const Vector3 so_raw = sa.hierarchy.levels[0][0].frame.centre, to_raw = ta.hierarchy.levels[0][0].frame.centre;
    const std::vector<PointMoments> sm = placed_moments(sa, source_placement, so_raw);
    const std::vector<PointMoments> tm = placed_moments(ta, target_matching, to_raw);
    const MatchingSide sside{sm, source_placement.apply(so_raw), sa.areas, sa.adjacency};
    const MatchingSide tside{tm, target_matching.apply(to_raw), ta.areas, ta.adjacency};
    plan.match = match_hierarchies(sa.hierarchy, sside, tside, options.matching);
    if (!target_placement.rotation.isApprox(target_matching.rotation, 0.0)) {
        // The target's node frames from where the matching placed it to where the output places it.
        const Matrix3 Q = target_placement.rotation * target_matching.rotation.transpose();
        const Vector3 d = target_placement.translation - Q * target_matching.translation;
        for (std::vector<MatchedNode>& level : plan.match.target)
            for (MatchedNode& node : level) node.frame.centre = Q * node.frame.centre + d, node.frame.rotation *= Q.transpose();
    }
    plan.part_slot[0] = finest_node_of_parts(plan.match.source, sa.part_count());
    plan.part_slot[1] = finest_node_of_parts(plan.match.target, ta.part_count());
    plan.ms_match = ms_since(t0);

    // §3.2.3 node contacts; §3.2.2 sizes, symmetric slots and the schedule.
    progress.report(0.4, "node contacts");
    t0 = Clock::now();
    const ContactSide scs{sa.contacts, sa.samples, plan.part_slot[0], plan.match.source_finest(),
                          source_placement.rotation, source_placement.translation};
    const ContactSide tcs{ta.contacts, ta.samples, plan.part_slot[1], plan.match.target_finest(),
                          target_placement.rotation, target_placement.translation};
    plan.contacts = build_contact_graph(scs, tcs, options.contact_distance * sa.diagonal, options.node_contacts);
    const int n = plan.slot_count();
    plan.switch_input.size.resize(static_cast<std::size_t>(n));
    plan.switch_input.height.resize(static_cast<std::size_t>(n));
    for (int j = 0; j < n; ++j) {
        const MatchedNode& a = plan.match.source_finest()[static_cast<std::size_t>(j)];
        const MatchedNode& b = plan.match.target_finest()[static_cast<std::size_t>(j)];
        plan.switch_input.size[static_cast<std::size_t>(j)] = a.area + b.area;
        const double total = a.area + b.area;
        plan.switch_input.height[static_cast<std::size_t>(j)] =
            total > 0.0 ? (a.area * a.frame.centre.z() + b.area * b.frame.centre.z()) / total
                        : 0.5 * (a.frame.centre.z() + b.frame.centre.z());
    }
    plan.symmetric = symmetric_slot_pairs(sa.hierarchy, plan.part_slot[0], sa.areas, n);
    for (const auto& pair : symmetric_slot_pairs(ta.hierarchy, plan.part_slot[1], ta.areas, n))
        if (std::find(plan.symmetric.begin(), plan.symmetric.end(), pair) == plan.symmetric.end()) plan.symmetric.push_back(pair);
    std::sort(plan.symmetric.begin(), plan.symmetric.end());
    reschedule(plan, options.order, options.symmetric_switch, options.brush);
    plan.ms_contacts = ms_since(t0);

    // The output vertices.
    progress.report(0.6, "layout");
    t0 = Clock::now();
    plan.layout[0] = build_layout(source, sa, source_placement);
    plan.layout[1] = build_layout(target, ta, target_placement);
    plan.renormalize = options.size == SizeMode::Shape;
    if (plan.renormalize) measure_parts(source, sa, plan.layout[0]), measure_parts(target, ta, plan.layout[1]);
    plan.ms_layout = ms_since(t0);
    plan.ms_total = ms_since(start);
    return plan;
}

void check_weight(double w) {
    if (!std::isfinite(w) || w < 0.0 || w > 1.0)
        throw InvalidInput("blend weight " + std::to_string(w) + " is outside [0, 1] (0 = source, 1 = target)");
}

/// Faces of one shape into the sequence, vertices offset by `base`.
void append_faces(MorphSequence& seq, const Shape& shape, const ShapeLayout& layout, int base, int shape_id) {
    const int offset0 = seq.face_indices.empty() ? 0 : static_cast<int>(seq.face_indices.size());
    for (std::size_t c = 0; c < layout.corner.size(); ++c) seq.face_indices.push_back(base + layout.corner[c]);
    if (seq.face_offsets.empty()) seq.face_offsets.push_back(0);
    for (int f = 0; f < shape.face_count(); ++f) {
        seq.face_offsets.push_back(offset0 + shape.face_offsets[static_cast<std::size_t>(f) + 1]);
        seq.face_shape.push_back(shape_id);
        seq.face_index.push_back(f);
    }
    for (const int v : layout.vertex) {
        seq.vertex_shape.push_back(shape_id);
        seq.vertex_index.push_back(v);
    }
}

void reserve(MorphSequence& seq, std::size_t corners, std::size_t faces, std::size_t vertices) {
    seq.face_indices.reserve(corners);
    seq.face_offsets.reserve(faces + 1);
    seq.face_shape.reserve(faces);
    seq.face_index.reserve(faces);
    seq.vertex_shape.reserve(vertices);
    seq.vertex_index.reserve(vertices);
}

void check_layout_fits(const Shape& shape, const ShapeLayout& layout, const std::string& name) {
    if (layout.corner.size() != shape.face_indices.size() || layout.part_begin.empty())
        throw InvalidInput("the plan was made for another " + name + " than '" + shape.name + "' (" +
                           std::to_string(shape.face_indices.size()) + " polygon corners, the plan's " +
                           std::to_string(layout.corner.size()) + "); plan again");
}

}  // namespace

RecombinePlan plan_recombination(const Shape& source, const ShapeAnalysis& source_analysis, const Shape& target,
                                 const ShapeAnalysis& target_analysis, const RecombineOptions& options,
                                 const Progress& progress) {
    return plan_impl(source, source_analysis, RigidPlacement{}, target, target_analysis, options, progress);
}

void reschedule(RecombinePlan& plan, SwitchOrder order, bool symmetric_switch, const std::vector<int>& brush) {
    plan.switch_input.groups = symmetric_switch ? slot_groups(plan.slot_count(), plan.symmetric) : std::vector<std::vector<int>>{};
    plan.switch_input.forced = brush_slots(plan, brush);
    plan.schedule = schedule_switches(plan.switch_input, order);
}

std::vector<char> slots_from_target(const RecombinePlan& plan, double w) {
    check_weight(w);
    std::vector<char> result(static_cast<std::size_t>(plan.slot_count()));
    for (int j = 0; j < plan.slot_count(); ++j) result[static_cast<std::size_t>(j)] = plan.schedule.from_target(j, w) ? 1 : 0;
    return result;
}

ContactSolution solve_layout(const RecombinePlan& plan, double w) {
    const std::vector<char> from_target = slots_from_target(plan, w);
    return plan.memo.get(from_target, plan.enforcement,
                         [&] { return enforce_contacts(plan.contacts, from_target, plan.enforcement); });
}

void write_positions(const RecombinePlan& plan, const ContactSolution& solution, float* source_out, float* target_out) {
    const std::array<float*, 2> out = {source_out, target_out};
    const int n = plan.slot_count();
    for (int s = 0; s < 2; ++s) {
        if (!out[static_cast<std::size_t>(s)]) continue;
        const ShapeLayout& layout = plan.layout[static_cast<std::size_t>(s)];
        const auto& nodes = s == 0 ? plan.match.source_finest() : plan.match.target_finest();
        const auto& translation = solution.translation[static_cast<std::size_t>(s)];
        const auto& collapse = solution.collapse[static_cast<std::size_t>(s)];
        for (int j = 0; j < n; ++j) {
            const bool absent = (solution.from_target[static_cast<std::size_t>(j)] != 0) != (s == 1);
            const float tx = static_cast<float>(translation[static_cast<std::size_t>(j)].x()),
                        ty = static_cast<float>(translation[static_cast<std::size_t>(j)].y()),
                        tz = static_cast<float>(translation[static_cast<std::size_t>(j)].z());
            const float cx = static_cast<float>(collapse[static_cast<std::size_t>(j)].x()),
                        cy = static_cast<float>(collapse[static_cast<std::size_t>(j)].y()),
                        cz = static_cast<float>(collapse[static_cast<std::size_t>(j)].z());
            for (const int p : nodes[static_cast<std::size_t>(j)].parts) {
                const std::size_t begin = 3 * static_cast<std::size_t>(layout.part_begin[static_cast<std::size_t>(p)]);
                const std::size_t end = 3 * static_cast<std::size_t>(layout.part_begin[static_cast<std::size_t>(p) + 1]);
                float* dst = out[static_cast<std::size_t>(s)];
                const float* src = layout.rest.data();
                if (absent) {
                    for (std::size_t i = begin; i < end; i += 3) dst[i] = cx, dst[i + 1] = cy, dst[i + 2] = cz;
                } else if (tx == 0.0f && ty == 0.0f && tz == 0.0f) {
                    std::memcpy(dst + begin, src + begin, (end - begin) * sizeof(float));
                } else {
                    for (std::size_t i = begin; i < end; i += 3)
                        dst[i] = src[i] + tx, dst[i + 1] = src[i + 1] + ty, dst[i + 2] = src[i + 2] + tz;
                }
            }
        }
    }
}

namespace {

/// Issue 12 item 3: where the written in-between `out` (#N×3) goes on the size track: it is scaled by k
/// about `from` and moved to `to`. Its extent from the present parts (collapsed ones have no area): the
/// centroid Σ a_p (c_p + t_p) / Σ a_p exactly (the parts only translate), the size 2 × the farthest
/// present vertex from it. k = 1 when there is nothing to measure.
struct TrackMove {
    Vector3 from = Vector3::Zero(), to = Vector3::Zero();
    double k = 1.0;
};

TrackMove track_move(const RecombinePlan& plan, const ContactSolution& solution, double w, const float* out) {
    double area = 0.0, farthest = 0.0;
    Vector3 sum = Vector3::Zero();
    const auto present_parts = [&](auto&& visit) {
        for (int s = 0; s < 2; ++s) {
            const auto& nodes = s == 0 ? plan.match.source_finest() : plan.match.target_finest();
            for (int j = 0; j < plan.slot_count(); ++j)
                if ((solution.from_target[static_cast<std::size_t>(j)] != 0) == (s == 1))
                    for (const int p : nodes[static_cast<std::size_t>(j)].parts) visit(s, j, p);
        }
    };
    present_parts([&](int s, int j, int p) {
        const ShapeLayout& layout = plan.layout[static_cast<std::size_t>(s)];
        const double a = layout.part_area[static_cast<std::size_t>(p)];
        area += a;
        sum += a * (layout.part_centre[static_cast<std::size_t>(p)] + solution.translation[static_cast<std::size_t>(s)][static_cast<std::size_t>(j)]);
    });
    TrackMove move;
    if (!(area > 0.0)) return move;
    const Vector3 centre = sum / area;
    const std::array<const float*, 2> base = {out, out + 3 * static_cast<std::size_t>(plan.layout[0].vertex_count())};
    present_parts([&](int s, int, int p) {
        const ShapeLayout& layout = plan.layout[static_cast<std::size_t>(s)];
        for (int v = layout.part_begin[static_cast<std::size_t>(p)]; v < layout.part_begin[static_cast<std::size_t>(p) + 1]; ++v) {
            const float* x = base[static_cast<std::size_t>(s)] + 3 * static_cast<std::size_t>(v);
            farthest = std::max(farthest, (Vector3(x[0], x[1], x[2]) - centre).squaredNorm());
        }
    });
    if (!(farthest > 0.0)) return move;
    const SurfaceExtent &a = plan.layout[0].extent, &b = plan.layout[1].extent;
    move.k = std::pow(a.size, 1.0 - w) * std::pow(b.size, w) / (2.0 * std::sqrt(farthest));
    move.from = centre, move.to = (1.0 - w) * a.centre + w * b.centre;
    return move;
}

void scale_to_track(const RecombinePlan& plan, const ContactSolution& solution, double w, float* out) {
    const TrackMove move = track_move(plan, solution, w, out);
    if (move.k == 1.0 && move.from == move.to) return;
    Eigen::Map<RowMatrixX3f> X(out, plan.vertex_count(), 3);
    const Eigen::RowVector3f from_f = move.from.transpose().cast<float>(), to_f = move.to.transpose().cast<float>();
    X = ((X.rowwise() - from_f) * static_cast<float>(move.k)).rowwise() + to_f;
}

}  // namespace

double track_scale(const RecombinePlan& plan, const ContactSolution& solution, double w, const float* out) {
    return track_move(plan, solution, w, out).k;
}

void evaluate(const RecombinePlan& plan, double w, float* out) {
    const ContactSolution solution = solve_layout(plan, w);
    write_positions(plan, solution, out, out + 3 * static_cast<std::size_t>(plan.layout[0].vertex_count()));
    if (plan.renormalize && w > 0.0 && w < 1.0) scale_to_track(plan, solution, w, out);
}

MorphSequence recombination_sequence(const RecombinePlan& plan, const Shape& source, const Shape& target,
                                     const std::vector<double>& weights, const Progress& progress) {
    check_weights(weights);
    check_layout_fits(source, plan.layout[0], "source");
    check_layout_fits(target, plan.layout[1], "target");
    MorphSequence seq;
    seq.weights = weights;
    seq.vertex_count = plan.vertex_count();
    reserve(seq, source.face_indices.size() + target.face_indices.size(),
            static_cast<std::size_t>(source.face_count() + target.face_count()), static_cast<std::size_t>(seq.vertex_count));
    append_faces(seq, source, plan.layout[0], 0, 0);
    append_faces(seq, target, plan.layout[1], plan.layout[0].vertex_count(), 1);
    const std::size_t N3 = 3 * static_cast<std::size_t>(seq.vertex_count);
    seq.keys.resize(weights.size() * N3);
    for (std::size_t k = 0; k < weights.size(); ++k) {
        evaluate(plan, weights[k], seq.keys.data() + k * N3);
        progress.report(static_cast<double>(k + 1) / static_cast<double>(weights.size()), "write keys");
    }
    return seq;
}

RecombineResult recombine(const Shape& source, const ShapeAnalysis& source_analysis, const Shape& target,
                          const ShapeAnalysis& target_analysis, const RecombineOptions& options, const Progress& progress) {
    check_weights(options.weights);
    RecombineResult result;
    result.plan = plan_recombination(source, source_analysis, target, target_analysis, options, progress);
    result.sequence = recombination_sequence(result.plan, source, target, options.weights, progress);
    return result;
}

ChainPlan plan_chain(const std::vector<const Shape*>& shapes, const std::vector<const ShapeAnalysis*>& analyses,
                     const RecombineOptions& options, const Progress& progress) {
    if (shapes.size() < 2)
        throw InvalidInput("a multi-shape blend needs at least two shapes (the source and one target); got " +
                           std::to_string(shapes.size()));
    if (analyses.size() != shapes.size())
        throw InvalidInput("a multi-shape blend got " + std::to_string(shapes.size()) + " shapes but " +
                           std::to_string(analyses.size()) + " analyses; give one analysis per shape");
    for (std::size_t i = 0; i < shapes.size(); ++i)
        if (!shapes[i] || !analyses[i]) throw InvalidInput("shape or analysis " + std::to_string(i) + " of the chain is missing");
    ChainPlan chain;
    RigidPlacement placement;
    for (std::size_t i = 0; i + 1 < shapes.size(); ++i) {
        RecombineOptions o = options;
        if (i > 0) o.brush.clear(), o.placement.reset();
        chain.blends.push_back(plan_impl(*shapes[i], *analyses[i], placement, *shapes[i + 1], *analyses[i + 1], o, progress));
        placement = chain.blends.back().layout[1].placement;
    }
    chain.vertex_offset.push_back(0);
    chain.vertex_offset.push_back(chain.blends[0].layout[0].vertex_count());
    for (const RecombinePlan& plan : chain.blends) chain.vertex_offset.push_back(chain.vertex_offset.back() + plan.layout[1].vertex_count());
    return chain;
}

void evaluate_chain(const ChainPlan& chain, double w, float* out) {
    check_weight(w);
    const int segments = static_cast<int>(chain.blends.size());
    const int i = std::min(static_cast<int>(std::floor(w * segments)), segments - 1);
    const double local = std::clamp(w * segments - i, 0.0, 1.0);
    const auto at = [&](int shape) { return out + 3 * static_cast<std::size_t>(chain.vertex_offset[static_cast<std::size_t>(shape)]); };
    for (int b = 0; b < segments; ++b) {
        const RecombinePlan& plan = chain.blends[static_cast<std::size_t>(b)];
        if (b == i) {
            const ContactSolution solution = solve_layout(plan, local);
            write_positions(plan, solution, at(b), at(b + 1));  // (S_b and S_{b+1}: one contiguous block)
            if (plan.renormalize && local > 0.0 && local < 1.0) scale_to_track(plan, solution, local, at(b));
        } else if (b < i) {
            // Blend b is over: its source S_b stays collapsed as it left it (w = 1); S_{b+1} is written by a later blend.
            write_positions(plan, solve_layout(plan, 1.0), at(b), nullptr);
        } else {
            // Blend b has not begun: its target S_{b+1} is collapsed where it would start (w = 0).
            write_positions(plan, solve_layout(plan, 0.0), nullptr, at(b + 1));
        }
    }
}

MorphSequence chain_sequence(const ChainPlan& chain, const std::vector<const Shape*>& shapes,
                             const std::vector<double>& weights, const Progress& progress) {
    check_weights(weights);
    if (shapes.size() != chain.blends.size() + 1)
        throw InvalidInput("the chain was planned for " + std::to_string(chain.blends.size() + 1) + " shapes, got " +
                           std::to_string(shapes.size()));
    MorphSequence seq;
    seq.weights = weights;
    seq.vertex_count = chain.vertex_count();
    std::size_t corners = 0, faces = 0;
    for (const Shape* shape : shapes) corners += shape->face_indices.size(), faces += static_cast<std::size_t>(shape->face_count());
    reserve(seq, corners, faces, static_cast<std::size_t>(seq.vertex_count));
    check_layout_fits(*shapes[0], chain.blends[0].layout[0], "source");
    append_faces(seq, *shapes[0], chain.blends[0].layout[0], 0, 0);
    for (std::size_t b = 0; b < chain.blends.size(); ++b) {
        check_layout_fits(*shapes[b + 1], chain.blends[b].layout[1], "target");
        append_faces(seq, *shapes[b + 1], chain.blends[b].layout[1], chain.vertex_offset[b + 1], static_cast<int>(b + 1));
    }
    const std::size_t N3 = 3 * static_cast<std::size_t>(seq.vertex_count);
    seq.keys.resize(weights.size() * N3);
    for (std::size_t k = 0; k < weights.size(); ++k) {
        evaluate_chain(chain, weights[k], seq.keys.data() + k * N3);
        progress.report(static_cast<double>(k + 1) / static_cast<double>(weights.size()), "write keys");
    }
    return seq;
}

ChainPlan single_blend(RecombinePlan plan) {
    ChainPlan chain;
    chain.vertex_offset = {0, plan.layout[0].vertex_count(), plan.vertex_count()};
    chain.blends.push_back(std::move(plan));
    return chain;
}

MorphSequence recombine_chain(const std::vector<const Shape*>& shapes, const std::vector<const ShapeAnalysis*>& analyses,
                              const RecombineOptions& options, const Progress& progress) {
    check_weights(options.weights);
    return chain_sequence(plan_chain(shapes, analyses, options, progress), shapes, options.weights, progress);
}

}  // namespace shapeblend
