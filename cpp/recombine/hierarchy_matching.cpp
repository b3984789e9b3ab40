#include "recombine/hierarchy_matching.h"

#include <algorithm>
#include <limits>
#include <numeric>
#include <string>

#include "core/errors.h"

namespace shapeblend {
namespace {

using Levels = MatchedLevels;

void check_side(const MatchingSide& side, const char* name) {
    const std::size_t P = side.moments.size();
    if (side.areas.size() != P || side.adjacency.size() != P)
        throw InvalidInput(std::string("match_hierarchies: the ") + name + " has " + std::to_string(P) +
                           " parts with moments but " + std::to_string(side.areas.size()) + " areas and " +
                           std::to_string(side.adjacency.size()) + " adjacency lists");
    for (std::size_t p = 0; p < P; ++p) {
        if (!(side.moments[p].count > 0.0))
            throw InvalidInput(std::string("match_hierarchies: part ") + std::to_string(p) + " of the " + name +
                               " has no samples; re-run the analysis");
        for (const int q : side.adjacency[p])
            if (q < 0 || static_cast<std::size_t>(q) >= P)
                throw InvalidInput(std::string("match_hierarchies: the ") + name + "'s adjacency names part " +
                                   std::to_string(q) + " of " + std::to_string(P));
    }
}

class Matcher {
public:
    Matcher(const Hierarchy& h, const MatchingSide& s, const MatchingSide& t, const HierarchyMatchingOptions& o)
        : h_(h), s_(s), t_(t), options_(o) {
        for (std::size_t p = 0; p < t.moments.size(); ++p)
            target_centre_.push_back(t.origin + t.moments[p].sum / t.moments[p].count);
        target_label_.assign(t.moments.size(), -1);
    }

    HierarchyMatch run() {
        HierarchyMatch m;
        const int Ps = static_cast<int>(s_.moments.size()), Pt = static_cast<int>(t_.moments.size());
        check_hierarchy(Ps);
        MatchedNode sroot, troot;
        sroot.parts.resize(static_cast<std::size_t>(Ps));
        std::iota(sroot.parts.begin(), sroot.parts.end(), 0);
        troot.parts.resize(static_cast<std::size_t>(Pt));
        std::iota(troot.parts.begin(), troot.parts.end(), 0);
        finish(sroot, s_);
        finish(troot, t_);
        m.source.push_back({std::move(sroot)});
        m.target.push_back({std::move(troot)});
        // The original children (indices into the analysis's next level) of each current source node.
        std::vector<std::vector<int>> original_children = {h_.levels[0][0].children};
        for (std::size_t k = 1; k < h_.levels.size(); ++k) {
            Level next = copy_children(k, m.source.back(), m.target.back(), original_children);  // step 1
            for (MatchedNode& node : next.source) finish(node, s_);
            for (std::size_t j = 0; j < m.source.back().size(); ++j) {
                const std::vector<int>& kids = m.source.back()[j].children;
                if (kids.empty())
                    throw InvalidInput("match_hierarchies: node " + std::to_string(j) + " of level " + std::to_string(k - 1) +
                                       " of the source hierarchy has no children; re-run the analysis");
                const std::vector<Vector3> local = local_centres(m.source.back()[j], next.source, kids);
                assign_to_nearest_child(m.target.back()[j], kids, local, next.target);  // step 2
                merge_empty_children(kids, local, next, m);                             // step 3
                std::vector<int> live;                                                  // step 4
                for (const int c : kids)
                    if (!next.dead[static_cast<std::size_t>(c)]) live.push_back(c);
                enforce_connected(next.target, live, m);
            }
            compact(next, m.source.back(), m.target.back());
            for (MatchedNode& node : next.source) finish(node, s_);
            for (MatchedNode& node : next.target) {
                std::sort(node.parts.begin(), node.parts.end());
                finish(node, t_);
            }
            m.source.push_back(std::move(next.source));
            m.target.push_back(std::move(next.target));
            original_children = std::move(next.original_children);
        }
        return m;
    }

private:
    /// The level being built: both shapes' children of the current nodes and, per source child, its
    /// children in the analysis (what the next level copies) and whether step 3 merged it away.
    struct Level {
        std::vector<MatchedNode> source, target;
        std::vector<std::vector<int>> original_children;
        std::vector<char> dead;
    };

    /// Step 1: the children of every source node copied into the target (empty, same indices, same links).
    Level copy_children(std::size_t k, std::vector<MatchedNode>& sparents, std::vector<MatchedNode>& tparents,
                        const std::vector<std::vector<int>>& original_children) const {
        Level next;
        for (std::size_t j = 0; j < sparents.size(); ++j) {
            std::vector<int> originals = original_children[j];
            std::sort(originals.begin(), originals.end());
            for (const int c : originals) {
                MatchedNode node;
                node.parts = h_.levels[k][static_cast<std::size_t>(c)].parts;
                node.parent = static_cast<int>(j);
                sparents[j].children.push_back(static_cast<int>(next.source.size()));
                tparents[j].children.push_back(static_cast<int>(next.source.size()));
                next.original_children.push_back(h_.levels[k][static_cast<std::size_t>(c)].children);
                next.source.push_back(std::move(node));
                MatchedNode empty;
                empty.parent = static_cast<int>(j);
                next.target.push_back(std::move(empty));
            }
        }
        next.dead.assign(next.source.size(), 0);
        return next;
    }

    /// c'_{1,m} = T_{1,p(m),k−1}(c_{1,m}): the source children's centres in their parent's local frame.
    static std::vector<Vector3> local_centres(const MatchedNode& parent, const std::vector<MatchedNode>& children,
                                              const std::vector<int>& kids) {
        std::vector<Vector3> local(kids.size());
        for (std::size_t i = 0; i < kids.size(); ++i)
            local[i] = parent.frame.apply(children[static_cast<std::size_t>(kids[i])].frame.centre);
        return local;
    }

    /// Step 2: every part of a target parent goes to the child whose source counterpart's local centre
    /// lies nearest to the part's centre in the target parent's frame, c'_{2,j} = T_{2,p(j),k−1}(c_{2,j}).
    void assign_to_nearest_child(const MatchedNode& tparent, const std::vector<int>& kids, const std::vector<Vector3>& local,
                                 std::vector<MatchedNode>& tkids) const {
        for (const int p : tparent.parts) {
            const Vector3 q = tparent.frame.apply(target_centre_[static_cast<std::size_t>(p)]);
            std::size_t best = 0;
            double best_d = std::numeric_limits<double>::infinity();
            for (std::size_t i = 0; i < kids.size(); ++i) {
                const double d = (local[i] - q).squaredNorm();
                if (d < best_d) best_d = d, best = i;
            }
            tkids[static_cast<std::size_t>(kids[best])].parts.push_back(p);
        }
    }

    /// Step 3: an empty target child is removed and its source counterpart merged into the sibling
    /// nearest to it (in the source parent's frame) whose target node has parts.
    static void merge_empty_children(const std::vector<int>& kids, const std::vector<Vector3>& local, Level& next,
                                     HierarchyMatch& m) {
        std::vector<std::size_t> filled;
        for (std::size_t i = 0; i < kids.size(); ++i)
            if (!next.target[static_cast<std::size_t>(kids[i])].parts.empty()) filled.push_back(i);
        for (std::size_t i = 0; i < kids.size(); ++i) {
            const auto e = static_cast<std::size_t>(kids[i]);
            if (!next.target[e].parts.empty()) continue;
            std::size_t best = filled.front();
            double best_d = std::numeric_limits<double>::infinity();
            for (const std::size_t f : filled) {
                const double d = (local[f] - local[i]).squaredNorm();
                if (d < best_d) best_d = d, best = f;
            }
            const auto survivor = static_cast<std::size_t>(kids[best]);
            MatchedNode& into = next.source[survivor];
            into.parts.insert(into.parts.end(), next.source[e].parts.begin(), next.source[e].parts.end());
            std::sort(into.parts.begin(), into.parts.end());
            next.original_children[survivor].insert(next.original_children[survivor].end(),
                                                    next.original_children[e].begin(), next.original_children[e].end());
            next.dead[e] = 1;
            ++m.source_merges;
        }
    }

    /// Drops the merged nodes of the level and renumbers the parents' links.
    static void compact(Level& next, std::vector<MatchedNode>& sparents, std::vector<MatchedNode>& tparents) {
        std::vector<int> new_index(next.source.size(), -1);
        Level kept;
        for (std::size_t i = 0; i < next.source.size(); ++i) {
            if (next.dead[i]) continue;
            new_index[i] = static_cast<int>(kept.source.size());
            kept.source.push_back(std::move(next.source[i]));
            kept.target.push_back(std::move(next.target[i]));
            kept.original_children.push_back(std::move(next.original_children[i]));
        }
        for (std::size_t j = 0; j < sparents.size(); ++j) {
            std::vector<int> children;
            for (const int c : sparents[j].children)
                if (new_index[static_cast<std::size_t>(c)] >= 0) children.push_back(new_index[static_cast<std::size_t>(c)]);
            sparents[j].children = children;
            tparents[j].children = std::move(children);
        }
        kept.dead.assign(kept.source.size(), 0);
        next = std::move(kept);
    }

    void check_hierarchy(int part_count) const {
        if (h_.levels.empty() || h_.levels[0].size() != 1)
            throw InvalidInput("match_hierarchies: the source hierarchy must start with one root node; re-run the analysis");
        for (std::size_t k = 0; k < h_.levels.size(); ++k) {
            std::vector<char> seen(static_cast<std::size_t>(part_count), 0);
            int count = 0;
            for (const HierarchyNode& node : h_.levels[k]) {
                for (const int p : node.parts) {
                    if (p < 0 || p >= part_count || seen[static_cast<std::size_t>(p)])
                        throw InvalidInput("match_hierarchies: level " + std::to_string(k) +
                                           " of the source hierarchy names part " + std::to_string(p) +
                                           " twice or out of range; re-run the analysis");
                    seen[static_cast<std::size_t>(p)] = 1, ++count;
                }
                for (const int c : node.children)
                    if (k + 1 >= h_.levels.size() || c < 0 || static_cast<std::size_t>(c) >= h_.levels[k + 1].size())
                        throw InvalidInput("match_hierarchies: a node of level " + std::to_string(k) +
                                           " has child " + std::to_string(c) + " out of range");
            }
            if (count != part_count)
                throw InvalidInput("match_hierarchies: level " + std::to_string(k) + " of the source hierarchy holds " +
                                   std::to_string(count) + " of " + std::to_string(part_count) +
                                   " parts; the analysis does not belong to this shape");
        }
    }

    void finish(MatchedNode& node, const MatchingSide& side) const {
        PointMoments m;
        node.area = 0.0;
        for (const int p : node.parts) {
            m += side.moments[static_cast<std::size_t>(p)];
            node.area += side.areas[static_cast<std::size_t>(p)];
        }
        node.frame = frame_from_moments(m, side.origin, options_.axes);
    }

    /// Step 4 among the target children `live` of one parent (indices into `kids`).
    void enforce_connected(std::vector<MatchedNode>& kids, const std::vector<int>& live, HierarchyMatch& m) {
        if (live.size() < 2) return;
        const auto& adjacency = t_.adjacency;
        const auto& areas = t_.areas;
        for (const int c : live)
            for (const int p : kids[static_cast<std::size_t>(c)].parts) target_label_[static_cast<std::size_t>(p)] = c;
        struct Fragment {
            std::vector<int> parts;
            int home;
            double area;
        };
        std::vector<Fragment> fragments;
        std::vector<double> area(kids.size(), 0.0);
        for (const int c : live) {
            // Contact-connected sets of the node (BFS over parts labelled c).
            std::vector<std::vector<int>> sets;
            std::vector<double> set_area;
            std::vector<int> stack;
            for (const int start : kids[static_cast<std::size_t>(c)].parts) {
                if (target_label_[static_cast<std::size_t>(start)] != c) continue;
                std::vector<int> set;
                double a = 0.0;
                target_label_[static_cast<std::size_t>(start)] = -2;  // visited
                stack.assign(1, start);
                while (!stack.empty()) {
                    const int p = stack.back();
                    stack.pop_back();
                    set.push_back(p);
                    a += areas[static_cast<std::size_t>(p)];
                    for (const int q : adjacency[static_cast<std::size_t>(p)])
                        if (target_label_[static_cast<std::size_t>(q)] == c)
                            target_label_[static_cast<std::size_t>(q)] = -2, stack.push_back(q);
                }
                sets.push_back(std::move(set));
                set_area.push_back(a);
            }
            const auto largest = static_cast<std::size_t>(std::max_element(set_area.begin(), set_area.end()) - set_area.begin());
            for (std::size_t i = 0; i < sets.size(); ++i) {
                const int label = i == largest ? c : -1;
                for (const int p : sets[i]) target_label_[static_cast<std::size_t>(p)] = label;
                if (i == largest)
                    area[static_cast<std::size_t>(c)] = set_area[i];
                else
                    fragments.push_back({std::move(sets[i]), c, set_area[i]});
            }
        }
        if (fragments.empty()) {
            for (const int c : live)
                for (const int p : kids[static_cast<std::size_t>(c)].parts) target_label_[static_cast<std::size_t>(p)] = -1;
            return;
        }
        std::stable_sort(fragments.begin(), fragments.end(),
                         [](const Fragment& a, const Fragment& b) { return a.area > b.area; });
        std::vector<char> placed(fragments.size(), 0);
        const auto is_live = [&](int label) { return std::find(live.begin(), live.end(), label) != live.end(); };
        for (bool changed = true; changed;) {
            changed = false;
            for (std::size_t f = 0; f < fragments.size(); ++f) {
                if (placed[f]) continue;
                int best = -1;
                for (const int p : fragments[f].parts)
                    for (const int q : adjacency[static_cast<std::size_t>(p)]) {
                        const int label = target_label_[static_cast<std::size_t>(q)];
                        if (label >= 0 && is_live(label) &&
                            (best < 0 || area[static_cast<std::size_t>(label)] < area[static_cast<std::size_t>(best)] ||
                             (area[static_cast<std::size_t>(label)] == area[static_cast<std::size_t>(best)] && label < best)))
                            best = label;
                    }
                if (best < 0) continue;
                for (const int p : fragments[f].parts) target_label_[static_cast<std::size_t>(p)] = best;
                area[static_cast<std::size_t>(best)] += fragments[f].area;
                if (best != fragments[f].home) m.target_regrouped += static_cast<int>(fragments[f].parts.size());
                placed[f] = 1, changed = true;
            }
        }
        for (std::size_t f = 0; f < fragments.size(); ++f)
            if (!placed[f]) {
                for (const int p : fragments[f].parts) target_label_[static_cast<std::size_t>(p)] = fragments[f].home;
                ++m.target_disconnected;
            }
        std::vector<int> all;
        for (const int c : live) {
            all.insert(all.end(), kids[static_cast<std::size_t>(c)].parts.begin(), kids[static_cast<std::size_t>(c)].parts.end());
            kids[static_cast<std::size_t>(c)].parts.clear();
        }
        for (const int p : all) {
            kids[static_cast<std::size_t>(target_label_[static_cast<std::size_t>(p)])].parts.push_back(p);
            target_label_[static_cast<std::size_t>(p)] = -1;
        }
    }

    const Hierarchy& h_;
    const MatchingSide& s_;
    const MatchingSide& t_;
    HierarchyMatchingOptions options_;
    std::vector<Vector3> target_centre_;
    std::vector<int> target_label_;  ///< per target part: its node on the level being built (scratch)
};

}  // namespace

HierarchyMatch match_hierarchies(const Hierarchy& source_hierarchy, const MatchingSide& source,
                                 const MatchingSide& target, const HierarchyMatchingOptions& options) {
    check_side(source, "source");
    check_side(target, "target");
    if (target.moments.empty()) throw InvalidInput("match_hierarchies: the target has no parts");
    return Matcher(source_hierarchy, source, target, options).run();
}

std::vector<int> finest_node_of_parts(const MatchedLevels& levels, int part_count) {
    std::vector<int> node(static_cast<std::size_t>(part_count), -1);
    if (levels.empty()) return node;
    for (std::size_t j = 0; j < levels.back().size(); ++j)
        for (const int p : levels.back()[j].parts) node[static_cast<std::size_t>(p)] = static_cast<int>(j);
    return node;
}

}  // namespace shapeblend
