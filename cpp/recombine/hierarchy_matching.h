#pragma once
/// Shape matching of Jain et al. 2012 §3.2.1 (Algorithm 1): the target hierarchy is rebuilt level by
/// level to follow the source's, so that both end with the same levels and one-to-one nodes.
#include <span>
#include <vector>

#include "analysis/hierarchy.h"
#include "recombine/node_frames.h"

namespace shapeblend {

/// What Algorithm 1 needs of one shape, per part (all arrays #P of that shape). Positions are in
/// the frame the shape is matched in (the target placed against the source, DESIGN.md Placement).
struct MatchingSide {
    std::span<const PointMoments> moments;         ///< #P: moments of each part's samples about `origin`
    Vector3 origin = Vector3::Zero();
    std::span<const double> areas;                 ///< #P: surface areas
    std::span<const std::vector<int>> adjacency;   ///< #P: contact graph (ShapeAnalysis::adjacency)
};

struct HierarchyMatchingOptions {
    FrameAxes axes = FrameAxes::World;  ///< how parent frames are ordered and signed (node_frames.h)
};

/// A node of a matched hierarchy: N_{i,j,k}.
struct MatchedNode {
    std::vector<int> parts;     ///< ascending part ids of its shape
    int parent = -1;            ///< index into the previous level (-1 for the root)
    std::vector<int> children;  ///< indices into the next level
    EigenTransform frame;       ///< T_{i,j,k} of its parts' samples (frame_from_moments)
    double area = 0.0;          ///< Σ of its parts' areas
};
using MatchedLevels = std::vector<std::vector<MatchedNode>>;

/// The result of Algorithm 1: source.size() == target.size() (levels), source[k].size() ==
/// target[k].size() for every k, node j of level k of one matches node j of level k of the other
/// (N_{1,j,k} ↔ N_{2,j,k}), and corresponding nodes have the same parent and children indices.
/// Every level of each holds every part of its shape exactly once; every target node holds at
/// least one part.
struct HierarchyMatch {
    MatchedLevels source;  ///< the source hierarchy, with the merges of step 3 applied
    MatchedLevels target;  ///< the rebuilt target hierarchy
    // Counts summed over all levels:
    int source_merges = 0;       ///< step 3: source nodes merged into a sibling (their target node was empty)
    int target_regrouped = 0;    ///< step 4: target parts moved to another node to keep nodes connected
    int target_disconnected = 0; ///< step 4: target fragments that touch no sibling and stay where they are

    const std::vector<MatchedNode>& source_finest() const { return source.back(); }
    const std::vector<MatchedNode>& target_finest() const { return target.back(); }
};

/// Algorithm 1. For every source level k ≥ 1 (coarse to fine):
/// 1. the children of every source node are copied into the target (empty, same indices, same links);
/// 2. every part of a target parent goes to the child whose source counterpart's centre
///    c'_{1,m} = T_{1,p(m),k−1}(c_{1,m}) lies nearest to the part's centre c'_{2,j} = T_{2,p(j),k−1}(c_{2,j})
///    (both in their parent's local frame, §3.2.1 and Fig. 8);
/// 3. an empty target child is removed and its source counterpart merged into the sibling nearest to
///    it (in the source parent's frame) whose target node has parts; the merged node's children
///    become the survivor's;
/// 4. nodes without disconnected parts, with the node count fixed (§3.2.1 "with one exception"):
///    each target child keeps its largest contact-connected set (by area); every other set joins the
///    smallest sibling it touches (repeatedly, so chains of sets find their way); a set touching no
///    sibling stays in its node (the parent itself is then disconnected, e.g. a shape of several
///    pieces). Keeping each node's largest set is what preserves the one-to-one correspondence.
/// source_hierarchy: the source's analysis hierarchy (parts, children); its frames are recomputed
/// from `source.moments` with options.axes, like the target's.
/// \throws InvalidInput for mismatched arrays, a part without samples, a malformed hierarchy.
HierarchyMatch match_hierarchies(const Hierarchy& source_hierarchy, const MatchingSide& source,
                                 const MatchingSide& target, const HierarchyMatchingOptions& options = {});

/// For the finest level of `levels`: the node holding each part (#P).
std::vector<int> finest_node_of_parts(const MatchedLevels& levels, int part_count);

}  // namespace shapeblend
