#include "spherical/spherical_overlay.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <string>
#include <utility>
#include <vector>

#include "core/errors.h"
#include "core/mesh_topology.h"
#include "core/random.h"
#include "core/sphere_predicates.h"

namespace shapeblend {
namespace {

/// A predicate met a coincidence: the caller rotates B and starts again.
struct Degenerate {};

Vector3 row(const RowMatrixX3d& X, int i) { return X.row(i).transpose(); }

/// Sign of det[a,b,c], never zero (zero: Degenerate).
int side(const Vector3& a, const Vector3& b, const Vector3& c) {
    const int s = sphere_orientation(a, b, c);
    if (s == 0) throw Degenerate{};
    return s;
}

int next3(int h) { return h % 3 == 2 ? h - 2 : h + 1; }

/// Half-edge connectivity of one input mesh. Half-edge 3t+i goes from T(t,i) to T(t,i+1).
struct Mesh {
    RowMatrixX3d V;
    const RowMatrixX3i* T = nullptr;
    int nv = 0, nt = 0, ne = 0;
    std::vector<int> twin, edge_of, he0;  ///< he0[e]: the canonical (smaller) half-edge of edge e
    std::vector<int> vstart, vedges;      ///< CSR vertex -> incident edges
    std::vector<int> corner;              ///< one half-edge leaving each vertex
    int org(int h) const { return (*T)(h / 3, h % 3); }
    int dst(int h) const { return (*T)(h / 3, (h % 3 + 1) % 3); }
    int other(int e, int v) const { return org(he0[e]) == v ? dst(he0[e]) : org(he0[e]); }
};

void build(Mesh& m, const RowMatrixX3d& V, const RowMatrixX3i& T, const char* name) {
    const std::string who = std::string("spherical_overlay: mesh ") + name;
    if (V.rows() < 4 || T.rows() < 4) throw InvalidInput(who + " needs at least 4 vertices and 4 triangles");
    if (!V.allFinite()) throw InvalidInput(who + " has NaN or infinite positions");
    m.V = V;
    m.T = &T;
    m.nv = static_cast<int>(V.rows());
    m.nt = static_cast<int>(T.rows());
    for (int i = 0; i < m.nv; ++i) {
        if (std::abs(m.V.row(i).norm() - 1.0) > 1e-6)
            throw InvalidInput(who + ": vertex " + std::to_string(i) + " is not a unit vector");
    }
    const int nh = 3 * m.nt;
    for (int h = 0; h < nh; ++h) {
        const int a = m.org(h), b = m.dst(h);
        if (a < 0 || a >= m.nv || b < 0 || b >= m.nv || a == b)
            throw InvalidInput(who + ": triangle " + std::to_string(h / 3) + " has a bad vertex index");
    }
    const DirectedEdges edges(T, m.nv);
    const ManifoldDefect defect = find_manifold_defect(T, edges, true);
    if (defect.kind == ManifoldDefect::Kind::Misoriented) throw InvalidInput(who + " is not consistently oriented");
    if (defect.kind == ManifoldDefect::Kind::NonManifoldVertex)
        throw InvalidInput(who + " has a non-manifold vertex (" + std::to_string(defect.a) + ")");
    if (defect)
        throw InvalidInput(who + " is not closed and edge-manifold (edge of triangle " + std::to_string(defect.triangle) + ")");
    // Twins and edges; edge e numbered in ascending (min, max) vertex order, he0[e] its smaller half-edge.
    m.twin.assign(static_cast<std::size_t>(nh), -1);
    m.edge_of.assign(static_cast<std::size_t>(nh), -1);
    for (int a = 0; a < m.nv; ++a)
        for (int i = edges.begin(a); i < edges.begin(a + 1); ++i) {
            const int b = edges.destination(i);
            if (b < a) continue;
            const int h = edges.corner_at(i), g = edges.corner(b, a);
            m.twin[static_cast<std::size_t>(h)] = g;
            m.twin[static_cast<std::size_t>(g)] = h;
            m.edge_of[static_cast<std::size_t>(h)] = m.edge_of[static_cast<std::size_t>(g)] = m.ne++;
            m.he0.push_back(std::min(h, g));
        }
    m.corner.assign(static_cast<std::size_t>(m.nv), -1);
    for (int h = 0; h < nh; ++h) m.corner[static_cast<std::size_t>(m.org(h))] = h;
    for (int v = 0; v < m.nv; ++v)
        if (m.corner[static_cast<std::size_t>(v)] < 0)
            throw InvalidInput(who + ": vertex " + std::to_string(v) + " is in no triangle");
    m.vstart.assign(static_cast<std::size_t>(m.nv) + 1, 0);
    for (int e = 0; e < m.ne; ++e) {
        ++m.vstart[static_cast<std::size_t>(m.org(m.he0[static_cast<std::size_t>(e)])) + 1];
        ++m.vstart[static_cast<std::size_t>(m.dst(m.he0[static_cast<std::size_t>(e)])) + 1];
    }
    for (int v = 0; v < m.nv; ++v) m.vstart[static_cast<std::size_t>(v) + 1] += m.vstart[static_cast<std::size_t>(v)];
    m.vedges.assign(static_cast<std::size_t>(2 * m.ne), 0);
    std::vector<int> fill(m.vstart.begin(), m.vstart.end() - 1);
    for (int e = 0; e < m.ne; ++e) {
        const int h = m.he0[static_cast<std::size_t>(e)];
        m.vedges[static_cast<std::size_t>(fill[static_cast<std::size_t>(m.org(h))]++)] = e;
        m.vedges[static_cast<std::size_t>(fill[static_cast<std::size_t>(m.dst(h))]++)] = e;
    }
}

void check_positive(const Mesh& m, const char* name) {
    for (int t = 0; t < m.nt; ++t)
        if (sphere_orientation(row(m.V, (*m.T)(t, 0)), row(m.V, (*m.T)(t, 1)), row(m.V, (*m.T)(t, 2))) <= 0)
            throw InvalidInput(std::string("spherical_overlay: triangle ") + std::to_string(t) + " of mesh " + name +
                               " is not positively oriented (det[a,b,c] <= 0): the embedding must be fold-free");
}

/// Triangle of M strictly containing x, by brute force.
int locate_brute(const Mesh& M, const Vector3& x) {
    for (int t = 0; t < M.nt; ++t) {
        const int s0 = sphere_orientation(row(M.V, (*M.T)(t, 0)), row(M.V, (*M.T)(t, 1)), x);
        if (s0 < 0) continue;
        const int s1 = sphere_orientation(row(M.V, (*M.T)(t, 1)), row(M.V, (*M.T)(t, 2)), x);
        if (s1 < 0) continue;
        const int s2 = sphere_orientation(row(M.V, (*M.T)(t, 2)), row(M.V, (*M.T)(t, 0)), x);
        if (s2 < 0) continue;
        if (s0 == 0 || s1 == 0 || s2 == 0) throw Degenerate{};
        return t;
    }
    throw Degenerate{};
}

/// One crossing of the traced arc with an edge of M: M's edge and its vertex left of the arc.
struct Hit {
    int edge, left;
};

/// Walks the arc p→q (p strictly inside triangle t of M) through M; appends the crossed edges in
/// order; returns the triangle containing q.
int trace(const Mesh& M, const Vector3& p, const Vector3& q, int t, std::vector<Hit>& hits) {
    const auto& T = *M.T;
    int s[3];
    for (int i = 0; i < 3; ++i) s[i] = side(p, q, row(M.V, T(t, i)));
    int exit = -1;
    for (int i = 0; i < 3; ++i)
        if (s[i] < 0 && s[(i + 1) % 3] > 0) exit = 3 * t + i;
    if (exit < 0) throw Degenerate{};
    for (int steps = 0; steps <= M.nt; ++steps) {
        const int u = M.org(exit), v = M.dst(exit);
        if (side(row(M.V, u), row(M.V, v), q) > 0) return exit / 3;
        hits.push_back({M.edge_of[static_cast<std::size_t>(exit)], v});
        const int g = M.twin[static_cast<std::size_t>(exit)];  // v -> u in the next triangle
        const int w = M.dst(next3(g));
        exit = side(p, q, row(M.V, w)) > 0 ? next3(g) : next3(next3(g));
    }
    throw Degenerate{};
}

/// Traces every edge of P through M. Per edge e of P (canonical direction): hits in
/// [start[e], start[e+1]). loc[v]: the triangle of M containing vertex v of P.
void trace_all(const Mesh& P, const Mesh& M, std::vector<int>& start, std::vector<Hit>& hits, std::vector<int>& loc) {
    std::vector<int> first(static_cast<std::size_t>(P.ne), -1), count(static_cast<std::size_t>(P.ne), 0);
    std::vector<Hit> raw;
    raw.reserve(static_cast<std::size_t>(2 * P.ne));
    loc.assign(static_cast<std::size_t>(P.nv), -1);
    std::vector<int> queue;
    queue.reserve(static_cast<std::size_t>(P.nv));
    loc[0] = locate_brute(M, row(P.V, 0));
    queue.push_back(0);
    for (std::size_t qi = 0; qi < queue.size(); ++qi) {
        const int p = queue[qi];
        for (int k = P.vstart[static_cast<std::size_t>(p)]; k < P.vstart[static_cast<std::size_t>(p) + 1]; ++k) {
            const int e = P.vedges[static_cast<std::size_t>(k)];
            if (first[static_cast<std::size_t>(e)] >= 0) continue;
            const int q = P.other(e, p);
            const std::size_t b = raw.size();
            first[static_cast<std::size_t>(e)] = static_cast<int>(b);
            const int tq = trace(M, row(P.V, p), row(P.V, q), loc[static_cast<std::size_t>(p)], raw);
            count[static_cast<std::size_t>(e)] = static_cast<int>(raw.size() - b);
            if (P.org(P.he0[static_cast<std::size_t>(e)]) != p) {  // traced backwards: canonical order and left side
                std::reverse(raw.begin() + static_cast<std::ptrdiff_t>(b), raw.end());
                for (std::size_t j = b; j < raw.size(); ++j) raw[j].left = M.other(raw[j].edge, raw[j].left);
            }
            if (loc[static_cast<std::size_t>(q)] < 0) {
                loc[static_cast<std::size_t>(q)] = tq;
                queue.push_back(q);
            } else if (loc[static_cast<std::size_t>(q)] != tq) {
                throw Degenerate{};
            }
        }
    }
    if (static_cast<int>(queue.size()) != P.nv)
        throw InvalidInput("spherical_overlay: a mesh is not connected; both must cover the sphere once");
    start.assign(static_cast<std::size_t>(P.ne) + 1, 0);
    for (int e = 0; e < P.ne; ++e)
        start[static_cast<std::size_t>(e) + 1] = start[static_cast<std::size_t>(e)] + count[static_cast<std::size_t>(e)];
    hits.resize(raw.size());
    for (int e = 0; e < P.ne; ++e)
        std::copy_n(raw.begin() + first[static_cast<std::size_t>(e)], count[static_cast<std::size_t>(e)],
                    hits.begin() + start[static_cast<std::size_t>(e)]);
}

std::array<double, 3> face_bary(const Mesh& M, int t, const Vector3& x) {
    const Vector3 a = row(M.V, (*M.T)(t, 0)), b = row(M.V, (*M.T)(t, 1)), c = row(M.V, (*M.T)(t, 2));
    const double wa = x.dot(b.cross(c)), wb = a.dot(x.cross(c)), wc = a.dot(b.cross(x));
    const double sum = wa + wb + wc;
    return {wa / sum, wb / sum, wc / sum};
}

OverlayLocation at_vertex(const Mesh& M, int v) {
    const int h = M.corner[static_cast<std::size_t>(v)];
    OverlayLocation l;
    l.kind = OverlayLocation::Vertex;
    l.triangle = h / 3;
    l.bary[static_cast<std::size_t>(h % 3)] = 1.0;
    return l;
}

OverlayLocation in_face(const Mesh& M, int t, const Vector3& x) {
    OverlayLocation l;
    l.kind = OverlayLocation::Face;
    l.triangle = t;
    l.bary = face_bary(M, t, x);
    return l;
}

/// The crossings of A's edges with B's, each found by both traces and matched without new predicates.
/// Crossing c is hit c of A's trace: on A edge aedge[c] at position c − startA[aedge[c]] + 1, on B edge
/// hitsA[c].edge at position posB[c]; crossB[j] is the crossing of hit j of B's trace.
struct Crossings {
    std::vector<int> startA, startB;  ///< per edge of A (B): its hits in [start[e], start[e + 1])
    std::vector<int> locA, locB;      ///< per vertex of A (B): the triangle of B (A) containing it
    std::vector<Hit> hitsA, hitsB;
    std::vector<int> aedge, crossB, posB;
    std::vector<char> rleft;          ///< the B edge's canonical origin lies left of the A edge's canonical direction
    int count() const { return static_cast<int>(hitsA.size()); }
};

Crossings find_crossings(const Mesh& A, const Mesh& B) {
    Crossings x;
    trace_all(A, B, x.startA, x.hitsA, x.locA);
    trace_all(B, A, x.startB, x.hitsB, x.locB);
    const int nc = x.count();
    if (static_cast<int>(x.hitsB.size()) != nc) throw Degenerate{};
    x.aedge.resize(static_cast<std::size_t>(nc));
    for (int e = 0; e < A.ne; ++e)
        for (int c = x.startA[static_cast<std::size_t>(e)]; c < x.startA[static_cast<std::size_t>(e) + 1]; ++c)
            x.aedge[static_cast<std::size_t>(c)] = e;
    // the crossings of each B edge, bucketed (counting sort), then ordered along it by B's trace
    std::vector<int> bucket(static_cast<std::size_t>(B.ne) + 1, 0), bucketed(static_cast<std::size_t>(nc));
    for (int c = 0; c < nc; ++c) ++bucket[static_cast<std::size_t>(x.hitsA[static_cast<std::size_t>(c)].edge) + 1];
    for (int f = 0; f < B.ne; ++f) bucket[static_cast<std::size_t>(f) + 1] += bucket[static_cast<std::size_t>(f)];
    {
        std::vector<int> fill(bucket.begin(), bucket.end() - 1);
        for (int c = 0; c < nc; ++c)
            bucketed[static_cast<std::size_t>(fill[static_cast<std::size_t>(x.hitsA[static_cast<std::size_t>(c)].edge)]++)] = c;
    }
    x.crossB.resize(static_cast<std::size_t>(nc)), x.posB.resize(static_cast<std::size_t>(nc));
    for (int f = 0; f < B.ne; ++f) {
        const int b0 = x.startB[static_cast<std::size_t>(f)], b1 = x.startB[static_cast<std::size_t>(f) + 1];
        const int k0 = bucket[static_cast<std::size_t>(f)], k1 = bucket[static_cast<std::size_t>(f) + 1];
        if (b1 - b0 != k1 - k0) throw Degenerate{};
        for (int j = b0; j < b1; ++j) {
            const int e = x.hitsB[static_cast<std::size_t>(j)].edge;
            int found = -1;
            for (int k = k0; k < k1; ++k)
                if (x.aedge[static_cast<std::size_t>(bucketed[static_cast<std::size_t>(k)])] == e) found = bucketed[static_cast<std::size_t>(k)];
            if (found < 0) throw Degenerate{};
            x.crossB[static_cast<std::size_t>(j)] = found;
            x.posB[static_cast<std::size_t>(found)] = j - b0 + 1;
        }
    }
    x.rleft.resize(static_cast<std::size_t>(nc));
    for (int c = 0; c < nc; ++c) {
        const Hit& h = x.hitsA[static_cast<std::size_t>(c)];
        x.rleft[static_cast<std::size_t>(c)] = B.org(B.he0[static_cast<std::size_t>(h.edge)]) == h.left;
    }
    return x;
}

/// The half-edges of M_c: every edge of A and of B cut at its crossings into segments (A's first),
/// half-edge 2·segment + d (d = 0 along the edge's canonical direction, 1 against it). M_c vertices:
/// A's, then B's, then the crossings.
class OverlayGraph {
public:
    OverlayGraph(const Mesh& A, const Mesh& B, const Crossings& x)
        : A_(A), B_(B), x_(x), SA_(A.ne + x.count()), SB_(B.ne + x.count()), seg_edge_(static_cast<std::size_t>(SA_ + SB_)) {
        for (int e = 0; e < A.ne; ++e)
            for (int j = 0; j <= hits_on(true, e); ++j) seg_edge_[static_cast<std::size_t>(x.startA[static_cast<std::size_t>(e)] + e + j)] = e;
        for (int f = 0; f < B.ne; ++f)
            for (int j = 0; j <= hits_on(false, f); ++j)
                seg_edge_[static_cast<std::size_t>(SA_ + x.startB[static_cast<std::size_t>(f)] + f + j)] = f;
    }
    int half_edges() const { return 2 * (SA_ + SB_); }
    int segments() const { return SA_ + SB_; }

    /// The half-edge after h around the cell on its left: at a crossing, turn onto the other mesh's edge.
    int next(int h) const {
        const Segment s = decode(h);
        const std::vector<int>& start = s.in_a ? x_.startA : x_.startB;
        if (s.in_a) {
            const int he = A_.he0[static_cast<std::size_t>(s.edge)];
            if (s.d == 0) {
                if (s.j == s.k) return leave(true, next3(he));
                const int c = start[static_cast<std::size_t>(s.edge)] + s.j;
                const int f = x_.hitsA[static_cast<std::size_t>(c)].edge, m = x_.posB[static_cast<std::size_t>(c)];
                return x_.rleft[static_cast<std::size_t>(c)] ? segment_b(f, m - 1, 1) : segment_b(f, m, 0);
            }
            if (s.j == 0) return leave(true, next3(A_.twin[static_cast<std::size_t>(he)]));
            const int c = start[static_cast<std::size_t>(s.edge)] + s.j - 1;
            const int f = x_.hitsA[static_cast<std::size_t>(c)].edge, m = x_.posB[static_cast<std::size_t>(c)];
            return x_.rleft[static_cast<std::size_t>(c)] ? segment_b(f, m, 0) : segment_b(f, m - 1, 1);
        }
        const int he = B_.he0[static_cast<std::size_t>(s.edge)];
        if (s.d == 0) {
            if (s.j == s.k) return leave(false, next3(he));
            const int c = x_.crossB[static_cast<std::size_t>(start[static_cast<std::size_t>(s.edge)] + s.j)];
            const int a = x_.aedge[static_cast<std::size_t>(c)], m = position_on_a(c);
            return x_.rleft[static_cast<std::size_t>(c)] ? segment_a(a, m, 0) : segment_a(a, m - 1, 1);
        }
        if (s.j == 0) return leave(false, next3(B_.twin[static_cast<std::size_t>(he)]));
        const int c = x_.crossB[static_cast<std::size_t>(start[static_cast<std::size_t>(s.edge)] + s.j - 1)];
        const int a = x_.aedge[static_cast<std::size_t>(c)], m = position_on_a(c);
        return x_.rleft[static_cast<std::size_t>(c)] ? segment_a(a, m - 1, 1) : segment_a(a, m, 0);
    }

    /// The M_c vertex h starts at.
    int origin(int h) const {
        const Segment s = decode(h);
        return point(s.in_a, s.edge, s.d == 0 ? s.j : s.j + 1);
    }

    /// The triangle of h's own mesh on its left, and whether that mesh is A.
    int left_triangle(int h, bool& in_a) const {
        const int s = h >> 1, e = seg_edge_[static_cast<std::size_t>(s)];
        in_a = s < SA_;
        const Mesh& M = in_a ? A_ : B_;
        const int he = M.he0[static_cast<std::size_t>(e)];
        return ((h & 1) ? M.twin[static_cast<std::size_t>(he)] : he) / 3;
    }

private:
    struct Segment {
        bool in_a;
        int edge, j, d, k;  ///< its edge, its index along it (0..k), direction, the edge's crossings
    };
    int hits_on(bool in_a, int e) const {
        const std::vector<int>& start = in_a ? x_.startA : x_.startB;
        return start[static_cast<std::size_t>(e) + 1] - start[static_cast<std::size_t>(e)];
    }
    int segment_a(int e, int j, int d) const { return 2 * (x_.startA[static_cast<std::size_t>(e)] + e + j) + d; }
    int segment_b(int f, int j, int d) const { return 2 * (SA_ + x_.startB[static_cast<std::size_t>(f)] + f + j) + d; }
    /// The first segment of mesh half-edge h (A's when in_a), leaving its origin.
    int leave(bool in_a, int h) const {
        const Mesh& M = in_a ? A_ : B_;
        const int e = M.edge_of[static_cast<std::size_t>(h)];
        const bool forward = M.he0[static_cast<std::size_t>(e)] == h;
        if (in_a) return forward ? segment_a(e, 0, 0) : segment_a(e, hits_on(true, e), 1);
        return forward ? segment_b(e, 0, 0) : segment_b(e, hits_on(false, e), 1);
    }
    Segment decode(int h) const {
        Segment s;
        const int seg = h >> 1;
        s.d = h & 1;
        s.in_a = seg < SA_;
        s.edge = seg_edge_[static_cast<std::size_t>(seg)];
        const std::vector<int>& start = s.in_a ? x_.startA : x_.startB;
        s.j = (s.in_a ? seg : seg - SA_) - start[static_cast<std::size_t>(s.edge)] - s.edge;
        s.k = hits_on(s.in_a, s.edge);
        return s;
    }
    /// The M_c vertex at position j of an edge (0: its canonical origin, k + 1: its end).
    int point(bool in_a, int e, int j) const {
        const int k = hits_on(in_a, e);
        if (in_a) {
            if (j == 0) return A_.org(A_.he0[static_cast<std::size_t>(e)]);
            if (j == k + 1) return A_.dst(A_.he0[static_cast<std::size_t>(e)]);
            return A_.nv + B_.nv + x_.startA[static_cast<std::size_t>(e)] + j - 1;
        }
        if (j == 0) return A_.nv + B_.org(B_.he0[static_cast<std::size_t>(e)]);
        if (j == k + 1) return A_.nv + B_.dst(B_.he0[static_cast<std::size_t>(e)]);
        return A_.nv + B_.nv + x_.crossB[static_cast<std::size_t>(x_.startB[static_cast<std::size_t>(e)] + j - 1)];
    }
    int position_on_a(int c) const {
        return c - x_.startA[static_cast<std::size_t>(x_.aedge[static_cast<std::size_t>(c)])] + 1;
    }

    const Mesh& A_;
    const Mesh& B_;
    const Crossings& x_;
    int SA_, SB_;                 ///< segments of A's edges, of B's
    std::vector<int> seg_edge_;   ///< per segment: its edge (of A for the first SA_)
};

/// M_c's vertices and where each lies in A and in B: A's vertices, B's, then the crossings, each
/// constructed in double on A's arc and B's plane (§5.2.3 reads V_c-o, V_c-r from these locations).
void place_vertices(const Mesh& A, const Mesh& B, const Crossings& x, SphericalOverlay& out) {
    const int Va = A.nv, Vb = B.nv, nc = x.count();
    const int nvc = Va + Vb + nc;
    out.positions.resize(nvc, 3);
    out.in_a.assign(static_cast<std::size_t>(nvc), {});
    out.in_b.assign(static_cast<std::size_t>(nvc), {});
    for (int v = 0; v < Va; ++v) {
        out.positions.row(v) = A.V.row(v);
        out.in_a[static_cast<std::size_t>(v)] = at_vertex(A, v);
        out.in_b[static_cast<std::size_t>(v)] = in_face(B, x.locA[static_cast<std::size_t>(v)], row(A.V, v));
    }
    for (int v = 0; v < Vb; ++v) {
        out.positions.row(Va + v) = B.V.row(v);
        out.in_a[static_cast<std::size_t>(Va + v)] = in_face(A, x.locB[static_cast<std::size_t>(v)], row(B.V, v));
        out.in_b[static_cast<std::size_t>(Va + v)] = at_vertex(B, v);
    }
    for (int c = 0; c < nc; ++c) {
        const int ha = A.he0[static_cast<std::size_t>(x.aedge[static_cast<std::size_t>(c)])];
        const int hb = B.he0[static_cast<std::size_t>(x.hitsA[static_cast<std::size_t>(c)].edge)];
        const Vector3 p = row(A.V, A.org(ha)), q = row(A.V, A.dst(ha));
        const Vector3 r = row(B.V, B.org(hb)), s = row(B.V, B.dst(hb));
        const Vector3 nb = r.cross(s);
        const double wp = std::abs(nb.dot(q)), wq = std::abs(nb.dot(p));  // x on A's arc, on B's plane
        Vector3 point = wp * p + wq * q;
        point.normalize();
        OverlayLocation la;
        la.kind = OverlayLocation::Edge;
        la.triangle = ha / 3;
        la.bary[static_cast<std::size_t>(ha % 3)] = wp / (wp + wq);
        la.bary[static_cast<std::size_t>((ha % 3 + 1) % 3)] = wq / (wp + wq);
        const double wr = std::max(0.0, point.cross(s).dot(nb)), ws = std::max(0.0, r.cross(point).dot(nb));
        OverlayLocation lb;
        lb.kind = OverlayLocation::Edge;
        lb.triangle = hb / 3;
        lb.bary[static_cast<std::size_t>(hb % 3)] = wr / (wr + ws);
        lb.bary[static_cast<std::size_t>((hb % 3 + 1) % 3)] = ws / (wr + ws);
        out.positions.row(Va + Vb + c) = point.transpose();
        out.in_a[static_cast<std::size_t>(Va + Vb + c)] = la;
        out.in_b[static_cast<std::size_t>(Va + Vb + c)] = lb;
    }
}

/// The cells (`next` cycles: convex, ≤ 6 sides, each inside one A and one B triangle), fan-triangulated.
void triangulate_cells(const Crossings& x, const OverlayGraph& graph, int vertex_count, SphericalOverlay& out) {
    const int H = graph.half_edges(), Va = static_cast<int>(x.locA.size());
    std::vector<char> seen(static_cast<std::size_t>(H), 0);
    std::vector<int> tris, tin_a, tin_b, cycle;
    tris.reserve(static_cast<std::size_t>(3 * (2 * vertex_count)));
    int cells = 0;
    for (int h0 = 0; h0 < H; ++h0) {
        if (seen[static_cast<std::size_t>(h0)]) continue;
        cycle.clear();
        int fa = -1, fb = -1;
        for (int h = h0; !seen[static_cast<std::size_t>(h)]; h = graph.next(h)) {
            seen[static_cast<std::size_t>(h)] = 1;
            cycle.push_back(graph.origin(h));
            bool in_a = false;
            const int t = graph.left_triangle(h, in_a);
            if (in_a && fa < 0) fa = t;
            if (!in_a && fb < 0) fb = t;
            if (cycle.size() > 64) throw Error("spherical_overlay: internal error (a cell with more than 64 sides)");
        }
        if (!seen[static_cast<std::size_t>(h0)] || cycle.size() < 3)
            throw Error("spherical_overlay: internal error (a cell with fewer than 3 sides)");
        if (fa < 0) fa = x.locB[static_cast<std::size_t>(cycle[0] - Va)];  // a B triangle inside an A triangle
        if (fb < 0) fb = x.locA[static_cast<std::size_t>(cycle[0])];       // an A triangle inside a B triangle
        ++cells;
        for (std::size_t i = 1; i + 1 < cycle.size(); ++i) {
            tris.insert(tris.end(), {cycle[0], cycle[i], cycle[i + 1]});
            tin_a.push_back(fa);
            tin_b.push_back(fb);
        }
    }
    out.triangles.resize(static_cast<Eigen::Index>(tin_a.size()), 3);
    std::copy(tris.begin(), tris.end(), out.triangles.data());
    out.triangle_in_a = std::move(tin_a);
    out.triangle_in_b = std::move(tin_b);
    out.cells = cells;
}

/// One attempt: trace and match the crossings, place M_c's vertices, triangulate its cells; throws
/// Degenerate on a coincidence.
void overlay_once(const Mesh& A, const Mesh& B, SphericalOverlay& out) {
    const Crossings x = find_crossings(A, B);
    const OverlayGraph graph(A, B, x);
    place_vertices(A, B, x, out);
    triangulate_cells(x, graph, A.nv + B.nv + x.count(), out);
    out.a_vertices = A.nv;
    out.b_vertices = B.nv;
    out.crossings = x.count();
    out.overlay_edges = graph.segments();
}

}  // namespace

Vector3 location_point(const OverlayLocation& at, const RowMatrixX3i& T, const RowMatrixX3d& X) {
    Vector3 p = Vector3::Zero();
    for (int k = 0; k < 3; ++k)
        if (at.bary[static_cast<std::size_t>(k)] != 0.0) p += at.bary[static_cast<std::size_t>(k)] * row(X, T(at.triangle, k));
    return p;
}

RowMatrixX3d location_points(const std::vector<OverlayLocation>& at, const RowMatrixX3i& T, const RowMatrixX3d& X) {
    RowMatrixX3d P(static_cast<Eigen::Index>(at.size()), 3);
    for (std::size_t v = 0; v < at.size(); ++v) P.row(static_cast<Eigen::Index>(v)) = location_point(at[v], T, X).transpose();
    return P;
}

std::array<double, 3> weights_in_triangle(const OverlayLocation& at, const RowMatrixX3i& T, int t) {
    std::array<double, 3> weights{0, 0, 0};
    for (int a = 0; a < 3; ++a) {
        if (at.bary[static_cast<std::size_t>(a)] == 0.0) continue;
        const int vertex = T(at.triangle, a);
        int b = 0;
        while (b < 3 && T(t, b) != vertex) ++b;
        if (b == 3)
            throw Error("overlay location: vertex " + std::to_string(vertex) + " is not a corner of triangle " +
                        std::to_string(t) + " that should hold it (internal error)");
        weights[static_cast<std::size_t>(b)] += at.bary[static_cast<std::size_t>(a)];
    }
    return weights;
}

SphericalOverlay spherical_overlay(const RowMatrixX3d& Va, const RowMatrixX3i& Ta, const RowMatrixX3d& Vb,
                                   const RowMatrixX3i& Tb, const OverlayOptions& options) {
    const auto t0 = std::chrono::steady_clock::now();
    Mesh A, B;
    build(A, Va, Ta, "A");
    build(B, Vb, Tb, "B");
    check_positive(A, "A");
    check_positive(B, "B");
    SphericalOverlay out;
    std::uint64_t state = options.seed;
    double angle = options.rotation_angle;
    for (int attempt = 1;; ++attempt) {
        try {
            if (attempt > 1) {  // the rotated B must still be fold-free (rounding of det ~1e-17 triangles)
                for (int t = 0; t < B.nt; ++t)
                    if (sphere_orientation(row(B.V, Tb(t, 0)), row(B.V, Tb(t, 1)), row(B.V, Tb(t, 2))) <= 0) throw Degenerate{};
            }
            overlay_once(A, B, out);
            out.attempts = attempt;
            break;
        } catch (const Degenerate&) {
            if (attempt >= options.max_rotation_attempts)
                throw Error("spherical_overlay: degenerate input even after " + std::to_string(attempt - 1) +
                            " rotations of B; raise max_rotation_attempts or rotation_angle");
        }
        Vector3 axis;
        do {
            for (int k = 0; k < 3; ++k)
                axis[k] = unit_real(splitmix64(state)) * 2.0 - 1.0;
        } while (axis.norm() < 0.1 || axis.norm() > 1.0);
        out.rotation = Eigen::AngleAxisd(angle, axis.normalized()).toRotationMatrix();
        out.rotated = true;
        angle *= 2;
        B.V = Vb * out.rotation.transpose();
        for (int v = 0; v < B.nv; ++v) B.V.row(v).normalize();
    }
    for (Eigen::Index t = 0; t < out.triangles.rows(); ++t)
        if (sphere_orientation(out.positions.row(out.triangles(t, 0)).transpose(), out.positions.row(out.triangles(t, 1)).transpose(),
                   out.positions.row(out.triangles(t, 2)).transpose()) <= 0)
            ++out.inverted_triangles;
    out.total_ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
    return out;
}

}  // namespace shapeblend
