#include "layout/relink.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <memory>
#include <queue>
#include <tuple>

#include "core/spatial.h"

namespace shapeblend {
namespace {

/// A part's vertices with a kd-tree and a bounding box.
struct IndexedPart {
    const std::vector<int>* ids = nullptr;
    RowMatrixX3d points;
    std::unique_ptr<PointIndex> index;
    Vector3 lower = Vector3::Zero(), upper = Vector3::Zero(), centroid = Vector3::Zero();

    IndexedPart(const RowMatrixX3d& V, const std::vector<int>& vertex_ids) : ids(&vertex_ids) {
        points.resize(static_cast<Eigen::Index>(vertex_ids.size()), 3);
        for (std::size_t i = 0; i < vertex_ids.size(); ++i) points.row(static_cast<Eigen::Index>(i)) = V.row(vertex_ids[i]);
        index = std::make_unique<PointIndex>(points);
        if (points.rows()) {
            lower = points.colwise().minCoeff(), upper = points.colwise().maxCoeff();
            centroid = points.colwise().mean();
        }
    }
    double box_gap(const IndexedPart& o) const {
        return (lower - o.upper).cwiseMax(o.lower - upper).cwiseMax(0.0).norm();
    }
};

/// Distance from point p to the box [lower, upper] (0 inside).
double box_distance(const Eigen::RowVector3d& p, const Vector3& lower, const Vector3& upper) {
    return (lower - p.transpose()).cwiseMax(p.transpose() - upper).cwiseMax(0.0).norm();
}

/// Closest vertex distance between two parts: the smaller part's vertices queried against the
/// larger's kd-tree, skipping vertices whose distance to the larger's box already exceeds the best.
double closest_distance(const IndexedPart& a, const IndexedPart& b) {
    const IndexedPart& small = a.points.rows() <= b.points.rows() ? a : b;
    const IndexedPart& large = &small == &a ? b : a;
    double best = std::numeric_limits<double>::infinity();
    for (Eigen::Index i = 0; i < small.points.rows(); ++i)
        if (box_distance(small.points.row(i), large.lower, large.upper) < best)
            best = std::min(best, std::sqrt(large.index->nearest(small.points.row(i)).squared_distance));
    return best;
}

/// Vertex ids of `a` within `limit` of `b`, and their mean position. Vertices farther than
/// `limit` from b's bounding box are skipped without a query.
std::vector<int> near_set(const IndexedPart& a, const IndexedPart& b, double limit, Vector3& mean) {
    std::vector<int> ids;
    mean.setZero();
    for (Eigen::Index i = 0; i < a.points.rows(); ++i)
        if (box_distance(a.points.row(i), b.lower, b.upper) <= limit && b.index->any_within(a.points.row(i), limit)) {
            ids.push_back((*a.ids)[static_cast<std::size_t>(i)]);
            mean += a.points.row(i).transpose();
        }
    if (!ids.empty()) mean /= static_cast<double>(ids.size());
    return ids;
}

/// Nearest vertex sets of two parts (§6): S_a, S_b and mean(S_b) − mean(S_a).
struct NearestSets {
    std::vector<int> a, b;
    Vector3 offset = Vector3::Zero();
    double gap = 0.0;
};
NearestSets nearest_sets(const IndexedPart& a, const IndexedPart& b, double tolerance, double gap) {
    NearestSets s;
    s.gap = gap;
    const double limit = s.gap + tolerance;
    Vector3 mean_a, mean_b;
    s.a = near_set(a, b, limit, mean_a);
    s.b = near_set(b, a, limit, mean_b);
    s.offset = mean_b - mean_a;
    return s;
}

/// Source vertices of a blended part whose v_ave is closest to each of the target vertices `ids`.
std::vector<int> pull_back(const std::vector<int>& ids, const RowMatrixX3d& target_vertices, const BlendedPart& part,
                           const PointIndex& average_index) {
    std::vector<int> result;
    for (const int id : ids) result.push_back((*part.vertices)[static_cast<std::size_t>(average_index.nearest(target_vertices.row(id)).index)]);
    std::sort(result.begin(), result.end());
    result.erase(std::unique(result.begin(), result.end()), result.end());
    return result;
}

Vector3 mean_of(const RowMatrixX3d& V, const std::vector<int>& ids) {
    Vector3 sum = Vector3::Zero();
    for (const int id : ids) sum += V.row(id).transpose();
    return ids.empty() ? sum : Vector3(sum / static_cast<double>(ids.size()));
}

}  // namespace

RelinkPlan plan_relinking(const RowMatrixX3d& source_vertices, const std::vector<Part>& source_parts,
                          const RowMatrixX3d& target_vertices, const std::vector<Part>& target_parts,
                          const std::vector<BlendedPart>& blended, const RelinkOptions& options) {
    RelinkPlan plan;
    const int count = static_cast<int>(source_parts.size());
    std::vector<IndexedPart> parts;
    parts.reserve(source_parts.size());
    for (const Part& part : source_parts) parts.emplace_back(source_vertices, part.vertices);

    // The basic part.
    const Vector3 centre = source_vertices.colwise().mean();
    const auto score = [&](int p) {
        return options.basic_part == BasicPart::Largest ? (parts[p].upper - parts[p].lower).norm()
                                                         : -(parts[p].centroid - centre).norm();
    };
    for (int p = 1; p < count; ++p)
        if (score(p) > score(plan.basic_part)) plan.basic_part = p;

    // Prim's algorithm from the basic part; keys are box gaps (lower bounds) until the exact
    // closest distance is computed, so only promising pairs pay for kd-tree queries.
    using Item = std::tuple<double, bool, int, int>;  // key, exact?, parent, child
    std::priority_queue<Item, std::vector<Item>, std::greater<>> queue;
    std::vector<char> placed(static_cast<std::size_t>(count), 0);
    const auto place = [&](int p) {
        placed[p] = 1;
        for (int q = 0; q < count; ++q)
            if (!placed[q]) queue.emplace(parts[p].box_gap(parts[q]), false, p, q);
    };
    place(plan.basic_part);
    std::vector<std::tuple<int, int, double>> tree;  // parent, child, closest distance
    while (!queue.empty()) {
        const auto [key, exact, parent, child] = queue.top();
        queue.pop();
        if (placed[child]) continue;
        if (!exact) {
            queue.emplace(closest_distance(parts[parent], parts[child]), true, parent, child);
            continue;
        }
        tree.emplace_back(parent, child, key);
        place(child);
    }

    // Connections c_1 (source) and, where both parts blend, c_2 (target).
    std::vector<std::unique_ptr<IndexedPart>> target_indexed(target_parts.size());
    std::vector<std::unique_ptr<PointIndex>> average_index(source_parts.size());
    const auto target_part = [&](int t) -> const IndexedPart& {
        if (!target_indexed[t]) target_indexed[t] = std::make_unique<IndexedPart>(target_vertices, target_parts[t].vertices);
        return *target_indexed[t];
    };
    const auto averages = [&](int s) -> const PointIndex& {
        if (!average_index[s]) average_index[s] = std::make_unique<PointIndex>(*blended[s].average);
        return *average_index[s];
    };
    for (const auto& [parent, child, gap] : tree) {
        Connection c;
        c.parent = parent, c.child = child;
        NearestSets source = nearest_sets(parts[parent], parts[child], options.set_tolerance, gap);
        c.gap = source.gap;
        c.parent_set = std::move(source.a), c.child_set = std::move(source.b);
        c.source_offset = source.offset;
        const int tp = blended[parent].target_part, tc = blended[child].target_part;
        if (tp >= 0 && tc >= 0 && tp != tc) {  // parts of one group keep their source connection
            const IndexedPart &a = target_part(tp), &b = target_part(tc);
            const NearestSets target = nearest_sets(a, b, options.set_tolerance, closest_distance(a, b));
            c.has_target = true;
            c.target_offset = target.offset;
            c.parent_target_set = pull_back(target.a, target_vertices, blended[parent], averages(parent));
            c.child_target_set = pull_back(target.b, target_vertices, blended[child], averages(child));
        }
        plan.connections.push_back(std::move(c));
    }
    return plan;
}

std::vector<Vector3> relink_translations(const RelinkPlan& plan, const RowMatrixX3d& blended, double w, int part_count) {
    std::vector<Vector3> t(static_cast<std::size_t>(part_count), Vector3::Zero());
    for (const Connection& c : plan.connections) {
        Vector3 a = mean_of(blended, c.parent_set), b = mean_of(blended, c.child_set), offset = c.source_offset;
        if (c.has_target) {
            a = (1.0 - w) * a + w * mean_of(blended, c.parent_target_set);
            b = (1.0 - w) * b + w * mean_of(blended, c.child_target_set);
            offset = (1.0 - w) * c.source_offset + w * c.target_offset;
        }
        t[c.child] = t[c.parent] + offset - (b - a);
    }
    return t;
}

}  // namespace shapeblend
