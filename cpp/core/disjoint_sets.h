#pragma once
/// Union-find over the integers 0..n−1 (path halving), the one copy the engine uses: loose parts,
/// segment regions, switch groups, connected springs, vertex fans and mesh components.
#include <cstddef>
#include <numeric>
#include <vector>

namespace shapeblend {

/// Every set is represented by its smallest element (unite links the larger root below the
/// smaller), so representatives, and any numbering by them, do not depend on the order of unions.
class DisjointSets {
public:
    explicit DisjointSets(std::size_t count) : parent_(count) { std::iota(parent_.begin(), parent_.end(), 0); }

    /// The representative (smallest element) of x's set.
    int find(int x) {
        while (parent_[static_cast<std::size_t>(x)] != x)
            x = parent_[static_cast<std::size_t>(x)] = parent_[static_cast<std::size_t>(parent_[static_cast<std::size_t>(x)])];
        return x;
    }
    /// Joins the sets of a and b; false when they were one set already.
    bool unite(int a, int b) {
        a = find(a), b = find(b);
        if (a == b) return false;
        parent_[static_cast<std::size_t>(a < b ? b : a)] = a < b ? a : b;
        return true;
    }
    std::size_t size() const { return parent_.size(); }

private:
    std::vector<int> parent_;
};

}  // namespace shapeblend
