#pragma once
/// Issue 12 item 2: how well the in-betweens of a recombination keep their enforced contacts
/// (Jain et al. 2012 §3.2.3), measured on the surfaces of the placed nodes.
#include <vector>

#include "core/shape.h"
#include "recombine/recombine.h"

namespace shapeblend {

/// The enforced contacts of one key.
struct KeyContactGaps {
    double weight = 0.0;
    /// The largest gap over the key's enforced springs (ContactSolution::springs; the conflicting
    /// wishes and the proximity links are left out), in the plan's layout units (before the size
    /// track's scale). The gap of spring e between node a and node b: how close the two surfaces come
    /// near the contact, i.e. the smallest over the contact samples of a (NodeContact::points of a's
    /// contact towards b's slot, moved by t_a) and of b's towards a's slot where b has one, of the
    /// distance at which alternating projections onto the two surfaces (moved by t_b, t_a) settle from
    /// there (closest_approach). At rest (w = 0, 1) that is below the contact distance. 0 without springs.
    double largest = 0.0;
    double scale = 1.0;  ///< the size track's scale of the key (track_scale): world gap = scale × largest
    int springs = 0;     ///< enforced springs in the key
};

/// The gaps of every key at `weights` (check_weights). The nodes move rigidly, so each node's
/// surface is indexed once at rest (CGAL AABB tree over its polygons, fanned into triangles) and
/// queried with the key's translations. The shapes must be those the plan was made for.
std::vector<KeyContactGaps> contact_gaps(const RecombinePlan& plan, const Shape& source, const Shape& target,
                                         const std::vector<double>& weights);

}  // namespace shapeblend
