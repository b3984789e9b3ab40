#include "correspondence/geodesics.h"

#include <algorithm>
#include <functional>
#include <utility>

namespace shapeblend {

namespace {
constexpr double kInf = std::numeric_limits<double>::infinity();
}

Dijkstra::Dijkstra(const EdgeGraph& graph)
    : graph_(&graph),
      distance_(static_cast<std::size_t>(graph.vertex_count()), kInf),
      parent_(static_cast<std::size_t>(graph.vertex_count()), -1),
      slot_(static_cast<std::size_t>(graph.vertex_count()), -1) {}

void Dijkstra::sift_up(int slot) {
    const int v = heap_[static_cast<std::size_t>(slot)];
    const double key = distance_[static_cast<std::size_t>(v)];
    while (slot > 0) {
        const int up = (slot - 1) >> 2;
        const int u = heap_[static_cast<std::size_t>(up)];
        if (distance_[static_cast<std::size_t>(u)] <= key) break;
        heap_[static_cast<std::size_t>(slot)] = u, slot_[static_cast<std::size_t>(u)] = slot;
        slot = up;
    }
    heap_[static_cast<std::size_t>(slot)] = v, slot_[static_cast<std::size_t>(v)] = slot;
}

void Dijkstra::sift_down(int slot) {
    const int size = static_cast<int>(heap_.size());
    const int v = heap_[static_cast<std::size_t>(slot)];
    const double key = distance_[static_cast<std::size_t>(v)];
    for (;;) {
        const int first = 4 * slot + 1;
        if (first >= size) break;
        int best = first;
        double best_key = distance_[static_cast<std::size_t>(heap_[static_cast<std::size_t>(first)])];
        for (int c = first + 1; c < std::min(first + 4, size); ++c) {
            const double k = distance_[static_cast<std::size_t>(heap_[static_cast<std::size_t>(c)])];
            if (k < best_key) best_key = k, best = c;
        }
        if (best_key >= key) break;
        const int u = heap_[static_cast<std::size_t>(best)];
        heap_[static_cast<std::size_t>(slot)] = u, slot_[static_cast<std::size_t>(u)] = slot;
        slot = best;
    }
    heap_[static_cast<std::size_t>(slot)] = v, slot_[static_cast<std::size_t>(v)] = slot;
}

void Dijkstra::run(std::span<const int> sources, double limit, const std::vector<char>* blocked, int target,
                   const std::function<bool(int)>& stop) {
    for (const int v : touched_)
        distance_[static_cast<std::size_t>(v)] = kInf, parent_[static_cast<std::size_t>(v)] = -1, slot_[static_cast<std::size_t>(v)] = -1;
    touched_.clear();
    settled_.clear();
    heap_.clear();
    const auto reach = [&](int w, double d) {  // insert or decrease
        if (slot_[static_cast<std::size_t>(w)] == -1) {
            touched_.push_back(w);
            distance_[static_cast<std::size_t>(w)] = d;
            heap_.push_back(w);
            sift_up(static_cast<int>(heap_.size()) - 1);
        } else {
            distance_[static_cast<std::size_t>(w)] = d;
            sift_up(slot_[static_cast<std::size_t>(w)]);
        }
    };
    for (const int s : sources)
        if (slot_[static_cast<std::size_t>(s)] == -1) reach(s, 0.0);
    const auto& offsets = graph_->offsets;
    const auto& targets = graph_->targets;
    const auto& lengths = graph_->lengths;
    while (!heap_.empty()) {
        const int v = heap_.front();
        slot_[static_cast<std::size_t>(v)] = -2;
        const int last = heap_.back();
        heap_.pop_back();
        if (!heap_.empty()) {
            heap_.front() = last, slot_[static_cast<std::size_t>(last)] = 0;
            sift_down(0);
        }
        settled_.push_back(v);
        if (v == target || (stop && stop(v))) break;
        const double d = distance_[static_cast<std::size_t>(v)];
        for (int i = offsets[static_cast<std::size_t>(v)]; i < offsets[static_cast<std::size_t>(v) + 1]; ++i) {
            const int w = targets[static_cast<std::size_t>(i)];
            if (slot_[static_cast<std::size_t>(w)] == -2) continue;
            if (blocked && (*blocked)[static_cast<std::size_t>(w)] && w != target) continue;
            const double nd = d + lengths[static_cast<std::size_t>(i)];
            if (nd > limit || nd >= distance_[static_cast<std::size_t>(w)]) continue;
            parent_[static_cast<std::size_t>(w)] = v;
            reach(w, nd);
        }
    }
    // vertices still queued keep their tentative distances: only settled ones are exact (documented)
}

std::vector<int> shortest_path(Dijkstra& dijkstra, int a, int b, const std::vector<char>* blocked) {
    const int sources[1] = {a};
    dijkstra.run(sources, kInf, blocked, b);
    std::vector<int> path;
    if (dijkstra.distance(b) == kInf) return path;
    for (int v = b; v != -1; v = dijkstra.parent(v)) path.push_back(v);
    std::reverse(path.begin(), path.end());
    return path;
}

std::vector<int> farthest_point_samples(Dijkstra& dijkstra, int count, std::vector<std::vector<double>>& fields) {
    fields.clear();
    std::vector<int> samples;
    const int n = static_cast<int>(dijkstra.distances().size());
    if (n == 0 || count <= 0) return samples;
    const auto farthest = [&](const std::vector<double>& d) {  // ties: the lowest index
        int best = 0;
        for (int v = 1; v < n; ++v)
            if (d[static_cast<std::size_t>(v)] != kInf && d[static_cast<std::size_t>(v)] > d[static_cast<std::size_t>(best)])
                best = v;
        return best;
    };
    const int zero[1] = {0};
    dijkstra.run(zero);
    int next = farthest(dijkstra.distances());
    std::vector<double> nearest(static_cast<std::size_t>(n), kInf);
    for (int k = 0; k < std::min(count, n); ++k) {
        samples.push_back(next);
        const int source[1] = {next};
        dijkstra.run(source);
        fields.push_back(dijkstra.distances());
        for (int v = 0; v < n; ++v)
            nearest[static_cast<std::size_t>(v)] = std::min(nearest[static_cast<std::size_t>(v)], dijkstra.distance(v));
        next = farthest(nearest);
    }
    return samples;
}

}  // namespace shapeblend
