#pragma once
/// Geodesic distances on the edge graph of a triangle mesh (Dijkstra, multi-source, with a distance limit,
/// blocked vertices and an early stop at a target), shortest paths, and farthest-point sampling.
/// Edge-graph distances overestimate the surface geodesic by a few per cent (metrication), which the
/// feature detection of extremities.h tolerates; CGAL's Heat_method_3 is more exact but measured slower here
/// for the 24 sources the features need.
#include <functional>
#include <limits>
#include <span>
#include <vector>

#include "correspondence/corner_table.h"

namespace shapeblend {

/// Reusable Dijkstra state on one EdgeGraph: distances stay valid until the next run, and a run resets only
/// the vertices the previous one reached, so bounded runs cost what they explore.
class Dijkstra {
public:
    explicit Dijkstra(const EdgeGraph& graph);

    /// Distances from the nearest of `sources` (each at distance 0), up to `limit`; vertices with
    /// blocked[v] != 0 are never entered (unless they are sources); the run stops once `target` (≥ 0) is
    /// settled, or once `stop` (when given) returns true for a settled vertex. Afterwards distance(v) is exact
    /// for settled vertices, +inf for unreached ones.
    void run(std::span<const int> sources, double limit = std::numeric_limits<double>::infinity(),
             const std::vector<char>* blocked = nullptr, int target = -1, const std::function<bool(int)>& stop = {});

    double distance(int v) const { return distance_[static_cast<std::size_t>(v)]; }
    /// The vertex before v on a shortest path from the sources (−1 for sources and unreached vertices).
    int parent(int v) const { return parent_[static_cast<std::size_t>(v)]; }
    /// The vertices the last run reached (distance < inf), in the order they were settled.
    const std::vector<int>& settled() const { return settled_; }
    /// The whole distance field (#V; +inf where not reached).
    const std::vector<double>& distances() const { return distance_; }

private:
    void sift_up(int slot);
    void sift_down(int slot);

    const EdgeGraph* graph_;
    std::vector<double> distance_;
    std::vector<int> parent_;
    std::vector<int> touched_, settled_;
    std::vector<int> heap_;       ///< a 4-ary min-heap of vertices keyed by distance (decrease-key: half the time of
    std::vector<int> slot_;       ///< std::priority_queue with lazy deletion on man, 17 k vertices); slot_[v]: v's
                                  ///< position in heap_, −1 never queued, −2 settled
};

/// The vertices of a shortest edge path from a to b that enters no blocked vertex (a and b themselves
/// may be blocked), a first; empty when b cannot be reached.
std::vector<int> shortest_path(Dijkstra& dijkstra, int a, int b, const std::vector<char>* blocked = nullptr);

/// Farthest-point sampling: the first sample is the vertex farthest from vertex 0 (so the result does not
/// depend on which vertex comes first in the file), each next one the vertex farthest from all samples so far.
/// Fills `fields` with the distance field of every sample (#count rows of #V), which the average geodesic
/// distance reuses. \returns the samples in order.
std::vector<int> farthest_point_samples(Dijkstra& dijkstra, int count, std::vector<std::vector<double>>& fields);

}  // namespace shapeblend
