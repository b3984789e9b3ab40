#include "correspondence/cross_map.h"

#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <queue>

namespace shapeblend {

namespace {

using Kernel = CGAL::Exact_predicates_inexact_constructions_kernel;

Kernel::Point_2 point(const Point2& p) { return {p.x(), p.y()}; }

double cross(const Point2& u, const Point2& v) { return u.x() * v.y() - u.y() * v.x(); }

/// Barycentric weights of q in the counter-clockwise triangle abc, from differences to q (exact for nearby points,
/// so tiny triangles keep their relative precision), clamped to [0, 1] and normalized.
Vector3 barycentric(const Point2& a, const Point2& b, const Point2& c, const Point2& q) {
    const Point2 qa = a - q, qb = b - q, qc = c - q;
    Vector3 w(cross(qb, qc), cross(qc, qa), cross(qa, qb));
    w = w.cwiseMax(0.0);
    const double sum = w.sum();
    if (!(sum > 0.0)) {  // q at a vertex (or a degenerate triangle): the nearest corner
        const double d[3] = {qa.squaredNorm(), qb.squaredNorm(), qc.squaredNorm()};
        const int k = static_cast<int>(std::min_element(d, d + 3) - d);
        return Vector3::Unit(k);
    }
    return w / sum;
}

/// Input corner order <-> layout corner order (corners 1 and 2 swap for an inward mesh).
Vector3 to_input_order(const OrbifoldEmbedding& e, const Vector3& w) { return e.flipped ? Vector3(w(0), w(2), w(1)) : w; }

}  // namespace

OrbifoldLocator::OrbifoldLocator(const OrbifoldEmbedding& layout) : e_(layout) {
    lo_ = Point2::Constant(std::numeric_limits<double>::infinity());
    hi_ = -lo_;
    for (int c = 0; c < 3 * static_cast<int>(layout.triangles.rows()); ++c) {
        const Point2 p = layout.corner_position(c);
        lo_ = lo_.cwiseMin(p), hi_ = hi_.cwiseMax(p);
    }
}

LayoutLocation OrbifoldLocator::locate(const Point2& q, int start_triangle, OrbifoldTransform frame) const {
    const Kernel::Orientation_2 orientation = Kernel().orientation_2_object();
    const int triangles = static_cast<int>(e_.triangles.rows());
    const int limit = 4 * triangles + 64;
    LayoutLocation out;
    int t = std::clamp(start_triangle, 0, triangles - 1);
    int entered = -1;  // the corner whose edge the walk came through
    std::uint32_t random = 0x9e3779b9u ^ static_cast<std::uint32_t>(start_triangle);
    for (int step = 0; step < limit; ++step) {
        const Point2 qt = frame.apply(q);
        const Point2 p[3] = {e_.corner_position(3 * t), e_.corner_position(3 * t + 1), e_.corner_position(3 * t + 2)};
        random ^= random << 13, random ^= random >> 17, random ^= random << 5;  // xorshift: the stochastic edge order
        const int first = static_cast<int>(random % 3u);
        int exit = -1;
        for (int i = 0; i < 3 && exit < 0; ++i) {
            const int k = (first + i) % 3, c = 3 * t + k;
            if (c == entered) continue;
            if (orientation(point(p[k]), point(p[(k + 1) % 3]), point(qt)) == CGAL::RIGHT_TURN) exit = c;
        }
        if (exit < 0) {
            out.triangle = t;
            out.barycentric = barycentric(p[0], p[1], p[2], qt);
            out.frame = frame;
            out.steps = step;
            return out;
        }
        frame = frame.then(e_.edge_transition[static_cast<std::size_t>(exit)]);
        entered = e_.topology.twin[static_cast<std::size_t>(exit)];
        t = entered / 3;
    }
    out = exhaustive(q);
    out.steps = limit;
    return out;
}

LayoutLocation OrbifoldLocator::exhaustive(const Point2& q) const {
    const Kernel::Orientation_2 orientation = Kernel().orientation_2_object();
    LayoutLocation best;
    best.fallback = true;
    double best_deficit = std::numeric_limits<double>::infinity();
    for (const int s : {1, -1}) {
        const Point2 a = s * q;
        const int m0 = static_cast<int>(std::floor((lo_.x() - a.x()) / 2.0)), m1 = static_cast<int>(std::ceil((hi_.x() - a.x()) / 2.0));
        const int n0 = static_cast<int>(std::floor((lo_.y() - a.y()) / 2.0)), n1 = static_cast<int>(std::ceil((hi_.y() - a.y()) / 2.0));
        for (int m = m0; m <= m1; ++m)
            for (int n = n0; n <= n1; ++n) {
                const OrbifoldTransform g{static_cast<std::int8_t>(s), static_cast<std::int16_t>(m), static_cast<std::int16_t>(n)};
                const Point2 qt = g.apply(q);
                for (int t = 0; t < static_cast<int>(e_.triangles.rows()); ++t) {
                    const Point2 p[3] = {e_.corner_position(3 * t), e_.corner_position(3 * t + 1), e_.corner_position(3 * t + 2)};
                    bool inside = true;
                    for (int k = 0; k < 3 && inside; ++k)
                        inside = orientation(point(p[k]), point(p[(k + 1) % 3]), point(qt)) != CGAL::RIGHT_TURN;
                    if (inside) {
                        best.triangle = t, best.frame = g, best.barycentric = barycentric(p[0], p[1], p[2], qt);
                        return best;
                    }
                    // not inside: remember the triangle that misses by the least (negative barycentric mass)
                    const Point2 qa = p[0] - qt, qb = p[1] - qt, qc = p[2] - qt;
                    const double area = cross(p[1] - p[0], p[2] - p[0]);
                    if (!(area > 0.0)) continue;
                    const double deficit = -(std::min(0.0, cross(qb, qc)) + std::min(0.0, cross(qc, qa)) + std::min(0.0, cross(qa, qb))) / area;
                    if (deficit < best_deficit)
                        best_deficit = deficit, best.triangle = t, best.frame = g, best.barycentric = barycentric(p[0], p[1], p[2], qt);
                }
            }
    }
    return best;
}

VertexMap map_vertices(const OrbifoldEmbedding& from, const OrbifoldEmbedding& to) {
    const int n = static_cast<int>(from.positions.rows());
    VertexMap map;
    map.triangle.assign(static_cast<std::size_t>(n), -1);
    map.layout_triangle.assign(static_cast<std::size_t>(n), -1);
    map.frame.assign(static_cast<std::size_t>(n), OrbifoldTransform{});
    map.barycentric.setZero(n, 3);
    const OrbifoldLocator locator(to);
    long long steps = 0;
    std::vector<char> queued(static_cast<std::size_t>(n), 0);
    std::queue<int> queue;
    const auto record = [&](int v, const LayoutLocation& l) {
        queued[static_cast<std::size_t>(v)] = 1;
        map.layout_triangle[static_cast<std::size_t>(v)] = l.triangle;
        map.frame[static_cast<std::size_t>(v)] = l.frame;
        map.barycentric.row(v) = l.barycentric.transpose();
        map.fallbacks += l.fallback;
        steps += l.steps;
        queue.push(v);
    };
    for (int root = 0; root < n; ++root) {  // one component in practice; the loop keeps every vertex mapped
        if (queued[static_cast<std::size_t>(root)]) continue;
        record(root, locator.locate(from.positions.row(root).transpose(), 0));
        while (!queue.empty()) {
            const int u = queue.front();
            queue.pop();
            const int start = from.topology.vertex_corner[static_cast<std::size_t>(u)];
            int c = start;
            do {
                const int cv = CornerTable::next(c), v = from.vertex(cv);
                if (!queued[static_cast<std::size_t>(v)]) {
                    // v's position in the frame where u landed: through the triangle of edge u → v
                    const OrbifoldTransform guess = from.corner_transform[static_cast<std::size_t>(cv)]
                                                        .then(from.corner_transform[static_cast<std::size_t>(c)].inverse())
                                                        .then(map.frame[static_cast<std::size_t>(u)]);
                    record(v, locator.locate(from.positions.row(v).transpose(),
                                             map.layout_triangle[static_cast<std::size_t>(u)], guess));
                }
                c = from.topology.around(c);
            } while (c != start);
        }
    }
    for (int v = 0; v < n; ++v) {
        map.triangle[static_cast<std::size_t>(v)] = map.layout_triangle[static_cast<std::size_t>(v)];
        map.barycentric.row(v) = to_input_order(to, map.barycentric.row(v).transpose()).transpose();
    }
    map.mean_steps = n > 0 ? static_cast<double>(steps) / n : 0.0;
    return map;
}

SurfacePoint map_point(const OrbifoldEmbedding& from, const OrbifoldEmbedding& to, const VertexMap& vertex_map,
                       const OrbifoldLocator& locator, const SurfacePoint& point_in) {
    const int t = point_in.triangle;
    const Vector3 w = to_input_order(from, point_in.barycentric);  // the same swap converts both ways
    const Point2 q = w(0) * from.corner_position(3 * t) + w(1) * from.corner_position(3 * t + 1) +
                     w(2) * from.corner_position(3 * t + 2);
    const int u = from.vertex(3 * t);
    const OrbifoldTransform guess =
        from.corner_transform[static_cast<std::size_t>(3 * t)].inverse().then(vertex_map.frame[static_cast<std::size_t>(u)]);
    const LayoutLocation l = locator.locate(q, vertex_map.layout_triangle[static_cast<std::size_t>(u)], guess);
    return {l.triangle, to_input_order(to, l.barycentric)};
}

RowMatrixX3d surface_positions(const RowMatrixX3d& V, const RowMatrixX3i& T, const std::vector<int>& triangle,
                               const RowMatrixX3d& barycentric) {
    RowMatrixX3d P(static_cast<Eigen::Index>(triangle.size()), 3);
    for (Eigen::Index i = 0; i < P.rows(); ++i) {
        const int t = triangle[static_cast<std::size_t>(i)];
        P.row(i) = barycentric(i, 0) * V.row(T(t, 0)) + barycentric(i, 1) * V.row(T(t, 1)) + barycentric(i, 2) * V.row(T(t, 2));
    }
    return P;
}

}  // namespace shapeblend
