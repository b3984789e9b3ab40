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

/// One attempt; throws Degenerate on a coincidence.
void overlay_once(const Mesh& A, const Mesh& B, SphericalOverlay& out) {
    std::vector<int> startA, startB, locA, locB;  // locA[v]: triangle of B containing A's vertex v
    std::vector<Hit> hitsA, hitsB;
    trace_all(A, B, startA, hitsA, locA);
    trace_all(B, A, startB, hitsB, locB);
    const int nc = static_cast<int>(hitsA.size());
    if (static_cast<int>(hitsB.size()) != nc) throw Degenerate{};
    // crossing c = index into hitsA: A edge aedge[c] (position c - startA[e] + 1), B edge hitsA[c].edge
    std::vector<int> aedge(static_cast<std::size_t>(nc));
    for (int e = 0; e < A.ne; ++e)
        for (int c = startA[static_cast<std::size_t>(e)]; c < startA[static_cast<std::size_t>(e) + 1]; ++c)
            aedge[static_cast<std::size_t>(c)] = e;
    // match: crossings of each B edge, ordered along it (from B's trace), without new predicates
    std::vector<int> bucket(static_cast<std::size_t>(B.ne) + 1, 0), bucketed(static_cast<std::size_t>(nc));
    for (int c = 0; c < nc; ++c) ++bucket[static_cast<std::size_t>(hitsA[static_cast<std::size_t>(c)].edge) + 1];
    for (int f = 0; f < B.ne; ++f) bucket[static_cast<std::size_t>(f) + 1] += bucket[static_cast<std::size_t>(f)];
    {
        std::vector<int> fill(bucket.begin(), bucket.end() - 1);
        for (int c = 0; c < nc; ++c)
            bucketed[static_cast<std::size_t>(fill[static_cast<std::size_t>(hitsA[static_cast<std::size_t>(c)].edge)]++)] = c;
    }
    std::vector<int> crossB(static_cast<std::size_t>(nc)), posB(static_cast<std::size_t>(nc));
    for (int f = 0; f < B.ne; ++f) {
        const int b0 = startB[static_cast<std::size_t>(f)], b1 = startB[static_cast<std::size_t>(f) + 1];
        const int k0 = bucket[static_cast<std::size_t>(f)], k1 = bucket[static_cast<std::size_t>(f) + 1];
        if (b1 - b0 != k1 - k0) throw Degenerate{};
        for (int j = b0; j < b1; ++j) {
            const int e = hitsB[static_cast<std::size_t>(j)].edge;
            int found = -1;
            for (int k = k0; k < k1; ++k)
                if (aedge[static_cast<std::size_t>(bucketed[static_cast<std::size_t>(k)])] == e) found = bucketed[static_cast<std::size_t>(k)];
            if (found < 0) throw Degenerate{};
            crossB[static_cast<std::size_t>(j)] = found;
            posB[static_cast<std::size_t>(found)] = j - b0 + 1;
        }
    }
    // rleft[c]: B edge's canonical origin lies left of A edge's canonical direction
    std::vector<char> rleft(static_cast<std::size_t>(nc));
    for (int c = 0; c < nc; ++c) {
        const Hit& h = hitsA[static_cast<std::size_t>(c)];
        rleft[static_cast<std::size_t>(c)] = B.org(B.he0[static_cast<std::size_t>(h.edge)]) == h.left;
    }

    // segments and half-edges of M_c: half-edge 2·seg + (0 forward | 1 backward along the canonical edge)
    const int SA = A.ne + nc, SB = B.ne + nc;
    auto segA = [&](int e, int j, int d) { return 2 * (startA[static_cast<std::size_t>(e)] + e + j) + d; };
    auto segB = [&](int f, int j, int d) { return 2 * (SA + startB[static_cast<std::size_t>(f)] + f + j) + d; };
    std::vector<int> seg_edge(static_cast<std::size_t>(SA + SB));
    for (int e = 0; e < A.ne; ++e)
        for (int j = 0; j <= startA[static_cast<std::size_t>(e) + 1] - startA[static_cast<std::size_t>(e)]; ++j)
            seg_edge[static_cast<std::size_t>(startA[static_cast<std::size_t>(e)] + e + j)] = e;
    for (int f = 0; f < B.ne; ++f)
        for (int j = 0; j <= startB[static_cast<std::size_t>(f) + 1] - startB[static_cast<std::size_t>(f)]; ++j)
            seg_edge[static_cast<std::size_t>(SA + startB[static_cast<std::size_t>(f)] + f + j)] = f;
    const int Va = A.nv, Vb = B.nv;
    auto leaveA = [&](int h) {  // first segment of A half-edge h
        const int e = A.edge_of[static_cast<std::size_t>(h)];
        if (A.he0[static_cast<std::size_t>(e)] == h) return segA(e, 0, 0);
        return segA(e, startA[static_cast<std::size_t>(e) + 1] - startA[static_cast<std::size_t>(e)], 1);
    };
    auto leaveB = [&](int h) {
        const int f = B.edge_of[static_cast<std::size_t>(h)];
        if (B.he0[static_cast<std::size_t>(f)] == h) return segB(f, 0, 0);
        return segB(f, startB[static_cast<std::size_t>(f) + 1] - startB[static_cast<std::size_t>(f)], 1);
    };
    // origin vertex and next half-edge
    auto decode = [&](int h, bool& isA, int& e, int& j, int& d, int& k) {
        const int s = h >> 1;
        d = h & 1;
        isA = s < SA;
        e = seg_edge[static_cast<std::size_t>(s)];
        const auto& st = isA ? startA : startB;
        j = (isA ? s : s - SA) - st[static_cast<std::size_t>(e)] - e;
        k = st[static_cast<std::size_t>(e) + 1] - st[static_cast<std::size_t>(e)];
    };
    auto point = [&](bool isA, int e, int j) {  // M_c vertex at position j of edge e (0: origin, k+1: end)
        if (isA) {
            const int k = startA[static_cast<std::size_t>(e) + 1] - startA[static_cast<std::size_t>(e)];
            if (j == 0) return A.org(A.he0[static_cast<std::size_t>(e)]);
            if (j == k + 1) return A.dst(A.he0[static_cast<std::size_t>(e)]);
            return Va + Vb + startA[static_cast<std::size_t>(e)] + j - 1;
        }
        const int k = startB[static_cast<std::size_t>(e) + 1] - startB[static_cast<std::size_t>(e)];
        if (j == 0) return Va + B.org(B.he0[static_cast<std::size_t>(e)]);
        if (j == k + 1) return Va + B.dst(B.he0[static_cast<std::size_t>(e)]);
        return Va + Vb + crossB[static_cast<std::size_t>(startB[static_cast<std::size_t>(e)] + j - 1)];
    };
    auto posA = [&](int c) { return c - startA[static_cast<std::size_t>(aedge[static_cast<std::size_t>(c)])] + 1; };
    auto next = [&](int h) {
        bool isA;
        int e, j, d, k;
        decode(h, isA, e, j, d, k);
        if (isA) {
            if (d == 0) {
                if (j == k) return leaveA(next3(A.he0[static_cast<std::size_t>(e)]));
                const int c = startA[static_cast<std::size_t>(e)] + j;
                const int f = hitsA[static_cast<std::size_t>(c)].edge, m = posB[static_cast<std::size_t>(c)];
                return rleft[static_cast<std::size_t>(c)] ? segB(f, m - 1, 1) : segB(f, m, 0);
            }
            if (j == 0) return leaveA(next3(A.twin[static_cast<std::size_t>(A.he0[static_cast<std::size_t>(e)])]));
            const int c = startA[static_cast<std::size_t>(e)] + j - 1;
            const int f = hitsA[static_cast<std::size_t>(c)].edge, m = posB[static_cast<std::size_t>(c)];
            return rleft[static_cast<std::size_t>(c)] ? segB(f, m, 0) : segB(f, m - 1, 1);
        }
        if (d == 0) {
            if (j == k) return leaveB(next3(B.he0[static_cast<std::size_t>(e)]));
            const int c = crossB[static_cast<std::size_t>(startB[static_cast<std::size_t>(e)] + j)];
            const int a = aedge[static_cast<std::size_t>(c)], m = posA(c);
            return rleft[static_cast<std::size_t>(c)] ? segA(a, m, 0) : segA(a, m - 1, 1);
        }
        if (j == 0) return leaveB(next3(B.twin[static_cast<std::size_t>(B.he0[static_cast<std::size_t>(e)])]));
        const int c = crossB[static_cast<std::size_t>(startB[static_cast<std::size_t>(e)] + j - 1)];
        const int a = aedge[static_cast<std::size_t>(c)], m = posA(c);
        return rleft[static_cast<std::size_t>(c)] ? segA(a, m - 1, 1) : segA(a, m, 0);
    };
    auto origin = [&](int h) {
        bool isA;
        int e, j, d, k;
        decode(h, isA, e, j, d, k);
        return point(isA, e, d == 0 ? j : j + 1);
    };

    // vertices and their locations
    const int nvc = Va + Vb + nc;
    out.positions.resize(nvc, 3);
    out.in_a.assign(static_cast<std::size_t>(nvc), {});
    out.in_b.assign(static_cast<std::size_t>(nvc), {});
    for (int v = 0; v < Va; ++v) {
        out.positions.row(v) = A.V.row(v);
        out.in_a[static_cast<std::size_t>(v)] = at_vertex(A, v);
        out.in_b[static_cast<std::size_t>(v)] = in_face(B, locA[static_cast<std::size_t>(v)], row(A.V, v));
    }
    for (int v = 0; v < Vb; ++v) {
        out.positions.row(Va + v) = B.V.row(v);
        out.in_a[static_cast<std::size_t>(Va + v)] = in_face(A, locB[static_cast<std::size_t>(v)], row(B.V, v));
        out.in_b[static_cast<std::size_t>(Va + v)] = at_vertex(B, v);
    }
    for (int c = 0; c < nc; ++c) {
        const int ha = A.he0[static_cast<std::size_t>(aedge[static_cast<std::size_t>(c)])];
        const int hb = B.he0[static_cast<std::size_t>(hitsA[static_cast<std::size_t>(c)].edge)];
        const Vector3 p = row(A.V, A.org(ha)), q = row(A.V, A.dst(ha));
        const Vector3 r = row(B.V, B.org(hb)), s = row(B.V, B.dst(hb));
        const Vector3 nb = r.cross(s);
        const double wp = std::abs(nb.dot(q)), wq = std::abs(nb.dot(p));  // x on A's arc, on B's plane
        Vector3 x = wp * p + wq * q;
        x.normalize();
        OverlayLocation la;
        la.kind = OverlayLocation::Edge;
        la.triangle = ha / 3;
        la.bary[static_cast<std::size_t>(ha % 3)] = wp / (wp + wq);
        la.bary[static_cast<std::size_t>((ha % 3 + 1) % 3)] = wq / (wp + wq);
        const double wr = std::max(0.0, x.cross(s).dot(nb)), ws = std::max(0.0, r.cross(x).dot(nb));
        OverlayLocation lb;
        lb.kind = OverlayLocation::Edge;
        lb.triangle = hb / 3;
        lb.bary[static_cast<std::size_t>(hb % 3)] = wr / (wr + ws);
        lb.bary[static_cast<std::size_t>((hb % 3 + 1) % 3)] = ws / (wr + ws);
        out.positions.row(Va + Vb + c) = x.transpose();
        out.in_a[static_cast<std::size_t>(Va + Vb + c)] = la;
        out.in_b[static_cast<std::size_t>(Va + Vb + c)] = lb;
    }

    // cells: `next` cycles; fan-triangulated
    const int H = 2 * (SA + SB);
    std::vector<char> seen(static_cast<std::size_t>(H), 0);
    std::vector<int> tris, tin_a, tin_b, cycle;
    tris.reserve(static_cast<std::size_t>(3 * (2 * nvc)));
    int cells = 0;
    for (int h0 = 0; h0 < H; ++h0) {
        if (seen[static_cast<std::size_t>(h0)]) continue;
        cycle.clear();
        int fa = -1, fb = -1;
        for (int h = h0; !seen[static_cast<std::size_t>(h)]; h = next(h)) {
            seen[static_cast<std::size_t>(h)] = 1;
            cycle.push_back(origin(h));
            const int s = h >> 1, e = seg_edge[static_cast<std::size_t>(s)];
            if (s < SA) {
                if (fa < 0) fa = ((h & 1) ? A.twin[static_cast<std::size_t>(A.he0[static_cast<std::size_t>(e)])] : A.he0[static_cast<std::size_t>(e)]) / 3;
            } else if (fb < 0) {
                fb = ((h & 1) ? B.twin[static_cast<std::size_t>(B.he0[static_cast<std::size_t>(e)])] : B.he0[static_cast<std::size_t>(e)]) / 3;
            }
            if (cycle.size() > 64) throw Error("spherical_overlay: internal error (a cell with more than 64 sides)");
        }
        if (!seen[static_cast<std::size_t>(h0)] || cycle.size() < 3)
            throw Error("spherical_overlay: internal error (a cell with fewer than 3 sides)");
        if (fa < 0) fa = locB[static_cast<std::size_t>(cycle[0] - Va)];  // a B triangle inside an A triangle
        if (fb < 0) fb = locA[static_cast<std::size_t>(cycle[0])];       // an A triangle inside a B triangle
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
    out.a_vertices = Va;
    out.b_vertices = Vb;
    out.crossings = nc;
    out.cells = cells;
    out.overlay_edges = SA + SB;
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
