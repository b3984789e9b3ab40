// The PCA frame of a whole shape: centroid, axes and size (analysis/normalization.h).
#include <gtest/gtest.h>

#include <cmath>
#include <utility>
#include <vector>

#include "analysis/normalization.h"
#include "core/errors.h"
#include "generators.h"

namespace shapeblend {
namespace {

ShapeFrame frame_of(const Shape& s) { return shape_frame(s, triangulate(s)); }

TEST(ShapeFrame, BoxCentroidAxesAndSize) {
    const Matrix3 R = test::rotation_deg(25, Vector3(1, -1, 2));
    const Vector3 t(1, 2, 3);
    const ShapeFrame f = frame_of(test::transformed(test::make_centred_box(4, 2, 1), R, t));
    EXPECT_NEAR((f.centroid - t).norm(), 0.0, 1e-12);
    EXPECT_NEAR(f.size, std::sqrt(21.0), 1e-9);  // diagonal in the PCA frame: the box's own
    for (int i = 0; i < 3; ++i) EXPECT_NEAR(std::abs(f.axes.axes.col(i).dot(R.col(i))), 1.0, 1e-9);
}

TEST(ShapeFrame, LooseVerticesAreIgnored) {
    Shape s = test::make_box(Vector3::Zero(), Vector3(4, 2, 1));
    s.vertices.conservativeResize(9, 3);
    s.vertices.row(8) << 100, 100, 100;  // no face uses it
    const ShapeFrame f = frame_of(s);
    EXPECT_NEAR(f.size, std::sqrt(21.0), 1e-12);
    EXPECT_NEAR((f.centroid - Vector3(2, 1, 0.5)).norm(), 0.0, 1e-12);
}

TEST(ShapeFrame, CollapsedShapeThrows) {
    RowMatrixX3d V = RowMatrixX3d::Ones(3, 3);
    const Shape s = make_shape("dot", V, std::vector<std::int64_t>{0, 1, 2}, std::vector<std::int64_t>{0, 3}, {});
    EXPECT_THROW(frame_of(s), InvalidInput);
}

TEST(ShapeFrame, SizeIsRotationInvariantForDistinctVariances) {
    const Shape table = test::make_table();
    const double size = frame_of(table).size;
    for (const double deg : {10.0, 30.0, 60.0, 90.0, 135.0}) {
        const Shape turned = test::transformed(table, test::rotation_deg(deg, Vector3(0.3, 1, 0.5)), Vector3(4, 0, 0));
        EXPECT_NEAR(frame_of(turned).size, size, 1e-9 * size) << deg;
    }
}

TEST(ShapeFrame, SizeIsTheDiameterOfTheSphereAboutTheCentroid) {
    // size: diameter of the smallest sphere about the centroid holding every face vertex
    const Shape table = test::make_table();
    const ShapeFrame f = frame_of(table);
    const double radius = (table.vertices.rowwise() - f.centroid.transpose()).rowwise().norm().maxCoeff();
    EXPECT_NEAR(f.size, 2 * radius, 1e-12);
}

TEST(ShapeFrame, SizeOfShapesWithEqualVariancesDoesNotDependOnTheirOrientation) {
    // A cube (three equal variances) or a square slab (two) has no unique PCA frame; its size must
    // not depend on the frame the eigen-solver returns. (Found with the earlier definition, the
    // bounding-box diagonal in the PCA frame: a unit cube measured √5, turned cubes 2.25–2.66.)
    const std::vector<std::pair<Shape, double>> cases = {
        {test::make_box(), std::sqrt(3.0)},
        {test::transformed(test::make_box(), test::rotation_deg(10, Vector3(1, 2, 3))), std::sqrt(3.0)},
        {test::transformed(test::make_box(), test::rotation_deg(30, Vector3(1, 2, 3))), std::sqrt(3.0)},
        {test::transformed(test::make_box(), test::rotation_deg(45, Vector3(1, 2, 3))), std::sqrt(3.0)},
        {test::make_centred_box(2, 2, 0.5), std::sqrt(8.25)},
        {test::transformed(test::make_centred_box(2, 2, 0.5), test::rotation_deg(30, Vector3::UnitZ())), std::sqrt(8.25)},
    };
    for (std::size_t i = 0; i < cases.size(); ++i) EXPECT_NEAR(frame_of(cases[i].first).size, cases[i].second, 1e-9) << "case " << i;
}

}  // namespace
}  // namespace shapeblend
