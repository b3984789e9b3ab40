// Automatic SDF segmentation of single-piece meshes (analysis/segmentation.h).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <limits>
#include <map>
#include <numbers>
#include <set>
#include <string>
#include <vector>

#include "analysis/segmentation.h"
#include "core/errors.h"
#include "core/mesh_file.h"
#include "generators.h"

namespace shapeblend {
namespace {

using Labels = std::vector<std::int64_t>;

/// The dumbbell of generators.h (one closed genus-0 surface, 190 polygons) and each face's mean x.
struct Dumbbell {
    Shape shape;
    std::vector<double> face_x;  ///< #F: mean x of each face's vertices
};

Dumbbell make_dumbbell(int sides = 10, int arc_steps = 6, int bar_steps = 5) {
    Dumbbell d{test::make_dumbbell(sides, arc_steps, bar_steps), {}};
    for (int f = 0; f < d.shape.face_count(); ++f) {
        double x = 0;
        for (int i = d.shape.face_offsets[f]; i < d.shape.face_offsets[f + 1]; ++i) x += d.shape.vertices(d.shape.face_indices[i], 0);
        d.face_x.push_back(x / (d.shape.face_offsets[f + 1] - d.shape.face_offsets[f]));
    }
    return d;
}

/// The same surface as triangles (vertex ids kept); with `scramble`, two of every three triangles
/// (the first one among them) are reversed: inconsistent, and consistent only the wrong way round.
Shape as_triangles(const Shape& shape, bool scramble = false) {
    const Triangulation tri = triangulate(shape);
    test::MeshBuilder b;
    for (int v = 0; v < shape.vertex_count(); ++v) b.add_vertex(shape.vertices.row(v).transpose());
    for (Eigen::Index t = 0; t < tri.triangles.rows(); ++t) {
        const int a = tri.triangles(t, 0), c = tri.triangles(t, 1), e = tri.triangles(t, 2);
        if (scramble && t % 3 != 2) b.add_face({a, e, c}, 0);
        else b.add_face({a, c, e}, 0);
    }
    return b.build(shape.name, false);
}

int label_count(const Labels& labels) { return labels.empty() ? 0 : static_cast<int>(*std::max_element(labels.begin(), labels.end()) + 1); }

/// Number of edge-connected components of the faces carrying `label`.
int components_of(const Shape& shape, const Labels& labels, std::int64_t label) {
    std::map<std::pair<int, int>, std::vector<int>> edge_faces;
    std::vector<int> members;
    for (int f = 0; f < shape.face_count(); ++f) {
        if (labels[static_cast<std::size_t>(f)] != label) continue;
        members.push_back(f);
        const int begin = shape.face_offsets[f], end = shape.face_offsets[f + 1];
        for (int i = begin; i < end; ++i) {
            const int a = shape.face_indices[i], b = shape.face_indices[i + 1 < end ? i + 1 : begin];
            edge_faces[{std::min(a, b), std::max(a, b)}].push_back(f);
        }
    }
    std::map<int, int> component;
    int count = 0;
    std::map<int, std::vector<int>> adjacent;
    for (const auto& [edge, faces] : edge_faces)
        for (const int f : faces)
            for (const int g : faces)
                if (f != g) adjacent[f].push_back(g);
    for (const int start : members) {
        if (component.count(start)) continue;
        ++count;
        std::vector<int> stack{start};
        component[start] = count;
        while (!stack.empty()) {
            const int f = stack.back();
            stack.pop_back();
            for (const int g : adjacent[f])
                if (!component.count(g)) component[g] = count, stack.push_back(g);
        }
    }
    return count;
}

/// Every face labelled, labels 0.. numbered in order of first face, each one edge-connected region.
void expect_valid_labels(const Shape& shape, const Labels& labels) {
    ASSERT_EQ(labels.size(), static_cast<std::size_t>(shape.face_count()));
    std::int64_t next = 0;
    for (const std::int64_t l : labels) {
        ASSERT_GE(l, 0);
        ASSERT_LE(l, next) << "labels are not numbered in order of first face";
        if (l == next) ++next;
    }
    for (std::int64_t l = 0; l < next; ++l) EXPECT_EQ(components_of(shape, labels, l), 1) << "label " << l;
}

/// Label of the faces around x (all of them must agree).
std::int64_t label_near(const Dumbbell& d, const Labels& labels, double x, double tolerance) {
    std::set<std::int64_t> found;
    for (std::size_t f = 0; f < labels.size(); ++f)
        if (std::abs(d.face_x[f] - x) < tolerance) found.insert(labels[f]);
    EXPECT_EQ(found.size(), 1u) << "faces near x = " << x << " carry " << found.size() << " labels";
    return found.empty() ? -1 : *found.begin();
}

void expect_dumbbell_parts(const Dumbbell& d, const Labels& labels) {
    expect_valid_labels(d.shape, labels);
    EXPECT_GE(label_count(labels), 3);
    const std::int64_t left = label_near(d, labels, -2.5, 0.5), right = label_near(d, labels, 2.5, 0.5),
                       bar = label_near(d, labels, 0.0, 0.8);
    EXPECT_NE(left, right);
    EXPECT_NE(bar, left);
    EXPECT_NE(bar, right);
}

TEST(SdfSegmentation, DumbbellEndsAndBarAreSeparateParts) {
    const Dumbbell d = make_dumbbell();
    expect_dumbbell_parts(d, sdf_segmentation(d.shape));
}

TEST(SdfSegmentation, IsDeterministic) {
    const Dumbbell d = make_dumbbell();
    const Labels first = sdf_segmentation(d.shape, {.part_count = 3});
    EXPECT_EQ(sdf_segmentation(d.shape, {.part_count = 3}), first);
    expect_dumbbell_parts(d, first);
}

TEST(SdfSegmentation, OnePartGivesOneLabelPerConnectedPiece) {
    const Dumbbell d = make_dumbbell();
    const Labels one = sdf_segmentation(d.shape, {.part_count = 1});
    EXPECT_EQ(one, Labels(one.size(), 0));

    test::MeshBuilder b;  // two disjoint boxes
    b.add_subdivided_box({0, 0, 0}, {1, 1, 1}, 3, 0);
    b.add_subdivided_box({3, 0, 0}, {4, 1, 1}, 3, 0);
    const Labels two = sdf_segmentation(b.build("boxes", false), {.part_count = 1});
    EXPECT_EQ(label_count(two), 2);
    EXPECT_EQ(two.front(), 0);
    EXPECT_EQ(two.back(), 1);
}

TEST(SdfSegmentation, MisorientedTrianglesGiveTheQuadsParts) {
    // Faces are oriented consistently (CGAL's orient_polygon_soup) and closed meshes outward before
    // the SDF rays are cast inward; a polygon takes the label of most of its triangles. So the
    // scrambled fan triangles of the dumbbell's quads get the quads' parts.
    const Dumbbell d = make_dumbbell();
    const Labels quads = sdf_segmentation(d.shape);
    const Labels triangles = sdf_segmentation(as_triangles(d.shape, /*scramble=*/true));
    const Triangulation tri = triangulate(d.shape);
    ASSERT_EQ(triangles.size(), tri.face.size());
    EXPECT_EQ(label_count(triangles), label_count(quads));
    std::map<std::int64_t, std::map<std::int64_t, int>> overlap;  // quad label -> triangle label -> count
    for (std::size_t t = 0; t < tri.face.size(); ++t) ++overlap[quads[static_cast<std::size_t>(tri.face[t])]][triangles[t]];
    std::size_t agree = 0;
    for (const auto& [q, counts] : overlap) {
        int best = 0;
        for (const auto& [t, n] : counts) best = std::max(best, n);
        agree += static_cast<std::size_t>(best);
    }
    EXPECT_GT(static_cast<double>(agree), 0.95 * static_cast<double>(tri.face.size()));
}

TEST(SdfSegmentation, DegenerateFaceIsLabelledWithoutHarm) {
    // Split edge ab of one triangle (a, b, c) at its midpoint m on one side only and close the
    // crack with the zero-area triangle (a, b, m): still a closed 2-manifold.
    const Dumbbell d = make_dumbbell();
    Shape tri = as_triangles(d.shape);
    test::MeshBuilder b;
    for (int v = 0; v < tri.vertex_count(); ++v) b.add_vertex(tri.vertices.row(v).transpose());
    const int t0 = tri.face_count() / 3;  // on the left ball's side
    const int a = tri.face_indices[3 * t0], bb = tri.face_indices[3 * t0 + 1], c = tri.face_indices[3 * t0 + 2];
    const int m = b.add_vertex(0.5 * (tri.vertices.row(a) + tri.vertices.row(bb)).transpose());
    for (int f = 0; f < tri.face_count(); ++f) {
        if (f == t0) {
            b.add_face({a, m, c}, 0);
            b.add_face({m, bb, c}, 0);
            b.add_face({a, bb, m}, 0);  // zero area
        } else {
            b.add_face({tri.face_indices[3 * f], tri.face_indices[3 * f + 1], tri.face_indices[3 * f + 2]}, 0);
        }
    }
    const Shape degenerate = b.build("dumbbell with a sliver", false);
    const Labels labels = sdf_segmentation(degenerate);
    expect_valid_labels(degenerate, labels);
    EXPECT_GE(label_count(labels), 3);
    // the sliver sits inside the part of its neighbours
    EXPECT_EQ(labels.back(), labels[labels.size() - 2]);

    // An n-gon with a collinear corner has a zero-area fan triangle: fine too.
    test::MeshBuilder p;
    const int q0 = p.add_vertex({0, 0, 0}), q1 = p.add_vertex({1, 0, 0}), q2 = p.add_vertex({1, 1, 0}), q3 = p.add_vertex({0, 1, 0});
    const int mid = p.add_vertex({0.5, 0, 0}), apex = p.add_vertex({0.5, 0.5, 1});
    p.add_face({q0, q3, q2, q1, mid}, 0);  // bottom, fan from q0 ends with (q0, q1, mid): zero area
    p.add_face({q0, mid, apex}, 0), p.add_face({mid, q1, apex}, 0);
    p.add_face({q1, q2, apex}, 0), p.add_face({q2, q3, apex}, 0), p.add_face({q3, q0, apex}, 0);
    const Shape pyramid = p.build("pyramid", false);
    expect_valid_labels(pyramid, sdf_segmentation(pyramid));
}

TEST(SdfSegmentation, RejectsPartCountAndLambdaOutOfRange) {
    const Shape box = test::make_subdivided_box(2);
    for (const int count : {0, -1, 65})
        EXPECT_THROW(sdf_segmentation(box, {.part_count = count}), InvalidInput) << count;
    for (const double lambda : {-0.1, 1.5, std::numeric_limits<double>::quiet_NaN()})
        EXPECT_THROW(sdf_segmentation(box, {.smoothing_lambda = lambda}), InvalidInput) << lambda;
    // the limits themselves are fine (64 clusters on a small mesh: fewer distinct SDF values than clusters)
    expect_valid_labels(box, sdf_segmentation(box, {.part_count = 64, .smoothing_lambda = 1.0}));
    expect_valid_labels(box, sdf_segmentation(box, {.part_count = 1, .smoothing_lambda = 0.0}));
}

TEST(SdfSegmentation, NonManifoldEdgeThrowsUnsupported) {
    test::MeshBuilder b;  // three triangles on the edge (0, 1)
    b.add_vertex({0, 0, 0}), b.add_vertex({1, 0, 0});
    b.add_vertex({0.5, 1, 0}), b.add_vertex({0.5, -1, 0}), b.add_vertex({0.5, 0, 1});
    b.add_face({0, 1, 2}, 0), b.add_face({1, 0, 3}, 0), b.add_face({0, 1, 4}, 0);
    try {
        sdf_segmentation(b.build("fin", false));
        FAIL() << "expected Unsupported";
    } catch (const Unsupported& e) {
        const std::string message = e.what();
        EXPECT_NE(message.find("fin"), std::string::npos) << message;
        EXPECT_NE(message.find("non-manifold edges"), std::string::npos) << message;
        EXPECT_NE(message.find("loose parts"), std::string::npos) << message;
    }
}

TEST(SdfSegmentation, NonManifoldVertexThrowsUnsupported) {
    test::MeshBuilder b;  // two tetrahedra sharing only the vertex 0
    b.add_tetrahedron({0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, 0, 1}, 0);
    b.add_tetrahedron({0, 0, 0}, {-1, 0, 0}, {0, -1, 0}, {0, 0, -1}, 0);
    Shape shape = b.build("bow tie", false);
    // weld the two copies of the origin
    for (int& i : shape.face_indices)
        if (i == 4) i = 0;
    EXPECT_THROW(sdf_segmentation(shape), Unsupported);
}

TEST(SdfSegmentation, FlatMeshThrowsUnsupported) {
    test::MeshBuilder b;  // an open square: no ray finds an opposite side
    b.add_vertex({0, 0, 0}), b.add_vertex({1, 0, 0}), b.add_vertex({1, 1, 0}), b.add_vertex({0, 1, 0});
    b.add_face({0, 1, 2, 3}, 0);
    EXPECT_THROW(sdf_segmentation(b.build("plane", false)), Unsupported);
}

/// ../shared/data/organic next to the repository (absent on a plain checkout: the tests skip).
std::string organic(const std::string& name) {
    return (std::filesystem::path(SHAPEBLEND_TEST_DATA_DIR) / "../../../../shared/data/organic" / name).lexically_normal().string();
}

Shape read_shape(const std::string& path) {
    const MeshFile file = read_mesh_file(path);
    return make_shape(std::filesystem::path(path).stem().string(), file.vertices, file.indices, file.offsets, {});
}

TEST(SdfSegmentation, HandGetsFingersAndRespondsToPartCount) {
#if !defined(NDEBUG) || defined(__SANITIZE_ADDRESS__)
    GTEST_SKIP() << "the 2 390-face hand takes ~40 s per SDF segmentation unoptimized under the sanitizers; "
                    "this test runs in optimized builds (0.5 s per segmentation)";
#endif
    if (!std::filesystem::exists(organic("hand.off"))) GTEST_SKIP() << organic("hand.off") << " not found";
    const Shape hand = read_shape(organic("hand.off"));
    // The hand is a fist. CGAL's default smoothing (0.26) keeps the curled fingers together: fist,
    // thumb and the ball of the thumb. A lighter smoothing cuts the fingers apart, and then the
    // number of clusters controls how finely (tests/python/test_analysis.py runs the same
    // optimized in CI, with the man cut into head, body, arms and legs).
    const Labels fist = sdf_segmentation(hand);
    expect_valid_labels(hand, fist);
    EXPECT_GE(label_count(fist), 3);
    const Labels fingers = sdf_segmentation(hand, {.part_count = 6, .smoothing_lambda = 0.1});
    expect_valid_labels(hand, fingers);
    EXPECT_EQ(label_count(fingers), 6);  // more regions than clusters: the smallest merged away
    EXPECT_EQ(label_count(sdf_segmentation(hand, {.part_count = 2, .smoothing_lambda = 0.1})), 2);
}

}  // namespace
}  // namespace shapeblend
