#pragma once
/// Hierarchy generation of Jain et al. 2012 §3.1 ("Hierarchy", "Enforcing Nodes without
/// Disconnected Parts").
#include <span>
#include <vector>

#include "analysis/eigen_transform.h"
#include "analysis/sampling.h"
#include "analysis/symmetry.h"

namespace shapeblend {

struct HierarchyOptions {
    /// A part whose centre lies closer to the splitting plane than this fraction of the parent's
    /// largest singular value goes to a third child (paper: "in close proximity to the splitting plane").
    double near_plane = 0.05;
    /// Merged nodes whose area is at least this fraction of the smallest kept node's are kept too (paper).
    double size_exception = 0.95;
    int max_levels = 64;  ///< a guard; the hierarchy stops by itself when no node splits (≈ log #parts levels)
};

/// N_{j,k}: a set of parts on level k.
struct HierarchyNode {
    std::vector<int> parts;     ///< ascending part ids
    int parent = -1;            ///< index into the previous level (-1 for the root)
    std::vector<int> children;  ///< indices into the next level
    EigenTransform frame;       ///< T_{j,k} of the samples of its parts
    Symmetry symmetry;          ///< H_{j,k} of its parts (dominant_symmetry of the node's subset)
    double area = 0.0;          ///< total surface area of its parts (the merging step sorts by it)
};

/// levels[0] holds the root (all parts, the shape's frame and dominant symmetry); every level holds
/// every part exactly once; the hierarchy ends with the finest level (none of its nodes splits).
struct Hierarchy {
    std::vector<std::vector<HierarchyNode>> levels;
};

/// What building the hierarchy needs of each part.
struct HierarchyInput {
    std::span<const PartSamples> samples;            ///< per part
    std::span<const EigenTransform> frames;          ///< per part (eigen_transform of its samples)
    std::span<const double> areas;                   ///< per part
    std::span<const std::vector<int>> adjacency;     ///< per part: contact graph (contact_adjacency)
    double diagonal = 1.0;                                      ///< the shape's bounding-box diagonal
    Symmetry global_symmetry;                                   ///< for the root (dominant_symmetry of all parts)
};

/// Coarse to fine: each node splits in two by its symmetry's plane (reflection plane; the plane
/// halfway along a translation; for a rotation the plane through the axis bisecting the angle),
/// falling back to the x = 0, y = 0, z = 0 planes of its own frame; parts near the plane form a third
/// child; a split succeeds when at least two children get parts. After each level the separating
/// step splits nodes into contact-connected sets and the merging step merges them back to the
/// level's node count (largest by area kept, the 95 % exception), so no node holds disconnected parts.
/// Merging stays among the children of one parent (so the hierarchy stays a tree); a set that touches
/// none of the kept ones stays a node of its own rather than making a disconnected node.
Hierarchy build_hierarchy(const HierarchyInput& input, const SymmetryOptions& symmetry = {},
                          const HierarchyOptions& options = {});

/// Whether the parts of every node below the root are connected through contacts (the root holds
/// the whole shape, which may consist of several pieces).
bool nodes_are_connected(const Hierarchy& hierarchy, const std::vector<std::vector<int>>& adjacency);

}  // namespace shapeblend
