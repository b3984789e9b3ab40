"""Independent numpy reference implementations the binding tests compare against.

Nothing here calls shapeblend's engine: each function restates a formula of DESIGN.md or
seed 000 in plain numpy, slowly and obviously, so that a test comparing the engine with it
fails when the engine is wrong.
"""
from __future__ import annotations

import numpy as np


def polygons(shape) -> list[np.ndarray]:
    """The polygons of a shapeblend.Shape (or a MorphSequence) as a list of index arrays."""
    off = np.asarray(shape.face_offsets)
    idx = np.asarray(shape.face_indices)
    return [idx[off[f]:off[f + 1]] for f in range(len(off) - 1)]


def fan_triangles(shape) -> tuple[np.ndarray, np.ndarray]:
    """(T, 3) fan triangles (p0, pi, pi+1) of every polygon and (T,) the polygon of each."""
    tris, face = [], []
    for f, poly in enumerate(polygons(shape)):
        for k in range(1, len(poly) - 1):
            tris.append((poly[0], poly[k], poly[k + 1]))
            face.append(f)
    return np.array(tris, dtype=np.int64).reshape(-1, 3), np.array(face, dtype=np.int64)


def surface_frame(vertices: np.ndarray, triangles: np.ndarray) -> tuple[np.ndarray, float]:
    """(centroid, size) of DESIGN.md "Placement" / seed 000 §3: the area-weighted surface
    centroid and the diameter of the smallest sphere about it holding every face vertex."""
    a, b, c = (vertices[triangles[:, i]] for i in range(3))
    area = 0.5 * np.linalg.norm(np.cross(b - a, c - a), axis=1)
    centroid = (area[:, None] * (a + b + c)).sum(0) / 3.0 / area.sum()
    used = vertices[np.unique(triangles)]
    size = 2.0 * float(np.linalg.norm(used - centroid, axis=1).max())
    return centroid, size


def directed_hausdorff(X: np.ndarray, Y: np.ndarray) -> float:
    """h(X, Y) = max_x min_y |x - y| (seed 000 eq. 1), brute force."""
    d = np.sqrt(((X[:, None, :] - Y[None, :, :]) ** 2).sum(-1))
    return float(d.min(axis=1).max())


def hausdorff(X: np.ndarray, Y: np.ndarray) -> float:
    """dH(X, Y) = max{h(X, Y), h(Y, X)} (seed 000 eq. 2)."""
    return max(directed_hausdorff(X, Y), directed_hausdorff(Y, X))


def greedy_matching(source: list, target: list, theta: float) -> list[tuple[int, int, float]]:
    """Seed 000 §4 as written: repeatedly take the globally smallest remaining dH; below θ the
    pair matches and both parts leave; stop when the smallest is not below θ. Ties by
    (source id, target id). Two one-part shapes always match (DESIGN.md / engine contract)."""
    D = np.array([[hausdorff(s, t) for t in target] for s in source]).reshape(len(source), len(target))
    if len(source) == 1 and len(target) == 1:
        return [(0, 0, float(D[0, 0]))]
    candidates = sorted((float(D[s, t]), s, t) for s in range(len(source)) for t in range(len(target)))
    used_s, used_t, pairs = set(), set(), []
    for d, s, t in candidates:
        if not d < theta:
            break
        if s in used_s or t in used_t:
            continue
        used_s.add(s), used_t.add(t)
        pairs.append((s, t, d))
    return pairs


def renumbered(labels) -> tuple[np.ndarray, np.ndarray]:
    """(part index of each face, ascending unique labels): DESIGN.md "labels renumbered"."""
    unique, inverse = np.unique(np.asarray(labels, dtype=np.int64), return_inverse=True)
    return inverse, unique


def loose_parts(vertex_count: int, polys: list) -> np.ndarray:
    """Connected components of the faces through shared vertices, numbered in order of each
    component's first face (as Blender's "Separate by Loose Parts" would find them)."""
    parent = list(range(vertex_count))

    def find(x):
        while parent[x] != x:
            parent[x] = parent[parent[x]]
            x = parent[x]
        return x

    for poly in polys:
        for v in poly[1:]:
            ra, rb = find(int(poly[0])), find(int(v))
            parent[max(ra, rb)] = min(ra, rb)
    order, labels = {}, []
    for poly in polys:
        root = find(int(poly[0]))
        labels.append(order.setdefault(root, len(order)))
    return np.array(labels, dtype=np.int64)


def point_surface_distance(P: np.ndarray, V: np.ndarray, T: np.ndarray, chunk: int = 256) -> np.ndarray:
    """(N,) distance of every point P (N, 3) to the triangle surface (V, T), brute force: per
    triangle the distance to its plane where the projection falls inside (all barycentric
    coordinates >= 0), else the distance to the nearest of its three edges."""
    a, b, c = V[T[:, 0]], V[T[:, 1]], V[T[:, 2]]
    n = np.cross(b - a, c - a)
    n2 = np.einsum("ij,ij->i", n, n)
    ok = n2 > 0

    def segment(p, s0, s1):  # p (k, 1, 3), s0/s1 (1, t, 3) -> (k, t)
        d = s1 - s0
        t = np.clip(np.einsum("ktj,ktj->kt", p - s0, np.broadcast_to(d, (p.shape[0],) + d.shape[1:]))
                    / np.maximum(np.einsum("ktj,ktj->kt", d, d), 1e-300), 0.0, 1.0)
        return np.linalg.norm(p - (s0 + t[..., None] * d), axis=-1)

    out = np.empty(len(P))
    for start in range(0, len(P), chunk):
        p = P[start:start + chunk, None, :]
        w = p - a[None]
        # barycentric signs: the point's projection is inside when it is left of all three edges
        inside = ok[None] & (np.einsum("ktj,tj->kt", np.cross(b - a, w), n) >= 0) \
            & (np.einsum("ktj,tj->kt", np.cross(c - b, p - b[None]), n) >= 0) \
            & (np.einsum("ktj,tj->kt", np.cross(a - c, p - c[None]), n) >= 0)
        plane = np.abs(np.einsum("ktj,tj->kt", w, n)) / np.sqrt(np.where(ok, n2, 1.0))[None]
        edges = np.minimum(np.minimum(segment(p, a[None], b[None]), segment(p, b[None], c[None])),
                           segment(p, c[None], a[None]))
        out[start:start + chunk] = np.where(inside, plane, edges).min(axis=1)
    return out


def surface_moments(V: np.ndarray, T: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(centroid (3,), covariance (3, 3)) of the surface of triangles T: area-weighted, in closed form
    per triangle (the integral of x x^T over a triangle is A/12 (sum of v_i v_i^T + s s^T), s = v_0+v_1+v_2)."""
    a, b, c = (V[T[:, i]] for i in range(3))
    area = 0.5 * np.linalg.norm(np.cross(b - a, c - a), axis=1)
    s = a + b + c
    total = area.sum()
    centroid = (area[:, None] * s).sum(0) / 3.0 / total
    second = sum(np.einsum("t,ti,tj->ij", area / 12.0, x, x) for x in (a, b, c, s)) / total
    return centroid, second - np.outer(centroid, centroid)


def vertex_correspondence(Vo: np.ndarray, To: np.ndarray, Vr: np.ndarray, Tr: np.ndarray) -> tuple[dict, set]:
    """Seed 000 §5.1 for one part pair, as written: principal axes of both surfaces (§5.1.1); M turns
    the original's first axis onto the reference axis closest to it (eq. 4; the identity when either
    axis is not defined, its variance within 5 % of the largest of another's); every original facet
    takes the reference facet whose centroid offset is nearest to M (p - o) (eq. 6) and the cyclic
    shift of its corners with the least sum of vector differences (§5.1.2); v_ave of a vertex is the
    mean of its corresponding vertex set (eq. 7). Brute force. Returns ({vertex: v_ave (3,)}, the
    vertices whose facets had a tie in the nearest-facet choice, which the engine may break either way)."""
    def axes(T, V):
        centroid, covariance = surface_moments(V, T)
        variances, vectors = np.linalg.eigh(covariance)
        return centroid, variances[::-1], vectors[:, ::-1]

    def defined(variances, i):
        return all(abs(variances[i] - variances[j]) > 0.05 * variances[0] for j in range(3) if j != i)

    co, vo, Ao = axes(To, Vo)
    cr, vr, Ar = axes(Tr, Vr)
    e = Ao[:, 0]
    closest = int(np.argmax(np.abs(Ar.T @ e)))
    er = Ar[:, closest] * (1.0 if Ar[:, closest] @ e >= 0 else -1.0)
    M = np.eye(3)
    n = np.cross(e, er)
    if np.linalg.norm(n) >= 1e-12 and defined(vo, 0) and defined(vr, closest):
        n /= np.linalg.norm(n)
        M = np.column_stack([er, n, np.cross(n, er)]) @ np.column_stack([e, n, np.cross(n, e)]).T
    ref_centroids = Vr[Tr].mean(axis=1)
    offsets = ref_centroids - cr
    sets, ambiguous = {}, set()
    for tri in To:
        p = Vo[tri].mean(axis=0)
        d = np.linalg.norm(offsets - M @ (p - co), axis=1)
        r = int(np.argmin(d))
        if np.count_nonzero(d <= d[r] * (1 + 1e-12) + 1e-15) > 1:
            ambiguous.update(int(v) for v in tri)
        a = (M @ (Vo[tri] - p).T).T
        b = Vr[Tr[r]] - ref_centroids[r]
        shift = min(range(3), key=lambda s: sum(np.linalg.norm(a[k] - b[(k + s) % 3]) for k in range(3)))
        for k in range(3):
            sets.setdefault(int(tri[k]), set()).add(int(Tr[r][(k + shift) % 3]))
    return {v: Vr[sorted(ids)].mean(axis=0) for v, ids in sets.items()}, ambiguous


def euler_characteristic(indices: np.ndarray, offsets: np.ndarray) -> int:
    """V - E + F of a polygon mesh (V: the vertices its faces use; E: distinct undirected edges)."""
    sizes = np.diff(offsets)
    nxt = np.arange(len(indices)) + 1
    nxt[offsets[1:] - 1] = offsets[:-1]
    edges = np.sort(np.stack([indices, indices[nxt]], 1), axis=1)
    return len(np.unique(indices)) - len(np.unique(edges, axis=0)) + len(sizes)
