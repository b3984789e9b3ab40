// Contact analysis (Jain et al. 2012 §3.1).
#include <gtest/gtest.h>

#include <cmath>

#include "analysis/contacts.h"
#include "core/errors.h"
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
