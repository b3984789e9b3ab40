#include "recombine/contact_gaps.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <map>
#include <memory>

#include "core/spatial.h"
#include "morph/vertex_blend.h"

namespace shapeblend {
namespace {

/// Shape s's polygons (of 3 or more corners) grouped by part, once per shape, so that each node's
/// surface costs only its own polygons; a polygon's part is the one owning its first corner's output vertex.
PartFaces part_faces(const ShapeLayout& layout, const Shape& shape) {
    std::vector<int> part(static_cast<std::size_t>(shape.face_count()), -1);
    for (int f = 0; f < shape.face_count(); ++f) {
        const int o = shape.face_offsets[static_cast<std::size_t>(f)];
        if (shape.face_offsets[static_cast<std::size_t>(f) + 1] - o < 3) continue;
        const int v = layout.corner[static_cast<std::size_t>(o)];
        part[static_cast<std::size_t>(f)] = static_cast<int>(
            std::upper_bound(layout.part_begin.begin(), layout.part_begin.end(), v) - layout.part_begin.begin() - 1);
    }
    return faces_by_part(part, static_cast<int>(layout.part_begin.size()) - 1);
}

/// The rest surface of finest node j of shape s: its parts' polygons fanned into triangles over the
/// layout's rest positions of its own vertices (a part's output vertices are contiguous).
SurfaceIndex node_surface(const RecombinePlan& plan, const Shape& shape, const PartFaces& by_part, int s, int j) {
    const ShapeLayout& layout = plan.layout[static_cast<std::size_t>(s)];
    const auto& nodes = s == 0 ? plan.match.source_finest() : plan.match.target_finest();
    const std::vector<int>& parts = nodes[static_cast<std::size_t>(j)].parts;
    std::vector<std::array<double, 3>> points;
    std::vector<std::array<int, 3>> fan;
    for (const int p : parts) {
        const int first = layout.part_begin[static_cast<std::size_t>(p)];
        const int base = static_cast<int>(points.size()) - first;  // output vertex v is row v + base
        for (int v = first; v < layout.part_begin[static_cast<std::size_t>(p) + 1]; ++v) {
            const float* x = &layout.rest[3 * static_cast<std::size_t>(v)];
            points.push_back({x[0], x[1], x[2]});
        }
        for (int i = by_part.begin[static_cast<std::size_t>(p)]; i < by_part.begin[static_cast<std::size_t>(p) + 1]; ++i) {
            const int f = by_part.faces[static_cast<std::size_t>(i)];
            const int o = shape.face_offsets[static_cast<std::size_t>(f)], e = shape.face_offsets[static_cast<std::size_t>(f) + 1];
            for (int c = o + 1; c + 1 < e; ++c)
                fan.push_back({layout.corner[static_cast<std::size_t>(o)] + base, layout.corner[static_cast<std::size_t>(c)] + base,
                               layout.corner[static_cast<std::size_t>(c) + 1] + base});
        }
    }
    RowMatrixX3d V(static_cast<Eigen::Index>(points.size()), 3);
    for (std::size_t v = 0; v < points.size(); ++v) V.row(static_cast<Eigen::Index>(v)) << points[v][0], points[v][1], points[v][2];
    RowMatrixX3i T(static_cast<Eigen::Index>(fan.size()), 3);
    for (std::size_t i = 0; i < fan.size(); ++i) T.row(static_cast<Eigen::Index>(i)) << fan[i][0], fan[i][1], fan[i][2];
    return SurfaceIndex(V, T);
}

/// How close surface `own` (its rest frame shifted by `shift` into the frame of `other`) comes to
/// `other` near x, a point of `own`: alternating projections x → other → own → … (at most 8 steps),
/// whose distances never grow and end at a locally closest pair. Squared distance.
double closest_approach(const SurfaceIndex& own, const SurfaceIndex& other, const Vector3& x, const Vector3& shift) {
    Vector3 on_own = x;
    double best = std::numeric_limits<double>::infinity();
    for (int step = 0; step < 8; ++step) {
        const Vector3 on_other = other.closest_point(on_own);
        const double d2 = (on_other - on_own).squaredNorm();
        if (!(d2 < 0.999 * best)) {
            best = std::min(best, d2);
            break;
        }
        best = d2;
        on_own = own.closest_point(on_other - shift) + shift;
    }
    return best;
}

/// The contact of shape s's node j towards slot `partner` (its own node there or the stand-in), or null.
const NodeContact* node_contact(const ContactGraph& g, int s, int j, int partner) {
    for (const int i : g.of_node[static_cast<std::size_t>(s)][static_cast<std::size_t>(j)])
        if (g.contacts[static_cast<std::size_t>(s)][static_cast<std::size_t>(i)].partner == partner)
            return &g.contacts[static_cast<std::size_t>(s)][static_cast<std::size_t>(i)];
    return nullptr;
}

}  // namespace

std::vector<KeyContactGaps> contact_gaps(const RecombinePlan& plan, const Shape& source, const Shape& target,
                                         const std::vector<double>& weights) {
    check_weights(weights);
    const std::array<const Shape*, 2> shapes = {&source, &target};
    const std::array<PartFaces, 2> by_part = {part_faces(plan.layout[0], source), part_faces(plan.layout[1], target)};
    std::map<std::pair<int, int>, std::unique_ptr<SurfaceIndex>> surfaces;  // (shape, node) → rest surface
    const auto surface = [&](int s, int j) -> const SurfaceIndex& {
        std::unique_ptr<SurfaceIndex>& index = surfaces[{s, j}];
        if (!index)
            index = std::make_unique<SurfaceIndex>(node_surface(plan, *shapes[static_cast<std::size_t>(s)],
                                                                by_part[static_cast<std::size_t>(s)], s, j));
        return *index;
    };
    std::vector<KeyContactGaps> result;
    std::vector<float> written(3 * static_cast<std::size_t>(plan.vertex_count()));
    for (const double w : weights) {
        const ContactSolution solution = solve_layout(plan, w);
        KeyContactGaps key;
        key.weight = w;
        key.springs = static_cast<int>(solution.springs.size());
        for (const ContactSpring& e : solution.springs) {
            const std::array<Vector3, 2> t = {
                solution.translation[static_cast<std::size_t>(e.shape_a)][static_cast<std::size_t>(e.node_a)],
                solution.translation[static_cast<std::size_t>(e.shape_b)][static_cast<std::size_t>(e.node_b)]};
            const std::array<int, 2> shape = {e.shape_a, e.shape_b}, node = {e.node_a, e.node_b};
            // The key reports the largest over its springs of each spring's smallest gap: once a sample
            // comes within the largest so far, the rest of this spring's samples cannot change it.
            const double known2 = key.largest * key.largest;
            double gap2 = std::numeric_limits<double>::infinity();
            for (int end = 0; end < 2 && gap2 > known2; ++end) {  // one end's contact samples against the other's surface
                const NodeContact* contact = node_contact(plan.contacts, shape[end], node[end], node[1 - end]);
                if (!contact) continue;
                if (contact->proximity) continue;  // a link between pieces that do not touch: no contact to keep
                const SurfaceIndex &own = surface(shape[end], node[end]), &other = surface(shape[1 - end], node[1 - end]);
                for (std::size_t i = 0; i < contact->points.size() && gap2 > known2; ++i)  // in the other end's rest frame
                    gap2 = std::min(gap2, closest_approach(own, other, contact->points[i] + t[end] - t[1 - end],
                                                           t[end] - t[1 - end]));
            }
            if (std::isfinite(gap2)) key.largest = std::max(key.largest, std::sqrt(gap2));
        }
        if (plan.renormalize && w > 0.0 && w < 1.0) {
            write_positions(plan, solution, written.data(), written.data() + 3 * static_cast<std::size_t>(plan.layout[0].vertex_count()));
            key.scale = track_scale(plan, solution, w, written.data());
        }
        result.push_back(key);
    }
    return result;
}

}  // namespace shapeblend
