#include "analysis/contacts.h"

#include <algorithm>
#include <cmath>
#include <map>

#include "core/errors.h"
#include "core/spatial.h"

namespace shapeblend {

std::vector<Contact> find_contacts(const std::vector<PartSamples>& samples, const RowMatrixX3d& vertices,
                                   const RowMatrixX3i& triangles, double diagonal, const ContactOptions& options) {
    if (!(options.relative_distance > 0.0) || !std::isfinite(options.relative_distance))
        throw InvalidInput("the contact distance must be a positive fraction of the diagonal, e.g. 0.001");
    const double distance = options.relative_distance * diagonal;

    // All samples of the shape in one CGAL kd-tree, each knowing its part.
    Eigen::Index total = 0;
    for (const PartSamples& s : samples) total += s.points.rows();
    RowMatrixX3d all(total, 3);
    std::vector<int> part_of(static_cast<std::size_t>(total)), index_in_part(static_cast<std::size_t>(total));
    double spacing = 0.0;  // the largest sample spacing: how far a surface point may be from its part's samples
    for (std::size_t p = 0, r = 0; p < samples.size(); ++p) {
        for (Eigen::Index i = 0; i < samples[p].points.rows(); ++i, ++r) {
            all.row(static_cast<Eigen::Index>(r)) = samples[p].points.row(i);
            part_of[r] = static_cast<int>(p), index_in_part[r] = static_cast<int>(i);
        }
    }
    for (const PartSamples& s : samples) spacing = std::max(spacing, s.spacing);
    const PointIndex index(all);

    // A sample x of part a is in contact with part b when b's surface comes closer than `distance`:
    // candidates are b's samples within distance + 2·spacing (b's surface near x is covered by them),
    // and the distance is measured to the triangles those samples lie on.
    std::map<std::pair<int, int>, std::vector<int>> found;
    std::vector<int> near;
    for (Eigen::Index r = 0; r < total; ++r) {
        near.clear();
        index.within(all.row(r), distance + 2.0 * spacing, near);
        const int a = part_of[r];
        std::vector<int> touched;
        for (const int n : near) {
            const int b = part_of[n];
            if (b == a || std::find(touched.begin(), touched.end(), b) != touched.end()) continue;
            const int t = samples[b].triangles[index_in_part[n]];
            if (t < 0) continue;
            const double d2 = squared_distance_to_triangle(all.row(r), vertices.row(triangles(t, 0)),
                                                           vertices.row(triangles(t, 1)), vertices.row(triangles(t, 2)));
            if (d2 < distance * distance) touched.push_back(b);
        }
        for (const int b : touched) found[{a, b}].push_back(index_in_part[r]);
    }
    std::vector<Contact> contacts;
    for (auto& [key, list] : found) contacts.push_back({key.first, key.second, std::move(list)});
    return contacts;
}

std::vector<std::vector<int>> contact_adjacency(const std::vector<Contact>& contacts, int part_count) {
    std::vector<std::vector<int>> adjacency(static_cast<std::size_t>(part_count));
    for (const Contact& c : contacts) {
        adjacency[c.part_a].push_back(c.part_b);
        adjacency[c.part_b].push_back(c.part_a);
    }
    for (auto& list : adjacency) {
        std::sort(list.begin(), list.end());
        list.erase(std::unique(list.begin(), list.end()), list.end());
    }
    return adjacency;
}

}  // namespace shapeblend
