#include "recombine/switch_order.h"

#include <algorithm>
#include <map>
#include <limits>
#include <set>
#include <string>

#include "core/disjoint_sets.h"
#include "core/errors.h"

namespace shapeblend {

std::vector<std::vector<int>> slot_groups(int slot_count, const std::vector<std::pair<int, int>>& pairs) {
    DisjointSets sets(static_cast<std::size_t>(slot_count));
    for (const auto& [a, b] : pairs) {
        if (a < 0 || b < 0 || a >= slot_count || b >= slot_count)
            throw InvalidInput("slot_groups: pair (" + std::to_string(a) + ", " + std::to_string(b) + ") out of range");
        sets.unite(a, b);
    }
    std::vector<std::vector<int>> groups;
    std::vector<int> index(static_cast<std::size_t>(slot_count), -1);
    for (int s = 0; s < slot_count; ++s) {
        const int r = sets.find(s);
        if (index[static_cast<std::size_t>(r)] < 0) index[static_cast<std::size_t>(r)] = static_cast<int>(groups.size()), groups.emplace_back();
        groups[static_cast<std::size_t>(index[static_cast<std::size_t>(r)])].push_back(s);
    }
    return groups;
}

std::vector<std::pair<int, int>> symmetric_slot_pairs(const Hierarchy& hierarchy, const std::vector<int>& part_slot,
                                                      const std::vector<double>& part_area, int slot_count) {
    if (part_area.size() != part_slot.size())
        throw InvalidInput("symmetric_slot_pairs: " + std::to_string(part_slot.size()) + " part slots but " +
                           std::to_string(part_area.size()) + " part areas");
    std::vector<double> slot_area(static_cast<std::size_t>(slot_count), 0.0);
    for (std::size_t p = 0; p < part_slot.size(); ++p)
        if (part_slot[p] >= 0 && part_slot[p] < slot_count) slot_area[static_cast<std::size_t>(part_slot[p])] += part_area[p];
    // best[(a, b)] = the area of slot a's parts that one symmetry relates (K or K⁻¹) to parts of
    // slot b; the largest over the hierarchy's symmetries decides.
    std::map<std::pair<int, int>, double> best;
    for (const auto& level : hierarchy.levels)
        for (const HierarchyNode& node : level) {
            if (node.symmetry.kind == SymmetryKind::None || node.symmetry.partner.size() != node.parts.size()) continue;
            std::set<std::pair<int, int>> related;  // (part, slot it is related to)
            for (std::size_t i = 0; i < node.parts.size(); ++i) {
                const int p = node.parts[i], q = node.symmetry.partner[i];
                if (q < 0 || p < 0 || static_cast<std::size_t>(p) >= part_slot.size() ||
                    static_cast<std::size_t>(q) >= part_slot.size())
                    continue;
                related.insert({p, part_slot[static_cast<std::size_t>(q)]});
                related.insert({q, part_slot[static_cast<std::size_t>(p)]});
            }
            std::map<std::pair<int, int>, double> area;
            for (const auto& [p, b] : related) {
                const int a = part_slot[static_cast<std::size_t>(p)];
                if (a >= 0 && b >= 0 && a < slot_count && b < slot_count && a != b) area[{a, b}] += part_area[static_cast<std::size_t>(p)];
            }
            for (const auto& [key, value] : area) best[key] = std::max(best[key], value);
        }
    std::vector<std::pair<int, int>> pairs;
    for (const auto& [key, value] : best) {
        const auto [a, b] = key;
        if (a > b) continue;
        const auto back = best.find({b, a});
        if (back == best.end()) continue;
        if (2.0 * value >= slot_area[static_cast<std::size_t>(a)] && 2.0 * back->second >= slot_area[static_cast<std::size_t>(b)])
            pairs.emplace_back(a, b);
    }
    std::sort(pairs.begin(), pairs.end());
    return pairs;
}

SwitchSchedule schedule_switches(const SwitchInput& input, SwitchOrder order) {
    const int n_slots = static_cast<int>(input.size.size());
    if (input.height.size() != input.size.size())
        throw InvalidInput("schedule_switches: " + std::to_string(input.size.size()) + " sizes but " +
                           std::to_string(input.height.size()) + " heights");
    SwitchSchedule s;
    s.groups = input.groups;
    if (s.groups.empty())
        for (int j = 0; j < n_slots; ++j) s.groups.push_back({j});
    s.group.assign(static_cast<std::size_t>(n_slots), -1);
    for (std::size_t g = 0; g < s.groups.size(); ++g)
        for (const int j : s.groups[g]) {
            if (j < 0 || j >= n_slots || s.group[static_cast<std::size_t>(j)] >= 0)
                throw InvalidInput("schedule_switches: the groups are not a partition of the " + std::to_string(n_slots) +
                                   " slots (slot " + std::to_string(j) + ")");
            s.group[static_cast<std::size_t>(j)] = static_cast<int>(g);
        }
    for (int j = 0; j < n_slots; ++j)
        if (s.group[static_cast<std::size_t>(j)] < 0)
            throw InvalidInput("schedule_switches: slot " + std::to_string(j) + " is in no group");
    std::vector<char> forced(s.groups.size(), 0);
    for (const int j : input.forced) {
        if (j < 0 || j >= n_slots)
            throw InvalidInput("schedule_switches: forced slot " + std::to_string(j) + " out of range [0, " +
                               std::to_string(n_slots) + ")");
        forced[static_cast<std::size_t>(s.group[static_cast<std::size_t>(j)])] = 1;
    }

    // Units: the groups not forced, with their conjoined size and mean height.
    struct Unit {
        int group;
        double size, height;
        int count, first;
    };
    std::vector<Unit> units;
    int n = 0;
    for (std::size_t g = 0; g < s.groups.size(); ++g) {
        if (forced[g]) continue;
        Unit u{static_cast<int>(g), 0.0, 0.0, static_cast<int>(s.groups[g].size()), s.groups[g].front()};
        double weight = 0.0;
        for (const int j : s.groups[g]) {
            u.size += input.size[static_cast<std::size_t>(j)];
            u.height += input.height[static_cast<std::size_t>(j)] * input.size[static_cast<std::size_t>(j)];
            weight += input.size[static_cast<std::size_t>(j)];
        }
        u.height = weight > 0.0 ? u.height / weight : input.height[static_cast<std::size_t>(u.first)];
        units.push_back(u);
        n += u.count;
    }
    const auto by_size_desc = [](const Unit& a, const Unit& b) { return a.size > b.size || (a.size == b.size && a.first < b.first); };
    std::vector<Unit> sequence;
    switch (order) {
        case SwitchOrder::CentredBySize: {
            std::sort(units.begin(), units.end(), by_size_desc);
            std::vector<Unit> left, right;  // left: before the centre (reversed), right: after it
            int left_count = 0, right_count = 0;
            for (std::size_t i = 1; i < units.size(); ++i) {
                if (left_count <= right_count) left.push_back(units[i]), left_count += units[i].count;
                else right.push_back(units[i]), right_count += units[i].count;
            }
            sequence.assign(left.rbegin(), left.rend());
            if (!units.empty()) sequence.push_back(units.front());
            sequence.insert(sequence.end(), right.begin(), right.end());
            break;
        }
        case SwitchOrder::LargestFirst:
            sequence = units;
            std::sort(sequence.begin(), sequence.end(), by_size_desc);
            break;
        case SwitchOrder::SmallestFirst:
            sequence = units;
            std::sort(sequence.begin(), sequence.end(),
                      [](const Unit& a, const Unit& b) { return a.size < b.size || (a.size == b.size && a.first < b.first); });
            break;
        case SwitchOrder::Matching:
            sequence = units;
            std::sort(sequence.begin(), sequence.end(), [](const Unit& a, const Unit& b) { return a.first < b.first; });
            break;
        case SwitchOrder::BottomUp:
            sequence = units;
            std::sort(sequence.begin(), sequence.end(),
                      [](const Unit& a, const Unit& b) { return a.height < b.height || (a.height == b.height && a.first < b.first); });
            break;
    }
    s.threshold.assign(static_cast<std::size_t>(n_slots), -std::numeric_limits<double>::infinity());
    for (std::size_t g = 0; g < s.groups.size(); ++g)
        if (forced[g]) s.order.insert(s.order.end(), s.groups[g].begin(), s.groups[g].end());
    int before = 0;
    for (const Unit& u : sequence) {
        const double threshold = (before + 0.5 * u.count) / static_cast<double>(n);
        for (const int j : s.groups[static_cast<std::size_t>(u.group)]) {
            s.threshold[static_cast<std::size_t>(j)] = threshold;
            s.order.push_back(j);
        }
        before += u.count;
    }
    return s;
}

}  // namespace shapeblend
