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

/// The rest surface of finest node j of shape s: its parts' polygons fanned into triangles over the
/// layout's rest positions.
SurfaceIndex node_surface(const RecombinePlan& plan, const Shape& shape, int s, int j) {
    const ShapeLayout& layout = plan.layout[static_cast<std::size_t>(s)];
    const auto& nodes = s == 0 ? plan.match.source_finest() : plan.match.target_finest();
    std::vector<char> in_node(layout.part_begin.size() - 1, 0);
    for (const int p : nodes[static_cast<std::size_t>(j)].parts) in_node[static_cast<std::size_t>(p)] = 1;
    const auto part_of = [&](int v) {
        return static_cast<std::size_t>(std::upper_bound(layout.part_begin.begin(), layout.part_begin.end(), v) -
                                        layout.part_begin.begin() - 1);
    };
    std::vector<std::array<int, 3>> fan;
    for (int f = 0; f < shape.face_count(); ++f) {
        const int o = shape.face_offsets[static_cast<std::size_t>(f)], e = shape.face_offsets[static_cast<std::size_t>(f) + 1];
        if (e - o < 3 || !in_node[part_of(layout.corner[static_cast<std::size_t>(o)])]) continue;
        for (int c = o + 1; c + 1 < e; ++c)
            fan.push_back({layout.corner[static_cast<std::size_t>(o)], layout.corner[static_cast<std::size_t>(c)],
                           layout.corner[static_cast<std::size_t>(c) + 1]});
    }
    RowMatrixX3d V(layout.vertex_count(), 3);
    for (int v = 0; v < layout.vertex_count(); ++v)
        for (int k = 0; k < 3; ++k) V(v, k) = layout.rest[3 * static_cast<std::size_t>(v) + static_cast<std::size_t>(k)];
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
    std::map<std::pair<int, int>, std::unique_ptr<SurfaceIndex>> surfaces;  // (shape, node) → rest surface
    const auto surface = [&](int s, int j) -> const SurfaceIndex& {
        std::unique_ptr<SurfaceIndex>& index = surfaces[{s, j}];
        if (!index) index = std::make_unique<SurfaceIndex>(node_surface(plan, *shapes[static_cast<std::size_t>(s)], s, j));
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
            double gap2 = std::numeric_limits<double>::infinity();
            for (int end = 0; end < 2; ++end) {  // contact samples of one end against the other end's surface
                const NodeContact* contact = node_contact(plan.contacts, shape[end], node[end], node[1 - end]);
                if (!contact) continue;
                if (contact->proximity) continue;  // a link between pieces that do not touch: no contact to keep
                const SurfaceIndex &own = surface(shape[end], node[end]), &other = surface(shape[1 - end], node[1 - end]);
                for (const Vector3& x : contact->points)  // in the other end's rest frame
                    gap2 = std::min(gap2, closest_approach(own, other, x + t[end] - t[1 - end], t[end] - t[1 - end]));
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
