#pragma once
/// Shape interpolation of Jain et al. 2012 §3.2.2: which matched node comes from which shape at a
/// blend weight w, and in which order the nodes switch.
#include <limits>
#include <utility>
#include <vector>

#include "analysis/hierarchy.h"

namespace shapeblend {

/// The order in which matched node pairs ("slots") switch from the source to the target.
enum class SwitchOrder {
    /// The paper's choice: by conjoined size (source node area + target node area), the largest in
    /// the middle of the blend (w = 0.5) and sizes decreasing towards w = 0 and w = 1. Default.
    CentredBySize,
    LargestFirst,   ///< by conjoined size, descending
    SmallestFirst,  ///< by conjoined size, ascending
    Matching,       ///< the index order Algorithm 1 produced
    BottomUp,       ///< by the height (world z) of the conjoined centre, lowest first
};

/// What the schedule needs per slot j (all arrays #slots).
struct SwitchInput {
    std::vector<double> size;    ///< conjoined size: area of N_{1,j} + area of N_{2,j}
    std::vector<double> height;  ///< z of the area-weighted mean of the two nodes' centres
    /// A partition of the slots into groups that switch together (symmetric nodes, §3.2.2); empty =
    /// every slot alone.
    std::vector<std::vector<int>> groups;
    std::vector<int> forced;     ///< slots that come from the target at every weight (object brush, §4)
};

/// Slot j comes from the target at weight w iff w ≥ threshold[j].
///
/// Eq. of §3.2.2: P_j(w) = P_{2,j} if j < w·n else P_{1,j}, for the n slots reindexed by the
/// criterion. A group of g slots that switch together occupies g consecutive indices [a, a + g)
/// and switches at threshold (a + g/2)/n, the centre of its interval of the paper's rule (a single
/// slot j switches at (j + ½)/n): every threshold lies in (0, 1), so w = 0 is the source and w = 1
/// the target, and a slot never switches back as w grows. Forced slots have threshold −∞ and the
/// other slots share the blend among themselves (n = the number of slots not forced).
struct SwitchSchedule {
    std::vector<double> threshold;  ///< #slots
    std::vector<int> order;         ///< the slots in switching order (order[i] is the paper's index i)
    std::vector<int> group;         ///< #slots: the group of each slot (index into groups)
    std::vector<std::vector<int>> groups;

    bool from_target(int slot, double w) const { return w >= threshold[static_cast<std::size_t>(slot)]; }
};

/// \throws InvalidInput for mismatched sizes, groups that are not a partition, forced slots out of range.
SwitchSchedule schedule_switches(const SwitchInput& input, SwitchOrder order = SwitchOrder::CentredBySize);

/// Symmetric slots of one shape (§3.2.2 "if two nodes in the source or in the target are
/// symmetric"): slots a ≠ b are symmetric when one node symmetry H_{i,j,k} of the analysis hierarchy
/// (kind ≠ None) relates — by H or H⁻¹, so that rows and rings count — parts holding at least half
/// of the area of slot a's node to parts of slot b's node, and the same from b to a (the best
/// symmetry for each direction). Both directions and by area, so that a small part riding on a
/// large one (a leg grouped with a table top on the mirror plane) does not tie the large one to
/// the small part's mirror image. part_slot: #P, the slot of each part of the shape; part_area: #P.
/// Returns the pairs (a, b), a < b, without repeats.
std::vector<std::pair<int, int>> symmetric_slot_pairs(const Hierarchy& hierarchy, const std::vector<int>& part_slot,
                                                      const std::vector<double>& part_area, int slot_count);

/// The connected components of the pairs over slot_count slots, each ascending, ordered by their
/// smallest slot (a partition of 0..slot_count-1).
std::vector<std::vector<int>> slot_groups(int slot_count, const std::vector<std::pair<int, int>>& pairs);

}  // namespace shapeblend
