// The smooth interpolator of seed 002 (smooth/): the shared surface of n keys, the I-mesh's
// key reproduction and smoothness in t (eq. 5), line constraints (eq. 6–7), multiresolution
// levels (§2.3.2), sharpness flags (§2.4.2), the warp (eq. 9) and the detail transfer.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <map>
#include <numbers>
#include <numeric>
#include <string>
#include <vector>

#include "core/errors.h"
#include "core/geometry.h"
#include "core/spatial.h"
#include "morph/key_placement.h"
#include "quality/morph_quality.h"
#include "smooth/interpolator.h"
#include "smooth/shared_surface.h"
#include "smooth/smooth_blend.h"
#include "generators.h"

namespace shapeblend {
namespace {

using namespace test;

SmoothBlendResult blend(const std::vector<const Shape*>& keys, const SmoothBlendOptions& options) {
    return morph_smooth(keys, options);
}

/// The weights t_l of layers l (evenly spaced ones, as make_layers puts them when the keys fall on layers).
std::vector<double> layer_weights(int layers, std::initializer_list<int> ids) {
    std::vector<double> w;
    for (const int l : ids) w.push_back(static_cast<double>(l) / (layers - 1));
    return w;
}

/// The largest distance of the rows of X (those not flagged in `skip`) from the surface of `shape`
/// moved by p ↦ R (p − c) + d: how well a key slice lies on its key shape, independently of how the
/// blend located its vertices there.
double distance_from_surface(const RowMatrixX3d& X, const Shape& shape, const Matrix3& R = Matrix3::Identity(),
                             const Vector3& c = Vector3::Zero(), const Vector3& d = Vector3::Zero(),
                             const std::vector<char>& skip = {}) {
    const RowMatrixX3d placed = ((shape.vertices.rowwise() - c.transpose()) * R.transpose()).rowwise() + d.transpose();
    const SurfaceIndex surface(placed, triangulate(shape).triangles);
    double worst = 0.0;
    for (Eigen::Index v = 0; v < X.rows(); ++v)
        if (skip.empty() || !skip[static_cast<std::size_t>(v)])
            worst = std::max(worst, std::sqrt(surface.squared_distance(X.row(v).transpose())));
    return worst;
}

TEST(SmoothBlend, KeysAtTheirTimesAreTheKeyShapes) {
    const Shape a = make_ellipsoid(4, {1, 1, 1}, "sphere");
    const Shape b = make_ellipsoid(5, {1.6, 0.8, 0.7}, "long");
    const Shape c = transformed(make_ellipsoid(3, {0.7, 1.4, 0.9}, "wide"), rotation_deg(10, {0, 0, 1}));
    SmoothBlendOptions options;
    options.weights = {0.0, 0.25, 0.5, 0.75, 1.0};
    const SmoothBlendResult r = blend({&a, &b, &c}, options);
    const MorphSequence& s = r.sequence;
    ASSERT_EQ(s.weights.size(), 5u);
    EXPECT_EQ(r.report.shared_inverted, 0);
    EXPECT_GT(r.report.shared_vertices, a.vertex_count() + b.vertex_count() + c.vertex_count());
    // every key vertex sits where it is in its key (key 0 in the world, the others placed on key 0)
    const Shape* shapes[3] = {&a, &b, &c};
    const std::size_t at[3] = {0, 2, 4};
    int checked[3] = {0, 0, 0};
    for (int v = 0; v < s.vertex_count; ++v) {
        const int k = s.vertex_shape[v];
        if (k < 0) continue;
        const RowMatrixX3d K = key(s, at[k]);
        const Placement& p = r.report.keys[k].alignment.target;
        const Vector3 expected = k == 0 ? Vector3(a.vertices.row(s.vertex_index[v]))
                                        : Vector3(p.rotation * (shapes[k]->vertices.row(s.vertex_index[v]).transpose() - p.centre) +
                                                  r.report.keys[0].alignment.source.centre);
        EXPECT_LT((K.row(v).transpose() - expected).norm(), 1e-6) << "key " << k << " vertex " << s.vertex_index[v];
        ++checked[k];
    }
    EXPECT_EQ(checked[0], a.vertex_count());
    EXPECT_EQ(checked[1], b.vertex_count());
    EXPECT_EQ(checked[2], c.vertex_count());
    // and each whole key slice, the other keys' vertices and the crossings too, lies on its key's surface
    for (int k = 0; k < 3; ++k) {
        const Placement& p = r.report.keys[k].alignment.target;
        const double gap = k == 0 ? distance_from_surface(key(s, at[k]), a)
                                  : distance_from_surface(key(s, at[k]), *shapes[k], p.rotation, p.centre,
                                                          r.report.keys[0].alignment.source.centre);
        EXPECT_LT(gap, 1e-6) << "key " << k;
    }
    EXPECT_EQ(s.corner_maps.size(), 3u);
}

TEST(SmoothBlend, VelocityJumpsAtAMiddleKeyAreTenTimesSmallerThanLinearBlendings) {
    const Shape a = make_ellipsoid(4, {1, 1, 1}, "sphere");
    const Shape b = make_ellipsoid(4, {1.8, 0.7, 0.7}, "long");
    const Shape c = make_ellipsoid(4, {0.7, 0.7, 1.8}, "tall");
    SmoothBlendOptions options;
    options.alignment.mode = AlignmentMode::Centres;
    const int L = options.layers;   // keys at layers 0, (L−1)/2, L−1
    const int m = (L - 1) / 2;
    options.weights = layer_weights(L, {0, m - 1, m, m + 1, L - 1});
    const SmoothBlendResult r = blend({&a, &b, &c}, options);
    const MorphSequence& s = r.sequence;
    const double dt = 1.0 / (L - 1);
    const RowMatrixX3d before = key(s, 1), middle = key(s, 2), after = key(s, 3);
    const RowMatrixX3d k0 = key(s, 0), k2 = key(s, 4);
    // velocity jump at the middle key: one-sided velocities over one layer; linear blending's: over each half
    const double smooth = ((after - middle) / dt - (middle - before) / dt).rowwise().norm().mean();
    const double linear = ((k2 - middle) / 0.5 - (middle - k0) / 0.5).rowwise().norm().mean();
    std::printf("velocity jump: smooth %.4f linear %.4f (%.1f %%)\n", smooth, linear, 100 * smooth / linear);
    ASSERT_GT(linear, 0.5);
    EXPECT_LT(smooth, 0.1 * linear) << "smooth " << smooth << " linear " << linear;
}

/// The vertex of `shape` farthest along direction d.
int extreme_vertex(const Shape& shape, const Vector3& d) {
    Eigen::Index best = 0;
    (shape.vertices * d).maxCoeff(&best);
    return static_cast<int>(best);
}

/// The output vertex that is key `k`'s vertex `v`.
int output_vertex(const MorphSequence& s, int k, int v) {
    for (int i = 0; i < s.vertex_count; ++i)
        if (s.vertex_shape[i] == k && s.vertex_index[i] == v) return i;
    return -1;
}

TEST(SmoothBlend, ALandmarkPairsTrajectoryFollowsItsLineConstraint) {
    const Shape a = make_ellipsoid(4, {1, 1, 1}, "sphere");
    const Shape b = make_ellipsoid(5, {1.6, 0.8, 0.7}, "long");
    SmoothBlendOptions options;
    options.size = SizeMode::World;  // world units: the controls and the old blend
    options.alignment.mode = AlignmentMode::Centres;
    options.weights = {0.0, 0.25, 0.5, 0.75, 1.0};
    SmoothLandmark landmark;  // the sphere's +y pole becomes the long one's +x tip
    landmark.vertices = {extreme_vertex(a, {0, 1, 0}), extreme_vertex(b, {1, 0, 0})};
    options.landmarks = {landmark};
    options.landmark_samples = 39;  // every layer
    const SmoothBlendResult with = blend({&a, &b}, options);
    options.landmarks.clear();
    const SmoothBlendResult without = blend({&a, &b}, options);
    const Vector3 pa = a.vertices.row(landmark.vertices[0]);
    const Vector3 pb = Vector3(b.vertices.row(landmark.vertices[1])) +
                       with.report.keys[0].alignment.source.centre - with.report.keys[1].alignment.target.centre;
    EXPECT_EQ(with.report.landmark_constraints, 39);
    EXPECT_GT(with.report.keys[1].landmark_rotation_degrees, 60.0);  // the spheres turned to bring them together
    for (const std::size_t k : {1u, 2u, 3u}) {
        const double u = with.sequence.weights[k];
        const Vector3 line = (1 - u) * pa + u * pb;
        const Vector3 on = key(with.sequence, k).row(output_vertex(with.sequence, 0, landmark.vertices[0]));
        const Vector3 off = key(without.sequence, k).row(output_vertex(without.sequence, 0, landmark.vertices[0]));
        EXPECT_LT((on - line).norm(), 0.03) << "t = " << u;   // the shape is 2 across
        EXPECT_GT((off - line).norm(), 0.3) << "t = " << u;
    }
}

TEST(SmoothBlend, CoarseLevelPullsActGloballyFineLevelPullsLocally) {
    const Shape a = make_ellipsoid(5, {1, 1, 1}, "sphere");
    const Shape b = make_ellipsoid(4, {1.4, 0.9, 0.8}, "long");
    SmoothBlendOptions options;
    options.size = SizeMode::World;  // world units: the controls and the old blend
    options.alignment.mode = AlignmentMode::Centres;
    options.weights = {0.5};
    options.detail_transfer = false;
    const SmoothBlendResult plain = blend({&a, &b}, options);
    const int top = extreme_vertex(a, {0, 0, 1});
    const Vector3 offset(0, 0, 0.4);
    const auto displacement = [&](int level) {
        SmoothBlendOptions o = options;
        o.pulls = {{0, top, 0.5, offset, level}};
        const SmoothBlendResult r = blend({&a, &b}, o);
        EXPECT_EQ(r.report.pull_constraints, 1);
        return RowMatrixX3d(key(r.sequence, 0) - key(plain.sequence, 0));
    };
    const RowMatrixX3d coarse = displacement(0), fine = displacement(4);
    const MorphSequence& s = plain.sequence;
    const int apex = output_vertex(s, 0, top), side = output_vertex(s, 0, extreme_vertex(a, {1, 0, 2}));
    std::printf("pull: apex %.3f / %.3f, side %.3f / %.3f (coarse / fine)\n", coarse.row(apex).z(), fine.row(apex).z(), coarse.row(side).norm(), fine.row(side).norm());
    EXPECT_GT(coarse.row(apex).z(), 0.2);
    EXPECT_GT(fine.row(apex).z(), 0.3);
    EXPECT_GT(coarse.row(side).norm(), 0.1);   // about 27° away: moved by the broad basis
    EXPECT_LT(fine.row(side).norm(), 0.02);    // untouched by the narrow one
}

TEST(SmoothBlend, ASweepMakesProgressMonotoneAlongItsAxis) {
    const Shape a = make_ellipsoid(4, {1, 1, 1}, "sphere");
    const Shape b = make_ellipsoid(4, {1.6, 0.8, 0.7}, "long");
    SmoothBlendOptions options;
    options.weights = {0.25, 0.5, 0.75};
    options.warp = Warp::sweep(0, 0.5);
    const SmoothBlendResult r = blend({&a, &b}, options);
    const RowMatrixX3d& x = r.plan.warp_coordinates;
    std::vector<int> order(static_cast<std::size_t>(x.rows()));
    std::iota(order.begin(), order.end(), 0);
    std::sort(order.begin(), order.end(), [&](int i, int j) { return x(i, 0) < x(j, 0); });
    for (std::size_t w = 0; w < 3; ++w) {
        const std::vector<float>& p = r.progress[w];
        for (std::size_t i = 1; i < order.size(); ++i) ASSERT_LE(p[order[i]], p[order[i - 1]] + 1e-6) << "weight " << w;
        EXPECT_GT(p[order.front()] - p[order.back()], 0.15);   // the low end leads
        EXPECT_GT(p[order.front()], r.sequence.weights[w]);
    }
    // without the warp every vertex is at the slice's t
    options.warp = Warp();
    const SmoothBlendResult u = blend({&a, &b}, options);
    for (const float p : u.progress[1]) ASSERT_EQ(p, 0.5f);
    // the uniform warp is the identity
    options.warp = Warp::uniform();
    const SmoothBlendResult uniform = blend({&a, &b}, options);
    for (const float p : uniform.progress[1]) ASSERT_NEAR(p, 0.5f, 1e-6);
}

/// Mean angle (degrees) between the normals of the two triangles at every edge where key `k`'s are
/// more than 45° apart: how sharp the creases are.
double crease_angle(const MorphSequence& s, std::size_t reference, std::size_t k) {
    const RowMatrixX3d R = key(s, reference), X = key(s, k);
    const auto normal = [&](const RowMatrixX3d& P, std::size_t f) {
        const int* t = s.face_indices.data() + 3 * f;
        return Vector3((P.row(t[1]) - P.row(t[0])).cross(P.row(t[2]) - P.row(t[0])).normalized().transpose());
    };
    std::map<std::pair<int, int>, std::size_t> first;
    double sum = 0;
    int count = 0;
    const std::size_t F = s.face_indices.size() / 3;
    for (std::size_t f = 0; f < F; ++f)
        for (int c = 0; c < 3; ++c) {
            const int u = s.face_indices[3 * f + c], v = s.face_indices[3 * f + (c + 1) % 3];
            const auto e = std::make_pair(std::min(u, v), std::max(u, v));
            const auto it = first.find(e);
            if (it == first.end()) {
                first[e] = f;
                continue;
            }
            if (normal(R, f).dot(normal(R, it->second)) > std::cos(std::numbers::pi / 4)) continue;
            sum += std::acos(std::clamp(normal(X, f).dot(normal(X, it->second)), -1.0, 1.0));
            ++count;
        }
    return sum / std::max(count, 1) * 180.0 / std::numbers::pi;
}

/// Edges of a polygon mesh whose two polygons' normals are more than 45° apart.
std::vector<std::array<int, 2>> sharp_edges_of(const Shape& shape) {
    std::map<std::pair<int, int>, Vector3> seen;
    std::vector<std::array<int, 2>> sharp;
    for (int f = 0; f < shape.face_count(); ++f) {
        const int* p = shape.face_indices.data() + shape.face_offsets[f];
        const int m = shape.face_offsets[f + 1] - shape.face_offsets[f];
        const Vector3 n = (shape.vertices.row(p[1]) - shape.vertices.row(p[0]))
                              .cross(shape.vertices.row(p[2]) - shape.vertices.row(p[0])).normalized().transpose();
        for (int c = 0; c < m; ++c) {
            const auto e = std::make_pair(std::min(p[c], p[(c + 1) % m]), std::max(p[c], p[(c + 1) % m]));
            const auto it = seen.find(e);
            if (it == seen.end()) seen[e] = n;
            else if (it->second.dot(n) < std::cos(std::numbers::pi / 4)) sharp.push_back({e.first, e.second});
        }
    }
    return sharp;
}

TEST(SmoothBlend, EdgesFlaggedSharpStaySharperInTheInBetweens) {
    const Shape a = make_subdivided_box(4, {-1, -1, -1}, {1, 1, 1}, "cube");
    const Shape b = make_subdivided_box(5, {-1.4, -0.8, -1}, {1.4, 0.8, 1}, "slab");
    SmoothBlendOptions options;
    options.alignment.mode = AlignmentMode::Centres;
    options.weights = {0.0, 0.5, 1.0};
    options.detail_transfer = false;
    options.interpolation.surface_smoothness = 1e5;
    const SmoothBlendResult smooth = blend({&a, &b}, options);
    options.sharp_edges = {sharp_edges_of(a), sharp_edges_of(b)};
    ASSERT_EQ(options.sharp_edges[0].size(), 12u * 4u);
    const SmoothBlendResult sharp = blend({&a, &b}, options);
    EXPECT_GT(sharp.report.sharp_edges, 12 * 4);
    const double flagged = crease_angle(sharp.sequence, 0, 1), unflagged = crease_angle(smooth.sequence, 0, 1);
    std::printf("crease angle at t = 0.5: %.1f° flagged, %.1f° not (keys: %.1f°)\n", flagged, unflagged,
                crease_angle(sharp.sequence, 0, 0));
    EXPECT_GT(flagged, unflagged + 10.0);
}

/// Height of the bump around +z of key 0 on slice k: the apex's distance from the centre minus the
/// mean over the vertices 0.6–0.8 rad away from it (outside the bump).
double bump_height(const MorphSequence& s, std::size_t k, int apex) {
    const RowMatrixX3d K0 = key(s, 0), X = key(s, k);
    const Vector3 centre = X.colwise().mean().transpose();
    double ring = 0;
    int count = 0;
    for (int v = 0; v < s.vertex_count; ++v) {
        const double theta = std::acos(std::clamp(K0.row(v).normalized().dot(K0.row(apex).normalized()), -1.0, 1.0));
        if (theta > 0.6 && theta < 0.8) ring += (X.row(v).transpose() - centre).norm(), ++count;
    }
    return (X.row(apex).transpose() - centre).norm() - ring / count;
}

TEST(SmoothBlend, DetailTransferKeepsABumpOfBothEndsInTheMiddle) {
    const Shape a = make_ellipsoid(6, {1, 1, 1}, "bumpy sphere", 0.3, 0.25);
    const Shape b = make_ellipsoid(5, {1.3, 1.0, 0.9}, "bumpy ellipsoid", 0.3, 0.25);
    SmoothBlendOptions options;
    options.size = SizeMode::World;  // world units: the controls and the old blend
    options.alignment.mode = AlignmentMode::Centres;
    options.weights = {0.0, 0.5, 1.0};
    options.interpolation.surface_smoothness = 1e4;
    const SmoothBlendResult with = blend({&a, &b}, options);
    options.detail_transfer = false;
    const SmoothBlendResult without = blend({&a, &b}, options);
    const int apex = output_vertex(with.sequence, 0, extreme_vertex(a, {0, 0, 1}));
    const int apex_without = output_vertex(without.sequence, 0, extreme_vertex(a, {0, 0, 1}));
    const double ends = 0.5 * (bump_height(with.sequence, 0, apex) + bump_height(with.sequence, 2, apex));
    const double kept = bump_height(with.sequence, 1, apex), lost = bump_height(without.sequence, 1, apex_without);
    std::printf("bump: ends %.3f, middle %.3f with detail transfer, %.3f without\n", ends, kept, lost);
    ASSERT_GT(ends, 0.1);
    EXPECT_GT(kept, 0.85 * ends);
    EXPECT_LT(kept, 1.35 * ends);
    EXPECT_LT(lost, 0.7 * ends);
}

TEST(SmoothBlend, BadKeysAndOptionsSayWhatIsWrong) {
    const Shape a = make_ellipsoid(3, {1, 1, 1}, "sphere");
    const Shape b = make_ellipsoid(3, {1.5, 1, 1}, "ellipsoid");
    MeshBuilder two;
    two.add_box({0, 0, 0}, {1, 1, 1}, 0);
    two.add_box({2, 0, 0}, {3, 1, 1}, 0);
    const Shape pair = two.build("two boxes");
    const auto message = [&](const std::vector<const Shape*>& keys, const SmoothBlendOptions& o) {
        try {
            morph_smooth(keys, o);
        } catch (const Error& e) {
            return std::string(e.what());
        }
        return std::string("no error");
    };
    SmoothBlendOptions o;
    EXPECT_NE(message({&a, &pair}, o).find("closed genus-0 surfaces (one per key shape, or one per matched part of two), but key shape 'two boxes'"), std::string::npos)
        << message({&a, &pair}, o);
    EXPECT_NE(message({&a}, o).find("at least two key shapes"), std::string::npos);
    o.key_times = {0.0, 0.7};
    EXPECT_NE(message({&a, &b}, o).find("start at 0 and end at 1"), std::string::npos);
    o.key_times = {0.0, 0.5, 0.51, 1.0};
    EXPECT_NE(message({&a, &b, &a, &b}, o).find("same of 41 layers; raise layers"), std::string::npos);
    o = SmoothBlendOptions();
    o.layers = 2;
    EXPECT_NE(message({&a, &b}, o).find("layers is 2"), std::string::npos);
    o = SmoothBlendOptions();
    o.landmarks = {SmoothLandmark{{0}, {}, kFinestLevel}};
    EXPECT_NE(message({&a, &b}, o).find("landmark 0 has 1 vertices for 2 key shapes"), std::string::npos);
    o.landmarks = {SmoothLandmark{{0, 999}, {}, kFinestLevel}};
    EXPECT_NE(message({&a, &b}, o).find("names vertex 999 of key shape 'ellipsoid'"), std::string::npos);
    o = SmoothBlendOptions();
    o.pulls = {{0, 0, 0.0, Vector3(0, 0, 1), 2}};
    EXPECT_NE(message({&a, &b}, o).find("0 < t < 1"), std::string::npos);
    o = SmoothBlendOptions();
    o.warp.control.assign(256, 0.5);
    EXPECT_NE(message({&a, &b}, o).find("map t = 0 to 0 and t = 1 to 1"), std::string::npos);
    o = SmoothBlendOptions();
    o.sharp_edges = {{{0, 1}}};
    EXPECT_NE(message({&a, &b}, o).find("one per key"), std::string::npos);
    // an open key shape is closed by hole filling first
    MeshBuilder open;
    open.add_box({-1, -1, -1}, {1, 1, 1}, 0, /*open_top=*/true);
    const Shape cup = open.build("open box");
    const SmoothBlendResult r = morph_smooth({&a, &cup}, SmoothBlendOptions());
    EXPECT_EQ(r.report.keys[1].holes, 1);
    EXPECT_LT(distance_from_surface(key(r.sequence, 0), a), 1e-6);  // the first slice on the closed key
}

/// Parts appended to `b` from `shape` (one part label), moved by t.
void add_shape(MeshBuilder& b, const Shape& shape, const Vector3& t, std::int64_t part) {
    const int first = b.vertex_count();
    for (int v = 0; v < shape.vertex_count(); ++v) b.add_vertex(Vector3(shape.vertices.row(v).transpose()) + t);
    for (int f = 0; f < shape.face_count(); ++f) {
        std::vector<int> ids;
        for (int c = shape.face_offsets[f]; c < shape.face_offsets[f + 1]; ++c) ids.push_back(first + shape.face_indices[c]);
        b.add_face(ids, part);
    }
}

TEST(SmoothBlend, TwoShapesOfSeveralPartsBlendTheirMatchedPairsAndKeepTheRest) {
    MeshBuilder s, t;  // a ball and a box side by side; then a longer ball, a taller box and a small extra ball
    add_shape(s, make_ellipsoid(4, {1, 1, 1}), {-2, 0, 0}, 0);
    add_shape(s, make_subdivided_box(3, {-0.8, -0.8, -0.8}, {0.8, 0.8, 0.8}), {2, 0, 0}, 1);
    add_shape(t, make_ellipsoid(3, {1.3, 0.9, 0.9}), {-2, 0, 0}, 0);
    add_shape(t, make_subdivided_box(4, {-0.8, -0.8, -1.1}, {0.8, 0.8, 1.1}), {2, 0, 0}, 1);
    add_shape(t, make_ellipsoid(3, {0.3, 0.3, 0.3}), {0, 0, 2.2}, 2);
    const Shape source = s.build("ball and box"), target = t.build("three parts");
    SmoothBlendOptions options;
    options.size = SizeMode::World;  // world units: the controls and the old blend
    options.alignment.mode = AlignmentMode::World;
    options.weights = {0.0, 0.25, 0.75, 1.0};
    const SmoothBlendResult r = morph_smooth({&source, &target}, options);
    ASSERT_TRUE(r.report.by_parts);
    ASSERT_EQ(r.report.part_pairs.size(), 2u);
    EXPECT_EQ(r.report.target_only, std::vector<int>{2});
    EXPECT_TRUE(r.report.source_only.empty());
    const MorphSequence& q = r.sequence;
    const RowMatrixX3d k0 = key(q, 0), k1 = key(q, 3), quarter = key(q, 1), late = key(q, 2);
    // the end slices on their keys' surfaces (at w = 0 without the target-only ball, collapsed there)
    std::vector<char> target_only(static_cast<std::size_t>(q.vertex_count), 0);
    for (int v = 0; v < q.vertex_count; ++v)
        target_only[static_cast<std::size_t>(v)] = q.vertex_shape[v] == 1 && target.vertices(q.vertex_index[v], 2) > 1.8;
    EXPECT_LT(distance_from_surface(k0, source, Matrix3::Identity(), Vector3::Zero(), Vector3::Zero(), target_only), 1e-6);
    EXPECT_LT(distance_from_surface(k1, target), 1e-6);
    int source_vertices = 0, target_vertices = 0, extra = 0;
    std::vector<int> ball;
    for (int v = 0; v < q.vertex_count; ++v) {
        if (q.vertex_shape[v] == 0) {
            ++source_vertices;
            EXPECT_LT((k0.row(v) - source.vertices.row(q.vertex_index[v])).norm(), 1e-6);
        } else if (q.vertex_shape[v] == 1) {
            ++target_vertices;
            EXPECT_LT((k1.row(v) - target.vertices.row(q.vertex_index[v])).norm(), 1e-6);
            if (target.vertices(q.vertex_index[v], 2) > 1.8) ++extra, ball.push_back(v);  // the extra ball
        }
    }
    EXPECT_EQ(source_vertices, source.vertex_count());
    EXPECT_EQ(target_vertices, target.vertex_count());
    EXPECT_EQ(extra, make_ellipsoid(3, {1, 1, 1}).vertex_count());
    // w = 0.25: collapsed to one point near its centre; w = 0.75: the ball itself, moved rigidly with the
    // box it sits nearest to (by less than the box changes)
    const Eigen::RowVector3d shift = late.row(ball[0]) - target.vertices.row(q.vertex_index[ball[0]]);
    EXPECT_LT(shift.norm(), 0.3);
    for (const int v : ball) {
        EXPECT_LT((quarter.row(v) - quarter.row(ball[0])).norm(), 1e-6);
        EXPECT_LT((late.row(v) - target.vertices.row(q.vertex_index[v]) - shift).norm(), 1e-5);
    }
    EXPECT_LT((quarter.row(ball[0]) - Eigen::RowVector3d(0, 0, 2.2)).norm(), 0.3);
    EXPECT_EQ(q.corner_maps.size(), 2u);
    // three keys of several parts are not supported: one surface per key then
    try {
        morph_smooth({&source, &target, &source}, options);
        ADD_FAILURE() << "no error";
    } catch (const Unsupported& e) {
        EXPECT_NE(std::string(e.what()).find("key shape 'ball and box'"), std::string::npos) << e.what();
    }
}


/// The smooth blend on the source's own mesh (issue 13 item 2): two keys, world placement.
SmoothBlendOptions source_topology(std::vector<double> weights = {0.0, 0.5, 1.0}) {
    SmoothBlendOptions options;
    options.topology = OutputTopology::Source;
    options.weights = std::move(weights);
    options.alignment.mode = AlignmentMode::World;
    return options;
}

TEST(SmoothSourceTopology, KeyZeroIsTheSourceAndTheLastKeyTheTarget) {
    const Shape source = make_ellipsoid(6, {1.0, 0.8, 0.6}, "source");  // quads, too coarse for the bump
    const Shape target = make_ellipsoid(10, {1.0, 0.8, 0.6}, "bumpy target", 0.3);
    const SmoothBlendResult r = blend({&source, &target}, source_topology());
    const MorphSequence& s = r.sequence;
    const int V = source.vertex_count();
    ASSERT_EQ(r.report.correspondences.size(), 1u);
    const int added = r.report.correspondences[0].added_vertices;
    EXPECT_GT(added, 0);
    EXPECT_EQ(s.vertex_count, V + added);  // the source's vertices and the appended ones only
    EXPECT_EQ(r.report.topology, OutputTopology::Source);
    const RowMatrixX3d key0 = key(s, 0), last = key(s, 2);
    for (int v = 0; v < V; ++v) {
        EXPECT_EQ(s.vertex_shape[v], 0);
        EXPECT_EQ(s.vertex_index[v], v);
        for (int k = 0; k < 3; ++k) EXPECT_EQ(static_cast<float>(key0(v, k)), static_cast<float>(source.vertices(v, k)));
    }
    for (int v = V; v < s.vertex_count; ++v) EXPECT_EQ(s.vertex_shape[v], -1);
    // unrefined polygons are the source's own, in order; refined ones have a corner map into their source polygon
    ASSERT_EQ(s.corner_maps.size(), 2u);
    EXPECT_EQ(s.corner_maps[0].face.size(), s.face_indices.size());
    int kept = 0;
    for (std::size_t f = 0; f + 1 < s.face_offsets.size(); ++f) {
        const int g = s.face_index[f], n = s.face_offsets[f + 1] - s.face_offsets[f];
        ASSERT_GE(g, 0);
        if (n != source.face_offsets[g + 1] - source.face_offsets[g]) continue;
        bool same = true;
        for (int c = 0; c < n; ++c) same = same && s.face_indices[s.face_offsets[f] + c] == source.face_indices[source.face_offsets[g] + c];
        kept += same;
    }
    EXPECT_GT(kept, 0);
    const RowMatrixX3i T = output_triangles(s);
    const double diagonal = bounding_box_diagonal(target.vertices);
    EXPECT_LE(r.report.hausdorff, 0.005);
    const double measured = hausdorff_distance(last, T, target.vertices, triangulate(target).triangles) / diagonal;
    EXPECT_LE(measured, 0.0075);  // independent samples, within sampling error
    EXPECT_LE(hausdorff_distance(key0, T, source.vertices, triangulate(source).triangles), 1e-6 * diagonal);
    // without refinement the source mesh alone misses the bump by more
    SmoothBlendOptions plain = source_topology();
    plain.refinement_rounds = 0;
    const SmoothBlendResult p = blend({&source, &target}, plain);
    EXPECT_EQ(p.sequence.vertex_count, V);
    EXPECT_GT(p.report.hausdorff, 2 * r.report.hausdorff);
}

TEST(SmoothSourceTopology, ALandmarkPairsTrajectoryFollowsItsLineConstraint) {
    const Shape a = make_ellipsoid(4, {1, 1, 1}, "sphere");
    const Shape b = make_ellipsoid(5, {1.6, 0.8, 0.7}, "long");
    SmoothBlendOptions options = source_topology({0.0, 0.25, 0.5, 0.75, 1.0});
    options.size = SizeMode::World;
    options.alignment.mode = AlignmentMode::Centres;
    SmoothLandmark landmark;  // the sphere's +y pole becomes the long one's +x tip
    landmark.vertices = {extreme_vertex(a, {0, 1, 0}), extreme_vertex(b, {1, 0, 0})};
    options.landmarks = {landmark};
    options.landmark_samples = 39;
    const SmoothBlendResult with = blend({&a, &b}, options);
    const Vector3 pa = a.vertices.row(landmark.vertices[0]);
    const Vector3 pb = Vector3(b.vertices.row(landmark.vertices[1])) +
                       with.report.keys[0].alignment.source.centre - with.report.keys[1].alignment.target.centre;
    EXPECT_EQ(with.report.landmark_constraints, 39);
    const int v = landmark.vertices[0];  // the source's vertices keep their ids
    EXPECT_LT((key(with.sequence, 4).row(v).transpose() - pb).norm(), 0.02);  // the correspondence keeps the pair
    options.detail_transfer = false;  // the I-mesh alone: its point on the line exactly
    const SmoothBlendResult plain = blend({&a, &b}, options);
    options.landmarks.clear();
    options.detail_transfer = true;
    const SmoothBlendResult without = blend({&a, &b}, options);
    for (const std::size_t k : {1u, 2u, 3u}) {
        const double u = with.sequence.weights[k];
        const Vector3 line = (1 - u) * pa + u * pb;
        const double on = (key(with.sequence, k).row(v).transpose() - line).norm();
        const double exact = (key(plain.sequence, k).row(v).transpose() - line).norm();
        const double off = (key(without.sequence, k).row(v).transpose() - line).norm();
        std::printf("t = %.2f: %.4f from the line (%.4f without detail transfer, %.4f without the landmark)\n", u, on, exact, off);
        EXPECT_LT(exact, 1e-3) << "t = " << u;
        // the key's detail rides on the line in the blended base's frames (the sphere's pole turns onto the tip)
        EXPECT_LT(on, 0.05) << "t = " << u;  // the shape is 2 across
        EXPECT_GT(off, 0.3) << "t = " << u;
    }
}

TEST(SmoothSourceTopology, ChainsAndSurfacesThatAreNotClosedGenusZeroAreRefused) {
    const Shape a = make_ellipsoid(4, {1, 1, 1}, "sphere");
    const Shape b = make_ellipsoid(5, {1.6, 0.8, 0.7}, "long");
    MeshBuilder open;
    open.add_box({-1, -1, -1}, {1, 1, 1}, 0, /*open_top=*/true);
    const Shape cup = open.build("open box");
    try {
        blend({&cup, &b}, source_topology());
        FAIL() << "expected Unsupported";
    } catch (const Unsupported& e) {
        EXPECT_NE(std::string(e.what()).find("closed genus-0"), std::string::npos) << e.what();
        EXPECT_NE(std::string(e.what()).find("open box"), std::string::npos) << e.what();
    }
    EXPECT_THROW(blend({&a, &b, &a}, source_topology()), Unsupported);
    SmoothBlendOptions bad = source_topology();
    bad.refinement_tolerance = 0.0;
    EXPECT_THROW(blend({&a, &b}, bad), InvalidInput);
}

}  // namespace
}  // namespace shapeblend
