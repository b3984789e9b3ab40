#pragma once
/// Contact analysis of Jain et al. 2012 §3.1.
#include <vector>

#include "analysis/sampling.h"

namespace shapeblend {

struct ContactOptions {
    double relative_distance = 1e-3;  ///< 0.1 % of the shape's bounding-box diagonal (paper)
};

/// The contact C_{a,b}: the samples of part a closer than the contact distance to part b's surface
/// (a ≠ b), or where none of either part's is, a's sample nearest to where the surfaces touch.
/// Contacts usually come in pairs: (a, b) and (b, a) (each with its own part's samples).
struct Contact {
    int part_a = -1, part_b = -1;
    std::vector<int> samples;  ///< indices into the samples of part_a
};

/// All contacts between the parts, sorted by (part_a, part_b). The paper's point test on the
/// surfaces themselves: a sample of part a is in contact with part b when one of b's triangles comes
/// closer than the contact distance (a CGAL AABB tree per part over its triangles that can touch
/// another part, exact point–triangle distances), however b happens to be sampled or tessellated
/// there. Beyond it,
/// two parts whose triangles come that close where no sample of either does (a finely tessellated
/// part resting on a coarse one, a tangent sphere, an edge on a face) are found triangle against
/// triangle (CGAL's exact Triangle_3 distance) and get, each, the sample nearest to where they touch.
/// A contact may be one-sided ((a, b) without (b, a): none of b's samples is near a). parts: the triangles of each part (#P, as sampled); vertices/triangles: the
/// shape and its triangulation (Part::triangles index it); diagonal: the shape's bounding-box diagonal.
/// \throws InvalidInput for a non-positive distance or #P ≠ #samples.
std::vector<Contact> find_contacts(const std::vector<Part>& parts, const std::vector<PartSamples>& samples,
                                   const RowMatrixX3d& vertices, const RowMatrixX3i& triangles, double diagonal,
                                   const ContactOptions& options = {});

/// Adjacency lists of the contact graph: result[p] = the parts p touches, ascending.
std::vector<std::vector<int>> contact_adjacency(const std::vector<Contact>& contacts, int part_count);

}  // namespace shapeblend
