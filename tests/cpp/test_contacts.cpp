// Contact analysis (Jain et al. 2012 §3.1).
#include <gtest/gtest.h>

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
        return find_contacts(samples, shape.vertices, triangulation.triangles, diagonal, {.relative_distance = relative});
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
