#include "contour/contour_set.h"

#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Polygon_2_algorithms.h>
#include <CGAL/intersections.h>

#include <algorithm>
#include <cmath>

#include "core/errors.h"

namespace shapeblend {
namespace {

using Kernel = CGAL::Exact_predicates_inexact_constructions_kernel;
using Point2 = Kernel::Point_2;
using Segment2 = Kernel::Segment_2;

std::vector<Point2> points_of(const Contour& loop) {
    std::vector<Point2> p;
    p.reserve(static_cast<std::size_t>(loop.rows()));
    for (Eigen::Index i = 0; i < loop.rows(); ++i) p.emplace_back(loop(i, 0), loop(i, 1));
    return p;
}

std::string where(int key, std::size_t loop) {
    return "key " + std::to_string(key) + ", loop " + std::to_string(loop);
}

/// Whether two loops' edges cross or touch (CGAL's exact segment test, boxes first).
bool loops_meet(const std::vector<Point2>& a, const std::vector<Point2>& b) {
    const CGAL::Bbox_2 box_a = CGAL::bbox_2(a.begin(), a.end()), box_b = CGAL::bbox_2(b.begin(), b.end());
    if (!CGAL::do_overlap(box_a, box_b)) return false;
    std::vector<Segment2> sb;
    std::vector<CGAL::Bbox_2> bb;
    for (std::size_t j = 0; j < b.size(); ++j) {
        sb.emplace_back(b[j], b[(j + 1) % b.size()]);
        bb.push_back(sb.back().bbox());
    }
    for (std::size_t i = 0; i < a.size(); ++i) {
        const Segment2 s(a[i], a[(i + 1) % a.size()]);
        const CGAL::Bbox_2 box = s.bbox();
        if (!CGAL::do_overlap(box, box_b)) continue;
        for (std::size_t j = 0; j < sb.size(); ++j)
            if (CGAL::do_overlap(box, bb[j]) && CGAL::do_intersect(s, sb[j])) return true;
    }
    return false;
}

}  // namespace

double twice_signed_area(const Contour& loop) {
    double a = 0.0;
    const Eigen::Index n = loop.rows();
    for (Eigen::Index i = 0; i < n; ++i) {
        const Eigen::Index j = (i + 1) % n;
        a += loop(i, 0) * loop(j, 1) - loop(j, 0) * loop(i, 1);
    }
    return a;
}

std::vector<int> nesting_depths(const std::vector<Contour>& loops) {
    std::vector<std::vector<Point2>> points;
    for (const Contour& c : loops) points.push_back(points_of(c));
    std::vector<int> depth(loops.size(), 0);
    for (std::size_t i = 0; i < loops.size(); ++i)
        for (std::size_t j = 0; j < loops.size(); ++j)
            if (i != j && !points[i].empty() && points[j].size() >= 3 &&
                CGAL::bounded_side_2(points[j].begin(), points[j].end(), points[i].front(), Kernel()) ==
                    CGAL::ON_BOUNDED_SIDE)
                ++depth[i];
    return depth;
}

std::vector<bool> orient_by_nesting(std::vector<Contour>& loops) {
    const std::vector<int> depth = nesting_depths(loops);
    std::vector<bool> reversed(loops.size(), false);
    for (std::size_t i = 0; i < loops.size(); ++i) {
        const bool ccw = twice_signed_area(loops[i]) > 0.0;
        if (ccw != (depth[i] % 2 == 0)) {
            loops[i] = loops[i].colwise().reverse().eval();
            reversed[i] = true;
        }
    }
    return reversed;
}

void check_contour_key(const ContourKey& key, int key_index) {
    if (key.loops.empty())
        throw InvalidInput("key " + std::to_string(key_index) + " has no contour; every key shape needs at least one closed loop");
    if (!key.sharp.empty() && key.sharp.size() != key.loops.size())
        throw InvalidInput("key " + std::to_string(key_index) + " has " + std::to_string(key.loops.size()) +
                           " loops but sharpness flags for " + std::to_string(key.sharp.size()));
    std::vector<std::vector<Point2>> points;
    for (std::size_t l = 0; l < key.loops.size(); ++l) {
        const Contour& c = key.loops[l];
        const Eigen::Index n = c.rows();
        if (n < 3)
            throw InvalidInput(where(key_index, l) + " has " + std::to_string(n) +
                               " vertices; a closed contour needs at least 3 (an open polyline or a point cannot bound a shape)");
        if (!c.allFinite()) throw InvalidInput(where(key_index, l) + " has a NaN or infinite coordinate");
        const double extent = (c.colwise().maxCoeff() - c.colwise().minCoeff()).norm();
        for (Eigen::Index i = 0; i < n; ++i)
            if ((c.row((i + 1) % n) - c.row(i)).norm() <= 1e-12 * extent)
                throw InvalidInput(where(key_index, l) + ": vertices " + std::to_string(i) + " and " +
                                   std::to_string((i + 1) % n) +
                                   " coincide (a zero-length edge); remove the duplicate (a closing copy of the first "
                                   "vertex is removed by the Python API)");
        points.push_back(points_of(c));
        const std::vector<Point2>& p = points.back();
        bool collinear = true;
        for (std::size_t i = 2; i < p.size() && collinear; ++i) collinear = CGAL::collinear(p[0], p[1], p[i]);
        if (collinear || std::abs(twice_signed_area(c)) <= 1e-9 * extent * extent)
            if (collinear || CGAL::is_simple_2(p.begin(), p.end(), Kernel()))
                throw InvalidInput(where(key_index, l) + " encloses no area (its vertices are collinear); it is not a closed contour");
        if (!CGAL::is_simple_2(p.begin(), p.end(), Kernel()))
            throw InvalidInput(where(key_index, l) + " crosses itself; split it into simple loops");
        if (l < key.sharp.size() && !key.sharp[l].empty() && key.sharp[l].size() != static_cast<std::size_t>(n))
            throw InvalidInput(where(key_index, l) + " has " + std::to_string(n) + " vertices but " +
                               std::to_string(key.sharp[l].size()) + " sharpness flags");
    }
    for (std::size_t a = 0; a < points.size(); ++a)
        for (std::size_t b = a + 1; b < points.size(); ++b)
            if (loops_meet(points[a], points[b]))
                throw InvalidInput("key " + std::to_string(key_index) + ": loops " + std::to_string(a) + " and " +
                                   std::to_string(b) + " cross or touch; the loops of a key must be disjoint");
}

}  // namespace shapeblend
