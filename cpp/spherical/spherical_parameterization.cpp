#include "spherical/spherical_parameterization.h"

#include "core/timing.h"
#include "spherical/part_normalization.h"

#include <OpenMesh/Core/Mesh/TriMesh_ArrayKernelT.hh>

#include <Eigen/Sparse>
#include <Eigen/SparseCholesky>

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <limits>
#include <numbers>
#include <optional>
#include <queue>
#include <string>
#include <tuple>
#include <unordered_map>
#include <utility>
#include <vector>

#include "core/errors.h"
#include "core/geometry.h"
#include "core/mesh_topology.h"
#include "core/sphere_predicates.h"

namespace shapeblend {
namespace {

using Tri = std::array<int, 3>;

/// v / |v|, a zero vector left as it is.
Vector3 unit(const Vector3& v) {
    const double n = v.norm();
    return n > 0 ? Vector3((1.0 / n) * v) : v;
}
Vector3 row(const RowMatrixX3d& M, int i) { return M.row(i).transpose(); }

/// Signed area of the spherical triangle abc (unit vectors), Van Oosterom–Strackee.
double spherical_area(const Vector3& a, const Vector3& b, const Vector3& c) {
    return 2.0 * std::atan2(a.dot(b.cross(c)), 1.0 + a.dot(b) + b.dot(c) + c.dot(a));
}

/// Working state: positions on the sphere and, per vertex, its alive incident faces.
struct SphereMesh {
    RowMatrixX3d X;                      // #V×3 unit vectors (rows of removed vertices unused)
    std::vector<Tri> tri;                // current vertex triple of each input face
    std::vector<char> alive;             // face alive at the current level
    std::vector<std::vector<int>> vf;    // alive faces incident to each vertex
    std::vector<double> weight;          // target area of each alive face (area_step)

    bool face_ok(int f, int v, const Vector3& p) const {
        const Tri& t = tri[static_cast<std::size_t>(f)];
        return positively_oriented(t[0] == v ? p : row(X, t[0]), t[1] == v ? p : row(X, t[1]), t[2] == v ? p : row(X, t[2]));
    }
    /// Non-positive triangles around v if v were at p; stops counting above `limit`.
    int bad_faces(int v, const Vector3& p, int limit = std::numeric_limits<int>::max()) const {
        int bad = 0;
        for (const int f : vf[static_cast<std::size_t>(v)])
            if (!face_ok(f, v, p) && ++bad > limit) break;
        return bad;
    }
    /// Uniform Laplacian target of eq. 8–9 (every neighbour appears in two incident faces).
    Vector3 laplacian_target(int v) const {
        Vector3 s = Vector3::Zero();
        for (const int f : vf[static_cast<std::size_t>(v)])
            for (const int u : tri[static_cast<std::size_t>(f)])
                if (u != v) s += row(X, u);
        return s.norm() > 0 ? unit(s) : row(X, v);
    }
    /// Area-equalizing move of v (the final position, or x when no move helps). With the one-ring
    /// fixed, det_f(v) = v·(a_f × b_f) is linear in v, so on the tangent plane at x the barrier
    /// E(u) = Σ_f c_f² / det_f(x + u) (c_f = `weight[f]`, the face's target area) is convex inside
    /// the spherical kernel and infinite on its border; its minimum has det_f ∝ c_f (the ring's total
    /// det being nearly fixed), i.e. spherical areas proportional to the target areas. A damped
    /// Newton step, each det kept above half its value, E never increased; normalizing v scales every
    /// det alike. Dets are formed from the small differences a − x, b − x (accurate for tiny triangles).
    Vector3 area_step(int v) const {
        const Vector3 x = row(X, v);
        const Vector3 helper = std::abs(x.x()) < 0.6 ? Vector3::UnitX() : Vector3::UnitY();
        const Vector3 e1 = unit(helper.cross(x)), e2 = x.cross(e1);
        struct Term {
            double d, g0, g1, c;
        };
        thread_local std::vector<Term> terms;
        terms.clear();
        double gr0 = 0, gr1 = 0, h00 = 0, h01 = 0, h11 = 0;
        for (const int f : vf[static_cast<std::size_t>(v)]) {
            const Tri& t = tri[static_cast<std::size_t>(f)];
            const int k = t[0] == v ? 0 : t[1] == v ? 1 : 2;
            const Vector3 al = row(X, t[static_cast<std::size_t>((k + 1) % 3)]) - x,
                          be = row(X, t[static_cast<std::size_t>((k + 2) % 3)]) - x;
            const Vector3 ab = al.cross(be);
            const Vector3 n = ab + x.cross(be - al);  // a × b
            // det[x, a, b]; the caller checked it positive exactly, so a double value rounded to <= 0
            // is a positive det below the rounding error: a strong barrier term
            const double d = std::max(x.dot(ab), 1e-30);
            const double c = weight[static_cast<std::size_t>(f)] * weight[static_cast<std::size_t>(f)];
            const double g0 = e1.dot(n), g1 = e2.dot(n);
            const double id = 1.0 / d, s1 = c * id * id, s2 = 2.0 * s1 * id;
            gr0 -= s1 * g0, gr1 -= s1 * g1;
            h00 += s2 * g0 * g0, h01 += s2 * g0 * g1, h11 += s2 * g1 * g1;
            terms.push_back({d, g0, g1, c});
        }
        // a term of a det far below its target dominates H (nearly rank 1): regularize, so that the
        // step along its gradient stays well defined
        const double reg = 1e-9 * (h00 + h11);
        h00 += reg, h11 += reg;
        const double detH = h00 * h11 - h01 * h01;
        if (!(detH > 0) || !std::isfinite(detH)) return x;
        double u0 = -(h11 * gr0 - h01 * gr1) / detH, u1 = -(h00 * gr1 - h01 * gr0) / detH;
        double limit = 0.25 / std::max(std::sqrt(u0 * u0 + u1 * u1), 1e-300);  // local: |u| <= 0.25
        for (const Term& q : terms) {  // every det stays above half its value
            const double slope = u0 * q.g0 + u1 * q.g1;
            if (slope < 0) limit = std::min(limit, 0.5 * q.d / -slope);
        }
        const auto energy = [&](double s) {
            double e = 0;
            for (const Term& q : terms) e += q.c / (q.d + s * (u0 * q.g0 + u1 * q.g1));
            return e;
        };
        // line search along the Newton direction: from a det far below its target the barrier's
        // Newton step only grows it by half, so extrapolate (double the step) while E decreases
        double step = std::min(1.0, limit), e = energy(step);
        const double e0 = energy(0);
        if (e < e0) {
            while (2 * step <= limit) {
                const double e2 = energy(2 * step);
                if (!(e2 < e)) break;
                step *= 2, e = e2;
            }
            return unit(x + (step * u0) * e1 + (step * u1) * e2);
        }
        for (int attempt = 0; attempt < 8; ++attempt) {
            step *= 0.5;
            if (energy(step) < e0) return unit(x + (step * u0) * e1 + (step * u1) * e2);
        }
        return x;
    }
    /// `sweeps` Gauss–Seidel sweeps of area-equalizing moves over `vertices`; each move re-checked
    /// exactly (halved up to 4 times, then rejected), so a valid state stays valid.
    void area_sweeps(const std::vector<int>& vertices, int sweeps) {
        for (int s = 0; s < sweeps; ++s)
            for (const int v : vertices) {
                const Vector3 x = row(X, v);
                const Vector3 target = area_step(v);
                if (target == x) continue;
                double t = 1.0;  // (a ring that is not valid yet may only become valid: no check of x needed)
                for (int attempt = 0; attempt < 5; ++attempt, t *= 0.5) {
                    const Vector3 p = attempt == 0 ? target : unit(x + t * (target - x));
                    if (bad_faces(v, p, 0) == 0) {
                        X.row(v) = p.transpose();
                        break;
                    }
                }
            }
    }
    /// Target areas of the alive faces: their 3D areas in V at the current vertex triples, plus
    /// `floor` times the mean (so that near-degenerate input triangles still get room).
    void set_weights(const RowMatrixX3d& V, double floor) {
        weight.assign(tri.size(), 0.0);
        double total = 0;
        int count = 0;
        for (std::size_t f = 0; f < tri.size(); ++f) {
            if (!alive[f]) continue;
            weight[f] = triangle_area(row(V, tri[f][0]), row(V, tri[f][1]), row(V, tri[f][2]));
            total += weight[f];
            ++count;
        }
        const double add = count > 0 ? floor * total / count : 0.0;
        for (std::size_t f = 0; f < tri.size(); ++f)
            if (alive[f]) weight[f] += add;
    }
    /// One Gauss–Seidel sweep of eq. 9 over `vertices` (uniform Laplacian targets).
    /// A move never increases the number of non-positive incident triangles (from a valid state it
    /// keeps every triangle positive): the step is halved up to 4 times, then rejected.
    int safe_sweep(const std::vector<int>& vertices) {
        int moved = 0;
        for (const int v : vertices) {
            const Vector3 x = row(X, v);
            Vector3 target = laplacian_target(v);
            if (x.dot(target) < 0.5) {  // keep the chord well-conditioned: at most 60° along the geodesic
                const Vector3 d = target - x.dot(target) * x;
                if (!(d.norm() > 1e-12)) continue;
                target = unit(0.5 * x + (std::sqrt(3.0) / 2) * unit(d));
            }
            const int before = bad_faces(v, x);
            const int limit = std::max(before - 1, 0);
            double t = 1.0;
            for (int attempt = 0; attempt < 5; ++attempt, t *= 0.5) {
                const Vector3 p = unit(x + t * (target - x));
                if (bad_faces(v, p, limit) <= limit) {
                    X.row(v) = p.transpose();
                    ++moved;
                    break;
                }
            }
        }
        return moved;
    }
};

SphericalCheck check(const RowMatrixX3d& S, const std::vector<Tri>& tri, const std::vector<char>* alive) {
    SphericalCheck c;
    c.min_orientation = std::numeric_limits<double>::infinity();
    for (std::size_t f = 0; f < tri.size(); ++f) {
        if (alive && !(*alive)[f]) continue;
        const Vector3 a = row(S, tri[f][0]), b = row(S, tri[f][1]), d = row(S, tri[f][2]);
        if (!positively_oriented(a, b, d)) ++c.inverted_triangles;
        c.min_orientation = std::min(c.min_orientation, a.dot(b.cross(d)));
        c.total_area += spherical_area(a, b, d);
    }
    return c;
}

std::vector<Tri> to_tris(const RowMatrixX3i& T) {
    std::vector<Tri> tri(static_cast<std::size_t>(T.rows()));
    for (Eigen::Index f = 0; f < T.rows(); ++f) tri[static_cast<std::size_t>(f)] = {T(f, 0), T(f, 1), T(f, 2)};
    return tri;
}

bool valid(const SphericalCheck& c) {
    return c.inverted_triangles == 0 && std::abs(c.total_area - 4.0 * std::numbers::pi) < 1e-6;
}

/// Mirror the sphere (x -> -x) when most triangles are negative: an inward-oriented input.
void orient_positive(RowMatrixX3d& X, const std::vector<Tri>& tri, const std::vector<char>* alive) {
    int pos = 0, neg = 0;
    for (std::size_t f = 0; f < tri.size(); ++f) {
        if (alive && !(*alive)[f]) continue;
        (positively_oriented(row(X, tri[f][0]), row(X, tri[f][1]), row(X, tri[f][2])) ? pos : neg)++;
    }
    if (neg > pos) X.col(0) = -X.col(0);
}

/// The paper's own method (§5.2.2): centre projection, then Jacobi sweeps of eq. 9 with
/// re-normalization about the centre c (inside the mesh).
bool paper_embedding(const RowMatrixX3d& V, const std::vector<Tri>& tri, const Vector3& c, int sweeps, RowMatrixX3d& X) {
    X.resize(V.rows(), 3);
    for (Eigen::Index i = 0; i < V.rows(); ++i) {
        const Vector3 d = row(V, static_cast<int>(i)) - c;
        if (!(d.norm() > 0)) return false;
        X.row(i) = d.normalized().transpose();
    }
    std::vector<std::vector<int>> nb(static_cast<std::size_t>(V.rows()));
    for (const Tri& t : tri)
        for (int k = 0; k < 3; ++k) nb[static_cast<std::size_t>(t[k])].push_back(t[(k + 1) % 3]);  // each neighbour once
    RowMatrixX3d Y(V.rows(), 3);
    for (int s = 0; s < sweeps; ++s) {
        for (Eigen::Index i = 0; i < V.rows(); ++i) {
            Vector3 m = Vector3::Zero();
            for (const int j : nb[static_cast<std::size_t>(i)]) m += row(X, j);
            m /= static_cast<double>(nb[static_cast<std::size_t>(i)].size());  // v + Σ (v_j − v)/|i*|
            if (m.norm() > 0) Y.row(i) = m.normalized().transpose(); else Y.row(i) = X.row(i);
        }
        std::swap(X, Y);
    }
    return true;
}

/// One half-edge collapse u -> w, with the faces around u just before it (current triples).
struct Collapse {
    int u, w;
    std::vector<std::pair<int, Tri>> faces;
};

/// Möbius map of the unit sphere moving point a (|a| < 1) of the ball to the centre.
Vector3 mobius(const Vector3& x, const Vector3& a) {
    const Vector3 d = x - a;
    return ((1.0 - a.squaredNorm()) * d / d.squaredNorm() - a).normalized();
}

/// Uniform Tutte embedding of the alive mesh on the sphere: the vertex p of highest degree goes to
/// the north pole, its link to a regular polygon on the unit circle of the plane (the equator), the
/// rest is the uniform Tutte solution inside (SimplicialLDLT), lifted by inverse stereographic
/// projection. Every face at p is a positive lune; a face across a link edge (b, a, x) has
/// det = -x_z sin(Δθ) > 0 because x lies in the southern hemisphere, so the boundary cannot fold
/// (a fixed outer *triangle* would: its straight edges map to circles, not great circles).
void tutte_embedding(SphereMesh& sm, const std::vector<int>& alive_list, int n) {
    int pole = alive_list.front();
    for (const int v : alive_list)
        if (sm.vf[static_cast<std::size_t>(v)].size() > sm.vf[static_cast<std::size_t>(pole)].size()) pole = v;
    // the link of the pole as a cycle: face (p, a, b) gives next[a] = b
    std::unordered_map<int, int> next;
    for (const int f : sm.vf[static_cast<std::size_t>(pole)]) {
        const Tri& t = sm.tri[static_cast<std::size_t>(f)];
        const int k = t[0] == pole ? 0 : t[1] == pole ? 1 : 2;
        next[t[static_cast<std::size_t>((k + 1) % 3)]] = t[static_cast<std::size_t>((k + 2) % 3)];
    }
    std::vector<int> ring;
    int start = next.begin()->first;
    for (const auto& [a, b] : next) start = std::min(start, a);  // deterministic start
    for (int v = start;;) {
        ring.push_back(v);
        v = next.at(v);
        if (v == start || ring.size() > next.size()) break;
    }
    std::vector<int> index(static_cast<std::size_t>(n), -1);  // -1 interior unknown, -2 pole, -3-i ring i
    index[static_cast<std::size_t>(pole)] = -2;
    for (std::size_t i = 0; i < ring.size(); ++i) index[static_cast<std::size_t>(ring[i])] = -3 - static_cast<int>(i);
    std::vector<int> interior;
    for (const int v : alive_list)
        if (index[static_cast<std::size_t>(v)] == -1) {
            index[static_cast<std::size_t>(v)] = static_cast<int>(interior.size());
            interior.push_back(v);
        }
    const auto ring_point = [&](std::size_t i) {
        const double a = 2.0 * std::numbers::pi * static_cast<double>(i) / static_cast<double>(ring.size());
        return Eigen::Vector2d(std::cos(a), std::sin(a));
    };
    const int ni = static_cast<int>(interior.size());
    std::vector<Eigen::Triplet<double>> entries;
    Eigen::MatrixX2d rhs = Eigen::MatrixX2d::Zero(ni, 2);
    for (int r = 0; r < ni; ++r) {
        const int v = interior[static_cast<std::size_t>(r)];
        int degree = 0;  // neighbours of v: the vertex after v in each incident face (each once)
        for (const int f : sm.vf[static_cast<std::size_t>(v)]) {
            const Tri& t = sm.tri[static_cast<std::size_t>(f)];
            const int k = t[0] == v ? 0 : t[1] == v ? 1 : 2;
            const int u = t[static_cast<std::size_t>((k + 1) % 3)];
            ++degree;
            const int iu = index[static_cast<std::size_t>(u)];
            if (iu >= 0)
                entries.emplace_back(r, iu, -1.0);
            else
                rhs.row(r) += ring_point(static_cast<std::size_t>(-3 - iu)).transpose();  // interior: never the pole
        }
        entries.emplace_back(r, r, static_cast<double>(degree));
    }
    Eigen::MatrixX2d P(ni, 2);
    if (ni > 0) {
        Eigen::SparseMatrix<double> L(ni, ni);
        L.setFromTriplets(entries.begin(), entries.end());
        Eigen::SimplicialLDLT<Eigen::SparseMatrix<double>> solver(L);
        if (solver.info() != Eigen::Success) throw Error("spherical parameterization: the Tutte system could not be factored");
        P = solver.solve(rhs);
    }
    const auto lift = [](const Eigen::Vector2d& q) {
        const double r2 = q.squaredNorm();
        return Vector3(2 * q.x() / (1 + r2), 2 * q.y() / (1 + r2), (r2 - 1) / (1 + r2)).normalized();
    };
    sm.X.row(pole) = Vector3(0, 0, 1).transpose();
    for (std::size_t i = 0; i < ring.size(); ++i) sm.X.row(ring[i]) = lift(ring_point(i)).transpose();
    for (int r = 0; r < ni; ++r) sm.X.row(interior[static_cast<std::size_t>(r)]) = lift(P.row(r).transpose()).transpose();
}

/// The state of a coarse-to-fine embedding at one moment: faces, live vertices, collapses applied.
struct Snapshot {
    std::vector<Tri> tri;
    std::vector<char> alive, vertex_alive;
    std::size_t collapses = 0;
    int vertices = 0;
};

/// Coarse to fine (NOTES.md, Praun & Hoppe 2003): 1. simplify by half-edge collapses, 2. embed the
/// coarse mesh (uniform Tutte, Möbius centring) or a tetrahedron, 3. undo the collapses level by
/// level, each vertex inside the spherical kernel of its one-ring, 4. the paper's relaxation and the
/// area-equalizing sweeps as safe smoothers. Writes its counts and timings into `out`.
class CoarseToFine {
public:
    CoarseToFine(const RowMatrixX3d& V, const RowMatrixX3i& T, const std::vector<Tri>& input,
                 const SphericalOptions& options, SphericalEmbedding& out)
        : V_(V), T_(T), options_(options), out_(out), n_(static_cast<int>(V.rows())), m_(static_cast<int>(T.rows())) {
        sm_.tri = input;
    }

    RowMatrixX3d run() {
        out_.levels = out_.fallback_placements = out_.repaired_placements = 0;
        auto t0 = Clock::now();
        simplify();
        out_.timings.simplify_ms = ms_since(t0);
        t0 = Clock::now();
        embed_coarse();
        out_.timings.embed_ms = ms_since(t0);
        t0 = Clock::now();
        refine();
        out_.timings.refine_ms = ms_since(t0);
        t0 = Clock::now();
        relax();
        out_.timings.relax_ms = ms_since(t0);
        return std::move(sm_.X);
    }

private:
    /// 1. Half-edge collapses (link condition: OpenMesh is_collapse_ok), shortest first, all the way
    /// down to a tetrahedron; the state at `coarse_vertices` is kept for Tutte.
    void simplify() {
        sm_.alive.assign(static_cast<std::size_t>(m_), 1);
        vertex_alive_.assign(static_cast<std::size_t>(n_), 1);
        alive_vertices_ = n_;
        const int target = std::max(options_.coarse_vertices, 4);
        if (alive_vertices_ <= target) coarse_ = snapshot();
        using Mesh = OpenMesh::TriMesh_ArrayKernelT<>;
        Mesh mesh;
        mesh.request_vertex_status();
        mesh.request_edge_status();
        mesh.request_face_status();
        mesh.request_halfedge_status();
        for (int i = 0; i < n_; ++i) mesh.add_vertex(Mesh::Point(V_(i, 0), V_(i, 1), V_(i, 2)));
        for (int f = 0; f < m_; ++f) {
            const auto fh = mesh.add_face(Mesh::VertexHandle(T_(f, 0)), Mesh::VertexHandle(T_(f, 1)), Mesh::VertexHandle(T_(f, 2)));
            if (!fh.is_valid() || fh.idx() != f)
                throw Unsupported("triangle " + std::to_string(f) + " could not be added to a half-edge mesh");
        }
        using Entry = std::tuple<double, int>;  // (squared length, halfedge index), smallest first
        std::priority_queue<Entry, std::vector<Entry>, std::greater<>> queue;
        const auto length2 = [&](Mesh::HalfedgeHandle h) {
            return (mesh.point(mesh.to_vertex_handle(h)) - mesh.point(mesh.from_vertex_handle(h))).sqrnorm();
        };
        bool progress = true;
        while (alive_vertices_ > 4) {
            if (queue.empty()) {  // refill: collapses refused earlier may be allowed now
                if (!progress) break;
                progress = false;
                for (int h = 0; h < static_cast<int>(mesh.n_halfedges()); ++h)
                    if (!mesh.status(mesh.edge_handle(Mesh::HalfedgeHandle(h))).deleted())
                        queue.emplace(length2(Mesh::HalfedgeHandle(h)), h);
                continue;
            }
            const auto [len, hi] = queue.top();
            queue.pop();
            const Mesh::HalfedgeHandle h(hi);
            if (mesh.status(mesh.edge_handle(h)).deleted()) continue;
            if (const double now = length2(h); now != len) {  // a halfedge moved from u to w: requeue
                queue.emplace(now, hi);
                continue;
            }
            if (!mesh.is_collapse_ok(h)) continue;
            const int u = mesh.from_vertex_handle(h).idx(), w = mesh.to_vertex_handle(h).idx();
            Collapse c{u, w, {}};
            for (auto fit = mesh.vf_iter(Mesh::VertexHandle(u)); fit.is_valid(); ++fit)
                c.faces.emplace_back(fit->idx(), sm_.tri[static_cast<std::size_t>(fit->idx())]);
            std::sort(c.faces.begin(), c.faces.end());
            mesh.collapse(h);
            for (const auto& [f, t] : c.faces) {
                if (mesh.status(Mesh::FaceHandle(f)).deleted()) {
                    sm_.alive[static_cast<std::size_t>(f)] = 0;
                } else {
                    for (int& x : sm_.tri[static_cast<std::size_t>(f)])
                        if (x == u) x = w;
                }
            }
            vertex_alive_[static_cast<std::size_t>(u)] = 0;
            --alive_vertices_;
            collapses_.push_back(std::move(c));
            progress = true;
            if (alive_vertices_ == target) coarse_ = snapshot();
        }
    }

    /// 2. The coarse embedding: uniform Tutte of the coarse mesh (outer face fixed), inverse
    /// stereographic, Möbius centring; accepted only if every triangle is positive (exact) and none is
    /// thinner than min_coarse_orientation. Otherwise the regular tetrahedron at the end of the collapses.
    void embed_coarse() {
        sm_.X = RowMatrixX3d::Zero(n_, 3);
        start_ = collapses_.size();  // collapses still applied at the coarse level
        bool tutte_ok = false;
        if (coarse_.vertices > 4) {
            Snapshot finest = snapshot();
            std::swap(sm_.tri, coarse_.tri);
            std::swap(sm_.alive, coarse_.alive);
            std::swap(vertex_alive_, coarse_.vertex_alive);
            alive_vertices_ = coarse_.vertices;
            build_vf();
            list_alive();
            tutte_embedding(sm_, alive_list_, n_);
            tutte_ok = centre_by_mobius();
            if (tutte_ok) {
                start_ = coarse_.collapses;
            } else {
                sm_.tri = std::move(finest.tri);
                sm_.alive = std::move(finest.alive);
                vertex_alive_ = std::move(finest.vertex_alive);
                alive_vertices_ = finest.vertices;
            }
        }
        if (!tutte_ok) {
            build_vf();
            list_alive();
            if (alive_vertices_ == 4) {
                // regular tetrahedron, the first alive face positive (then all four are)
                const std::array<Vector3, 4> p = {Vector3(1, 1, 1).normalized(), Vector3(1, -1, -1).normalized(),
                                                  Vector3(-1, 1, -1).normalized(), Vector3(-1, -1, 1).normalized()};
                for (int k = 0; k < 4; ++k) sm_.X.row(alive_list_[static_cast<std::size_t>(k)]) = p[static_cast<std::size_t>(k)].transpose();
                orient_positive(sm_.X, sm_.tri, &sm_.alive);
            } else {
                tutte_embedding(sm_, alive_list_, n_);  // simplification stalled: best effort, reported below
            }
        }
        out_.coarse_tutte = tutte_ok;
        out_.coarse_vertex_count = alive_vertices_;
        level_smooth();
    }

    /// Möbius centring of the vertex centroid of the Tutte embedding, each step re-checked (a Möbius
    /// map can flip a great-arc triangle); whether the result is valid and thick enough.
    bool centre_by_mobius() {
        SphericalCheck c = check(sm_.X, sm_.tri, &sm_.alive);
        for (int it = 0; it < options_.centring_iterations && c.inverted_triangles == 0; ++it) {
            Vector3 centroid = Vector3::Zero();
            for (const int v : alive_list_) centroid += row(sm_.X, v);
            centroid /= static_cast<double>(alive_list_.size());
            if (centroid.norm() < 1e-3) break;
            RowMatrixX3d Y = sm_.X;
            const Vector3 a = 0.5 * centroid;
            for (const int v : alive_list_) Y.row(v) = mobius(row(sm_.X, v), a).transpose();
            const SphericalCheck cy = check(Y, sm_.tri, &sm_.alive);
            if (cy.inverted_triangles > 0) break;
            sm_.X = std::move(Y);
            c = cy;
        }
        return valid(c) && c.min_orientation > options_.min_coarse_orientation;
    }

    /// 3. The collapses undone level by level (×level_growth vertices), each vertex placed inside the
    /// kernel of its one-ring; smoothing after every level but the last.
    void refine() {
        double next_level = std::max(1.0, alive_vertices_ * options_.level_growth);
        for (auto it = collapses_.rbegin() + static_cast<std::ptrdiff_t>(collapses_.size() - start_); it != collapses_.rend(); ++it) {
            restore(*it);
            place(*it);
            if (alive_vertices_ >= next_level || it + 1 == collapses_.rend()) {
                ++out_.levels;
                next_level = alive_vertices_ * options_.level_growth;
                list_alive();
                if (it + 1 != collapses_.rend()) level_smooth();
            }
        }
    }

    /// Undoes collapse u → w: the faces around u come back (collapsed ones alive again).
    void restore(const Collapse& c) {
        const int u = c.u, w = c.w;
        auto& fw = sm_.vf[static_cast<std::size_t>(w)];
        for (const auto& [f, t] : c.faces) {
            const auto fi = static_cast<std::size_t>(f);
            if (sm_.alive[fi]) {
                fw.erase(std::find(fw.begin(), fw.end(), f));
            } else {
                sm_.alive[fi] = 1;
                for (const int x : t)
                    if (x != u) sm_.vf[static_cast<std::size_t>(x)].push_back(f);
            }
            sm_.tri[fi] = t;
            sm_.vf[static_cast<std::size_t>(u)].push_back(f);
        }
        vertex_alive_[static_cast<std::size_t>(u)] = 1;
        ++alive_vertices_;
    }

    /// Places the restored vertex u of collapse u → w inside the spherical kernel of its one-ring: its
    /// one-ring's mean, else halfway towards it, else just inside the wedge next to w (fallback), else
    /// (the kernel numerically empty) the best candidate repaired by safe moves of its one-ring.
    void place(const Collapse& c) {
        const int u = c.u, w = c.w;
        const Vector3 xw = row(sm_.X, w);
        sm_.X.row(u) = xw.transpose();  // so that laplacian_target sees only the one-ring
        const Vector3 mean = sm_.laplacian_target(u);
        if (sm_.bad_faces(u, mean) == 0) {
            sm_.X.row(u) = mean.transpose();
            return;
        }
        // wedge direction at w: inside both re-created faces (u, w, x) / (w, u, x)
        Vector3 d = Vector3::Zero();
        double reach = 0;
        for (const auto& [f, t] : c.faces) {
            for (const int x : t)
                if (x != u) reach = std::max(reach, (row(sm_.X, x) - xw).norm());
            const bool has_w = t[0] == w || t[1] == w || t[2] == w;
            if (!has_w) continue;
            int k = 0;
            while (t[static_cast<std::size_t>(k)] != u) ++k;
            const int next = t[static_cast<std::size_t>((k + 1) % 3)], prev = t[static_cast<std::size_t>((k + 2) % 3)];
            // (u, w, x): d·(w×x) > 0; (u, x, w) = (w, u, x): d·(x×w) > 0
            const Vector3 normal = next == w ? xw.cross(row(sm_.X, prev)) : row(sm_.X, next).cross(xw);
            if (normal.norm() > 0) d += normal.normalized();
        }
        int best_bad = std::numeric_limits<int>::max();
        Vector3 best = xw;
        const auto try_at = [&](const Vector3& p) {
            const int bad = sm_.bad_faces(u, p);
            if (bad < best_bad) best_bad = bad, best = p;
            return bad == 0;
        };
        for (double t = 0.5; t * reach > 1e-15; t *= 0.5) {
            if (const Vector3 pa = (xw + t * (mean - xw)).normalized(); try_at(pa)) {
                sm_.X.row(u) = pa.transpose();
                return;
            }
            if (d.norm() > 0) {
                if (const Vector3 pb = (xw + t * reach * d.normalized()).normalized(); try_at(pb)) {
                    sm_.X.row(u) = pb.transpose();
                    ++out_.fallback_placements;
                    return;
                }
            }
        }
        // the kernel is numerically empty (a region compressed below double precision): take the best
        // candidate and let safe moves of u and its one-ring remove the inversions; the final exact
        // check reports any that remain
        ++out_.repaired_placements;
        sm_.X.row(u) = best.transpose();
        std::vector<int> local{u};
        for (const auto& [f, t] : c.faces)
            for (const int x : t)
                if (std::find(local.begin(), local.end(), x) == local.end()) local.push_back(x);
        for (int s = 0; s < 100 && sm_.bad_faces(u, row(sm_.X, u)) > 0; ++s) sm_.safe_sweep(local);
    }

    /// 4. The paper's relaxation (eq. 8–9) as a safe smoother on the full mesh (final_uniform_relaxation),
    /// then the area-equalizing sweeps.
    void relax() {
        alive_list_.resize(static_cast<std::size_t>(n_));
        for (int v = 0; v < n_; ++v) alive_list_[static_cast<std::size_t>(v)] = v;
        if (options_.final_uniform_relaxation)
            for (int s = 0; s < options_.relaxation_sweeps; ++s) sm_.safe_sweep(alive_list_);
        sm_.set_weights(V_, options_.area_floor);
        sm_.area_sweeps(alive_list_, options_.final_area_sweeps);
    }

    /// The smoothing after a level: area-equalizing sweeps (or uniform eq. 8–9 moves) of the live vertices.
    void level_smooth() {
        if (options_.area_weighted_levels) {
            sm_.set_weights(V_, options_.area_floor);
            sm_.area_sweeps(alive_list_, options_.level_sweeps);
        } else {
            for (int s = 0; s < options_.level_sweeps; ++s) sm_.safe_sweep(alive_list_);
        }
    }

    Snapshot snapshot() const { return {sm_.tri, sm_.alive, vertex_alive_, collapses_.size(), alive_vertices_}; }
    void build_vf() {
        sm_.vf.assign(static_cast<std::size_t>(n_), {});
        for (int f = 0; f < m_; ++f)
            if (sm_.alive[static_cast<std::size_t>(f)])
                for (const int v : sm_.tri[static_cast<std::size_t>(f)]) sm_.vf[static_cast<std::size_t>(v)].push_back(f);
    }
    void list_alive() {
        alive_list_.clear();
        for (int v = 0; v < n_; ++v)
            if (vertex_alive_[static_cast<std::size_t>(v)]) alive_list_.push_back(v);
    }

    const RowMatrixX3d& V_;
    const RowMatrixX3i& T_;
    const SphericalOptions& options_;
    SphericalEmbedding& out_;
    const int n_, m_;
    SphereMesh sm_;
    std::vector<Collapse> collapses_;
    std::vector<char> vertex_alive_;
    int alive_vertices_ = 0;
    Snapshot coarse_;             ///< the state at coarse_vertices (vertices 0 when never reached)
    std::size_t start_ = 0;       ///< collapses still applied when refinement starts
    std::vector<int> alive_list_;
};

/// Seed 000's own method (§5.2.2) tried first: centre projection about options.centre (or the vertex
/// centroid when it lies inside) and the relaxation; the embedding if it is fold-free and covers the
/// sphere once.
std::optional<RowMatrixX3d> paper_path(const RowMatrixX3d& V, const RowMatrixX3i& T, const std::vector<Tri>& input,
                                       const SphericalOptions& options) {
    RowMatrixX3d X;
    const Vector3 centre = options.centre ? projection_centre(V, T, *options.centre) : Vector3(V.colwise().mean().transpose());
    if (!(options.centre || std::abs(winding_number(V, T, centre)) >= 0.5) ||
        !paper_embedding(V, input, centre, options.relaxation_sweeps, X))
        return std::nullopt;
    orient_positive(X, input, nullptr);
    if (!valid(check(X, input, nullptr))) return std::nullopt;
    return X;
}

}  // namespace

void check_closed_genus0(const RowMatrixX3d& V, const RowMatrixX3i& T) {
    const int n = static_cast<int>(V.rows());
    const int m = static_cast<int>(T.rows());
    if (n == 0 || m == 0)
        throw InvalidInput("spherical parameterization received an empty mesh (" + std::to_string(n) +
                           " vertices, " + std::to_string(m) + " triangles)");
    for (int i = 0; i < n; ++i)
        if (!V.row(i).allFinite())
            throw InvalidInput("vertices contain NaN or infinity (first bad row: " + std::to_string(i) +
                               "); fix or delete those vertices");
    std::vector<int> used(static_cast<std::size_t>(n), 0);
    for (int f = 0; f < m; ++f) {
        for (int k = 0; k < 3; ++k)
            if (T(f, k) < 0 || T(f, k) >= n)
                throw InvalidInput("triangle " + std::to_string(f) + " has vertex index " + std::to_string(T(f, k)) +
                                   " outside [0, " + std::to_string(n) + ")");
        if (T(f, 0) == T(f, 1) || T(f, 1) == T(f, 2) || T(f, 2) == T(f, 0))
            throw Unsupported("triangle " + std::to_string(f) +
                              " repeats a vertex (degenerate); the spherical method needs a closed manifold "
                              "genus-0 mesh: remove degenerate faces first");
        for (int k = 0; k < 3; ++k) used[static_cast<std::size_t>(T(f, k))] = 1;
    }
    for (int i = 0; i < n; ++i)
        if (!used[static_cast<std::size_t>(i)])
            throw Unsupported("vertex " + std::to_string(i) +
                              " belongs to no triangle; remove unreferenced vertices before the spherical method");
    const ManifoldDefect defect = find_manifold_defect(T, n, true);
    const std::string edge = "edge (" + std::to_string(defect.a) + ", " + std::to_string(defect.b) + ")";
    switch (defect.kind) {
        case ManifoldDefect::Kind::NonManifoldEdge:
            throw Unsupported(edge + " is shared by " + std::to_string(defect.uses) +
                              " triangles: the mesh is non-manifold; the spherical method needs a closed manifold genus-0 mesh");
        case ManifoldDefect::Kind::Misoriented:
            throw Unsupported(edge + " is used twice in the same direction: the mesh is not consistently oriented; the "
                              "spherical method needs a closed manifold genus-0 mesh");
        case ManifoldDefect::Kind::Boundary:
            throw Unsupported("the mesh is not closed: " + std::to_string(defect.count) +
                              " boundary edges; fill its holes before the spherical method");
        case ManifoldDefect::Kind::NonManifoldVertex:
            throw Unsupported("vertex " + std::to_string(defect.a) + " is non-manifold (" + std::to_string(defect.uses) +
                              " separate fans of triangles); the spherical method needs a closed manifold genus-0 mesh");
        case ManifoldDefect::Kind::None: break;
    }
    const int components = connected_pieces(T, n);
    if (components != 1)
        throw Unsupported("the mesh has " + std::to_string(components) +
                          " connected pieces; parameterize each closed genus-0 piece separately");
    const long long euler = static_cast<long long>(n) - 3LL * m / 2 + m;
    if (euler != 2)
        throw Unsupported("the mesh is not genus 0 (Euler characteristic V - E + F = " + std::to_string(euler) +
                          ", genus " + std::to_string((2 - euler) / 2) +
                          "); the spherical method maps only sphere-like (genus-0) parts: close its handles or use "
                          "the vertex blend");
    if (n < 4) throw Unsupported("a closed mesh needs at least 4 vertices for the spherical method");
}

SphericalCheck check_spherical_embedding(const RowMatrixX3d& S, const RowMatrixX3i& T) {
    return check(S, to_tris(T), nullptr);
}

SphericalEmbedding spherical_parameterization(const RowMatrixX3d& V, const RowMatrixX3i& T,
                                              const SphericalOptions& options) {
    const auto t_start = Clock::now();
    SphericalEmbedding out;
    check_closed_genus0(V, T);
    const std::vector<Tri> input = to_tris(T);
    out.timings.validate_ms = ms_since(t_start);
    const auto finish = [&](RowMatrixX3d X) {
        const auto t0 = Clock::now();
        const SphericalCheck c = check(X, input, nullptr);
        out.positions = std::move(X);
        out.inverted_triangles = c.inverted_triangles;
        out.min_orientation = c.min_orientation;
        out.total_area = c.total_area;
        out.timings.check_ms = ms_since(t0);
        out.timings.total_ms = ms_since(t_start);
        return out;
    };
    if (options.try_paper_first) {
        const auto t0 = Clock::now();
        std::optional<RowMatrixX3d> X = paper_path(V, T, input, options);
        out.timings.paper_ms = ms_since(t0);
        if (X) {
            out.paper_method = true;
            return finish(std::move(*X));
        }
    }
    // Coarse to fine; should the result fail the check (a repair around a numerically empty kernel can
    // leave a double cover), it runs again with twice the smoothing per level (at most twice).
    RowMatrixX3d X = CoarseToFine(V, T, input, options, out).run();
    SphericalOptions retry = options;
    for (int attempt = 0; attempt < 2 && !valid(check(X, input, nullptr)); ++attempt) {
        retry.level_sweeps = 2 * std::max(retry.level_sweeps, 1);
        retry.final_area_sweeps = 2 * std::max(retry.final_area_sweeps, 1);
        X = CoarseToFine(V, T, input, retry, out).run();
    }
    return finish(std::move(X));
}

}  // namespace shapeblend
