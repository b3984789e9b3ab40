#include "analysis/hierarchy.h"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <span>
#include <string>

#include "core/errors.h"

namespace shapeblend {
namespace {

/// A splitting plane n·(x − point) = 0.
struct Plane {
    Vector3 normal, point;
};

/// Contact-connected components of `parts` (the adjacency restricted to them), each ascending.
std::vector<std::vector<int>> connected_sets(const std::vector<int>& parts, std::span<const std::vector<int>> adjacency) {
    std::vector<std::vector<int>> sets;
    std::vector<char> seen(parts.size(), 0);
    const auto position = [&](int part) {
        const auto it = std::lower_bound(parts.begin(), parts.end(), part);
        return it != parts.end() && *it == part ? static_cast<int>(it - parts.begin()) : -1;
    };
    for (std::size_t start = 0; start < parts.size(); ++start) {
        if (seen[start]) continue;
        std::vector<int> set, stack = {static_cast<int>(start)};
        seen[start] = 1;
        while (!stack.empty()) {
            const int i = stack.back();
            stack.pop_back();
            set.push_back(parts[static_cast<std::size_t>(i)]);
            for (const int neighbour : adjacency[static_cast<std::size_t>(parts[static_cast<std::size_t>(i)])]) {
                const int j = position(neighbour);
                if (j >= 0 && !seen[static_cast<std::size_t>(j)]) seen[static_cast<std::size_t>(j)] = 1, stack.push_back(j);
            }
        }
        std::sort(set.begin(), set.end());
        sets.push_back(std::move(set));
    }
    return sets;
}

class Builder {
public:
    Builder(const HierarchyInput& input, const SymmetryOptions& symmetry, const HierarchyOptions& options)
        : input_(input), symmetry_(symmetry), options_(options) {
        for (const EigenTransform& frame : input.frames) centres_.push_back(frame.centre);
    }

    Hierarchy build() {
        Hierarchy h;
        std::vector<int> all(input_.samples.size());
        std::iota(all.begin(), all.end(), 0);
        HierarchyNode root = make_node(all, -1);
        root.symmetry = input_.global_symmetry;
        h.levels.push_back({std::move(root)});
        while (static_cast<int>(h.levels.size()) < options_.max_levels) {
            std::vector<HierarchyNode>& parents = h.levels.back();
            std::vector<HierarchyNode> level;
            for (std::size_t j = 0; j < parents.size(); ++j)
                for (std::vector<int>& parts : enforce_connected(split(parents[j])))
                    level.push_back(make_node(parts, static_cast<int>(j)));
            if (level.size() == parents.size()) break;  // no node split: the previous level is the finest
            for (std::size_t i = 0; i < level.size(); ++i)
                parents[static_cast<std::size_t>(level[i].parent)].children.push_back(static_cast<int>(i));
            h.levels.push_back(std::move(level));
        }
        return h;
    }

private:
    HierarchyNode make_node(std::vector<int> parts, int parent) const {
        HierarchyNode node;
        node.parts = std::move(parts);
        node.parent = parent;
        Eigen::Index rows = 0;
        for (const int p : node.parts) rows += input_.samples[static_cast<std::size_t>(p)].points.rows(), node.area += input_.areas[static_cast<std::size_t>(p)];
        RowMatrixX3d points(rows, 3);
        rows = 0;
        for (const int p : node.parts) {
            const RowMatrixX3d& s = input_.samples[static_cast<std::size_t>(p)].points;
            points.middleRows(rows, s.rows()) = s;
            rows += s.rows();
        }
        node.frame = eigen_transform(points);
        if (node.parts.size() > 1 && parent >= 0)
            node.symmetry = dominant_symmetry({input_.frames, input_.samples, node.parts, input_.diagonal}, symmetry_);
        return node;
    }

    /// The planes to try, in the paper's order: the node's symmetry plane, then x = 0, y = 0, z = 0
    /// of its own frame.
    std::vector<Plane> planes(const HierarchyNode& node) const {
        std::vector<Plane> result;
        const Symmetry& s = node.symmetry;
        Vector3 mean = Vector3::Zero();
        for (const int p : node.parts) mean += centres_[static_cast<std::size_t>(p)];
        mean /= static_cast<double>(node.parts.size());
        if (s.kind == SymmetryKind::Reflection) result.push_back({s.normal, s.point});
        if (s.kind == SymmetryKind::Translation && s.offset.norm() > 0.0)  // halfway along the offset
            result.push_back({s.offset.normalized(), mean});
        if (s.kind == SymmetryKind::Rotation) {  // through the axis, between two parts related by K
            Vector3 radial = centres_[static_cast<std::size_t>(node.parts.front())] - s.centre;
            radial -= radial.dot(s.axis) * s.axis;
            if (radial.norm() > 0.0) {
                const Vector3 between = Eigen::AngleAxisd(0.5 * s.angle, s.axis) * radial.normalized();
                result.push_back({s.axis.cross(between).normalized(), s.centre});
            }
        }
        for (int i = 0; i < 3; ++i) result.push_back({node.frame.rotation.row(i).transpose(), node.frame.centre});
        return result;
    }

    /// Two or three part sets if a plane splits the node (at least two non-empty), else the node whole.
    std::vector<std::vector<int>> split(const HierarchyNode& node) const {
        if (node.parts.size() < 2) return std::vector<std::vector<int>>(1, node.parts);  // (GCC 14 misreads {parts})
        const double near = options_.near_plane * node.frame.singular_values(0);
        for (const Plane& plane : planes(node)) {
            std::vector<int> positive, negative, on_plane;
            for (const int p : node.parts) {
                const double d = plane.normal.dot(centres_[static_cast<std::size_t>(p)] - plane.point);
                (std::abs(d) < near ? on_plane : d > 0.0 ? positive : negative).push_back(p);
            }
            std::vector<std::vector<int>> sets;
            for (auto* set : {&positive, &negative, &on_plane})
                if (!set->empty()) sets.push_back(std::move(*set));
            if (sets.size() >= 2) return sets;
        }
        return std::vector<std::vector<int>>(1, node.parts);
    }

    /// The separating and merging steps for the children of one parent: split every child into
    /// contact-connected sets, keep the largest by area (as many as there were children, plus those
    /// within the 95 % exception) and merge every other set into the smallest kept set it touches.
    /// Sets touching no kept set stay separate (merging them would disconnect a node). Merging stays
    /// among the children of one parent, so the hierarchy remains a tree.
    std::vector<std::vector<int>> enforce_connected(const std::vector<std::vector<int>>& children) const {
        std::vector<std::vector<int>> sets;
        for (const std::vector<int>& child : children)
            for (std::vector<int>& set : connected_sets(child, input_.adjacency)) sets.push_back(std::move(set));
        if (sets.size() <= children.size()) return sets;
        const auto area = [&](const std::vector<int>& set) {
            double a = 0.0;
            for (const int p : set) a += input_.areas[static_cast<std::size_t>(p)];
            return a;
        };
        std::stable_sort(sets.begin(), sets.end(), [&](const auto& a, const auto& b) { return area(a) > area(b); });
        std::size_t kept = children.size();
        const double smallest = area(sets[kept - 1]);
        while (kept < sets.size() && area(sets[kept]) >= options_.size_exception * smallest) ++kept;
        std::vector<std::vector<int>> result(sets.begin(), sets.begin() + static_cast<std::ptrdiff_t>(kept));
        std::vector<std::vector<int>> waiting(sets.begin() + static_cast<std::ptrdiff_t>(kept), sets.end());
        const auto touches = [&](const std::vector<int>& a, const std::vector<int>& b) {
            for (const int p : a)
                for (const int q : input_.adjacency[static_cast<std::size_t>(p)])
                    if (std::binary_search(b.begin(), b.end(), q)) return true;
            return false;
        };
        for (bool merged = true; merged && !waiting.empty();) {  // rounds: a set may touch only another waiting one
            merged = false;
            for (auto it = waiting.begin(); it != waiting.end();) {
                int target = -1;
                for (std::size_t k = 0; k < result.size(); ++k)
                    if (touches(*it, result[k]) && (target < 0 || area(result[k]) < area(result[static_cast<std::size_t>(target)])))
                        target = static_cast<int>(k);
                if (target < 0) {
                    ++it;
                    continue;
                }
                std::vector<int>& into = result[static_cast<std::size_t>(target)];
                into.insert(into.end(), it->begin(), it->end());
                std::sort(into.begin(), into.end());
                it = waiting.erase(it);
                merged = true;
            }
        }
        for (std::vector<int>& set : waiting) result.push_back(std::move(set));
        return result;
    }

    const HierarchyInput& input_;
    const SymmetryOptions& symmetry_;
    const HierarchyOptions& options_;
    std::vector<Vector3> centres_;
};

}  // namespace

Hierarchy build_hierarchy(const HierarchyInput& input, const SymmetryOptions& symmetry, const HierarchyOptions& options) {
    if (input.samples.empty()) throw InvalidInput("build_hierarchy needs at least one part");
    const std::size_t n = input.samples.size();
    if (input.frames.size() != n || input.areas.size() != n || input.adjacency.size() != n)
        throw InvalidInput("build_hierarchy: samples, frames, areas and adjacency must have one entry per part (got " +
                           std::to_string(n) + " samples, " + std::to_string(input.frames.size()) + " frames, " +
                           std::to_string(input.areas.size()) + " areas, " + std::to_string(input.adjacency.size()) +
                           " adjacency lists)");
    for (const PartSamples& s : input.samples)
        if (s.points.rows() == 0) throw InvalidInput("build_hierarchy: every part needs samples");
    if (!(options.near_plane >= 0.0) || !(options.size_exception > 0.0 && options.size_exception <= 1.0) ||
        options.max_levels < 1)
        throw InvalidInput("hierarchy options: near_plane >= 0, 0 < size_exception <= 1, max_levels >= 1");
    return Builder(input, symmetry, options).build();
}

bool nodes_are_connected(const Hierarchy& hierarchy, const std::vector<std::vector<int>>& adjacency) {
    for (std::size_t k = 1; k < hierarchy.levels.size(); ++k)
        for (const HierarchyNode& node : hierarchy.levels[k])
            if (connected_sets(node.parts, adjacency).size() > 1) return false;
    return true;
}

}  // namespace shapeblend
