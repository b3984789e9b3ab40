#include "correspondence/orbifold_flow.h"

#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>

#include <Eigen/LU>

#include <algorithm>
#include <cmath>
#include <limits>
#include <utility>

#include "core/errors.h"
#include "core/timing.h"

namespace shapeblend {

namespace {

using Kernel = CGAL::Exact_predicates_inexact_constructions_kernel;

/// One image g·a_j of a kernel centre.
struct Image {
    Point2 p;
    double s;   ///< the linear part of g
    int j;      ///< the centre
};

/// Every image of the centres within `reach` of the box [lo, hi].
std::vector<Image> images_near(const RowMatrixX2d& centres, const Point2& lo, const Point2& hi, double reach) {
    std::vector<Image> out;
    for (Eigen::Index j = 0; j < centres.rows(); ++j)
        for (const int s : {1, -1}) {
            const Point2 a = s * centres.row(j).transpose();
            const int m0 = static_cast<int>(std::ceil((lo.x() - reach - a.x()) / 2.0)),
                      m1 = static_cast<int>(std::floor((hi.x() + reach - a.x()) / 2.0));
            const int n0 = static_cast<int>(std::ceil((lo.y() - reach - a.y()) / 2.0)),
                      n1 = static_cast<int>(std::floor((hi.y() + reach - a.y()) / 2.0));
            for (int m = m0; m <= m1; ++m)
                for (int n = n0; n <= n1; ++n) out.push_back({a + Point2(2.0 * m, 2.0 * n), static_cast<double>(s), static_cast<int>(j)});
        }
    return out;
}

class FoldTest {
public:
    explicit FoldTest(const OrbifoldEmbedding& e) : e_(e) {}
    /// Whether triangle t is strictly counter-clockwise with vertex positions X.
    bool positive(const RowMatrixX2d& X, Eigen::Index t) const {
        Kernel::Point_2 p[3];
        for (int k = 0; k < 3; ++k) {
            const int c = static_cast<int>(3 * t + k);
            const Point2 q = e_.corner_transform[static_cast<std::size_t>(c)].apply(X.row(e_.vertex(c)).transpose());
            p[k] = Kernel::Point_2(q.x(), q.y());
        }
        return orientation_(p[0], p[1], p[2]) == CGAL::LEFT_TURN;
    }
    /// Whether every triangle around vertex v is.
    bool fan_positive(const RowMatrixX2d& X, int v) const {
        const int first = e_.topology.vertex_corner[static_cast<std::size_t>(v)];
        int c = first;
        do {
            if (!positive(X, c / 3)) return false;
            c = e_.topology.around(c);
        } while (c != first);
        return true;
    }

private:
    const OrbifoldEmbedding& e_;
    Kernel::Orientation_2 orientation_ = Kernel().orientation_2_object();
};

double cross(const Point2& u, const Point2& v) { return u.x() * v.y() - u.y() * v.x(); }

/// Moves vertex v into the kernel of its one-ring in layout X (where every triangle around v is counter-clockwise):
/// the kernel point nearest to v's position, pulled a tenth of the way to the kernel's centroid, else the centroid.
/// The ring is taken in v's own frame (corner transforms undone), so this works across the cut. Returns whether the
/// fan is positive afterwards (X unchanged otherwise). For slivers of the input mesh (3D triangles with height/length
/// ~1e-6), whose layout triangles invert under any smooth non-affine displacement of the plane.
bool place_in_kernel(const OrbifoldEmbedding& e, const FoldTest& fold, RowMatrixX2d& X, int v) {
    std::vector<std::pair<Point2, Point2>> edges;  // the ring edges a → b; the kernel lies to their left
    Point2 lo = Point2::Constant(std::numeric_limits<double>::infinity()), hi = -lo;
    const int first = e.topology.vertex_corner[static_cast<std::size_t>(v)];
    int c = first;
    do {
        const OrbifoldTransform back = e.corner_transform[static_cast<std::size_t>(c)].inverse();
        const int ca = CornerTable::next(c), cb = CornerTable::prev(c);
        const Point2 a = back.apply(e.corner_transform[static_cast<std::size_t>(ca)].apply(X.row(e.vertex(ca)).transpose()));
        const Point2 b = back.apply(e.corner_transform[static_cast<std::size_t>(cb)].apply(X.row(e.vertex(cb)).transpose()));
        edges.emplace_back(a, b);
        lo = lo.cwiseMin(a), hi = hi.cwiseMax(a);
        c = e.topology.around(c);
    } while (c != first);
    // the kernel: a box around the ring clipped by each edge's half-plane (Sutherland–Hodgman)
    const Point2 margin = Point2::Constant((hi - lo).maxCoeff() + 1e-300);
    std::vector<Point2> poly{lo - margin, Point2(hi.x() + margin.x(), lo.y() - margin.y()), hi + margin,
                             Point2(lo.x() - margin.x(), hi.y() + margin.y())};
    for (const auto& [a, b] : edges) {
        std::vector<Point2> clipped;
        for (std::size_t i = 0; i < poly.size(); ++i) {
            const Point2 &p = poly[i], &q = poly[(i + 1) % poly.size()];
            const double sp = cross(b - a, p - a), sq = cross(b - a, q - a);
            if (sp >= 0.0) clipped.push_back(p);
            if ((sp >= 0.0) != (sq >= 0.0)) clipped.push_back(p + (q - p) * (sp / (sp - sq)));
        }
        poly.swap(clipped);
        if (poly.size() < 3) return false;
    }
    Point2 centroid = Point2::Zero();
    for (const Point2& p : poly) centroid += p;
    centroid /= static_cast<double>(poly.size());
    const Point2 x = X.row(v).transpose();
    Point2 nearest = x;
    double best = std::numeric_limits<double>::infinity();
    for (std::size_t i = 0; i < poly.size(); ++i) {
        const Point2 &p = poly[i], &q = poly[(i + 1) % poly.size()];
        const double t = std::clamp((x - p).dot(q - p) / std::max((q - p).squaredNorm(), 1e-300), 0.0, 1.0);
        const Point2 y = p + t * (q - p);
        if ((y - x).squaredNorm() < best) best = (y - x).squaredNorm(), nearest = y;
    }
    for (const Point2& candidate : {Point2(0.9 * nearest + 0.1 * centroid), centroid}) {
        X.row(v) = candidate.transpose();
        if (fold.fan_positive(X, v)) return true;
    }
    X.row(v) = x.transpose();
    return false;
}

}  // namespace

FlowReport orbifold_flow(OrbifoldEmbedding& e, std::span<const int> features, const RowMatrixX2d& targets,
                         const FlowOptions& options) {
    const auto t_start = Clock::now();
    FlowReport report;
    const int F = static_cast<int>(features.size());
    const Eigen::Index n = e.positions.rows(), m = e.triangles.rows();
    if (targets.rows() != F) throw InvalidInput("the flow needs one target per feature");
    if (!(options.sigma > 0.0) || !(options.min_fraction > 0.0) || !(options.first_fraction > 0.0))
        throw InvalidInput("flow options: sigma, first_fraction and min_fraction must be positive");
    std::vector<char> is_fixed(static_cast<std::size_t>(n), 0);
    for (const int c : e.cones) is_fixed[static_cast<std::size_t>(c)] = 1;
    std::vector<char> is_feature(static_cast<std::size_t>(n), 0);
    for (const int f : features) {
        if (f < 0 || f >= n || is_fixed[static_cast<std::size_t>(f)] || is_feature[static_cast<std::size_t>(f)])
            throw InvalidInput("flow feature " + std::to_string(f) + " is out of range, a cone (cones never move) or repeated");
        is_feature[static_cast<std::size_t>(f)] = 1;
    }
    if (F == 0) {
        report.ms = ms_since(t_start);
        return report;
    }
    const FoldTest fold(e);
    std::vector<char> was_positive(static_cast<std::size_t>(m));
    for (Eigen::Index t = 0; t < m; ++t) was_positive[static_cast<std::size_t>(t)] = fold.positive(e.positions, t);

    RowMatrixX2d start(F, 2), centres(F, 2);
    for (int i = 0; i < F; ++i) start.row(i) = e.positions.row(features[static_cast<std::size_t>(i)]);
    const double sigma2 = options.sigma * options.sigma;
    const double reach = 9.0 * options.sigma;  // exp(−r²/2σ²) < 2e-18 beyond
    double done = 0.0, fraction = options.first_fraction;
    RowMatrixX2d moved(n, 2);
    int attempts = 0;
    while (done < 1.0 - 1e-12 && attempts < options.max_steps) {
        ++attempts;
        int repaired = 0;
        const double f = std::min(fraction, 1.0 - done);
        for (int i = 0; i < F; ++i) centres.row(i) = e.positions.row(features[static_cast<std::size_t>(i)]);
        const RowMatrixX2d goal = start + (targets - start) * (done + f);
        const RowMatrixX2d step = goal - centres;
        const Point2 lo = e.positions.colwise().minCoeff().transpose(), hi = e.positions.colwise().maxCoeff().transpose();
        const std::vector<Image> images = images_near(centres, lo, hi, reach);
        Eigen::MatrixXd K = Eigen::MatrixXd::Identity(F, F) * options.regularization;
        for (int i = 0; i < F; ++i)
            for (const Image& im : images)
                K(i, im.j) += im.s * std::exp(-(centres.row(i).transpose() - im.p).squaredNorm() / (2.0 * sigma2));
        const Eigen::MatrixXd coefficients = K.partialPivLu().solve(Eigen::MatrixXd(step));
        // the field at every vertex
        for (Eigen::Index v = 0; v < n; ++v) {
            Point2 d = Point2::Zero();
            if (!is_fixed[static_cast<std::size_t>(v)]) {
                const Point2 x = e.positions.row(v).transpose();
                for (const Image& im : images) {
                    const double r2 = (x - im.p).squaredNorm();
                    if (r2 < reach * reach) d += (im.s * std::exp(-r2 / (2.0 * sigma2))) * coefficients.row(im.j).transpose();
                }
            }
            moved.row(v) = (e.positions.row(v).transpose() + d).transpose();
        }
        bool ok = moved.allFinite();
        if (ok) {
            // inverted triangles: move their free vertices into the kernels of their rings (a few rounds)
            std::vector<Eigen::Index> inverted;
            for (Eigen::Index t = 0; t < m; ++t)
                if (was_positive[static_cast<std::size_t>(t)] && !fold.positive(moved, t)) inverted.push_back(t);
            for (int round = 0; round < 3 && !inverted.empty(); ++round) {
                for (const Eigen::Index t : inverted)
                    for (int k = 0; k < 3; ++k) {
                        const int v = e.vertex(static_cast<int>(3 * t + k));
                        if (!is_fixed[static_cast<std::size_t>(v)] && !is_feature[static_cast<std::size_t>(v)] &&
                            place_in_kernel(e, fold, moved, v))
                            ++repaired;
                    }
                std::vector<Eigen::Index> still;
                for (Eigen::Index t = 0; t < m; ++t)
                    if (was_positive[static_cast<std::size_t>(t)] && !fold.positive(moved, t)) still.push_back(t);
                inverted.swap(still);
            }
            ok = inverted.empty();
        }
        if (!ok) {
            ++report.rejected_steps;
            fraction *= 0.5;
            if (fraction < options.min_fraction) break;
            continue;
        }
        e.positions.swap(moved);
        report.repaired_vertices += repaired;
        done += f;
        ++report.steps;
        fraction = std::min(fraction * 1.5, options.max_fraction);
    }
    report.progress = std::min(done, 1.0);

    // snap: each feature exactly onto its target when its triangles stay positive
    if (report.progress >= 1.0 - 1e-12) {
        for (int i = 0; i < F; ++i) {
            const int v = features[static_cast<std::size_t>(i)];
            const Point2 old = e.positions.row(v).transpose();
            e.positions.row(v) = targets.row(i);
            const bool ok = fold.fan_positive(e.positions, v);
            if (ok) ++report.snapped;
            else e.positions.row(v) = old.transpose();
        }
    }
    for (int i = 0; i < F; ++i)
        report.residual.push_back((e.positions.row(features[static_cast<std::size_t>(i)]) - targets.row(i)).norm());
    e.check = check_layout(e);
    report.ms = ms_since(t_start);
    return report;
}

}  // namespace shapeblend
