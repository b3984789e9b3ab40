#include "analysis/sampling.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "core/errors.h"
#include "core/geometry.h"
#include "core/random.h"
#include "core/spatial.h"

namespace shapeblend {
namespace {

/// The distinct corner positions of a part of zero area.
PartSamples corners(const RowMatrixX3d& V, const RowMatrixX3i& T, const Part& part) {
    PartSamples s;
    std::vector<int> ids;
    for (const int t : part.triangles)
        for (int k = 0; k < 3; ++k) ids.push_back(T(t, k));
    std::sort(ids.begin(), ids.end());
    ids.erase(std::unique(ids.begin(), ids.end()), ids.end());
    s.points.resize(static_cast<Eigen::Index>(ids.size()), 3);
    for (std::size_t i = 0; i < ids.size(); ++i) s.points.row(static_cast<Eigen::Index>(i)) = V.row(ids[i]);
    s.triangles.assign(ids.size(), part.triangles.empty() ? -1 : part.triangles.front());
    return s;
}

/// A binary max-heap over item weights with decrease-key (the weights of sample elimination only
/// ever decrease). Ties pop the smaller index first, so the result is deterministic.
class MaxHeap {
public:
    explicit MaxHeap(std::vector<double>& weight) : weight_(weight), heap_(weight.size()), where_(weight.size()) {
        for (std::size_t i = 0; i < heap_.size(); ++i) heap_[i] = static_cast<int>(i), where_[i] = i;
        for (std::size_t i = heap_.size() / 2; i-- > 0;) down(i);
    }
    int pop() {
        const int top = heap_.front();
        move(heap_.size() - 1, 0);
        heap_.pop_back();
        if (!heap_.empty()) down(0);
        return top;
    }
    void decrease(int item, double by) {
        weight_[item] -= by;
        down(where_[item]);
    }

private:
    bool above(int a, int b) const { return weight_[a] > weight_[b] || (weight_[a] == weight_[b] && a < b); }
    void move(std::size_t from, std::size_t to) { heap_[to] = heap_[from], where_[heap_[to]] = to; }
    void down(std::size_t i) {
        const int item = heap_[i];
        for (std::size_t child; (child = 2 * i + 1) < heap_.size(); i = child) {
            if (child + 1 < heap_.size() && above(heap_[child + 1], heap_[child])) ++child;
            if (!above(heap_[child], item)) break;
            move(child, i);
        }
        heap_[i] = item, where_[item] = i;
    }
    std::vector<double>& weight_;
    std::vector<int> heap_;
    std::vector<std::size_t> where_;
};

}  // namespace

PartSamples blue_noise_samples(const RowMatrixX3d& V, const RowMatrixX3i& T, const Part& part, int count,
                               std::uint64_t seed) {
    if (part.triangles.empty()) throw InvalidInput("a part without faces has nothing to sample");
    count = std::max(1, count);
    std::vector<double> cumulative;
    cumulative.reserve(part.triangles.size());
    double area = 0.0;
    for (const int t : part.triangles) cumulative.push_back(area += triangle_area(V, T, t));
    if (!(area > 0.0)) return corners(V, T, part);

    // 1. Area-weighted random oversampling (5 candidates per sample, Yuksel 2015 §4).
    const int candidate_count = 5 * count;
    std::mt19937_64 rng(seed);
    const auto uniform = [&rng] { return uniform_real(rng); };  // the same on every standard library
    RowMatrixX3d candidates(candidate_count, 3);
    std::vector<int> candidate_triangles(static_cast<std::size_t>(candidate_count));
    for (int i = 0; i < candidate_count; ++i) {
        const auto it = std::lower_bound(cumulative.begin(), cumulative.end(), uniform() * area);
        const int t = part.triangles[static_cast<std::size_t>(std::min<std::ptrdiff_t>(
            it - cumulative.begin(), static_cast<std::ptrdiff_t>(cumulative.size()) - 1))];
        double u = uniform(), v = uniform();
        if (u + v > 1.0) u = 1.0 - u, v = 1.0 - v;
        const Vector3 a = V.row(T(t, 0)), b = V.row(T(t, 1)), c = V.row(T(t, 2));
        candidates.row(i) = a + u * (b - a) + v * (c - a);
        candidate_triangles[i] = t;
    }

    // 2. Weighted sample elimination: w_ij = (1 − d_ij / 2r)^8 within 2r, r the radius of `count`
    //    disks packed on the area (r = sqrt(A / (2√3 N))); remove the heaviest until N remain.
    const double radius = std::sqrt(area / (2.0 * std::sqrt(3.0) * count));
    const PointIndex index(candidates);
    std::vector<int> begin(static_cast<std::size_t>(candidate_count) + 1, 0), neighbour, found;
    std::vector<double> neighbour_weight, weight(static_cast<std::size_t>(candidate_count), 0.0);
    for (int i = 0; i < candidate_count; ++i) {  // neighbour lists in CSR form
        found.clear();
        index.within(candidates.row(i), 2.0 * radius, found);
        for (const int j : found) {
            if (j == i) continue;
            const double x = std::max(0.0, 1.0 - (candidates.row(i) - candidates.row(j)).norm() / (2.0 * radius));
            const double x2 = x * x, x4 = x2 * x2;
            neighbour.push_back(j);
            neighbour_weight.push_back(x4 * x4);
            weight[i] += x4 * x4;
        }
        begin[i + 1] = static_cast<int>(neighbour.size());
    }
    MaxHeap heap(weight);
    std::vector<char> removed(static_cast<std::size_t>(candidate_count), 0);
    for (int left = candidate_count; left > count; --left) {
        const int i = heap.pop();
        removed[i] = 1;
        for (int k = begin[i]; k < begin[i + 1]; ++k)
            if (!removed[neighbour[k]]) heap.decrease(neighbour[k], neighbour_weight[k]);
    }

    PartSamples samples;
    samples.spacing = std::sqrt(area / count);
    samples.points.resize(count, 3);
    samples.triangles.reserve(static_cast<std::size_t>(count));
    for (int i = 0, r = 0; i < candidate_count; ++i)
        if (!removed[i]) {
            samples.points.row(r++) = candidates.row(i);
            samples.triangles.push_back(candidate_triangles[i]);
        }
    return samples;
}

std::vector<PartSamples> sample_parts(const Shape& shape, const Triangulation& triangulation,
                                      const std::vector<Part>& parts, const SamplingOptions& options) {
    if (!(options.relative_spacing > 0.0) || !std::isfinite(options.relative_spacing))
        throw InvalidInput("the sample spacing must be a positive fraction of the diagonal, e.g. 0.01");
    if (options.min_samples < 1 || options.max_samples < options.min_samples)
        throw InvalidInput("sample counts need 1 <= min_samples <= max_samples");
    const double spacing = options.relative_spacing * bounding_box_diagonal(shape);
    std::vector<PartSamples> result;
    result.reserve(parts.size());
    for (std::size_t p = 0; p < parts.size(); ++p) {
        double area = 0.0;
        for (const int t : parts[p].triangles) area += triangle_area(shape.vertices, triangulation.triangles, t);
        const double wanted = spacing > 0.0 ? std::round(area / (spacing * spacing)) : 0.0;
        const int count = static_cast<int>(std::clamp(wanted, static_cast<double>(options.min_samples),
                                                      static_cast<double>(options.max_samples)));
        result.push_back(blue_noise_samples(shape.vertices, triangulation.triangles, parts[p], count, options.seed + p));
    }
    return result;
}

}  // namespace shapeblend
