// Contact analysis (Jain et al. 2012 §3.1).
#include <gtest/gtest.h>

#include <cmath>
#include <map>
#include <set>

#include "analysis/contacts.h"
#include "core/errors.h"
#include "core/spatial.h"
#include "generators.h"

namespace shapeblend {
namespace {

struct Analysed {
    Shape shape;
    Triangulation triangulation;
    std::vector<Part> parts;
    std::vector<PartSamples> samples;
    double diagonal;
    explicit Analysed(Shape s, double spacing = 0.02)
        : shape(std::move(s)), triangulation(triangulate(shape)), parts(split_parts(shape, triangulation)),
          samples(sample_parts(shape, triangulation, parts, {.relative_spacing = spacing})),
          diagonal((shape.vertices.colwise().maxCoeff() - shape.vertices.colwise().minCoeff()).norm()) {}
    std::vector<Contact> contacts(double relative = 1e-3) const {
        return find_contacts(parts, samples, shape.vertices, triangulation.triangles, diagonal, {.relative_distance = relative});
    }
};

TEST(Contacts, TableLegsTouchTheTopButNotEachOther) {
    const Analysed table(test::make_table());
    const std::vector<Contact> contacts = table.contacts();
    const auto adjacency = contact_adjacency(contacts, 5);
    EXPECT_EQ(adjacency[0], (std::vector<int>{1, 2, 3, 4}));
    for (int leg = 1; leg <= 4; ++leg) EXPECT_EQ(adjacency[leg], (std::vector<int>{0})) << leg;
    ASSERT_EQ(contacts.size(), 8u);  // (top, leg) and (leg, top) for four legs
    for (const Contact& c : contacts) {
        ASSERT_FALSE(c.samples.empty());
        for (const int i : c.samples) {  // every contact point lies where the leg meets the top (z = 0.9)
            const Vector3 p = table.samples[c.part_a].points.row(i);
            EXPECT_LT(std::abs(p.z() - 0.9), 1e-3 * table.diagonal + 1e-12);
        }
    }
    for (std::size_t i = 1; i < contacts.size(); ++i)
        EXPECT_LT(std::make_pair(contacts[i - 1].part_a, contacts[i - 1].part_b),
                  std::make_pair(contacts[i].part_a, contacts[i].part_b));
}

/// A dense sphere (49 152 triangles) of radius 0.1 hovering 0.9 contact distances above a plate of
/// two triangles whose corners lie 1.4 away: the surfaces are that close only below the sphere's
/// pole, where neither part's samples come within the contact distance of the other.
TEST(Contacts, ADenseSphereOnACoarsePlateTouchesItWhereverTheSamplesFall) {
    for (const double relative_gap : {0.9, 1.5}) {
        test::MeshBuilder b;
        b.add_subdivided_box({-1, -1, -1}, {1, 1, 1}, 64, 0);
        const double radius = 0.1, diagonal = std::sqrt(2.0 * 2.0 * 2.0 + 0.2 * 0.2);  // plate 2 × 2, sphere 0.2 high
        const double gap = relative_gap * 1e-3 * diagonal;
        for (int v = 0; v < b.vertex_count(); ++v) {
            double* p = b.xyz.data() + 3 * static_cast<std::size_t>(v);
            const Vector3 q = Vector3(p[0], p[1], p[2]).normalized() * radius + Vector3(0, 0, radius + gap);
            p[0] = q.x(), p[1] = q.y(), p[2] = q.z();
        }
        const int c = b.add_vertex({-1, -1, 0});
        b.add_vertex({1, -1, 0}), b.add_vertex({1, 1, 0}), b.add_vertex({-1, 1, 0});
        b.add_face({c, c + 1, c + 2, c + 3}, 1);
        const Analysed scene(b.build());
        ASSERT_NEAR(scene.diagonal, diagonal, 1e-3);
        const std::vector<Contact> contacts = scene.contacts();
        if (relative_gap > 1.0) {
            EXPECT_TRUE(contacts.empty()) << "a gap of 1.5 contact distances is no contact";
            continue;
        }
        ASSERT_EQ(contacts.size(), 2u) << "(sphere, plate) and (plate, sphere)";
        for (const Contact& contact : contacts) {
            ASSERT_FALSE(contact.samples.empty());
            for (const int i : contact.samples) {  // near the pole: within a sample spacing of (0, 0, 0)
                const Vector3 p = scene.samples[contact.part_a].points.row(i);
                EXPECT_LT(p.norm(), 3.0 * scene.samples[contact.part_a].spacing) << contact.part_a;
            }
        }
    }
}

/// The contacts by brute force: every sample of a against every triangle of b, and every triangle of a
/// against every triangle of b (a box bound only skips pairs farther apart than the distance).
struct BruteForceContacts {
    std::map<std::pair<int, int>, std::vector<int>> samples;  ///< (a, b): a's samples within the distance of b
    std::set<std::pair<int, int>> touching;                   ///< a < b: some triangles within the distance
};
BruteForceContacts brute_force_contacts(const Shape& shape, const Triangulation& tri, const std::vector<Part>& parts,
                                        const std::vector<PartSamples>& samples, double distance) {
    const double d2 = distance * distance;
    const auto corners = [&](int t) {
        return std::array<Vector3, 3>{shape.vertices.row(tri.triangles(t, 0)).transpose(),
                                      shape.vertices.row(tri.triangles(t, 1)).transpose(),
                                      shape.vertices.row(tri.triangles(t, 2)).transpose()};
    };
    const auto gap2 = [](const Vector3& lo0, const Vector3& hi0, const Vector3& lo1, const Vector3& hi1) {
        return (lo0 - hi1).cwiseMax(lo1 - hi0).cwiseMax(0.0).squaredNorm();
    };
    std::vector<std::array<Vector3, 2>> box(static_cast<std::size_t>(tri.triangles.rows()));
    for (Eigen::Index t = 0; t < tri.triangles.rows(); ++t) {
        const auto c = corners(static_cast<int>(t));
        box[static_cast<std::size_t>(t)] = {c[0].cwiseMin(c[1]).cwiseMin(c[2]), c[0].cwiseMax(c[1]).cwiseMax(c[2])};
    }
    BruteForceContacts out;
    for (std::size_t a = 0; a < parts.size(); ++a)
        for (std::size_t b = 0; b < parts.size(); ++b) {
            if (a == b) continue;
            for (Eigen::Index i = 0; i < samples[a].points.rows(); ++i) {
                const Vector3 x = samples[a].points.row(i).transpose();
                for (const int t : parts[b].triangles) {
                    const auto& bb = box[static_cast<std::size_t>(t)];
                    if (gap2(x, x, bb[0], bb[1]) >= d2) continue;
                    const auto c = corners(t);
                    if (squared_distance_to_triangle(x, c[0], c[1], c[2]) < d2) {
                        out.samples[{static_cast<int>(a), static_cast<int>(b)}].push_back(static_cast<int>(i));
                        break;
                    }
                }
            }
            if (a > b) continue;
            bool touch = false;
            for (const int s : parts[a].triangles) {
                for (const int t : parts[b].triangles) {
                    const auto &bs = box[static_cast<std::size_t>(s)], &bt = box[static_cast<std::size_t>(t)];
                    if (gap2(bs[0], bs[1], bt[0], bt[1]) >= d2) continue;
                    if ((touch = squared_distance_between_triangles(corners(s), corners(t)) < d2)) break;
                }
                if (touch) break;
            }
            if (touch) out.touching.insert({static_cast<int>(a), static_cast<int>(b)});
        }
    return out;
}

/// Many finely tessellated parts, some touching face to face, some at gaps just inside and just
/// outside the contact distance, a dense sphere resting on one of them where no sample comes near,
/// the whole scene turned off the axes: the contacts are exactly those of the brute force.
TEST(Contacts, ManyTouchingFinelyTessellatedPartsGiveTheBruteForceContacts) {
    const double nominal = 1e-3 * std::sqrt(4.0 * 4.0 + 3.0 * 3.0 + 1.25 * 1.25);  // the contact distance, about
    const double column_gap[4] = {0.0, 0.6 * nominal, 1.4 * nominal, 0.0};           // after columns 0, 1, 2
    const double row_gap[3] = {0.0, 3.0 * nominal, 0.0};                            // after rows 0, 1
    test::MeshBuilder b;
    int part = 0;
    double y = 0.0;
    for (int row = 0; row < 3; ++row) {
        double x = 0.0;
        for (int column = 0; column < 4; ++column) {
            const double inset = (row == 2 && column == 3) ? 0.05 : 0.0;  // a part set back from its neighbours
            b.add_subdivided_box({x + inset, y + inset, 0.0}, {x + 1.0 - inset, y + 1.0 - inset, 1.0 - inset}, 6, part++);
            x += 1.0 + column_gap[column];
        }
        y += 1.0 + row_gap[row];
    }
    const int sphere_first = b.vertex_count();
    b.add_subdivided_box({-1, -1, -1}, {1, 1, 1}, 16, part++);
    const double radius = 0.125;
    for (int v = sphere_first; v < b.vertex_count(); ++v) {  // on top of the first box, 0.7 distances above it
        double* p = b.xyz.data() + 3 * static_cast<std::size_t>(v);
        const Vector3 q = Vector3(p[0], p[1], p[2]).normalized() * radius + Vector3(0.5, 0.5, 1.0 + radius + 0.7 * nominal);
        p[0] = q.x(), p[1] = q.y(), p[2] = q.z();
    }
    const Matrix3 turn = (Eigen::AngleAxisd(0.4, Vector3(1, 2, 3).normalized())).toRotationMatrix();
    for (int v = 0; v < b.vertex_count(); ++v) {
        double* p = b.xyz.data() + 3 * static_cast<std::size_t>(v);
        const Vector3 q = turn * Vector3(p[0], p[1], p[2]);
        p[0] = q.x(), p[1] = q.y(), p[2] = q.z();
    }
    const Analysed scene(b.build(), 0.03);
    const double distance = 1e-3 * scene.diagonal;
    const BruteForceContacts brute = brute_force_contacts(scene.shape, scene.triangulation, scene.parts, scene.samples, distance);
    std::map<std::pair<int, int>, std::vector<int>> expected = brute.samples;
    int surface_only = 0;
    for (const auto& [a, b2] : brute.touching)
        if (!brute.samples.count({a, b2}) && !brute.samples.count({b2, a})) expected[{a, b2}], expected[{b2, a}], ++surface_only;
    ASSERT_GE(brute.samples.size(), 20u) << "the scene has many contacts found by samples";
    ASSERT_GE(surface_only, 1) << "and some where no sample comes near";
    const std::vector<Contact> contacts = scene.contacts();
    std::map<std::pair<int, int>, std::vector<int>> got;
    for (const Contact& c : contacts) got[{c.part_a, c.part_b}] = c.samples;
    ASSERT_EQ(got.size(), expected.size());
    for (const auto& [key, list] : expected) {
        ASSERT_TRUE(got.count(key)) << key.first << "-" << key.second;
        if (!list.empty()) {
            EXPECT_EQ(got[key], list) << key.first << "-" << key.second;
        } else {  // found triangle against triangle: the one sample nearest to where they touch
            ASSERT_EQ(got[key].size(), 1u) << key.first << "-" << key.second;
        }
    }
}

TEST(Contacts, AGapWiderThanTheContactDistanceSeparatesTwoBoxes) {
    for (const double gap : {0.0, 0.0005, 0.01}) {
        test::MeshBuilder b;
        b.add_box({0, 0, 0}, {1, 1, 1}, 0);
        b.add_box({1 + gap, 0, 0}, {2 + gap, 1, 1}, 1);
        const Analysed boxes(b.build());
        const bool touching = gap < 1e-3 * boxes.diagonal;
        EXPECT_EQ(!boxes.contacts().empty(), touching) << "gap " << gap;
    }
}

TEST(Contacts, TheDistanceIsASetting) {
    test::MeshBuilder b;
    b.add_box({0, 0, 0}, {1, 1, 1}, 0);
    b.add_box({1.05, 0, 0}, {2.05, 1, 1}, 1);
    const Analysed boxes(b.build());
    EXPECT_TRUE(boxes.contacts().empty());
    EXPECT_EQ(boxes.contacts(0.03).size(), 2u);  // 3 % of the diagonal (2.05, 1, 1) bridges 0.05
    EXPECT_THROW(boxes.contacts(0.0), InvalidInput);
}

}  // namespace
}  // namespace shapeblend
