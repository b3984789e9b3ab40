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
