#include "smooth/smooth_blend.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <future>
#include <limits>
#include <numbers>
#include <numeric>
#include <set>

#include "analysis/normalization.h"
#include "core/errors.h"
#include "core/geometry.h"
#include "core/spatial.h"
#include "core/timing.h"
#include "morph/vertex_blend.h"
#include "smooth/detail_transfer.h"
#include "smooth/shared_surface.h"
#include "spherical/corner_maps.h"
#include "spherical/part_normalization.h"

namespace shapeblend {
namespace {

/// The angle of an icosahedron's edge seen from its centre: the support radius of a level-0 basis
/// function on the sphere (each 1-to-4 subdivision halves it).
constexpr double kLevelZeroRadius = 1.1071487177940904;

/// One key shape as a closed triangle mesh.
struct KeyMesh {
    Triangulation triangulation;
    std::vector<int> shape_vertex;   ///< local vertex → the shape's vertex (referenced vertices only)
    RowMatrixX3d normalized;         ///< local vertices in the common normalized space (alignment applied)
    RowMatrixX3i triangles;          ///< local ids, triangulation order
    SurfaceMoments moments;
    SphericalPart part;              ///< closed (holes filled), on the sphere
    RowMatrixX3d output;             ///< closed mesh's vertices in output (world) coordinates
    std::vector<int> first;          ///< first_triangles of the triangulation
};

KeyMesh key_mesh(const Shape& shape) {
    KeyMesh k;
    k.triangulation = triangulate(shape);
    const RowMatrixX3i& T = k.triangulation.triangles;
    std::vector<int> local(static_cast<std::size_t>(shape.vertex_count()), -1);
    for (Eigen::Index t = 0; t < T.rows(); ++t)
        for (int c = 0; c < 3; ++c) local[T(t, c)] = 0;
    for (int v = 0; v < shape.vertex_count(); ++v)
        if (local[v] == 0) local[v] = static_cast<int>(k.shape_vertex.size()), k.shape_vertex.push_back(v);
    k.triangles.resize(T.rows(), 3);
    for (Eigen::Index t = 0; t < T.rows(); ++t)
        for (int c = 0; c < 3; ++c) k.triangles(t, c) = local[T(t, c)];
    k.first = first_triangles(k.triangulation, shape.face_count());
    return k;
}

/// Where a direction lies on the shared sphere: a triangle and the gnomonic weights of its corners.
class SphereLocator {
public:
    explicit SphereLocator(const SharedSurface& s)
        : s_(s), points_(s.sphere), triangles_of_(static_cast<std::size_t>(s.sphere.rows())) {
        for (Eigen::Index t = 0; t < s.triangles.rows(); ++t)
            for (int k = 0; k < 3; ++k) triangles_of_[s.triangles(t, k)].push_back(static_cast<int>(t));
    }
    /// The point's basis weights: (vertices, weights) of its triangle's corners.
    void point(const Vector3& d, std::vector<int>& vertices, std::vector<double>& weights) const {
        const int near = points_.nearest(d).index;
        int best = -1;
        Vector3 best_w;
        double best_min = -std::numeric_limits<double>::infinity();
        const auto test = [&](int t) {
            Matrix3 A;
            for (int k = 0; k < 3; ++k) A.col(k) = s_.sphere.row(s_.triangles(t, k)).transpose();
            Vector3 w = A.partialPivLu().solve(d);
            if (!(w.sum() > 0)) return;
            w /= w.sum();
            if (w.minCoeff() > best_min) best_min = w.minCoeff(), best = t, best_w = w;
        };
        for (const int t : triangles_of_[near]) test(t);
        if (best_min < -1e-9)  // not in the nearest vertex's ring (a long sliver): every triangle
            for (Eigen::Index t = 0; t < s_.triangles.rows(); ++t) test(static_cast<int>(t));
        best_w = best_w.cwiseMax(0.0);
        best_w /= best_w.sum();
        vertices.clear(), weights.clear();
        for (int k = 0; k < 3; ++k)
            if (best_w[k] > 0) vertices.push_back(s_.triangles(best, k)), weights.push_back(best_w[k]);
    }
    /// The force basis of a level at d: none (the point's own) at the finest level, else the
    /// kernel (1 − (θ/r)²)² of radius r = kLevelZeroRadius · 2^-level over the vertices within it.
    void kernel(const Vector3& d, int level, std::vector<int>& vertices, std::vector<double>& weights) const {
        vertices.clear(), weights.clear();
        if (level < 0) return;
        const double r = kLevelZeroRadius * std::ldexp(1.0, -level);
        std::vector<int> near;
        points_.within(d, 2.0 * std::sin(0.5 * std::min(r, std::numbers::pi)), near);
        for (const int v : near) {
            const double theta = std::acos(std::clamp(d.dot(s_.sphere.row(v).transpose()), -1.0, 1.0)) / r;
            if (theta < 1.0) vertices.push_back(v), weights.push_back((1 - theta * theta) * (1 - theta * theta));
        }
    }

private:
    const SharedSurface& s_;
    PointIndex points_;
    std::vector<std::vector<int>> triangles_of_;
};

Vector3 slerp(const Vector3& a, const Vector3& b, double u) {
    const double angle = std::acos(std::clamp(a.dot(b), -1.0, 1.0));
    if (angle < 1e-9) return a;
    return ((std::sin((1 - u) * angle) * a + std::sin(u * angle) * b) / std::sin(angle)).normalized();
}

void check_options(const std::vector<const Shape*>& keys, const SmoothBlendOptions& o) {
    const std::size_t n = keys.size();
    if (n < 2) throw InvalidInput("the smooth blend needs at least two key shapes, got " + std::to_string(n));
    for (std::size_t k = 0; k < n; ++k)
        if (!keys[k]) throw InvalidInput("key shape " + std::to_string(k) + " is missing");
    check_weights(o.weights);
    if (!o.key_times.empty() && o.key_times.size() != n)
        throw InvalidInput("key_times has " + std::to_string(o.key_times.size()) + " values for " + std::to_string(n) +
                           " key shapes; give one per key (0 first, 1 last) or none");
    if (!o.sharp_edges.empty() && o.sharp_edges.size() != n)
        throw InvalidInput("sharp_edges has " + std::to_string(o.sharp_edges.size()) + " lists for " + std::to_string(n) +
                           " key shapes; give one per key (empty lists allowed) or none");
    for (std::size_t k = 0; k < o.sharp_edges.size(); ++k)
        for (const auto& e : o.sharp_edges[k])
            for (const int v : e)
                if (v < 0 || v >= keys[k]->vertex_count())
                    throw InvalidInput("a sharp edge of key shape '" + keys[k]->name + "' names vertex " + std::to_string(v) +
                                       ", but it has " + std::to_string(keys[k]->vertex_count()) + " vertices");
    for (std::size_t i = 0; i < o.landmarks.size(); ++i) {
        const SmoothLandmark& l = o.landmarks[i];
        if (l.vertices.size() != n)
            throw InvalidInput("landmark " + std::to_string(i) + " has " + std::to_string(l.vertices.size()) +
                               " vertices for " + std::to_string(n) + " key shapes; give one per key (-1 where a key lacks it)");
        if (!l.bulge.empty() && l.bulge.size() != n - 1)
            throw InvalidInput("landmark " + std::to_string(i) + " has " + std::to_string(l.bulge.size()) +
                               " bulges; give none or one per pair of consecutive keys (" + std::to_string(n - 1) + ")");
        for (std::size_t k = 0; k < n; ++k)
            if (l.vertices[k] < -1 || l.vertices[k] >= keys[k]->vertex_count())
                throw InvalidInput("landmark " + std::to_string(i) + " names vertex " + std::to_string(l.vertices[k]) +
                                   " of key shape '" + keys[k]->name + "', which has " +
                                   std::to_string(keys[k]->vertex_count()) + " vertices");
        if (l.level < kFinestLevel || l.level > 16)
            throw InvalidInput("landmark " + std::to_string(i) + " has level " + std::to_string(l.level) +
                               "; levels are 0 (global) to 16, or -1 (the finest)");
    }
    for (std::size_t i = 0; i < o.pulls.size(); ++i) {
        const SmoothPull& p = o.pulls[i];
        if (p.key < 0 || p.key >= static_cast<int>(n) || p.vertex < 0 || p.vertex >= keys[p.key]->vertex_count())
            throw InvalidInput("pull " + std::to_string(i) + " names vertex " + std::to_string(p.vertex) + " of key " +
                               std::to_string(p.key) + ", which does not exist");
        if (!(p.t > 0.0 && p.t < 1.0) || !p.offset.allFinite())
            throw InvalidInput("pull " + std::to_string(i) + " needs 0 < t < 1 and a finite offset");
        if (p.level < kFinestLevel || p.level > 16)
            throw InvalidInput("pull " + std::to_string(i) + " has level " + std::to_string(p.level) +
                               "; levels are 0 (global) to 16, or -1 (the finest)");
    }
    check_interpolator_options(o.interpolation);
    if (o.landmark_samples < 1)
        throw InvalidInput("landmark_samples must be at least 1, got " + std::to_string(o.landmark_samples));
    check_warp(o.warp);
}

}  // namespace

SmoothBlendResult morph_smooth(const std::vector<const Shape*>& keys, const SmoothBlendOptions& options,
                               const Progress& progress) {
    const auto start = Clock::now();
    check_options(keys, options);
    const int n = static_cast<int>(keys.size());
    SmoothBlendResult result;
    SmoothBlendReport& report = result.report;
    report.key_times = options.key_times;
    if (report.key_times.empty())
        for (int k = 0; k < n; ++k) report.key_times.push_back(static_cast<double>(k) / (n - 1));
    const Layers layers = make_layers(report.key_times, options.layers);
    report.layer_times = layers.t;
    report.keys.resize(static_cast<std::size_t>(n));

    // Placement against key 0 (seed 000 §3), each key as a closed triangle mesh.
    progress.report(0.0, "preprocess");
    auto t0 = Clock::now();
    std::vector<KeyMesh> mesh(static_cast<std::size_t>(n));
    std::vector<ShapeFrame> frames(static_cast<std::size_t>(n));
    for (int k = 0; k < n; ++k) {
        mesh[k] = key_mesh(*keys[k]);
        frames[k] = shape_frame(*keys[k], mesh[k].triangulation);
        if (k > 0)
            report.keys[k].alignment = align_pair(*keys[0], mesh[0].triangulation, frames[0], *keys[k], mesh[k].triangulation,
                                                  frames[k], options.alignment);
    }
    report.keys[0].alignment.source = report.keys[1].alignment.source;
    report.keys[0].alignment.target = report.keys[1].alignment.source;
    report.keys[0].alignment.candidate = "identity";
    std::vector<int> every;
    for (int k = 0; k < n; ++k) {
        KeyMesh& m = mesh[k];
        const Placement& placement = report.keys[k].alignment.target;
        m.normalized.resize(static_cast<Eigen::Index>(m.shape_vertex.size()), 3);
        for (std::size_t v = 0; v < m.shape_vertex.size(); ++v)
            m.normalized.row(static_cast<Eigen::Index>(v)) =
                (placement.rotation * (keys[k]->vertices.row(m.shape_vertex[v]).transpose() - placement.centre) /
                 placement.scale).transpose();
        every.resize(static_cast<std::size_t>(m.triangles.rows()));
        std::iota(every.begin(), every.end(), 0);
        m.moments = surface_moments(m.normalized, m.triangles, every);
    }
    report.ms_preprocess = ms_since(t0);

    // Seed 000 §5.2.1 frames against key 0, §5.2.2 embeddings, spheres turned onto each other.
    t0 = Clock::now();
    const EmbeddingOptions embedding{options.fill_holes, options.hole_filling, options.parameterization};
    std::vector<int> same_as(static_cast<std::size_t>(n), -1);  // a chain back to a shape: that shape's data
    for (int k = 1; k < n; ++k)
        for (int j = 0; j < k && same_as[k] < 0; ++j)
            if (keys[j] == keys[k]) same_as[k] = j;
    for (int k = 0; k < n; ++k) {
        progress.report(0.05 + 0.45 * k / n, "parameterize key shapes");
        const auto tk = Clock::now();
        if (same_as[k] >= 0) {  // (aligning a shape to itself is the identity, so key 0's data serve too)
            mesh[k] = mesh[same_as[k]];
            report.keys[k] = report.keys[same_as[k]];
            continue;
        }
        const PartPairNormalization pair = normalize_part_pair(mesh[0].normalized, mesh[0].moments, mesh[k == 0 ? 1 : k].normalized,
                                                               mesh[k == 0 ? 1 : k].moments, options.alignment.max_rotation);
        try {
            mesh[k].part = embed_part(mesh[k].normalized, mesh[k].triangles, k == 0 ? pair.original : pair.reference,
                                      mesh[k].moments.centroid, embedding, "key shape '" + keys[k]->name + "'");
        } catch (const Unsupported& e) {
            throw Unsupported(std::string("the smooth blend needs one closed genus-0 surface per key shape, but ") + e.what() +
                              ". Close or repair the mesh, or use the spherical blend, which takes one part pair at a time");
        }
        SmoothKeyReport& r = report.keys[k];
        const SphericalPart& part = mesh[k].part;
        r.vertices = static_cast<int>(mesh[k].shape_vertex.size());
        r.triangles = static_cast<int>(mesh[k].triangles.rows());
        r.holes = part.mesh.holes;
        r.inverted = part.embedding.inverted_triangles;
        r.paper_method = part.embedding.paper_method;
        // output coordinates: key 0 and keys kept in the world where they stand, others moved onto key 0's centre
        const Placement& placement = r.alignment.target;
        const bool world = k == 0 || options.alignment.mode == AlignmentMode::World;
        const Vector3 centre = world ? placement.centre : report.keys[0].alignment.source.centre;
        const Matrix3 back = world ? Matrix3(placement.rotation.transpose()) : Matrix3::Identity();
        KeyMesh& m = mesh[k];
        m.output = ((part.mesh.vertices * (placement.scale * back.transpose())).rowwise() + centre.transpose());
        if (world)
            for (std::size_t v = 0; v < m.shape_vertex.size(); ++v)
                m.output.row(static_cast<Eigen::Index>(v)) = keys[k]->vertices.row(m.shape_vertex[v]);
        r.ms_parameterize = ms_since(tk);
    }
    for (int k = 1; k < n && options.align_landmarks; ++k) {  // Procrustes of the landmarks onto the previous keys'
        if (same_as[k] >= 0) continue;  // located as the shape it repeats
        Matrix3 H = Matrix3::Zero();
        int pairs = 0;
        for (const SmoothLandmark& l : options.landmarks) {
            if (l.vertices[k] < 0) continue;
            int j = k - 1;
            while (j >= 0 && l.vertices[j] < 0) --j;
            if (j < 0) continue;
            const auto sphere_of = [&](int key) {
                const int local = static_cast<int>(std::lower_bound(mesh[key].shape_vertex.begin(), mesh[key].shape_vertex.end(),
                                                                    l.vertices[key]) - mesh[key].shape_vertex.begin());
                return Vector3(mesh[key].part.sphere.row(local).transpose());
            };
            H += sphere_of(j) * sphere_of(k).transpose(), ++pairs;
        }
        if (pairs == 0) continue;
        const Matrix3 R = procrustes_rotation(H + 1e-3 * pairs * Matrix3::Identity());  // the smallest turn that does it
        mesh[k].part.sphere = mesh[k].part.sphere * R.transpose();
        report.keys[k].landmark_rotation_degrees =
            std::acos(std::clamp(0.5 * (R.trace() - 1.0), -1.0, 1.0)) * 180.0 / std::numbers::pi;
    }
    for (const SmoothLandmark& l : options.landmarks)
        for (int k = 0; k < n; ++k)
            if (l.vertices[k] >= 0 && !std::binary_search(mesh[k].shape_vertex.begin(), mesh[k].shape_vertex.end(), l.vertices[k]))
                throw InvalidInput("a landmark names vertex " + std::to_string(l.vertices[k]) + " of key shape '" +
                                   keys[k]->name + "', which no face uses");
    report.ms_parameterize = ms_since(t0);

    // The shared surface (the TS-meshes' role, §2.2) and every key's positions on it.
    progress.report(0.5, "overlay key shapes");
    std::vector<KeySphere> spheres;
    for (int k = 0; k < n; ++k) spheres.push_back({&mesh[k].part.sphere, &mesh[k].part.mesh.triangles, same_as[k]});
    const SharedSurface surface = share_surface(spheres, options.overlay);
    report.ms_overlay = surface.overlay_ms;
    const int V = static_cast<int>(surface.sphere.rows());
    report.shared_vertices = V;
    report.shared_triangles = static_cast<int>(surface.triangles.rows());
    report.crossings = surface.crossings;
    report.shared_inverted = surface.inverted_triangles;
    report.overlay_rotated = surface.rotated;
    std::vector<RowMatrixX3d> P(static_cast<std::size_t>(n));
    for (int k = 0; k < n; ++k) P[k] = surface.positions_on(k, mesh[k].output, mesh[k].part.mesh.triangles);
    std::vector<std::vector<int>> shared_of(static_cast<std::size_t>(n));  // [key][closed-mesh vertex] → shared vertex
    for (int k = 0; k < n; ++k) shared_of[k].assign(static_cast<std::size_t>(mesh[k].part.mesh.vertices.rows()), -1);
    for (int v = 0; v < V; ++v)
        if (surface.origin_key[v] >= 0) shared_of[surface.origin_key[v]][surface.origin_vertex[v]] = v;
    const auto shared_vertex = [&](int key, int shape_vertex) {
        const std::vector<int>& ids = mesh[key].shape_vertex;
        return shared_of[key][static_cast<std::size_t>(std::lower_bound(ids.begin(), ids.end(), shape_vertex) - ids.begin())];
    };

    // §2.4.2: shared edges lying on a key's sharp edge.
    std::vector<std::array<int, 2>> sharp;
    if (!options.sharp_edges.empty()) {
        std::vector<std::set<std::pair<int, int>>> key_sharp(static_cast<std::size_t>(n));
        for (int k = 0; k < n; ++k)
            for (const auto& e : options.sharp_edges[k]) {
                const auto& ids = mesh[k].shape_vertex;
                if (!std::binary_search(ids.begin(), ids.end(), e[0]) || !std::binary_search(ids.begin(), ids.end(), e[1])) continue;
                const int a = static_cast<int>(std::lower_bound(ids.begin(), ids.end(), e[0]) - ids.begin());
                const int b = static_cast<int>(std::lower_bound(ids.begin(), ids.end(), e[1]) - ids.begin());
                key_sharp[k].insert({std::min(a, b), std::max(a, b)});
            }
        std::set<std::pair<int, int>> seen;
        for (Eigen::Index t = 0; t < surface.triangles.rows(); ++t)
            for (int c = 0; c < 3; ++c) {
                const int u = surface.triangles(t, c), w = surface.triangles(t, (c + 1) % 3);
                if (!seen.insert({std::min(u, w), std::max(u, w)}).second) continue;
                for (int k = 0; k < n; ++k) {
                    if (key_sharp[k].empty()) continue;
                    std::set<int> support;  // the key vertices carrying u and w
                    for (const int x : {u, w}) {
                        const OverlayLocation& at = surface.located[k][x];
                        for (int a = 0; a < 3; ++a)
                            if (at.bary[a] != 0.0) support.insert(mesh[k].part.mesh.triangles(at.triangle, a));
                    }
                    if (support.size() == 2 && key_sharp[k].count({*support.begin(), *support.rbegin()})) {
                        sharp.push_back({u, w});
                        break;
                    }
                }
            }
    }
    report.sharp_edges = static_cast<int>(sharp.size());
    const SparseMatrix U = umbrella_operator(V, surface.triangles, sharp);

    // Beyond the paper: smooth bases for the I-mesh, details to add back.
    progress.report(0.6, "detail transfer");
    t0 = Clock::now();
    const SurfaceFrames surface_frames(surface.triangles, V);
    std::vector<RowMatrixX3d> bases = P, details;
    const double mu = options.detail_smoothing >= 0.0
                          ? options.detail_smoothing
                          : 2.0 * options.interpolation.surface_smoothness / std::pow(std::numbers::pi, 4);
    report.detail_smoothing = mu;
    if (options.detail_transfer) {
        details.resize(static_cast<std::size_t>(n));
        const auto split = [&](int k) {
            bases[k] = smooth_base(U, P[k], mu, options.interpolation);
            details[k] = detail_coefficients(surface_frames, P[k], bases[k]);
        };
        auto odd = std::async(std::launch::async, [&] {  // the keys are independent: every other one on a second thread
            for (int k = 1; k < n; k += 2) split(k);
        });
        for (int k = 0; k < n; k += 2) split(k);
        odd.get();
    }
    report.ms_detail = ms_since(t0);

    // §2.4.1/§2.4.3 controls as layer constraints.
    std::vector<LayerConstraint> constraints;
    if (!options.landmarks.empty() || !options.pulls.empty()) {
        const SphereLocator locator(surface);
        for (const SmoothLandmark& l : options.landmarks)
            for (int k = 0; k + 1 < n; ++k) {
                if (l.vertices[k] < 0 || l.vertices[k + 1] < 0) continue;
                const int a = shared_vertex(k, l.vertices[k]), b = shared_vertex(k + 1, l.vertices[k + 1]);
                const Vector3 sa = surface.sphere.row(a), sb = surface.sphere.row(b);
                const Vector3 pa = P[k].row(a), pb = P[k + 1].row(b);
                const Vector3 bulge = l.bulge.empty() ? Vector3::Zero() : l.bulge[k];
                const int first = layers.key_layer[k], last = layers.key_layer[k + 1], inside = last - first - 1;
                const int samples = std::min(options.landmark_samples, inside);
                for (int s = 1; s <= samples; ++s) {
                    const int layer = first + static_cast<int>(std::lround(static_cast<double>(s) * (inside + 1) / (samples + 1)));
                    const double u = (layers.t[layer] - layers.t[first]) / (layers.t[last] - layers.t[first]);
                    const Vector3 d = slerp(sa, sb, u);
                    LayerConstraint c;
                    c.layer = layer;
                    locator.point(d, c.vertices, c.weights);
                    locator.kernel(d, l.level, c.force_vertices, c.force_weights);
                    c.target = (1 - u) * pa + u * pb + 4 * u * (1 - u) * bulge;  // eq. 6's L(t)
                    if (options.detail_transfer)  // the base carries the line; the point's detail rides on it
                        for (std::size_t e = 0; e < c.vertices.size(); ++e) {
                            const int v = c.vertices[e];
                            c.target -= c.weights[e] * ((1 - u) * (P[k].row(v) - bases[k].row(v)) +
                                                        u * (P[k + 1].row(v) - bases[k + 1].row(v))).transpose();
                        }
                    constraints.push_back(std::move(c));
                    ++report.landmark_constraints;
                }
            }
        for (const SmoothPull& p : options.pulls) {
            const int layer = static_cast<int>(std::upper_bound(layers.t.begin(), layers.t.end(), p.t) - layers.t.begin());
            const int nearest = layer > 0 && p.t - layers.t[layer - 1] < layers.t[layer] - p.t ? layer - 1 : layer;
            if (std::find(layers.key_layer.begin(), layers.key_layer.end(), nearest) != layers.key_layer.end())
                throw InvalidInput("a pull at t = " + std::to_string(p.t) + " falls on a key shape's layer; pull between the keys");
            LayerConstraint c;
            c.layer = nearest;
            const int v = shared_vertex(p.key, p.vertex);
            c.vertices = {v}, c.weights = {1.0};
            locator.kernel(surface.sphere.row(v).transpose(), p.level, c.force_vertices, c.force_weights);
            c.target = p.offset, c.displacement = true;
            constraints.push_back(std::move(c));
            ++report.pull_constraints;
        }
    }

    // §2.3: the I-mesh (and the details' own interpolation along t, without surface smoothing).
    progress.report(0.65, "solve the I-mesh");
    t0 = Clock::now();
    const IMesh imesh = solve_imesh(U, layers, bases, constraints, options.interpolation, &report.interpolation);
    IMesh detail_mesh;
    if (options.detail_transfer) {
        InterpolatorOptions along_t = options.interpolation;
        along_t.surface_smoothness = 0.0;
        detail_mesh = solve_imesh(U, layers, details, {}, along_t);
    }
    report.ms_solve = ms_since(t0);

    // §2.4.4 warp argument: each vertex's mean position over the blend, in the I-mesh's tight box.
    RowMatrixX3d& normalized = result.warp_coordinates;
    normalized = RowMatrixX3d::Zero(V, 3);
    if (!options.warp.control.empty()) {
        Eigen::RowVector3d lo = imesh.X[0].colwise().minCoeff(), hi = imesh.X[0].colwise().maxCoeff();
        for (const RowMatrixX3d& X : imesh.X) {
            normalized += X / static_cast<double>(imesh.X.size());
            lo = lo.cwiseMin(X.colwise().minCoeff()), hi = hi.cwiseMax(X.colwise().maxCoeff());
        }
        const Eigen::RowVector3d extent = (hi - lo).cwiseMax(1e-300);
        normalized = (normalized.rowwise() - lo).array().rowwise() / extent.array();
    }

    // §2.2 step 4: the slices.
    progress.report(0.8, "write keys");
    t0 = Clock::now();
    MorphSequence& sequence = result.sequence;
    sequence.weights = options.weights;
    sequence.vertex_count = V;
    sequence.keys.resize(options.weights.size() * 3 * static_cast<std::size_t>(V));
    RowMatrixX3d base, detail, X;
    const auto evaluate = [&](const std::vector<double>& at, RowMatrixX3d& out) {
        slice(imesh, at, base);
        if (!options.detail_transfer) return void(out = base);
        slice(detail_mesh, at, detail);
        add_detail(surface_frames, base, detail, out);
    };
    for (std::size_t w = 0; w < options.weights.size(); ++w) {
        const double T = options.weights[w];
        const std::vector<double> at = vertex_progress(options.warp, normalized, T);
        const auto key = std::find(report.key_times.begin(), report.key_times.end(), T);
        if (options.warp.control.empty() && key != report.key_times.end()) X = P[key - report.key_times.begin()];
        else evaluate(at, X);
        Eigen::Map<RowMatrixX3f>(sequence.keys.data() + 3 * static_cast<std::size_t>(V) * w, V, 3) = X.cast<float>();
        result.progress.emplace_back(at.begin(), at.end());
        progress.report(0.8 + 0.15 * static_cast<double>(w + 1) / static_cast<double>(options.weights.size()), "write keys");
    }
    for (int k = 0; k < n; ++k) {  // how well the I-mesh's own slices reproduce the keys (no shortcut)
        evaluate(std::vector<double>(static_cast<std::size_t>(V), report.key_times[k]), X);
        report.max_key_error = std::max(report.max_key_error, (X - P[k]).rowwise().norm().maxCoeff());
    }

    // The shared topology, with each vertex's and face's origin and every key's corner map.
    sequence.face_indices.assign(surface.triangles.data(), surface.triangles.data() + surface.triangles.size());
    sequence.face_offsets.resize(static_cast<std::size_t>(surface.triangles.rows()) + 1);
    for (std::size_t f = 0; f < sequence.face_offsets.size(); ++f) sequence.face_offsets[f] = static_cast<int>(3 * f);
    sequence.vertex_shape.resize(static_cast<std::size_t>(V)), sequence.vertex_index.resize(static_cast<std::size_t>(V));
    for (int v = 0; v < V; ++v) {
        const int k = surface.origin_key[v], local = surface.origin_vertex[v];
        const bool real = k >= 0 && local < static_cast<int>(mesh[k].shape_vertex.size());
        sequence.vertex_shape[v] = real ? k : -1;
        sequence.vertex_index[v] = real ? mesh[k].shape_vertex[local] : -1;
    }
    sequence.face_shape.assign(static_cast<std::size_t>(surface.triangles.rows()), 0);
    sequence.face_index.resize(static_cast<std::size_t>(surface.triangles.rows()));
    for (std::size_t f = 0; f < sequence.face_index.size(); ++f) {
        const int t = surface.containing[0][f];
        sequence.face_index[f] = t < mesh[0].part.mesh.input_triangles ? mesh[0].triangulation.face[static_cast<std::size_t>(t)] : -1;
    }
    sequence.corner_maps.resize(static_cast<std::size_t>(n));
    for (int k = 0; k < n; ++k) {
        std::vector<int> identity(static_cast<std::size_t>(mesh[k].part.mesh.input_triangles));
        std::iota(identity.begin(), identity.end(), 0);
        append_corners(sequence.corner_maps[k], surface.triangles, surface.located[k], surface.containing[k],
                       mesh[k].part.mesh.triangles, mesh[k].part.mesh.input_triangles, identity, mesh[k].triangulation,
                       mesh[k].first);
    }
    report.ms_keys = ms_since(t0);
    report.ms_total = ms_since(start);
    progress.report(1.0, "done");
    return result;
}

}  // namespace shapeblend
