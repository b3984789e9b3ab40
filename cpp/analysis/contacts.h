#pragma once
/// Contact analysis of Jain et al. 2012 §3.1.
#include <vector>

#include "analysis/sampling.h"

namespace shapeblend {

struct ContactOptions {
    double relative_distance = 1e-3;  ///< 0.1 % of the shape's bounding-box diagonal (paper)
};

/// The contact C_{a,b}: the samples of part a closer than the contact distance to part b (a ≠ b).
/// Contacts come in pairs: (a, b) and (b, a) are both listed (each with its own part's samples).
struct Contact {
    int part_a = -1, part_b = -1;
    std::vector<int> samples;  ///< indices into the samples of part_a
};

/// All contacts between the parts, sorted by (part_a, part_b). A sample of part a is in contact
/// with part b when b's surface comes closer than the contact distance: b's samples within that
/// distance plus twice the sample spacing are found with a CGAL kd-tree over all samples, and the
/// distance is measured to the triangles they lie on (so touching faces are found however the
/// samples of the two parts happen to fall). vertices/triangles: the shape and its triangulation
/// (PartSamples::triangles index it); diagonal: the shape's bounding-box diagonal.
std::vector<Contact> find_contacts(const std::vector<PartSamples>& samples, const RowMatrixX3d& vertices,
                                   const RowMatrixX3i& triangles, double diagonal, const ContactOptions& options = {});

/// Adjacency lists of the contact graph: result[p] = the parts p touches, ascending.
std::vector<std::vector<int>> contact_adjacency(const std::vector<Contact>& contacts, int part_count);

}  // namespace shapeblend
