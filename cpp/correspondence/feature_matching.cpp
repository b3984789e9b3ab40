#include "correspondence/feature_matching.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>
#include <set>
#include <span>

#include "core/errors.h"
#include "core/geometry.h"

namespace shapeblend {

std::vector<int> minimum_cost_assignment(const Eigen::MatrixXd& cost) {
    const bool transpose = cost.rows() > cost.cols();
    const Eigen::MatrixXd a = transpose ? Eigen::MatrixXd(cost.transpose()) : cost;
    const int n = static_cast<int>(a.rows()), m = static_cast<int>(a.cols());
    std::vector<int> result(static_cast<std::size_t>(cost.rows()), -1);
    if (n == 0 || m == 0) return result;
    if (!a.allFinite()) throw InvalidInput("the assignment costs must be finite");
    // shortest augmenting paths with potentials (the O(n² m) form of the Hungarian method); 1-based, column 0 virtual
    const double inf = std::numeric_limits<double>::infinity();
    std::vector<double> u(static_cast<std::size_t>(n) + 1, 0.0), v(static_cast<std::size_t>(m) + 1, 0.0);
    std::vector<int> p(static_cast<std::size_t>(m) + 1, 0), way(static_cast<std::size_t>(m) + 1, 0);
    for (int i = 1; i <= n; ++i) {
        p[0] = i;
        int j0 = 0;
        std::vector<double> minv(static_cast<std::size_t>(m) + 1, inf);
        std::vector<char> used(static_cast<std::size_t>(m) + 1, 0);
        do {
            used[static_cast<std::size_t>(j0)] = 1;
            const int i0 = p[static_cast<std::size_t>(j0)];
            double delta = inf;
            int j1 = 0;
            for (int j = 1; j <= m; ++j) {
                if (used[static_cast<std::size_t>(j)]) continue;
                const double cur = a(i0 - 1, j - 1) - u[static_cast<std::size_t>(i0)] - v[static_cast<std::size_t>(j)];
                if (cur < minv[static_cast<std::size_t>(j)]) minv[static_cast<std::size_t>(j)] = cur, way[static_cast<std::size_t>(j)] = j0;
                if (minv[static_cast<std::size_t>(j)] < delta) delta = minv[static_cast<std::size_t>(j)], j1 = j;
            }
            for (int j = 0; j <= m; ++j) {
                if (used[static_cast<std::size_t>(j)]) {
                    u[static_cast<std::size_t>(p[static_cast<std::size_t>(j)])] += delta;
                    v[static_cast<std::size_t>(j)] -= delta;
                } else {
                    minv[static_cast<std::size_t>(j)] -= delta;
                }
            }
            j0 = j1;
        } while (p[static_cast<std::size_t>(j0)] != 0);
        do {
            const int j1 = way[static_cast<std::size_t>(j0)];
            p[static_cast<std::size_t>(j0)] = p[static_cast<std::size_t>(j1)];
            j0 = j1;
        } while (j0 != 0);
    }
    std::vector<int> row_of_column(static_cast<std::size_t>(m), -1);
    for (int j = 1; j <= m; ++j) row_of_column[static_cast<std::size_t>(j - 1)] = p[static_cast<std::size_t>(j)] - 1;
    if (!transpose) {
        for (int j = 0; j < m; ++j)
            if (row_of_column[static_cast<std::size_t>(j)] >= 0) result[static_cast<std::size_t>(row_of_column[static_cast<std::size_t>(j)])] = j;
    } else {  // rows of `a` are the columns of `cost`
        for (int j = 0; j < m; ++j)
            if (row_of_column[static_cast<std::size_t>(j)] >= 0) result[static_cast<std::size_t>(j)] = row_of_column[static_cast<std::size_t>(j)];
    }
    return result;
}

RowMatrixX3d normalized_positions(const RowMatrixX3d& V, const RowMatrixX3i& T) {
    std::vector<int> all(static_cast<std::size_t>(T.rows()));
    std::iota(all.begin(), all.end(), 0);
    const SurfaceMoments moments = surface_moments(V, T, all);
    const double diagonal = bounding_box_diagonal(V);
    if (!(diagonal > 0.0)) throw InvalidInput("the surface has a zero bounding box (all vertices coincide)");
    RowMatrixX3d out = V.rowwise() - moments.centroid.transpose();
    return out / diagonal;
}

std::vector<FeaturePair> match_features(const FeatureSet& a, const FeatureSet& b,
                                        const std::vector<std::pair<int, int>>& landmarks,
                                        const RowMatrixX3d& normalized_a, const RowMatrixX3d& normalized_b,
                                        const FeatureMatchingOptions& options) {
    std::vector<FeaturePair> pairs;
    for (const auto& [la, lb] : landmarks) pairs.push_back({la, lb, 0.0, true});
    const auto free_features = [&](const FeatureSet& s, const RowMatrixX3d& normalized, bool side_a) {
        std::vector<int> kept;
        for (int i = 0; i < static_cast<int>(s.vertices.size()); ++i) {
            bool near = false;
            for (const auto& [la, lb] : landmarks) {
                const int l = side_a ? la : lb;
                near = near || (normalized.row(l) - s.positions.row(i)).norm() < options.landmark_exclusion;
            }
            if (!near) kept.push_back(i);
        }
        return kept;
    };
    const std::vector<int> fa = free_features(a, normalized_a, true), fb = free_features(b, normalized_b, false);
    Eigen::MatrixXd cost(static_cast<Eigen::Index>(fa.size()), static_cast<Eigen::Index>(fb.size()));
    for (std::size_t i = 0; i < fa.size(); ++i)
        for (std::size_t j = 0; j < fb.size(); ++j) {
            const int ia = fa[i], jb = fb[j];
            cost(static_cast<Eigen::Index>(i), static_cast<Eigen::Index>(j)) =
                (a.positions.row(ia) - b.positions.row(jb)).norm() +
                options.protrusion_weight * std::abs(a.protrusion[static_cast<std::size_t>(ia)] - b.protrusion[static_cast<std::size_t>(jb)]);
        }
    const std::vector<int> assigned = minimum_cost_assignment(cost);
    std::vector<FeaturePair> automatic;
    for (std::size_t i = 0; i < fa.size(); ++i)
        if (assigned[i] >= 0)
            automatic.push_back({a.vertices[static_cast<std::size_t>(fa[i])], b.vertices[static_cast<std::size_t>(fb[static_cast<std::size_t>(assigned[i])])],
                                 cost(static_cast<Eigen::Index>(i), assigned[i]), false});
    std::stable_sort(automatic.begin(), automatic.end(), [](const FeaturePair& x, const FeaturePair& y) { return x.cost < y.cost; });
    for (const FeaturePair& p : automatic)
        if (p.cost < options.threshold || static_cast<int>(pairs.size()) < options.minimum_pairs) pairs.push_back(p);
    return pairs;
}

namespace {

double tetrahedron_volume(const RowMatrixX3d& P, std::span<const int> ids) {
    const Vector3 o = P.row(ids[0]).transpose();
    Matrix3 m;
    for (int k = 0; k < 3; ++k) m.col(k) = P.row(ids[static_cast<std::size_t>(k) + 1]).transpose() - o;
    return std::abs(m.determinant()) / 6.0;
}

/// The cyclic order of four points with the shortest closed tour (of the three distinct ones).
std::array<int, 4> shortest_tour(std::array<int, 4> s, const std::vector<FeaturePair>& pairs, const RowMatrixX3d& A,
                                 const RowMatrixX3d& B) {
    const auto d = [&](int i, int j) {
        const FeaturePair &p = pairs[static_cast<std::size_t>(i)], &q = pairs[static_cast<std::size_t>(j)];
        return (A.row(p.a) - A.row(q.a)).norm() + (B.row(p.b) - B.row(q.b)).norm();
    };
    const std::array<std::array<int, 4>, 3> orders{{{0, 1, 2, 3}, {0, 1, 3, 2}, {0, 2, 1, 3}}};
    double best = std::numeric_limits<double>::infinity();
    std::array<int, 4> out = s;
    for (const auto& o : orders) {
        const std::array<int, 4> c{s[static_cast<std::size_t>(o[0])], s[static_cast<std::size_t>(o[1])],
                                   s[static_cast<std::size_t>(o[2])], s[static_cast<std::size_t>(o[3])]};
        const double length = d(c[0], c[1]) + d(c[1], c[2]) + d(c[2], c[3]) + d(c[3], c[0]);
        if (length < best - 1e-12) best = length, out = c;
    }
    return out;
}

}  // namespace

std::vector<std::array<int, 4>> ranked_cone_sets(const std::vector<FeaturePair>& pairs, const RowMatrixX3d& normalized_a,
                                                 const RowMatrixX3d& normalized_b, int count) {
    const int n = static_cast<int>(pairs.size());
    if (n < 4)
        throw Unsupported("the orbifold correspondence needs at least 4 matched features (cones), got " + std::to_string(n) +
                          "; give more landmarks");
    // score: the smaller side's tetrahedron volume; among sets that are flat on some side (a box's four corners of one
    // face, a quadruped's four feet on the ground: valid cones, only less spread) the smaller side's sum of distances
    struct Scored {
        double volume, spread;
        std::array<int, 4> set;
    };
    std::vector<Scored> sets;
    const auto spread = [](const RowMatrixX3d& P, const std::array<int, 4>& ids) {
        double sum = 0.0;
        for (int i = 0; i < 4; ++i)
            for (int j = i + 1; j < 4; ++j) sum += (P.row(ids[static_cast<std::size_t>(i)]) - P.row(ids[static_cast<std::size_t>(j)])).norm();
        return sum;
    };
    for (int i = 0; i < n; ++i)
        for (int j = i + 1; j < n; ++j)
            for (int k = j + 1; k < n; ++k)
                for (int l = k + 1; l < n; ++l) {
                    const std::array<int, 4> s{i, j, k, l};
                    std::array<int, 4> va{}, vb{};
                    for (int q = 0; q < 4; ++q)
                        va[static_cast<std::size_t>(q)] = pairs[static_cast<std::size_t>(s[static_cast<std::size_t>(q)])].a,
                        vb[static_cast<std::size_t>(q)] = pairs[static_cast<std::size_t>(s[static_cast<std::size_t>(q)])].b;
                    const bool distinct = std::set<int>(va.begin(), va.end()).size() == 4 &&
                                          std::set<int>(vb.begin(), vb.end()).size() == 4;
                    if (!distinct) continue;
                    const double volume = std::min(tetrahedron_volume(normalized_a, va), tetrahedron_volume(normalized_b, vb));
                    sets.push_back({volume > 1e-9 ? volume : 0.0, std::min(spread(normalized_a, va), spread(normalized_b, vb)), s});
                }
    if (sets.empty())
        throw Unsupported("the matched features repeat vertices, so no four of them can serve as the orbifold's cones; "
                          "give four landmarks on distinct vertices");
    std::stable_sort(sets.begin(), sets.end(), [](const Scored& x, const Scored& y) {
        return x.volume != y.volume ? x.volume > y.volume : x.spread > y.spread;
    });
    std::vector<std::array<int, 4>> out;
    for (const Scored& s : sets) {
        if (static_cast<int>(out.size()) >= count) break;
        out.push_back(shortest_tour(s.set, pairs, normalized_a, normalized_b));
    }
    return out;
}

}  // namespace shapeblend
