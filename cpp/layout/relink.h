#pragma once
/// Part re-linking of seed 000 §6: blended parts are moved so that their connections
/// (nearest vertex sets) follow c_b(w) = (1 − w) c_1 + w c_2 (w = 0 the source, DESIGN.md).
#include <vector>

#include "core/shape.h"
#include "core/types.h"

namespace shapeblend {

enum class BasicPart {
    Largest,  ///< the part with the largest bounding-box diagonal (§6 "maximum in geometry dimension")
    Central,  ///< the part whose centroid is closest to the shape's centroid (§6 "middlemost")
};

struct RelinkOptions {
    BasicPart basic_part = BasicPart::Largest;
    /// A vertex belongs to a nearest vertex set when it lies within (closest distance + this) of
    /// the other part; normalized units (shape size 1).
    double set_tolerance = 0.01;
};

/// One connection c = (S1, S2) between a parent part and a child part placed relative to it.
struct Connection {
    int parent = -1, child = -1;           ///< source part ids
    double gap = 0.0;                      ///< closest vertex distance in the source (normalized)
    std::vector<int> parent_set, child_set;  ///< S1, S2: source vertex ids
    Vector3 source_offset = Vector3::Zero();  ///< mean(S2) − mean(S1) in the source: c_1
    /// When both parts blend: the target's nearest vertex sets S1', S2' of the matched parts,
    /// carried back to source vertex ids through the correspondence (the source vertices whose
    /// v_ave is closest), so that the connection points travel from S to S' during the blend.
    bool has_target = false;
    std::vector<int> parent_target_set, child_target_set;
    Vector3 target_offset = Vector3::Zero();  ///< mean(S2') − mean(S1') in the target: c_2
};

/// The connections form a tree over all source parts rooted at the basic part (a minimum
/// spanning tree by closest vertex distance, so every part, touching or not, is positioned
/// relative to the basic part); parents come before their children.
struct RelinkPlan {
    int basic_part = 0;
    std::vector<Connection> connections;
};

/// A blended part's correspondence as re-linking needs it: for blended source parts, v_ave of
/// each of its vertices (PartCorrespondence); empty for parts kept as they are.
struct BlendedPart {
    int target_part = -1;          ///< matched target part, or -1 when the part does not blend
    const std::vector<int>* vertices = nullptr;  ///< source vertex ids (ascending)
    const RowMatrixX3d* average = nullptr;       ///< #vertices×3 v_ave
};

/// source/target vertices: #V×3 in the common normalized space; parts: split_parts of each.
RelinkPlan plan_relinking(const RowMatrixX3d& source_vertices, const std::vector<Part>& source_parts,
                          const RowMatrixX3d& target_vertices, const std::vector<Part>& target_parts,
                          const std::vector<BlendedPart>& blended, const RelinkOptions& options = {});

/// Translation of every source part (#P) at weight w, given the blended, not yet re-linked vertex
/// positions (#V×3): t_basic = 0, t_child = t_parent + c_b(w) − (b(w) − a(w)), where a(w), b(w) are
/// the blended connection points (the mean of the blended sets, moving from S to S' with w).
std::vector<Vector3> relink_translations(const RelinkPlan& plan, const RowMatrixX3d& blended, double w, int part_count);

}  // namespace shapeblend
