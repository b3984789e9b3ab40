// Principal-axis alignment (eq. 4-5), facet correspondence (eq. 6) and vertex correspondence
// (§5.1.2) of one matched part pair (morph/vertex_correspondence.h).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <random>
#include <string>
#include <utility>

#include "core/geometry.h"
#include "core/shape.h"
#include "core/spatial.h"
#include "morph/vertex_correspondence.h"
#include "generators.h"

namespace shapeblend {
namespace {

/// A one-part shape, its triangulation and its part.
struct OnePart {
    Shape shape;
    Triangulation t;
    Part part;
    explicit OnePart(Shape s) : shape(std::move(s)), t(triangulate(shape)), part(split_parts(shape, t).at(0)) {}
};

/// A 4×2×1 box centred at c, faces split 2×2 (26 vertices, 48 triangles).
Shape slab(const Vector3& c = Vector3(0.3, -0.2, 0.1)) {
    const Vector3 half(2, 1, 0.5);
    return test::make_subdivided_box(2, c - half, c + half, "slab");
}

/// correspond_part with the parts' surface moments computed here (as morph_vertex_blend does).
PartCorrespondence correspond_raw(const RowMatrixX3d& Vo, const RowMatrixX3i& To, const Part& po, const RowMatrixX3d& Vr,
                                  const RowMatrixX3i& Tr, const Part& pr) {
    return correspond_part(Vo, To, po, surface_moments(Vo, To, po.triangles), Vr, Tr, pr,
                           surface_moments(Vr, Tr, pr.triangles));
}

PartCorrespondence correspond(const OnePart& o, const OnePart& r) {
    return correspond_raw(o.shape.vertices, o.t.triangles, o.part, r.shape.vertices, r.t.triangles, r.part);
}

TEST(CorrespondPart, TranslatedCopyMapsEveryVertexToItsImageExactly) {
    const OnePart original(slab());
    const OnePart reference(test::translated(original.shape, Vector3(0.7, -1.1, 2.5)));
    const PartCorrespondence c = correspond(original, reference);
    EXPECT_EQ(c.vertices, original.part.vertices);
    ASSERT_EQ(c.average.rows(), original.shape.vertex_count());
    EXPECT_EQ(c.average, reference.shape.vertices);  // v_ave = the translated vertex, bit for bit
    EXPECT_NEAR(std::abs(c.original_axis.x()), 1.0, 1e-12);
    EXPECT_NEAR((c.reference_axis - c.original_axis).norm(), 0.0, 1e-12);
    EXPECT_EQ(c.rotation, Matrix3::Identity());
    ASSERT_EQ(c.distance.size(), original.part.vertices.size());
    for (const double d : c.distance) EXPECT_NEAR(d, 0.0, 1e-12);  // every v_ave lies on the reference
}

TEST(CorrespondPart, TranslatedCubeMapsEveryVertexToItsImage) {
    // A cube's surface covariance is isotropic, so its "first principal component" is whatever the
    // eigen-solver returns, and it differs between a cube and its translated copy.
    const OnePart original(test::make_subdivided_box(2));
    std::string wrong;
    for (const Vector3& t : {Vector3(0.7, -1.1, 2.5), Vector3(3, 3, 3)}) {
        const OnePart reference(test::translated(original.shape, t));
        const PartCorrespondence c = correspond(original, reference);
        const double error = (c.average - reference.shape.vertices).cwiseAbs().maxCoeff();
        if (error != 0.0)
            wrong += "t = (" + std::to_string(t.x()) + ", " + std::to_string(t.y()) + ", " + std::to_string(t.z()) +
                     "): max |v_ave - image| = " + std::to_string(error) + ", M turns by " +
                     std::to_string(Eigen::AngleAxisd(c.rotation).angle() * 180 / std::numbers::pi) + "°; ";
    }
    EXPECT_TRUE(wrong.empty()) << wrong;
}

TEST(CorrespondPart, ScaledCopyMapsEveryVertexToItsScaledImage) {
    const OnePart original(slab());
    for (const double s : {0.9, 1.1}) {
        const Vector3 centre(0.3, -0.2, 0.1);
        Shape scaled = original.shape;
        scaled.vertices = ((original.shape.vertices.rowwise() - centre.transpose()) * s).rowwise() +
                          (centre + Vector3(1, 2, 3)).transpose();
        const OnePart reference(scaled);
        const PartCorrespondence c = correspond(original, reference);
        EXPECT_EQ(c.average, reference.shape.vertices) << "scale " << s;
    }
}

TEST(CorrespondPart, RotatedCopyMapsEveryVertexToItsImage) {
    // rotations about axes perpendicular to the principal axis (x) by less than 45°: e_ref is the
    // rotated first component and M of eq. 4-5 is the rotation itself
    const OnePart original(slab());
    for (const auto& [deg, axis] : {std::pair{30.0, Vector3(0, 0, 1)}, std::pair{-40.0, Vector3(0, 1, 0)},
                                    std::pair{20.0, Vector3(0, 1, 1)}}) {
        const Matrix3 R = test::rotation_deg(deg, axis);
        const Vector3 centre(0.3, -0.2, 0.1);
        Shape turned = original.shape;
        turned.vertices = ((original.shape.vertices.rowwise() - centre.transpose()) * R.transpose()).rowwise() +
                          (centre + Vector3(-1, 0, 0.5)).transpose();
        const OnePart reference(turned);
        const PartCorrespondence c = correspond(original, reference);
        SCOPED_TRACE(deg);
        EXPECT_NEAR((c.rotation - R).norm(), 0.0, 1e-9);
        EXPECT_NEAR((c.reference_axis - R * c.original_axis).norm(), 0.0, 1e-9);
        EXPECT_EQ(c.average, reference.shape.vertices);
    }
}

TEST(CorrespondPart, CornersAreMatedCyclicallyWhateverCornerATriangleStartsAt) {
    // the reference lists every triangle starting at a different corner (same winding): §5.1.2's
    // minimum cyclic sum must still pair each vertex with its own image
    const OnePart original(slab());
    const Shape moved = test::translated(original.shape, Vector3(0.5, 0.25, -1));
    RowMatrixX3i turned = original.t.triangles;
    for (Eigen::Index t = 0; t < turned.rows(); ++t)
        for (int k = 0; k < 3; ++k) turned(t, k) = original.t.triangles(t, (k + 1 + t % 2) % 3);
    const PartCorrespondence c = correspond_raw(original.shape.vertices, original.t.triangles, original.part,
                                                moved.vertices, turned, original.part);
    EXPECT_EQ(c.average, moved.vertices);
}

TEST(CorrespondPart, DistanceIsAnUpperBoundOfTheDistanceToTheReferenceSurface) {
    const Vector3 lo(-2, -1, -0.5), hi(2, 1, 0.5);
    const OnePart coarse(test::make_box(lo, hi)), fine(test::make_subdivided_box(4, lo * 1.1, hi * 1.1));
    for (const auto& [o, r] : {std::pair{&coarse, &fine}, std::pair{&fine, &coarse}}) {
        const PartCorrespondence c = correspond(*o, *r);
        ASSERT_EQ(c.distance.size(), o->part.vertices.size());
        const SurfaceIndex surface(r->shape.vertices, r->t.triangles);
        for (std::size_t i = 0; i < c.distance.size(); ++i) {
            const double exact = std::sqrt(surface.squared_distance(c.average.row(static_cast<Eigen::Index>(i))));
            EXPECT_GE(c.distance[i], exact - 1e-12) << i;
            EXPECT_TRUE(std::isfinite(c.distance[i]));
        }
    }
}

TEST(CorrespondPart, ReferenceAxisIsTheComponentClosestToTheOriginalAxis) {
    // Fig. 3: the reference is longest along y, but its component closest to e_orig = x is its second
    const OnePart original(slab(Vector3::Zero()));
    const OnePart reference(test::transformed(test::make_subdivided_box(2, Vector3(-0.9, -2, -0.5), Vector3(0.9, 2, 0.5)),
                                              test::rotation_deg(10, Vector3::UnitZ())));
    const PartCorrespondence c = correspond(original, reference);
    const Vector3 expected = test::rotation_deg(10, Vector3::UnitZ()) * Vector3::UnitX();
    EXPECT_NEAR(std::abs(c.reference_axis.dot(expected)), 1.0, 1e-9);
    EXPECT_GT(c.reference_axis.dot(c.original_axis), 0.0);  // signs agree
    EXPECT_NEAR((c.rotation * c.original_axis - c.reference_axis).norm(), 0.0, 1e-9);
    EXPECT_NEAR(Eigen::AngleAxisd(c.rotation).angle(), 10.0 * std::numbers::pi / 180, 1e-9);
}

TEST(CorrespondPart, DifferentMeshesGiveAveragesOfReferenceVertices) {
    // coarse → fine and fine → coarse: every v_ave is a mean of reference vertices, so it lies in
    // the reference's bounding box, and every original vertex gets one
    const Vector3 lo(-2, -1, -0.5), hi(2, 1, 0.5);
    const OnePart coarse(test::make_box(lo, hi)), fine(test::make_subdivided_box(4, lo * 1.1, hi * 1.1));
    for (const auto& [o, r] : {std::pair{&coarse, &fine}, std::pair{&fine, &coarse}}) {
        const PartCorrespondence c = correspond(*o, *r);
        ASSERT_EQ(c.average.rows(), static_cast<Eigen::Index>(o->part.vertices.size()));
        const Eigen::RowVector3d rlo = r->shape.vertices.colwise().minCoeff(), rhi = r->shape.vertices.colwise().maxCoeff();
        for (Eigen::Index i = 0; i < c.average.rows(); ++i) {
            EXPECT_TRUE((c.average.row(i).array() >= rlo.array() - 1e-12).all()) << i;
            EXPECT_TRUE((c.average.row(i).array() <= rhi.array() + 1e-12).all()) << i;
        }
    }
}

TEST(CorrespondPart, PartOfALargerShapeUsesOnlyItsOwnVertices) {
    test::MeshBuilder b;
    b.add_box({5, 5, 5}, {6, 6, 6}, 0);
    b.add_subdivided_box({-2, -1, -0.5}, {2, 1, 0.5}, 2, 1);
    const Shape s = b.build("two");
    const Triangulation t = triangulate(s);
    const std::vector<Part> parts = split_parts(s, t);
    const Shape moved = test::translated(s, Vector3(0, 0, 1));
    const PartCorrespondence c = correspond_raw(s.vertices, t.triangles, parts[1], moved.vertices, t.triangles, parts[1]);
    EXPECT_EQ(c.vertices, parts[1].vertices);
    for (std::size_t i = 0; i < c.vertices.size(); ++i)
        EXPECT_EQ(Eigen::RowVector3d(c.average.row(static_cast<Eigen::Index>(i))), Eigen::RowVector3d(moved.vertices.row(c.vertices[i])));
}

// ---- rotation_between (eq. 4-5) ---------------------------------------------------------

TEST(RotationBetween, MapsFromOntoToAndFixesThePlaneNormal) {
    std::mt19937_64 rng(8);
    std::normal_distribution<double> g;
    for (int trial = 0; trial < 100; ++trial) {
        const Vector3 from = Vector3(g(rng), g(rng), g(rng)).normalized(), to = Vector3(g(rng), g(rng), g(rng)).normalized();
        const Matrix3 R = rotation_between(from, to);
        EXPECT_NEAR((R * from - to).norm(), 0.0, 1e-12);
        EXPECT_NEAR((R.transpose() * R - Matrix3::Identity()).norm(), 0.0, 1e-12);
        EXPECT_NEAR(R.determinant(), 1.0, 1e-12);
        const Vector3 n = from.cross(to).normalized();
        EXPECT_NEAR((R * n - n).norm(), 0.0, 1e-12);
        // the smallest such rotation: its angle is the angle between the vectors
        EXPECT_NEAR(Eigen::AngleAxisd(R).angle(), std::acos(std::clamp(from.dot(to), -1.0, 1.0)), 1e-9);
    }
}

TEST(RotationBetween, QuarterTurnClosedForm) {
    const Matrix3 R = rotation_between(Vector3::UnitX(), Vector3::UnitY());
    EXPECT_NEAR((R - test::rotation_deg(90, Vector3::UnitZ())).norm(), 0.0, 1e-15);
}

TEST(RotationBetween, IdentityForParallelVectors) {
    const Vector3 v = Vector3(1, 2, 3).normalized();
    EXPECT_EQ(rotation_between(v, v), Matrix3::Identity());
    EXPECT_EQ(rotation_between(Vector3::UnitZ(), Vector3::UnitZ()), Matrix3::Identity());
}

}  // namespace
}  // namespace shapeblend
