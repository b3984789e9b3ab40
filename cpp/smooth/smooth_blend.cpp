#include "smooth/smooth_blend.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <future>
#include <limits>
#include <numbers>
#include <numeric>
#include <optional>
#include <set>
#include <string>

#include "analysis/normalization.h"
#include "core/errors.h"
#include "core/geometry.h"
#include "core/spatial.h"
#include "core/timing.h"
#include "morph/pair_preparation.h"
#include "morph/vertex_blend.h"
#include "smooth/detail_transfer.h"
#include "smooth/shared_surface.h"
#include "spherical/corner_maps.h"
#include "spherical/part_normalization.h"
#include "spherical/source_topology.h"
#include "quality/morph_quality.h"

namespace shapeblend {
namespace {

/// The angle of an icosahedron's edge seen from its centre: the support radius of a level-0 basis
/// function on the sphere (each 1-to-4 subdivision halves it).
constexpr double kLevelZeroRadius = 1.1071487177940904;

/// A shape's triangulation, shared by the key meshes made of it.
struct ShapeMesh {
    Triangulation triangulation;
    std::vector<int> first;          ///< first_triangles of it
};

/// One key shape, or one part of it, as a closed triangle mesh.
struct KeyMesh {
    const ShapeMesh* shape = nullptr;
    std::string who;                 ///< for messages: "key shape 'a'" or "part 3 of key shape 'a'"
    std::vector<int> shape_vertex;   ///< local vertex → the shape's vertex (ascending)
    std::vector<int> shape_triangle; ///< local triangle → the shape's triangulation
    RowMatrixX3d normalized;         ///< local vertices in the common normalized space (alignment applied)
    RowMatrixX3i triangles;          ///< local ids
    SurfaceMoments moments;
    SphericalPart part;              ///< closed (holes filled), on the sphere
    RowMatrixX3d output;             ///< closed mesh's vertices in output (world) coordinates

    int local(int shape_vertex_id) const {  ///< −1 when the mesh does not use that vertex
        const auto it = std::lower_bound(shape_vertex.begin(), shape_vertex.end(), shape_vertex_id);
        return it != shape_vertex.end() && *it == shape_vertex_id ? static_cast<int>(it - shape_vertex.begin()) : -1;
    }
};

/// The triangles `triangles` (rows of the shape's triangulation) as a mesh of their own, its
/// vertices taken from `normalized` (#shape vertices × 3).
KeyMesh key_mesh(const ShapeMesh& shape, const std::vector<int>& triangles, const RowMatrixX3d& normalized) {
    KeyMesh k;
    k.shape = &shape;
    k.shape_triangle = triangles;
    const RowMatrixX3i& T = shape.triangulation.triangles;
    std::vector<int> ids;
    for (const int t : triangles)
        for (int c = 0; c < 3; ++c) ids.push_back(T(t, c));
    std::sort(ids.begin(), ids.end());
    ids.erase(std::unique(ids.begin(), ids.end()), ids.end());
    k.shape_vertex = std::move(ids);
    k.normalized.resize(static_cast<Eigen::Index>(k.shape_vertex.size()), 3);
    for (std::size_t v = 0; v < k.shape_vertex.size(); ++v)
        k.normalized.row(static_cast<Eigen::Index>(v)) = normalized.row(k.shape_vertex[v]);
    k.triangles.resize(static_cast<Eigen::Index>(triangles.size()), 3);
    for (std::size_t t = 0; t < triangles.size(); ++t)
        for (int c = 0; c < 3; ++c) k.triangles(static_cast<Eigen::Index>(t), c) = k.local(T(triangles[t], c));
    std::vector<int> every(triangles.size());
    std::iota(every.begin(), every.end(), 0);
    k.moments = surface_moments(k.normalized, k.triangles, every);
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
        Vector3 best_w = Vector3::Zero();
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
        vertices.clear(), weights.clear();
        if (best < 0) return;  // no triangle faces d (a degenerate shared sphere): no basis
        best_w = best_w.cwiseMax(0.0);
        best_w /= best_w.sum();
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
    if (o.topology == OutputTopology::Source) {
        if (n != 2)
            throw Unsupported("the smooth blend's source topology takes two key shapes (got " + std::to_string(n) +
                              "); blend a chain with topology 'combined'");
        check_refinement_options(o.refinement_tolerance, o.refinement_growth, o.refinement_rounds);
    }
}

/// One interpolated surface: the whole key shapes, or one matched part pair (n = 2).
struct Block {
    std::vector<KeyMesh> mesh;       ///< per key
    std::vector<int> same_as;        ///< per key: an earlier key with the same mesh, or −1
    SharedSurface surface;
    std::vector<RowMatrixX3d> P;     ///< per key: the shared vertices on it (the key's normalized form, KeyFrame)
    std::vector<RowMatrixX3d> placed;  ///< per key: the same in output coordinates, placed (the key slices)
    std::optional<SurfaceFrames> frames;
    IMesh imesh, detail_mesh;
    int first = 0;                   ///< its first output vertex
    /// Source topology (two keys): the cross-parameterization of key 0 with key 1, key 0's mesh refined to carry
    /// key 1, and per key-1 vertex the shared vertex nearest its preimage (what landmarks, pulls and sharp edges of
    /// key 1 name on the shared surface).
    bool on_source = false;
    SourceTopologyPair carried;
    RefinedPart refined;
    std::vector<int> preimage_vertex;
};

/// §5.2.1 frames against key 0, §5.2.2 embeddings in them, output coordinates (key 0 and keys kept in
/// the world where they stand, others moved onto key 0's centre with their own size), the spheres
/// turned to bring landmarks together.
void embed_block(Block& block, const std::vector<const Shape*>& keys, const SmoothBlendOptions& options,
                 SmoothBlendReport& report) {
    const int n = static_cast<int>(block.mesh.size());
    const EmbeddingOptions embedding{options.fill_holes, options.hole_filling, options.parameterization};
    std::vector<KeyMesh>& mesh = block.mesh;
    for (int k = 0; k < n; ++k) {
        const auto tk = Clock::now();
        if (block.same_as[k] >= 0) {  // (aligning a shape to itself is the identity, so key 0's data serve too)
            mesh[k] = mesh[block.same_as[k]];
            continue;
        }
        const int other = k == 0 ? 1 : k;
        const PartPairNormalization pair = normalize_part_pair(mesh[0].normalized, mesh[0].moments, mesh[other].normalized,
                                                               mesh[other].moments, options.alignment.max_rotation);
        if (block.on_source && k > 0) {  // carried by the cross-parameterization: no sphere of its own
            mesh[k].part.mesh = {mesh[k].normalized, mesh[k].triangles, static_cast<int>(mesh[k].normalized.rows()),
                                 static_cast<int>(mesh[k].triangles.rows()), 0};
        } else try {
            mesh[k].part = embed_part(mesh[k].normalized, mesh[k].triangles, k == 0 ? pair.original : pair.reference,
                                      mesh[k].moments.centroid, embedding, mesh[k].who);
        } catch (const Unsupported& e) {
            throw Unsupported(std::string("the smooth blend needs closed genus-0 surfaces (one per key shape, or one per "
                                          "matched part of two), but ") + e.what() +
                              ". Close or repair the mesh, or give it parts that are");
        }
        SmoothKeyReport& r = report.keys[k];
        const SphericalPart& part = mesh[k].part;
        r.triangles += static_cast<int>(mesh[k].triangles.rows());
        r.holes += part.mesh.holes;
        r.inverted += part.embedding.inverted_triangles;
        r.paper_method = r.paper_method || part.embedding.paper_method;
        const Placement& placement = r.alignment.target;
        const bool world = k == 0 || options.alignment.mode == AlignmentMode::World;
        const Vector3 centre = world ? placement.centre : report.keys[0].alignment.source.centre;
        const Matrix3 back = world ? Matrix3(placement.rotation.transpose()) : Matrix3::Identity();
        KeyMesh& m = mesh[k];
        m.output = ((part.mesh.vertices * (placement.scale * back.transpose())).rowwise() + centre.transpose());
        if (world)
            for (std::size_t v = 0; v < m.shape_vertex.size(); ++v)
                m.output.row(static_cast<Eigen::Index>(v)) = keys[k]->vertices.row(m.shape_vertex[v]);
        r.ms_parameterize += ms_since(tk);
    }
    for (int k = 1; k < n && options.align_landmarks && !block.on_source; ++k) {  // Procrustes of the landmarks onto the previous keys'
        if (block.same_as[k] >= 0) continue;  // located as the shape it repeats
        Matrix3 H = Matrix3::Zero();
        int pairs = 0;
        for (const SmoothLandmark& l : options.landmarks) {
            const int mine = l.vertices[k] < 0 ? -1 : mesh[k].local(l.vertices[k]);
            if (mine < 0) continue;
            int j = k - 1;
            while (j >= 0 && (l.vertices[j] < 0 || mesh[j].local(l.vertices[j]) < 0)) --j;
            if (j < 0) continue;
            H += Vector3(mesh[j].part.sphere.row(mesh[j].local(l.vertices[j])).transpose()) *
                 mesh[k].part.sphere.row(mine), ++pairs;
        }
        if (pairs == 0) continue;
        const Matrix3 R = procrustes_rotation(H + 1e-3 * pairs * Matrix3::Identity());  // the smallest turn that does it
        mesh[k].part.sphere = mesh[k].part.sphere * R.transpose();
        report.keys[k].landmark_rotation_degrees =
            std::max(report.keys[k].landmark_rotation_degrees,
                     std::acos(std::clamp(0.5 * (R.trace() - 1.0), -1.0, 1.0)) * 180.0 / std::numbers::pi);
    }
}

/// Source topology: the feature-aligned orbifold cross-parameterization of the block's two key meshes in the common
/// normalized space (correspondence/cross_parameterization.h), the landmarks kept as its own.
/// \throws Unsupported naming both keys when one is not a closed genus-0 surface as it is (no hole filling).
void correspond_block(Block& block, const Shape& source, const SmoothBlendOptions& options, SmoothBlendReport& report,
                      const Progress& progress) {
    const KeyMesh &a = block.mesh[0], &b = block.mesh[1];
    if (static_cast<int>(a.shape_vertex.size()) != source.vertex_count())
        throw Unsupported("the smooth blend's source topology keeps every vertex of " + a.who + " in order, but some vertices "
                          "are used by no face; delete them (Mesh > Clean Up > Delete Loose) or use topology 'combined'");
    std::vector<std::pair<int, int>> landmarks;
    for (const SmoothLandmark& l : options.landmarks) {
        const int p = l.vertices[0] < 0 ? -1 : a.local(l.vertices[0]), q = l.vertices[1] < 0 ? -1 : b.local(l.vertices[1]);
        if (p >= 0 && q >= 0) landmarks.emplace_back(p, q);
    }
    const auto t0 = Clock::now();
    try {
        block.carried.correspondence = cross_parameterize(
            a.normalized, a.triangles, b.normalized, b.triangles, landmarks, options.correspondence,
            Progress([&](double fraction, const std::string& stage) {
                progress.report(0.05 + 0.2 * fraction, "correspond key shapes: " + stage);
                return true;
            }));
    } catch (const Unsupported& e) {
        throw Unsupported("the smooth blend's source topology needs two closed genus-0 surfaces as they are, but " + a.who +
                          " and " + b.who + ": " + e.what() + ". Close or repair the mesh, or use topology 'combined' "
                          "(it fills holes)");
    }
    block.carried.ms_correspond = ms_since(t0);
    report.ms_correspond += block.carried.ms_correspond;
}

/// Source topology: the shared surface is key 0's mesh refined by refine_part until its image lies within the
/// tolerance of key 1 (appended vertices after key 0's). located[0]: key 0's vertices themselves (a triangle of theirs,
/// one weight 1), the appended ones where they were split; located[1]: every vertex's image through the
/// cross-parameterization; sphere: key 0's embedding, an appended vertex at its weights' normalized blend of its
/// triangle's corners (so the §2.3.2 kernels and the landmark points work as on the overlay). containing[0]: the key-0
/// triangle holding the shared one; containing[1]: −1 (a shared triangle's image spans several target triangles;
/// the output therefore writes the source's corner map and an empty one for the target, as the spherical source
/// topology does). origin: key 0's vertices, −1 for the appended ones.
void carry_surface(Block& block, const SmoothBlendOptions& options, SmoothBlendReport& report) {
    const auto t0 = Clock::now();
    const KeyMesh &a = block.mesh[0], &b = block.mesh[1];
    const CrossParameterization& correspondence = block.carried.correspondence;
    const RowMatrixX3d image =
        surface_positions(b.normalized, b.triangles, correspondence.a_to_b.triangle, correspondence.a_to_b.barycentric);
    const double diagonal = bounding_box_diagonal(b.normalized);
    block.refined = refine_part(a.triangles, std::vector<std::array<bool, 3>>(static_cast<std::size_t>(a.triangles.rows())),
                                image, correspondence, b.normalized, b.triangles,
                                kRefinementSplitShare * options.refinement_tolerance * diagonal, options.refinement_rounds,
                                static_cast<Eigen::Index>(options.refinement_growth *
                                                          static_cast<double>(a.normalized.rows() + b.normalized.rows())));
    const RefinedPart& refined = block.refined;
    SharedSurface& s = block.surface;
    const Eigen::Index v0 = a.normalized.rows(), V = refined.image.rows();
    s.triangles = refined.triangles;
    s.sphere.resize(V, 3);
    s.sphere.topRows(v0) = a.part.sphere.topRows(v0);
    s.located.assign(2, std::vector<OverlayLocation>(static_cast<std::size_t>(V)));
    for (Eigen::Index t = 0; t < a.triangles.rows(); ++t)
        for (int k = 0; k < 3; ++k) {
            OverlayLocation& at = s.located[0][static_cast<std::size_t>(a.triangles(t, k))];
            at.kind = OverlayLocation::Vertex, at.triangle = static_cast<int>(t), at.bary = {0, 0, 0}, at.bary[k] = 1.0;
        }
    for (Eigen::Index v = 0; v < v0; ++v) {
        OverlayLocation& at = s.located[1][static_cast<std::size_t>(v)];
        at.triangle = correspondence.a_to_b.triangle[static_cast<std::size_t>(v)];
        for (int k = 0; k < 3; ++k) at.bary[k] = correspondence.a_to_b.barycentric(v, k);
    }
    for (std::size_t j = 0; j < refined.added.size(); ++j) {
        const SurfacePoint& q = refined.added[j];
        const SurfacePoint& on_target = refined.added_on_target[j];
        const std::size_t v = static_cast<std::size_t>(v0) + j;
        Vector3 d = Vector3::Zero();
        for (int k = 0; k < 3; ++k) {
            d += q.barycentric(k) * a.part.sphere.row(a.triangles(q.triangle, k)).transpose();
            s.located[0][v].bary[k] = q.barycentric(k), s.located[1][v].bary[k] = on_target.barycentric(k);
        }
        s.sphere.row(static_cast<Eigen::Index>(v)) = d.normalized().transpose();
        s.located[0][v].triangle = q.triangle, s.located[1][v].triangle = on_target.triangle;
    }
    s.containing = {refined.original, std::vector<int>(static_cast<std::size_t>(s.triangles.rows()), -1)};
    s.origin_key.assign(static_cast<std::size_t>(V), -1), s.origin_vertex.assign(static_cast<std::size_t>(V), -1);
    for (Eigen::Index v = 0; v < v0; ++v) s.origin_key[v] = 0, s.origin_vertex[v] = static_cast<int>(v);
    block.preimage_vertex.resize(static_cast<std::size_t>(b.normalized.rows()));
    for (Eigen::Index j = 0; j < b.normalized.rows(); ++j) {
        Eigen::Index corner = 0;
        correspondence.b_to_a.barycentric.row(j).maxCoeff(&corner);
        block.preimage_vertex[static_cast<std::size_t>(j)] =
            a.triangles(correspondence.b_to_a.triangle[static_cast<std::size_t>(j)], corner);
    }
    SourceTopologyPair& carried = block.carried;
    carried.added_vertices = static_cast<int>(refined.added.size());
    carried.refinement_rounds = refined.rounds;
    carried.budget_reached = refined.budget_reached;
    carried.hausdorff = hausdorff_distance(refined.image, refined.triangles, b.normalized, b.triangles) / diagonal;
    carried.ms_refine = ms_since(t0);
    report.ms_refine += carried.ms_refine;
    report.hausdorff = std::max(report.hausdorff, carried.hausdorff);
}

/// The shared surface of a block (the TS-meshes' role, §2.2): the chained overlay of its keys'
/// spheres (or, source topology, carry_surface), and every shared vertex's position on each key (output coordinates).
void share_block_surface(Block& block, const SmoothBlendOptions& options, const std::vector<KeyFrame>& frames,
                         SmoothBlendReport& report) {
    const int n = static_cast<int>(block.mesh.size());
    std::vector<KeySphere> spheres;
    for (int k = 0; k < n; ++k)
        spheres.push_back({block.mesh[k].part.sphere, block.mesh[k].part.mesh.triangles, block.same_as[k]});
    if (block.on_source) carry_surface(block, options, report);
    else block.surface = share_surface(spheres, options.overlay);
    const SharedSurface& surface = block.surface;
    report.ms_overlay += surface.overlay_ms;
    report.shared_vertices += static_cast<int>(surface.sphere.rows());
    report.shared_triangles += static_cast<int>(surface.triangles.rows());
    report.crossings += surface.crossings;
    report.shared_inverted += surface.inverted_triangles;
    report.overlay_rotated = report.overlay_rotated || surface.rotated;
    block.P.resize(static_cast<std::size_t>(n));
    block.placed.resize(static_cast<std::size_t>(n));
    for (int k = 0; k < n; ++k) {  // output coordinates → placed keys and normalized forms
        const RowMatrixX3d X = surface.positions_on(k, block.mesh[k].output, block.mesh[k].part.mesh.triangles);
        const KeyFrame& f = frames[static_cast<std::size_t>(k)];
        block.placed[k] = X;
        if (!f.turn.isIdentity(0.0))
            block.placed[k] = ((X.rowwise() - f.centre.transpose()) * f.turn.transpose()).rowwise() + f.centre.transpose();
        block.P[k] = (X.rowwise() - f.centre.transpose()) / f.size;
    }
}

/// The shared vertex that a key's shape vertex became (−1: not in this block).
class SharedVertices {
public:
    explicit SharedVertices(const Block& block) : block_(block), of_(block.mesh.size()) {
        const SharedSurface& surface = block.surface;
        for (std::size_t k = 0; k < of_.size(); ++k)
            of_[k].assign(static_cast<std::size_t>(block.mesh[k].part.mesh.vertices.rows()), -1);
        for (Eigen::Index v = 0; v < surface.sphere.rows(); ++v)
            if (surface.origin_key[v] >= 0) of_[surface.origin_key[v]][surface.origin_vertex[v]] = static_cast<int>(v);
        if (block.on_source) of_[1] = block.preimage_vertex;  // key 1's vertices: the shared vertex nearest their preimage
    }
    int operator()(int key, int shape_vertex) const {
        const int local = block_.mesh[key].local(shape_vertex);
        return local < 0 ? -1 : of_[static_cast<std::size_t>(key)][static_cast<std::size_t>(local)];
    }

private:
    const Block& block_;
    std::vector<std::vector<int>> of_;  ///< [key][closed-mesh vertex] → shared vertex
};

/// §2.4.2: the shared edges lying on a key's sharp edge (both ends carried by that edge's two vertices).
std::vector<std::array<int, 2>> sharp_shared_edges(const Block& block, const SmoothBlendOptions& options) {
    std::vector<std::array<int, 2>> sharp;
    if (options.sharp_edges.empty()) return sharp;
    const int n = static_cast<int>(block.mesh.size());
    const SharedSurface& surface = block.surface;
    std::vector<std::set<std::pair<int, int>>> key_sharp(static_cast<std::size_t>(n));
    for (int k = 0; k < n; ++k)
        for (const auto& e : options.sharp_edges[k]) {
            const int a = block.mesh[k].local(e[0]), b = block.mesh[k].local(e[1]);
            if (a >= 0 && b >= 0) key_sharp[k].insert({std::min(a, b), std::max(a, b)});
        }
    std::set<std::pair<int, int>> seen;
    for (Eigen::Index t = 0; t < surface.triangles.rows(); ++t)
        for (int c = 0; c < 3; ++c) {
            const int u = surface.triangles(t, c), w = surface.triangles(t, (c + 1) % 3);
            if (!seen.insert({std::min(u, w), std::max(u, w)}).second) continue;
            for (int k = 0; k < n; ++k) {
                if (key_sharp[k].empty()) continue;
                // On the overlay a shared vertex on a key edge has exactly two non-zero weights; the source topology's
                // images of key 0's vertices (k ≥ 1) only come near the target's edges: weights up to 5 % count as off.
                const double off_edge = block.on_source && k > 0 ? 0.05 : 0.0;
                std::set<int> support;  // the key vertices carrying u and w
                for (const int x : {u, w}) {
                    const OverlayLocation& at = surface.located[k][x];
                    for (int a = 0; a < 3; ++a)
                        if (at.bary[a] > off_edge) support.insert(block.mesh[k].part.mesh.triangles(at.triangle, a));
                }
                if (support.size() == 2 && key_sharp[k].count({*support.begin(), *support.rbegin()})) {
                    sharp.push_back({u, w});
                    break;
                }
            }
        }
    return sharp;
}

/// Beyond the paper: per key a smooth base for the I-mesh and the detail to add back (both the
/// key's own positions without detail transfer).
void detail_bases(const Block& block, const SparseMatrix& U, const SmoothBlendOptions& options, double mu,
                  std::vector<RowMatrixX3d>& bases, std::vector<RowMatrixX3d>& details) {
    const int n = static_cast<int>(block.mesh.size());
    bases = block.P;
    if (!options.detail_transfer) return;
    details.resize(static_cast<std::size_t>(n));
    const auto split = [&](int k) {
        bases[k] = smooth_base(U, block.P[k], mu, options.interpolation);
        details[k] = detail_coefficients(*block.frames, block.P[k], bases[k]);
    };
    auto odd = std::async(std::launch::async, [&] {  // the keys are independent: every other one on a second thread
        for (int k = 1; k < n; k += 2) split(k);
    });
    for (int k = 0; k < n; k += 2) split(k);
    odd.get();
}

/// §2.4.1 feature correspondence: each landmark's line (eq. 6–7, bent by its bulge) between two
/// consecutive keys that have it, sampled at up to landmark_samples layers.
void landmark_constraints(const Block& block, const SharedVertices& shared, const SphereLocator& locator,
                          const SmoothBlendOptions& options, const std::vector<KeyFrame>& frames, const Layers& layers,
                          const std::vector<RowMatrixX3d>& bases,
                          std::vector<LayerConstraint>& constraints, SmoothBlendReport& report,
                          std::vector<int>& landmark_uses) {
    const int n = static_cast<int>(block.mesh.size());
    const SharedSurface& surface = block.surface;
    const std::vector<RowMatrixX3d>& P = block.P;
    for (std::size_t i = 0; i < options.landmarks.size(); ++i) {
        const SmoothLandmark& l = options.landmarks[i];
        for (int k = 0; k + 1 < n; ++k) {
            if (l.vertices[k] < 0 || l.vertices[k + 1] < 0) continue;
            const int a = shared(k, l.vertices[k]), b = shared(k + 1, l.vertices[k + 1]);
            if (a < 0 || b < 0) continue;
            ++landmark_uses[i];
            const Vector3 sa = surface.sphere.row(a), sb = surface.sphere.row(b);
            const Vector3 pa = P[k].row(a), pb = P[k + 1].row(b);
            const Vector3 bulge =  // world units → the normalized forms' (their frames' mean size)
                l.bulge.empty() ? Vector3::Zero() : Vector3(l.bulge[k] / std::sqrt(frames[k].size * frames[k + 1].size));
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
    }
}

/// §2.4.3 exaggeration: each pull as a displacement of its vertex at the layer nearest its t.
void pull_constraints(const Block& block, const SharedVertices& shared, const SphereLocator& locator,
                      const SmoothBlendOptions& options, const SmoothPlan& plan, const Layers& layers,
                      std::vector<LayerConstraint>& constraints, SmoothBlendReport& report, std::vector<int>& pull_uses) {
    for (std::size_t i = 0; i < options.pulls.size(); ++i) {
        const SmoothPull& p = options.pulls[i];
        const int v = shared(p.key, p.vertex);
        if (v < 0) continue;
        ++pull_uses[i];
        const int layer = static_cast<int>(std::upper_bound(layers.t.begin(), layers.t.end(), p.t) - layers.t.begin());
        const int nearest = layer > 0 && p.t - layers.t[layer - 1] < layers.t[layer] - p.t ? layer - 1 : layer;
        if (std::find(layers.key_layer.begin(), layers.key_layer.end(), nearest) != layers.key_layer.end())
            throw InvalidInput("a pull at t = " + std::to_string(p.t) + " falls on a key shape's layer; pull between the keys");
        LayerConstraint c;
        c.layer = nearest;
        c.vertices = {v}, c.weights = {1.0};
        locator.kernel(block.surface.sphere.row(v).transpose(), p.level, c.force_vertices, c.force_weights);
        const KeyFrame f = plan.frame_at(layers.t[nearest]);  // world units → the normalized form's
        c.target = f.turn.transpose() * p.offset / f.size, c.displacement = true;
        constraints.push_back(std::move(c));
        ++report.pull_constraints;
    }
}

/// §2.3: the I-mesh through the key bases with the controls (and the details' own interpolation
/// along t, without surface smoothing).
void solve_imeshes(Block& block, const SparseMatrix& U, const Layers& layers, const std::vector<RowMatrixX3d>& bases,
                   const std::vector<RowMatrixX3d>& details, const std::vector<LayerConstraint>& constraints,
                   const SmoothBlendOptions& options, SmoothBlendReport& report) {
    InterpolatorReport r;
    block.imesh = solve_imesh(U, layers, bases, constraints, options.interpolation, &r);
    report.interpolation.free_layers = r.free_layers;
    report.interpolation.constraints += r.constraints;
    report.interpolation.iterations += r.iterations;
    report.interpolation.ms_modes += r.ms_modes, report.interpolation.ms_solve += r.ms_solve;
    report.interpolation.ms_constraints += r.ms_constraints;
    if (options.detail_transfer) {
        InterpolatorOptions along_t = options.interpolation;
        along_t.surface_smoothness = 0.0;
        block.detail_mesh = solve_imesh(U, layers, details, {}, along_t);
    }
}

/// One block through §2.2–§2.4: the shared surface, sharpness (§2.4.2), detail bases (beyond the
/// paper), the controls (§2.4.1, §2.4.3) and the I-mesh (§2.3). Counts, per landmark and pull, the
/// blocks that took it.
void solve_block(Block& block, const SmoothBlendOptions& options, const SmoothPlan& plan, const Layers& layers,
                 SmoothBlendReport& report, std::vector<int>& landmark_uses, std::vector<int>& pull_uses) {
    share_block_surface(block, options, plan.frames, report);
    const SharedSurface& surface = block.surface;
    const int V = static_cast<int>(surface.sphere.rows());
    const std::vector<std::array<int, 2>> sharp = sharp_shared_edges(block, options);
    report.sharp_edges += static_cast<int>(sharp.size());
    const SparseMatrix U = umbrella_operator(V, surface.triangles, sharp);

    auto t0 = Clock::now();
    block.frames.emplace(surface.triangles, V);
    std::vector<RowMatrixX3d> bases, details;
    detail_bases(block, U, options, report.detail_smoothing, bases, details);
    report.ms_detail += ms_since(t0);

    std::vector<LayerConstraint> constraints;
    if (!options.landmarks.empty() || !options.pulls.empty()) {
        const SphereLocator locator(surface);
        const SharedVertices shared(block);
        landmark_constraints(block, shared, locator, options, plan.frames, layers, bases, constraints, report,
                             landmark_uses);
        pull_constraints(block, shared, locator, options, plan, layers, constraints, report, pull_uses);
    }

    t0 = Clock::now();
    solve_imeshes(block, U, layers, bases, details, constraints, options, report);
    report.ms_solve += ms_since(t0);
}

/// A part that one key has and the other lacks (§7): shown on its side of w = 0.5, else collapsed to
/// its centroid; either way carried along by the blended surface it is nearest to (the way that
/// surface's nearest vertex moves from its key), so it stays attached while the rest changes size.
struct LoosePart {
    int shape = 0;                   ///< 0 source-only, 1 target-only
    int part = -1;
    std::vector<int> vertices;       ///< shape vertices, ascending
    std::vector<int> triangles;      ///< rows of the shape's triangulation
    RowMatrixX3d output;             ///< their output positions
    Vector3 centroid = Vector3::Zero();
    int first = 0;
    int carrier = -1;                ///< output vertex of the nearest blended surface (−1: none)
    Vector3 carrier_at_key = Vector3::Zero();  ///< where that vertex is on this part's key
};

/// The output vertex (of any block) nearest to the loose part on its own key, and its position there.
void find_carrier(LoosePart& l, const std::vector<Block>& blocks) {
    double best = std::numeric_limits<double>::infinity();
    for (const Block& block : blocks) {
        const RowMatrixX3d& on_key = block.placed[static_cast<std::size_t>(l.shape)];
        const PointIndex index(on_key);
        for (Eigen::Index v = 0; v < l.output.rows(); ++v) {
            const PointIndex::Hit hit = index.nearest(l.output.row(v).transpose());
            if (hit.index >= 0 && hit.squared_distance < best)
                best = hit.squared_distance, l.carrier = block.first + hit.index,
                l.carrier_at_key = on_key.row(hit.index).transpose();
        }
    }
}

/// The blocks and loose parts of a smooth blend, what its stages hand on.
struct BlendStages {
    std::vector<ShapeMesh> shapes;   ///< per key (the key meshes point into it)
    std::vector<Block> blocks;
    std::vector<LoosePart> loose;
};

/// Placement against key 0 (seed 000 §3) and one block of the whole key shapes; a key repeating an
/// earlier shape takes that shape's data (a chain back to a shape returns to the same positions).
void prepare_whole_shapes(const std::vector<const Shape*>& keys, const SmoothBlendOptions& options,
                          SmoothBlendReport& report, BlendStages& stages) {
    const int n = static_cast<int>(keys.size());
    std::vector<ShapeFrame> frames(static_cast<std::size_t>(n));
    for (int k = 0; k < n; ++k) {
        ShapeMesh& shape = stages.shapes[static_cast<std::size_t>(k)];
        shape.triangulation = triangulate(*keys[k]);
        shape.first = first_triangles(shape.triangulation, keys[k]->face_count());
        frames[k] = shape_frame(*keys[k], shape.triangulation);
        if (k > 0)
            report.keys[k].alignment = align_pair(*keys[0], stages.shapes[0].triangulation, frames[0], *keys[k],
                                                  shape.triangulation, frames[k], options.alignment);
    }
    report.keys[0].alignment.source = report.keys[0].alignment.target = report.keys[1].alignment.source;
    report.keys[0].alignment.candidate = "identity";
    Block block;
    block.same_as.assign(static_cast<std::size_t>(n), -1);
    for (int k = 0; k < n; ++k) {
        const ShapeMesh& shape = stages.shapes[static_cast<std::size_t>(k)];
        const Placement& placement = report.keys[k].alignment.target;
        std::vector<int> all(static_cast<std::size_t>(shape.triangulation.triangles.rows()));
        std::iota(all.begin(), all.end(), 0);
        block.mesh.push_back(key_mesh(shape, all, placement.apply(keys[k]->vertices)));
        block.mesh.back().who = "key shape '" + keys[k]->name + "'";
        for (int j = 0; j < k && block.same_as[k] < 0; ++j)
            if (keys[j] == keys[k]) block.same_as[k] = j;
    }
    stages.blocks.push_back(std::move(block));
}

/// The placement's turn of a key placed against key 0: placement_rotation · matching rotationᵀ.
Matrix3 key_turn(const PairAlignment& a) { return a.placement_rotation * a.target.rotation.transpose(); }

/// Per key its KeyFrame: SizeMode::Shape the key's own centre (key 0's for keys moved onto it) and size;
/// SizeMode::World one centre (key 0's) and size 1, so that the I-mesh sees the output coordinates as
/// before issue 12 (shifted); either way the placement's turn (key 0: none).
std::vector<KeyFrame> key_frames(const SmoothBlendOptions& options, const SmoothBlendReport& report) {
    std::vector<KeyFrame> frames(report.keys.size());
    const Vector3 c0 = report.keys[0].alignment.source.centre;
    for (std::size_t k = 0; k < frames.size(); ++k) {
        const PairAlignment& a = report.keys[k].alignment;
        const bool world = k == 0 || options.alignment.mode == AlignmentMode::World;
        if (k > 0) frames[k].turn = key_turn(a);
        frames[k].centre = options.size == SizeMode::World || !world ? c0 : a.target.centre;
        frames[k].size = options.size == SizeMode::World ? 1.0 : a.target.scale;
    }
    return frames;
}

/// A part of one key (0 or 1) without a partner, at its output position: where it stands in the
/// world for key 0 and with AlignmentMode::World, else moved onto key 0's centre with its own size.
LoosePart loose_part(const std::vector<const Shape*>& keys, const SmoothBlendOptions& options,
                     const SmoothBlendReport& report, int shape, int part, const Part& elements,
                     const RowMatrixX3d& normalized) {
    LoosePart l;
    l.shape = shape, l.part = part, l.vertices = elements.vertices, l.triangles = elements.triangles;
    const Placement& placement = report.keys[shape].alignment.target;
    const bool world = shape == 0 || options.alignment.mode == AlignmentMode::World;
    l.output.resize(static_cast<Eigen::Index>(l.vertices.size()), 3);
    for (std::size_t v = 0; v < l.vertices.size(); ++v)
        l.output.row(static_cast<Eigen::Index>(v)) =
            world ? Eigen::RowVector3d(keys[shape]->vertices.row(l.vertices[v]))
                  : Eigen::RowVector3d(normalized.row(l.vertices[v]) * placement.scale +
                                       report.keys[0].alignment.source.centre.transpose());
    const Matrix3 turn = shape == 0 ? Matrix3::Identity() : key_turn(report.keys[shape].alignment);
    if (!turn.isIdentity(0.0)) {  // placed as the key is (KeyFrame::turn about key 0's centre)
        const Eigen::RowVector3d c = report.keys[0].alignment.source.centre.transpose();
        l.output = ((l.output.rowwise() - c) * turn.transpose()).rowwise() + c;
    }
    l.centroid = l.output.colwise().mean().transpose();
    return l;
}

/// Two keys of several parts: the pair placement and matching of seed 000 §3–§4, a block per matched
/// part pair, the unmatched parts kept as §7 shows.
void prepare_part_pairs(const std::vector<const Shape*>& keys, const SmoothBlendOptions& options,
                        SmoothBlendReport& report, BlendStages& stages) {
    PairOptions pair_options;
    pair_options.alignment = options.alignment;
    pair_options.matching = options.matching;
    pair_options.relink = false;
    PairReport pair_report;
    const PreparedPair pair = prepare_pair(*keys[0], *keys[1], pair_options, pair_report, Progress(), 0.0, 0.1, true);
    report.matching = pair_report.matching;
    report.keys[1].alignment = pair_report.alignment;
    report.keys[0].alignment = pair_report.alignment;
    report.keys[0].alignment.target = pair_report.alignment.source;
    report.keys[0].alignment.candidate = "identity";
    stages.shapes[0].triangulation = pair.source_triangles, stages.shapes[1].triangulation = pair.target_triangles;
    for (int k = 0; k < 2; ++k) stages.shapes[k].first = first_triangles(stages.shapes[k].triangulation, keys[k]->face_count());
    for (const int p : pair_report.blended_parts) {
        const int t = report.matching.target_of_source[p];
        Block block;
        block.same_as = {-1, -1};
        block.mesh.push_back(key_mesh(stages.shapes[0], pair.source_parts[p].triangles, pair.source_vertices));
        block.mesh.push_back(key_mesh(stages.shapes[1], pair.target_parts[t].triangles, pair.target_vertices));
        for (int k = 0; k < 2; ++k)
            block.mesh[k].who = "part " + std::to_string(keys[k]->part_labels[k == 0 ? p : t]) + " of key shape '" +
                                keys[k]->name + "'";
        report.part_pairs.push_back({p, t});
        stages.blocks.push_back(std::move(block));
    }
    for (std::size_t p = 0; p < pair.source_parts.size(); ++p)
        if (std::find(pair_report.blended_parts.begin(), pair_report.blended_parts.end(), static_cast<int>(p)) ==
            pair_report.blended_parts.end()) {
            stages.loose.push_back(loose_part(keys, options, report, 0, static_cast<int>(p), pair.source_parts[p], pair.source_vertices));
            report.source_only.push_back(static_cast<int>(p));
        }
    for (std::size_t t = 0; t < pair.target_parts.size(); ++t)
        if (report.matching.source_of_target[t] < 0) {
            stages.loose.push_back(loose_part(keys, options, report, 1, static_cast<int>(t), pair.target_parts[t], pair.target_vertices));
            report.target_only.push_back(static_cast<int>(t));
        }
}

/// Per block: the embeddings, the shared surface, the I-mesh; then every landmark and pull must
/// have found a surface.
void solve_blocks(const std::vector<const Shape*>& keys, const SmoothBlendOptions& options, const SmoothPlan& plan,
                  const Layers& layers, SmoothBlendReport& report, BlendStages& stages, const Progress& progress) {
    std::vector<Block>& blocks = stages.blocks;
    const auto t0 = Clock::now();
    for (std::size_t b = 0; b < blocks.size(); ++b) {
        if (options.topology == OutputTopology::Source) {
            blocks[b].on_source = true;
            correspond_block(blocks[b], *keys[0], options, report, progress);
        }
        progress.report(0.05 + 0.3 * static_cast<double>(b) / static_cast<double>(blocks.size()), "parameterize key shapes");
        embed_block(blocks[b], keys, options, report);
    }
    report.ms_parameterize = ms_since(t0) - report.ms_correspond;  // (the source topology's correspondence apart)
    std::vector<int> landmark_uses(options.landmarks.size(), 0), pull_uses(options.pulls.size(), 0);
    for (std::size_t b = 0; b < blocks.size(); ++b) {
        progress.report(0.35 + 0.45 * static_cast<double>(b) / static_cast<double>(blocks.size()), "solve the I-mesh");
        solve_block(blocks[b], options, plan, layers, report, landmark_uses, pull_uses);
    }
    for (std::size_t i = 0; i < options.landmarks.size(); ++i)
        if (landmark_uses[i] == 0)
            throw InvalidInput("landmark " + std::to_string(i) + " joins no two consecutive keys on one surface" +
                               (report.by_parts ? " (its vertices lie on parts that are not a matched pair)"
                                                : " (a vertex that no face uses, or one key only)"));
    for (std::size_t i = 0; i < options.pulls.size(); ++i)
        if (pull_uses[i] == 0)
            throw InvalidInput("pull " + std::to_string(i) + " names a vertex that no blended surface holds (a vertex no "
                               "face uses, or one on an unmatched part)");
}

/// The output topology: each block's shared surface (its faces in key 0's polygons, corner maps of
/// every key), then the loose parts' own polygons, each given the surface vertex that carries it.
void write_topology(const std::vector<const Shape*>& keys, BlendStages& stages, MorphSequence& sequence) {
    const int n = static_cast<int>(keys.size());
    if (n == 2 && stages.blocks.size() == 1 && stages.blocks[0].on_source) {  // the source's polygons, refined
        Block& block = stages.blocks[0];
        const ShapeMesh& shape = stages.shapes[0];
        std::vector<std::vector<RefinedPiece>> pieces(static_cast<std::size_t>(shape.triangulation.triangles.rows()));
        add_refined_pieces(block.refined, block.mesh[0].shape_vertex, block.mesh[0].shape_triangle, keys[0]->vertex_count(),
                           pieces);
        sequence.vertex_count = static_cast<int>(block.surface.sphere.rows());
        write_refined_topology(*keys[0], shape.triangulation, pieces, sequence.vertex_count, sequence);
        block.first = 0;
        return;
    }
    sequence.corner_maps.resize(static_cast<std::size_t>(n));
    sequence.face_offsets.push_back(0);
    int V = 0;
    for (Block& block : stages.blocks) {
        const SharedSurface& surface = block.surface;
        block.first = V;
        for (Eigen::Index f = 0; f < surface.triangles.rows(); ++f) {
            for (int c = 0; c < 3; ++c) sequence.face_indices.push_back(V + surface.triangles(f, c));
            sequence.face_offsets.push_back(static_cast<int>(sequence.face_indices.size()));
            const int t = surface.containing[0][static_cast<std::size_t>(f)];
            sequence.face_shape.push_back(0);
            sequence.face_index.push_back(
                t < block.mesh[0].part.mesh.input_triangles
                    ? block.mesh[0].shape->triangulation.face[static_cast<std::size_t>(block.mesh[0].shape_triangle[t])]
                    : -1);
        }
        for (Eigen::Index v = 0; v < surface.sphere.rows(); ++v) {
            const int k = surface.origin_key[v], local = surface.origin_vertex[v];
            const bool real = k >= 0 && local < static_cast<int>(block.mesh[k].shape_vertex.size());
            sequence.vertex_shape.push_back(real ? k : -1);
            sequence.vertex_index.push_back(real ? block.mesh[k].shape_vertex[local] : -1);
        }
        for (int k = 0; k < n; ++k)
            append_corners(sequence.corner_maps[k], surface.triangles, surface.located[k], surface.containing[k],
                           block.mesh[k].part.mesh.triangles, block.mesh[k].part.mesh.input_triangles,
                           block.mesh[k].shape_triangle, block.mesh[k].shape->triangulation, block.mesh[k].shape->first);
        V += static_cast<int>(surface.sphere.rows());
    }
    for (LoosePart& l : stages.loose) {
        l.first = V;
        find_carrier(l, stages.blocks);
        const Shape& shape = *keys[l.shape];
        const std::vector<int> faces = faces_of(Part{l.vertices, l.triangles}, stages.shapes[l.shape].triangulation);
        for (const int f : faces) {
            for (int c = shape.face_offsets[f]; c < shape.face_offsets[f + 1]; ++c)
                sequence.face_indices.push_back(
                    V + static_cast<int>(std::lower_bound(l.vertices.begin(), l.vertices.end(), shape.face_indices[c]) -
                                         l.vertices.begin()));
            sequence.face_offsets.push_back(static_cast<int>(sequence.face_indices.size()));
            sequence.face_shape.push_back(l.shape);
            sequence.face_index.push_back(f);
        }
        const std::size_t corners = static_cast<std::size_t>(sequence.face_offsets.back()) - sequence.corner_maps[l.shape].face.size();
        append_copied_corners(sequence.corner_maps[l.shape], shape, faces);
        append_no_corners(sequence.corner_maps[1 - l.shape], corners);
        for (const int v : l.vertices) sequence.vertex_shape.push_back(l.shape), sequence.vertex_index.push_back(v);
        V += static_cast<int>(l.vertices.size());
    }
    sequence.vertex_count = V;
}

/// §2.4.4's warp argument: each vertex's mean position over the blend, in the I-mesh's tight box
/// ([0, 1]³; #V×3 zeros without a warp).
RowMatrixX3d warp_coordinates(const SmoothBlendOptions& options, const std::vector<Block>& blocks, int vertex_count) {
    RowMatrixX3d normalized = RowMatrixX3d::Zero(vertex_count, 3);
    if (options.warp.control.empty() || blocks.empty()) return normalized;
    Eigen::RowVector3d lo = Eigen::RowVector3d::Constant(std::numeric_limits<double>::infinity()), hi = -lo;
    for (const Block& block : blocks) {
        auto mean = normalized.middleRows(block.first, block.surface.sphere.rows());
        for (const RowMatrixX3d& X : block.imesh.X) {
            mean += X / static_cast<double>(block.imesh.X.size());
            lo = lo.cwiseMin(X.colwise().minCoeff()), hi = hi.cwiseMax(X.colwise().maxCoeff());
        }
    }
    const Eigen::RowVector3d extent = (hi - lo).cwiseMax(1e-300);
    for (const Block& block : blocks) {
        auto mean = normalized.middleRows(block.first, block.surface.sphere.rows());
        mean = (mean.rowwise() - lo).array().rowwise() / extent.array();
    }
    return normalized;
}

/// What the slices need, kept as the result's plan (the live preview slices it at any T; key_times and
/// frames are set before): the I-meshes move out of the stages into it, the placed keys too; the keys'
/// normalized forms are returned (per surface, per key) for max_key_error.
std::vector<std::vector<RowMatrixX3d>> keep_plan(const SmoothBlendOptions& options, BlendStages& stages, RowMatrixX3d warp,
                                                 int vertex_count, SmoothPlan& plan) {
    plan.warp = options.warp;
    plan.detail_transfer = options.detail_transfer;
    plan.warp_coordinates = std::move(warp);
    plan.vertex_count = vertex_count;
    // The measured size (a farthest vertex) has kinks where the farthest vertex changes — at a round middle
    // key all at once — so the slices follow it only between two keys; through middle keys the frames' C2
    // track alone (exact at every key) keeps the paths free of velocity jumps (seed 002).
    plan.renormalize = options.size == SizeMode::Shape && plan.frames.size() == 2;
    Eigen::Index triangles = 0;
    for (const Block& block : stages.blocks) triangles += block.surface.triangles.rows();
    plan.triangles.resize(triangles, 3);
    triangles = 0;
    for (const Block& block : stages.blocks) {
        plan.triangles.middleRows(triangles, block.surface.triangles.rows()) = block.surface.triangles.array() + block.first;
        triangles += block.surface.triangles.rows();
    }
    const std::size_t n = plan.frames.size();
    for (std::size_t k = 0; k < n; ++k) {  // the size track's keys: the blended surfaces' normalized extents
        RowMatrixX3d normalized = RowMatrixX3d::Zero(vertex_count, 3);
        for (const Block& block : stages.blocks) normalized.middleRows(block.first, block.P[k].rows()) = block.P[k];
        plan.key_extents.push_back(surface_extent(normalized, plan.triangles));
    }
    std::vector<std::vector<RowMatrixX3d>> normalized_keys;
    for (Block& block : stages.blocks) {
        normalized_keys.push_back(std::move(block.P));
        plan.surfaces.push_back({std::move(block.imesh), std::move(block.detail_mesh), std::move(block.frames),
                                 std::move(block.placed), block.first, static_cast<int>(block.surface.sphere.rows())});
    }
    for (LoosePart& l : stages.loose)
        plan.kept.push_back({l.shape, std::move(l.output), l.centroid, l.first, l.carrier, l.carrier_at_key});
    return normalized_keys;
}

/// §2.2 step 4: the plan's slice at every weight (a key's own positions at its t without a warp).
void write_slices(const SmoothBlendOptions& options, SmoothBlendResult& result, const Progress& progress) {
    MorphSequence& sequence = result.sequence;
    const auto V = static_cast<std::size_t>(sequence.vertex_count);
    sequence.weights = options.weights;
    sequence.keys.resize(options.weights.size() * 3 * V);
    for (std::size_t w = 0; w < options.weights.size(); ++w) {
        std::vector<float> progressed(V);
        result.plan.slice(options.weights[w], sequence.keys.data() + 3 * V * w, progressed.data());
        result.progress.push_back(std::move(progressed));
        progress.report(0.8 + 0.15 * static_cast<double>(w + 1) / static_cast<double>(options.weights.size()), "write keys");
    }
}

/// How well the I-mesh's own slices reproduce the keys (no shortcut): the largest distance of a
/// surface's slice at a key's t from that key's normalized form, × the key's frame size (world units).
double max_key_error(const SmoothPlan& plan, const std::vector<std::vector<RowMatrixX3d>>& normalized_keys) {
    double error = 0.0;
    RowMatrixX3d X;
    for (std::size_t i = 0; i < plan.surfaces.size(); ++i) {
        const SmoothPlan::Surface& s = plan.surfaces[i];
        for (std::size_t k = 0; k < plan.key_times.size(); ++k) {
            plan.evaluate(s, std::vector<double>(static_cast<std::size_t>(s.count), plan.key_times[k]), X);
            error = std::max(error, (X - normalized_keys[i][k]).rowwise().norm().maxCoeff() * plan.frames[k].size);
        }
    }
    return error;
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
    report.detail_smoothing = !options.detail_transfer ? 0.0
                              : options.detail_smoothing >= 0.0
                                  ? options.detail_smoothing
                                  : 2.0 * options.interpolation.surface_smoothness / std::pow(std::numbers::pi, 4);
    for (int k = 0; k < n; ++k) report.keys[k].vertices = keys[k]->vertex_count();

    // Prepare the keys: placed against key 0, the blocks (the whole shapes, or with two keys of
    // several parts each matched part pair) and the unmatched parts.
    progress.report(0.0, "preprocess");
    auto t0 = Clock::now();
    BlendStages stages;
    stages.shapes.resize(static_cast<std::size_t>(n));
    report.by_parts = n == 2 && (keys[0]->part_count() > 1 || keys[1]->part_count() > 1);
    report.topology = options.topology;
    if (options.topology == OutputTopology::Source && report.by_parts)  // refused before the part pairs are matched
        throw Unsupported("the smooth blend's source topology takes two one-piece key shapes, but '" + keys[0]->name +
                          "' has " + std::to_string(keys[0]->part_count()) + " parts and '" + keys[1]->name + "' " +
                          std::to_string(keys[1]->part_count()) + "; use topology 'combined' (it blends matched part pairs)");
    if (report.by_parts) prepare_part_pairs(keys, options, report, stages);
    else prepare_whole_shapes(keys, options, report, stages);
    report.ms_preprocess = ms_since(t0);
    // The shared surfaces and their I-meshes.
    result.plan.key_times = report.key_times;
    result.plan.frames = key_frames(options, report);
    solve_blocks(keys, options, result.plan, layers, report, stages, progress);
    // Extract: the topology, the warp's argument, the slices.
    progress.report(0.8, "write keys");
    t0 = Clock::now();
    write_topology(keys, stages, result.sequence);
    const int V = result.sequence.vertex_count;
    const std::vector<std::vector<RowMatrixX3d>> normalized_keys =
        keep_plan(options, stages, warp_coordinates(options, stages.blocks, V), V, result.plan);
    write_slices(options, result, progress);
    report.max_key_error = max_key_error(result.plan, normalized_keys);
    for (Block& block : stages.blocks)
        if (block.on_source) report.correspondences.push_back(std::move(block.carried));
    report.ms_keys = ms_since(t0);
    report.ms_total = ms_since(start);
    progress.report(1.0, "done");
    return result;
}

}  // namespace shapeblend
