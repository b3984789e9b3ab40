"""Procedural sample meshes: primitives, a table and two aircraft (numpy only, deterministic).

Every part of every sample is a closed, watertight polygon mesh whose polygons wind
counter-clockwise seen from outside (normals point outward). Vertices are welded within a
part and never shared between parts. Aircraft follow the conventions of the real data they
imitate: Y up, X along the fuselage with the nose towards +X, Z along the span (right wing
at +Z, left at -Z), units roughly metres, mirror-symmetric about the plane z = 0.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Callable, Optional, Sequence

import numpy as np

__all__ = [
    "SampleMesh", "box", "uv_sphere", "ellipsoid", "cylinder", "loft", "combine", "table",
    "light_plane", "airliner", "plane_pair",
]


@dataclass(frozen=True, eq=False)
class SampleMesh:
    """Polygon mesh with one part label per face.

    vertices (V, 3) float64; face_indices (sum of polygon sizes,) int32, all polygons'
    vertex indices concatenated; face_offsets (F + 1,) int32, polygon f is
    face_indices[face_offsets[f]:face_offsets[f + 1]] and face_offsets[0] == 0;
    parts (F,) int32 labels in 0..P-1; part_names P strings.
    """

    vertices: np.ndarray
    face_indices: np.ndarray
    face_offsets: np.ndarray
    parts: np.ndarray
    part_names: tuple[str, ...]

    def __post_init__(self):
        fields = dict(
            vertices=np.ascontiguousarray(self.vertices, dtype=np.float64).reshape(-1, 3),
            face_indices=np.ascontiguousarray(self.face_indices, dtype=np.int32).reshape(-1),
            face_offsets=np.ascontiguousarray(self.face_offsets, dtype=np.int32).reshape(-1),
            parts=np.ascontiguousarray(self.parts, dtype=np.int32).reshape(-1),
            part_names=tuple(str(n) for n in self.part_names),
        )
        for k, v in fields.items():
            object.__setattr__(self, k, v)
        off = self.face_offsets
        if len(off) == 0 or off[0] != 0 or off[-1] != len(self.face_indices):
            raise ValueError("face_offsets must start at 0 and end at len(face_indices)")
        if len(self.parts) != len(off) - 1:
            raise ValueError("parts must have one label per face")

    def to_shape(self, name: str = "sample"):
        """This mesh as a shapeblend.Shape with its parts (needs the compiled engine)."""
        from .shape import Shape
        return Shape.from_polygons(self.vertices, self.face_indices, self.face_offsets, self.parts, name=name,
                                   part_names=dict(enumerate(self.part_names)))

    @property
    def num_faces(self) -> int:
        return len(self.face_offsets) - 1

    @property
    def num_parts(self) -> int:
        return len(self.part_names)

    def polygons(self) -> list:
        """List of F int32 arrays, the vertex indices of each polygon."""
        return np.split(self.face_indices, self.face_offsets[1:-1])

    def triangles(self) -> np.ndarray:
        """(T, 3) int32 fan triangulation of all polygons (face f gives len(f) - 2 triangles, in order)."""
        off, fi = self.face_offsets, self.face_indices
        ntri = np.diff(off) - 2
        fid = np.repeat(np.arange(len(ntri)), ntri)
        k = np.arange(len(fid)) - np.repeat(np.cumsum(ntri) - ntri, ntri)
        start = off[:-1][fid]
        return np.stack([fi[start], fi[start + k + 1], fi[start + k + 2]], axis=1)

    def part(self, p) -> "SampleMesh":
        """Part p (index or name) as a one-part mesh holding only the vertices it uses."""
        if isinstance(p, str):
            p = self.part_names.index(p)
        sel = np.flatnonzero(self.parts == p)
        sizes = np.diff(self.face_offsets)[sel]
        idx = self.face_indices[_ranges(self.face_offsets[sel], sizes)]
        used, inv = np.unique(idx, return_inverse=True)
        return SampleMesh(self.vertices[used], inv.reshape(-1), _offsets(sizes),
                          np.zeros(len(sel)), (self.part_names[p],))

    def to_obj(self, path: str) -> None:
        """Write a Wavefront OBJ file with one object ('o' record) per part."""
        lines = ["v %.9g %.9g %.9g" % tuple(v) for v in self.vertices]
        polys = self.polygons()
        for p, name in enumerate(self.part_names):
            lines.append("o " + name)
            lines += ["f " + " ".join(str(i + 1) for i in polys[f]) for f in np.flatnonzero(self.parts == p)]
        with open(path, "w") as fh:
            fh.write("\n".join(lines) + "\n")


# --------------------------------------------------------------------------- generic helpers

def _ranges(starts, sizes):
    """Concatenation of arange(s, s + n) for each (s, n): (sum(sizes),) int64."""
    starts, sizes = np.asarray(starts, np.int64), np.asarray(sizes, np.int64)
    return np.repeat(starts - (np.cumsum(sizes) - sizes), sizes) + np.arange(sizes.sum())


def _offsets(sizes):
    """(F + 1,) offsets from (F,) polygon sizes."""
    return np.concatenate([[0], np.cumsum(sizes)])


def _lerp(a, b, t):
    """a + (b - a) t that returns a and b exactly at t = 0 and t = 1."""
    return np.asarray(a, float) * (1 - t) + np.asarray(b, float) * t


def _ring_cos_sin(n):
    """cos, sin of the n angles 2 pi i / n, (n,) each, exactly mirror-symmetric (sin[i] == -sin[n-i])."""
    i = np.arange(n)
    k = np.minimum(i, n - i)
    c, s = np.cos(2 * np.pi * k / n), np.abs(np.sin(2 * np.pi * k / n))
    s = np.where(2 * i < n, s, -s)
    s[(i == 0) | (2 * i == n)] = 0.0
    return c, s


def _grid_quads(nu, nv, wrap=False):
    """(F, 4) quads over a row-major nu x nv grid of points; wrap closes the v direction."""
    idx = np.arange(nu * nv).reshape(nu, nv)
    if wrap:
        idx = np.concatenate([idx, idx[:, :1]], axis=1)
    return np.stack([idx[:-1, :-1], idx[1:, :-1], idx[1:, 1:], idx[:-1, 1:]], -1).reshape(-1, 4)


def _weld(vertices, blocks, tol=1e-9):
    """Merge vertices closer than tol (on a tol grid); returns (vertices, blocks), first-seen order."""
    keys = np.round(vertices / tol).astype(np.int64)
    _, first, inv = np.unique(keys, axis=0, return_index=True, return_inverse=True)
    order = np.argsort(first)
    rank = np.empty_like(order)
    rank[order] = np.arange(len(order))
    remap = rank[inv.reshape(-1)]
    return vertices[first[order]], [remap[b] for b in blocks]


def _part(vertices, blocks, name):
    """One-part SampleMesh from (V, 3) vertices and blocks of equal-size polygons ((F_i, n_i) arrays).

    Flips all polygons if the signed volume is negative, so that normals point outward.
    """
    blocks = [np.asarray(b).reshape(len(b), -1) for b in blocks if len(b)]
    fi = np.concatenate([b.reshape(-1) for b in blocks])
    off = _offsets(np.concatenate([np.full(len(b), b.shape[1]) for b in blocks]))
    mesh = SampleMesh(vertices, fi, off, np.zeros(len(off) - 1), (name,))
    return _flipped(mesh) if _signed_volume(mesh) < 0 else mesh


def _signed_volume(mesh):
    v = mesh.vertices[mesh.triangles()]
    return float(np.einsum("ij,ij->i", v[:, 0], np.cross(v[:, 1], v[:, 2])).sum() / 6.0)


def _flipped(mesh):
    """Same mesh with every polygon's winding reversed."""
    off = mesh.face_offsets
    sizes = np.diff(off)
    pos = np.arange(len(mesh.face_indices))
    fid = np.repeat(np.arange(len(sizes)), sizes)
    src = off[fid] + off[fid + 1] - 1 - pos
    return SampleMesh(mesh.vertices, mesh.face_indices[src], off, mesh.parts, mesh.part_names)


def _mirror_z(mesh, name):
    """Reflection z -> -z of a one-part mesh (winding reversed to stay outward), renamed."""
    m = _flipped(mesh)
    return SampleMesh(m.vertices * [1.0, 1.0, -1.0], m.face_indices, m.face_offsets, m.parts, (name,))


def _loft_blocks(rings, start=None, end=None):
    """Loft closed cross-sections rings (S, N, 3) into a closed surface.

    start / end: None closes that end with one n-gon (the ring itself), or a (3,) point
    that closes it with a triangle fan (pole). Returns (vertices (S*N [+1 +1], 3), blocks).
    """
    rings = np.asarray(rings, float)
    S, N, _ = rings.shape
    verts, blocks = [rings.reshape(-1, 3)], [_grid_quads(S, N, wrap=True)]
    first, last = np.arange(N), (S - 1) * N + np.arange(N)
    nxt = np.roll(np.arange(N), -1)
    for ring, pole, cap in ((first, start, first), (last, end, last[::-1])):
        if pole is None:
            blocks.append(cap[None, :])
        else:
            p = sum(len(v) for v in verts)
            verts.append(np.asarray(pole, float).reshape(1, 3))
            tri = np.stack([np.full(N, p), ring, ring[nxt]], 1)
            blocks.append(tri if cap is first else tri[:, [0, 2, 1]])
    return np.concatenate(verts), blocks


def _pchip(xk, yk, x):
    """Monotone piecewise-cubic (Fritsch-Carlson) interpolation of keys xk (K,), yk (K, D) at x (M,) -> (M, D)."""
    xk, yk, x = np.asarray(xk, float), np.asarray(yk, float), np.asarray(x, float)
    yk = yk.reshape(len(xk), -1)
    h = np.diff(xk)[:, None]
    d = np.diff(yk, axis=0) / h
    m = np.zeros_like(yk)
    m[0], m[-1] = d[0], d[-1]
    w1, w2 = 2 * h[1:] + h[:-1], h[1:] + 2 * h[:-1]
    with np.errstate(divide="ignore", invalid="ignore"):
        harm = (w1 + w2) / (w1 / d[:-1] + w2 / d[1:])
    m[1:-1] = np.where(d[:-1] * d[1:] > 0, harm, 0.0)
    i = np.clip(np.searchsorted(xk, x) - 1, 0, len(xk) - 2)
    t = ((x - xk[i]) / h[i, 0])[:, None]
    hh = h[i]
    return (yk[i] * (2 * t**3 - 3 * t**2 + 1) + m[i] * hh * (t**3 - 2 * t**2 + t)
            + yk[i + 1] * (-2 * t**3 + 3 * t**2) + m[i + 1] * hh * (t**3 - t**2))


# --------------------------------------------------------------------------- primitives

def _box_blocks(lo, hi, n):
    """Closed box between corners lo, hi (3,), each face an n x n grid of quads, welded."""
    t = np.linspace(0.0, 1.0, n + 1)
    U, W = np.meshgrid(t, t, indexing="ij")
    verts, blocks = [], []
    for a in range(3):
        b, c = (a + 1) % 3, (a + 2) % 3
        for side in (0, 1):
            p = np.empty((n + 1, n + 1, 3))
            p[..., a] = hi[a] if side else lo[a]
            p[..., b], p[..., c] = _lerp(lo[b], hi[b], U), _lerp(lo[c], hi[c], W)
            q = _grid_quads(n + 1, n + 1) + sum(len(v) for v in verts)
            blocks.append(q if side else q[:, ::-1])
            verts.append(p.reshape(-1, 3))
    scale = max(float(np.max(np.abs(np.concatenate([lo, hi])))), 1.0)
    return _weld(np.concatenate(verts), blocks, tol=1e-12 * scale)


def box(center=(0.0, 0.0, 0.0), size=(1.0, 1.0, 1.0), subdivisions: int = 1, *, name: str = "box") -> SampleMesh:
    """Closed box of quads, each side split into subdivisions x subdivisions; 6 n^2 faces, 6 n^2 + 2 vertices."""
    c, s = np.asarray(center, float), np.asarray(size, float)
    return _part(*_box_blocks(c - s / 2, c + s / 2, int(subdivisions)), name)


def _box_between(lo, hi, name, subdivisions=1):
    return _part(*_box_blocks(np.asarray(lo, float), np.asarray(hi, float), subdivisions), name)


def ellipsoid(center=(0.0, 0.0, 0.0), radii=(1.0, 1.0, 1.0), segments: int = 16, rings: int = 8,
              *, name: str = "ellipsoid") -> SampleMesh:
    """Closed UV ellipsoid with poles on the Y axis: quads plus triangle fans at the poles.

    rings latitude bands (rings - 1 vertex rings of `segments` vertices) + 2 poles.
    """
    c, r = np.asarray(center, float), np.asarray(radii, float)
    theta = np.pi * np.arange(1, rings) / rings
    co, si = _ring_cos_sin(segments)
    st, ct = np.sin(theta)[:, None], np.cos(theta)[:, None]
    unit = np.stack([st * co, np.broadcast_to(ct, st.shape[:1] + co.shape), st * si], -1)
    return _part(*_loft_blocks(c + r * unit, c + r * [0, 1, 0], c - r * [0, 1, 0]), name)


def uv_sphere(center=(0.0, 0.0, 0.0), radius: float = 1.0, segments: int = 16, rings: int = 8,
              *, name: str = "sphere") -> SampleMesh:
    """Closed UV sphere (see ellipsoid): segments * (rings - 1) + 2 vertices."""
    return ellipsoid(center, (radius,) * 3, segments, rings, name=name)


def blob(segments: int = 32, rings: int = 16, bumps: float = 0.12, *, name: str = "blob") -> SampleMesh:
    """A bumpy closed genus-0 ellipsoid (radii 1, 0.7, 0.8; Y up): the ellipsoid's vertices pushed
    out along their direction by 1 + bumps * sin(5 latitude) cos(3 longitude). segments * (rings - 1) + 2
    vertices, star-shaped about the origin (for bumps < 1)."""
    mesh = ellipsoid((0.0, 0.0, 0.0), (1.0, 0.7, 0.8), segments, rings, name=name)
    v = mesh.vertices
    latitude = np.arcsin(np.clip(v[:, 1] / np.linalg.norm(v, axis=1), -1.0, 1.0))
    longitude = np.arctan2(v[:, 2], v[:, 0])
    factor = 1.0 + bumps * np.sin(5.0 * latitude) * np.cos(3.0 * longitude)
    return SampleMesh(v * factor[:, None], mesh.face_indices, mesh.face_offsets, mesh.parts, mesh.part_names)


def cylinder(center=(0.0, 0.0, 0.0), radius: float = 0.5, height: float = 1.0, segments: int = 16,
             rings: int = 1, axis: int = 1, *, name: str = "cylinder") -> SampleMesh:
    """Closed cylinder along coordinate `axis` (0 x, 1 y, 2 z): `rings` bands of quads, one n-gon per cap."""
    co, si = _ring_cos_sin(segments)
    h = np.linspace(-height / 2, height / 2, rings + 1)
    local = np.zeros((rings + 1, segments, 3))
    local[..., axis] = h[:, None]
    local[..., (axis + 1) % 3], local[..., (axis + 2) % 3] = radius * co, radius * si
    return _part(*_loft_blocks(local + np.asarray(center, float)), name)


def dumbbell(segments: int = 10, arc_steps: int = 6, bar_steps: int = 5, *, name: str = "dumbbell") -> SampleMesh:
    """One closed piece along Y, for the automatic segmentation: two balls of radius 1 centred at y = ±2.5
    joined by a bar of radius 0.25 (creased where it meets them); quads between rings of `segments`
    vertices, triangle fans at the poles. One part; its natural parts are the two balls and the bar."""
    ball, centre, bar = 1.0, 2.5, 0.25
    junction = np.arcsin(bar / ball)  # angle from the axis where a ball meets the bar
    a = np.pi - (np.pi - junction) * np.arange(1, arc_steps + 1) / arc_steps
    bar_end = centre - ball * np.cos(junction)
    y = np.concatenate([centre - ball * np.cos(a), bar_end - 2 * bar_end * np.arange(1, bar_steps) / bar_steps,
                        -(centre - ball * np.cos(a))[::-1]])  # from the top pole's ring down
    r = np.concatenate([ball * np.sin(a), np.full(bar_steps - 1, bar), (ball * np.sin(a))[::-1]])
    co, si = _ring_cos_sin(segments)
    rings = np.stack([r[:, None] * co, np.broadcast_to(y[:, None], (len(y), segments)), r[:, None] * si], -1)
    return _part(*_loft_blocks(rings, (0.0, centre + ball, 0.0), (0.0, -centre - ball, 0.0)), name)


def loft(sections, start=None, end=None, *, name: str = "loft") -> SampleMesh:
    """Closed surface through cross-sections (S, N, 3) (each a closed ring, consecutive rings joined by quads).

    start / end: None caps that end with one n-gon, or a (3,) pole point closing it with a triangle fan.
    """
    return _part(*_loft_blocks(sections, start, end), name)


def combine(*meshes: SampleMesh, names: Optional[Sequence[str]] = None) -> SampleMesh:
    """Concatenate meshes (not welded); each input's parts become separate parts, labels offset in order.

    Part names are the inputs' names concatenated, or `names` (one per resulting part).
    """
    vo = np.cumsum([0] + [len(m.vertices) for m in meshes])
    io = np.cumsum([0] + [len(m.face_indices) for m in meshes])
    po = np.cumsum([0] + [m.num_parts for m in meshes])
    all_names = tuple(n for m in meshes for n in m.part_names)
    if names is not None:
        if len(names) != len(all_names):
            raise ValueError(f"expected {len(all_names)} names, got {len(names)}")
        all_names = tuple(names)
    return SampleMesh(
        np.concatenate([m.vertices for m in meshes]),
        np.concatenate([m.face_indices + vo[i] for i, m in enumerate(meshes)]),
        np.concatenate([[0]] + [m.face_offsets[1:] + io[i] for i, m in enumerate(meshes)]),
        np.concatenate([m.parts + po[i] for i, m in enumerate(meshes)]),
        all_names)


def table(legs: int = 4, *, top_size=(1.2, 0.05, 0.8), height: float = 0.75, leg_width: float = 0.06,
          inset: float = 0.05, subdivisions: int = 1) -> SampleMesh:
    """Table standing on y = 0: a box top ("top") and `legs` box legs ("leg_0", ...).

    Each leg's top face is coplanar with the top's underside (y = height - top thickness) and lies
    inside it; legs sit around the rim (one leg: centred) and never touch each other (ValueError if
    they would). The four legs of legs=4 sit at the corners.
    """
    sx, sy, sz = top_size
    y0 = height - sy
    parts = [_box_between((-sx / 2, y0, -sz / 2), (sx / 2, height, sz / 2), "top", subdivisions)]
    if legs < 0:
        raise ValueError("legs must be >= 0")
    if legs == 1:
        centres = np.zeros((1, 2))
    else:
        ang = np.pi / 4 + 2 * np.pi * np.arange(legs) / legs
        d = np.stack([np.cos(ang), np.sin(ang)], 1)
        d /= np.abs(d).max(axis=1, keepdims=True)  # onto the square's boundary: corners for 4 legs
        centres = d * [sx / 2 - inset - leg_width / 2, sz / 2 - inset - leg_width / 2]
        gap = np.where(np.eye(legs, dtype=bool), np.inf, np.abs(centres[:, None] - centres[None]).max(-1))
        if legs > 1 and gap.min() <= leg_width:
            raise ValueError("legs would touch each other")
    for i, (cx, cz) in enumerate(centres):
        lo, hi = (cx - leg_width / 2, 0.0, cz - leg_width / 2), (cx + leg_width / 2, y0, cz + leg_width / 2)
        parts.append(_box_between(lo, hi, f"leg_{i}", subdivisions))
    return combine(*parts)


# --------------------------------------------------------------------------- aircraft building blocks

def _naca(u, t, m, p=0.4):
    """NACA 4-digit camber line yc and half thickness yt (closed trailing edge) at chord fraction u."""
    yt = 5 * t * (0.2969 * np.sqrt(u) - 0.1260 * u - 0.3516 * u**2 + 0.2843 * u**3 - 0.1036 * u**4)
    yc = np.where(u < p, m / p**2 * (2 * p * u - u**2), m / (1 - p) ** 2 * (1 - 2 * p + 2 * p * u - u**2))
    return yc, np.maximum(yt, 0.0)


def _section(spec, s):
    """Leading-edge point (3,), chord and thickness ratio of a lifting surface at span fraction s."""
    return _lerp(spec["le_root"], spec["le_tip"], s), _lerp(*spec["chord"], s), _lerp(*spec["thick"], s)


def _airfoil_ring(le, chord, t, m, n, vertical):
    """(n, 3) airfoil ring: from the trailing edge over the upper side to the leading edge and back.

    Chord runs from le towards -X; thickness along +Y (horizontal surface) or Z (vertical fin).
    """
    co, si = _ring_cos_sin(n)
    u = 0.5 * (1 + co)  # cosine spacing: dense at the rounded leading edge and the thin trailing edge
    yc, yt = _naca(u, t, m)
    p = np.tile(np.asarray(le, float), (n, 1))
    p[:, 0] -= u * chord
    p[:, 2 if vertical else 1] += chord * (yc + np.sign(si) * yt)
    return p


def _surface(spec, n_chord, n_span, name, root_y: Optional[Callable] = None):
    """Tapered (swept) wing, stabilizer or fin lofted linearly from root to tip, flat n-gon caps.

    spec: le_root, le_tip (3,), chord (root, tip), thick (root, tip) ratios, camber, vertical.
    root_y: for a fin, maps root x (N,) to the y the root section should follow (fuselage top).
    """
    s = np.linspace(0.0, 1.0, n_span)
    rings = np.stack([_airfoil_ring(*_section(spec, si), spec.get("camber", 0.0), n_chord,
                                    spec.get("vertical", False)) for si in s])
    if root_y is not None:
        rings[:, :, 1] += (1 - s)[:, None] * (root_y(rings[0, :, 0]) - rings[0, :, 1])
    return _part(*_loft_blocks(rings), name)


def _body(keys, n_around, n_stations, name, cluster=0.7):
    """Body of superelliptic cross-sections lofted along X, closed by a pole at each end.

    keys (K, 5) rows (x, top y, bottom y, half width, exponent), x ascending; the first and last
    rows are the tail and nose tips (top == bottom, zero width). Returns (mesh, top(x) function).
    """
    rings, (tail, nose), top_y = _body_rings(keys, n_around, n_stations, cluster)
    return _part(*_loft_blocks(rings, tail, nose), name), top_y


def _body_rings(keys, n_around, n_stations, cluster=0.7):
    """The cross-sections of _body: rings (n_stations, n_around, 3), the (tail, nose) pole points and
    top(x), the body's top line."""
    keys = np.asarray(keys, float)
    x, top, bot = keys[:, 0], keys[:, 1], keys[:, 2]
    prof = np.stack([(top + bot) / 2, (top - bot) / 2, keys[:, 3], keys[:, 4]], 1)
    t = np.arange(1, n_stations + 1) / (n_stations + 1)
    t = t - cluster * np.sin(2 * np.pi * t) / (2 * np.pi)  # denser near both tips
    xs = _lerp(x[0], x[-1], t)
    cy, hy, w, e = _pchip(x, prof, xs).T
    co, si = _ring_cos_sin(n_around)
    pc = np.sign(co) * np.abs(co) ** (2 / e[:, None])
    ps = np.sign(si) * np.abs(si) ** (2 / e[:, None])
    rings = np.stack([np.broadcast_to(xs[:, None], pc.shape), cy[:, None] + hy[:, None] * pc, w[:, None] * ps], -1)

    def top_y(xq):
        c, h = _pchip(x, prof[:, :2], xq).T
        return c + h
    return rings, ((x[0], top[0], 0.0), (x[-1], top[-1], 0.0)), top_y


def _engine(wing, z, x_front, length, radius, name, n_circle=26, n_pylon=3, n_stations=12,
            gap=0.35, pylon_half=0.17, pylon_start=0.25):
    """Nacelle hung under `wing` at span position z, with its pylon, as one closed loft along X.

    Each cross-section is a keyhole: the nacelle circle plus a pylon of half thickness pylon_half
    on top, whose top edge rises from the nacelle to the wing's leading edge and then runs along
    the wing's camber line (inside the wing). n-gon caps at intake and exhaust.
    """
    s = (z - wing["le_root"][2]) / (wing["le_tip"][2] - wing["le_root"][2])
    le, chord, t = _section(wing, s)
    m = wing.get("camber", 0.0)
    x_rear = x_front - length
    xs = np.linspace(max(x_rear, le[0] - chord), le[0], 24)
    yc, yt = _naca((le[0] - xs) / chord, t, m)
    y_axis = (le[1] + chord * (yc - yt)).min() - gap - radius
    u = np.linspace(0.0, 1.0, n_stations)
    x = x_front - u * length
    r = radius * _pchip([0, 0.08, 0.35, 0.75, 1], [0.86, 0.97, 1.0, 0.88, 0.62], np.append(u, pylon_start))[:, 0]
    r, r_p = r[:-1], r[-1]
    x_p = x_front - pylon_start * length
    y_p = y_axis + r_p + 0.1
    camber = le[1] + chord * _naca(np.clip((le[0] - x) / chord, 0, 1), t, m)[0]
    ramp = _lerp(y_p, le[1], np.clip((x_p - x) / (x_p - le[0]), 0, 1))
    y_top = np.where(x > x_p, y_axis + r + 0.1, np.where(x > le[0], ramp, camber))
    phi_p = np.arcsin(pylon_half / r)
    rings = []
    for xi, ri, pi, yti in zip(x, r, phi_p, y_top):
        phi = np.linspace(pi, 2 * np.pi - pi, n_circle)
        arc = np.stack([np.full(n_circle, xi), y_axis + ri * np.cos(phi), z + ri * np.sin(phi)], 1)
        y0 = y_axis + ri * np.cos(pi)
        wall = _lerp(y0, yti, np.arange(1, n_pylon + 1) / n_pylon)
        left = np.stack([np.full(n_pylon, xi), wall, np.full(n_pylon, z - pylon_half)], 1)
        right = np.stack([np.full(n_pylon, xi), wall[::-1], np.full(n_pylon, z + pylon_half)], 1)
        rings.append(np.concatenate([arc, left, right]))
    return _part(*_loft_blocks(np.stack(rings)), name)


def _pair(mesh_right, base):
    """(left, right) parts from the right-hand (+Z) part, named base_left / base_right."""
    right = SampleMesh(mesh_right.vertices, mesh_right.face_indices, mesh_right.face_offsets,
                       mesh_right.parts, (base + "_right",))
    return _mirror_z(mesh_right, base + "_left"), right


# --------------------------------------------------------------------------- aircraft

def light_plane() -> SampleMesh:
    """High-wing single-engine propeller plane, ~8 m long, 11 m span; 7 parts, 5 004 vertices.

    Parts: fuselage, wing_left, wing_right, stabilizer_left, stabilizer_right, fin, propeller.
    """
    # x, top, bottom, half width, superellipse exponent (tail tip ... spinner tip)
    fuselage, top_y = _body([
        (-4.25, 0.45, 0.45, 0.00, 2.2),
        (-4.00, 0.56, 0.30, 0.09, 2.2),
        (-2.50, 0.76, 0.04, 0.28, 2.5),
        (-0.80, 1.04, -0.36, 0.50, 3.0),
        (0.00, 1.09, -0.45, 0.56, 3.0),
        (1.50, 1.07, -0.45, 0.56, 3.0),
        (2.30, 0.62, -0.40, 0.52, 2.8),
        (3.00, 0.55, -0.30, 0.47, 2.5),
        (3.40, 0.42, -0.14, 0.36, 2.2),
        (3.55, 0.32, -0.02, 0.17, 2.0),
        (3.70, 0.24, 0.06, 0.09, 2.0),
        (3.80, 0.15, 0.15, 0.00, 2.0),
    ], n_around=40, n_stations=44, name="fuselage")
    wing = dict(le_root=(1.55, 0.86, 0.25), le_tip=(1.40, 1.02, 5.5), chord=(1.6, 1.1),
                thick=(0.13, 0.11), camber=0.02)
    stab = dict(le_root=(-3.35, 0.43, 0.02), le_tip=(-3.80, 0.45, 1.7), chord=(0.78, 0.45),
                thick=(0.09, 0.08))
    fin = dict(le_root=(-2.95, 0.85, 0.0), le_tip=(-3.80, 1.95, 0.0), chord=(1.15, 0.62),
               thick=(0.10, 0.09), vertical=True)
    # propeller: two flat blades along Y through a round hub, lofted from tip to tip
    R, hub_x, hub_y = 0.95, 3.62, 0.15
    y = R * np.cos(np.pi * np.arange(1, 31)[::-1] / 31)
    ab = _pchip([0, 0.08, 0.2, 0.5, 0.95], [[0.09, 0.10], [0.08, 0.10], [0.025, 0.08], [0.02, 0.075],
                                            [0.014, 0.045]], np.abs(y))
    ab *= np.sqrt(1 - (np.abs(y) / R) ** 6)[:, None]
    co, si = _ring_cos_sin(20)
    rings = np.stack([hub_x + ab[:, :1] * co, np.broadcast_to((hub_y + y)[:, None], (30, 20)), ab[:, 1:] * si], -1)
    propeller = _part(*_loft_blocks(rings, (hub_x, hub_y - R, 0), (hub_x, hub_y + R, 0)), "propeller")
    return combine(
        fuselage, *_pair(_surface(wing, 48, 17, "w"), "wing"), *_pair(_surface(stab, 36, 9, "s"), "stabilizer"),
        _surface(fin, 36, 10, "fin", root_y=lambda x: top_y(x) - 0.04), propeller)


def airliner() -> SampleMesh:
    """Four-engine low-wing airliner with swept wings, ~40 m long, 38 m span; 11 parts, 6 216 vertices.

    Parts: fuselage, wing_left, wing_right, stabilizer_left, stabilizer_right, fin,
    engine_left_inner, engine_right_inner, engine_left_outer, engine_right_outer, belly_fairing.
    """
    fuselage, top_y = _body([
        (-20.0, 1.28, 1.28, 0.00, 2.0),
        (-19.6, 1.50, 1.05, 0.25, 2.0),
        (-17.0, 1.75, 0.45, 0.80, 2.0),
        (-12.0, 1.95, -0.90, 1.55, 2.0),
        (-7.0, 2.00, -2.00, 2.00, 2.0),
        (15.0, 2.00, -2.00, 2.00, 2.0),
        (16.5, 1.85, -1.95, 1.92, 2.0),
        (17.8, 1.50, -1.80, 1.70, 2.0),
        (18.8, 1.00, -1.50, 1.30, 2.0),
        (19.5, 0.45, -1.15, 0.85, 2.0),
        (19.85, 0.00, -0.85, 0.45, 2.0),
        (20.0, -0.45, -0.45, 0.00, 2.0),
    ], n_around=40, n_stations=56, name="fuselage", cluster=0.85)
    span, sweep, dihedral = 17.8, np.radians(30.0), np.radians(6.0)
    wing = dict(le_root=(3.5, -1.05, 1.2), le_tip=(3.5 - span * np.tan(sweep), -1.05 + span * np.tan(dihedral), 19.0),
                chord=(8.5, 1.9), thick=(0.14, 0.10), camber=0.02)
    stab = dict(le_root=(-14.5, 1.15, 0.15), le_tip=(-14.5 - 6.05 * np.tan(np.radians(33)), 1.15 + 6.05 * 0.1, 6.2),
                chord=(4.8, 1.6), thick=(0.12, 0.09))
    fin = dict(le_root=(-12.5, 1.9, 0.0), le_tip=(-12.5 - 6.3 * np.tan(np.radians(40)), 8.2, 0.0),
               chord=(6.5, 2.3), thick=(0.11, 0.09), vertical=True)
    belly, _ = _body([
        (-8.5, -1.5, -1.5, 0.0, 2.0), (-6.0, -0.9, -2.15, 1.35, 2.4), (0.0, -0.8, -2.35, 1.75, 2.6),
        (4.0, -0.9, -2.25, 1.6, 2.4), (7.5, -1.6, -1.6, 0.0, 2.0)], n_around=24, n_stations=8,
        name="belly_fairing", cluster=0.0)

    def engine(z, radius, length, base):
        s = (z - wing["le_root"][2]) / (wing["le_tip"][2] - wing["le_root"][2])
        x_front = _section(wing, s)[0][0] + 0.6 * length
        return _pair(_engine(wing, z, x_front, length, radius, "e"), base)

    el_in, er_in = engine(6.3, 0.95, 4.6, "engine")
    el_out, er_out = engine(11.4, 0.88, 4.3, "engine")
    return combine(
        fuselage, *_pair(_surface(wing, 48, 14, "w"), "wing"), *_pair(_surface(stab, 36, 8, "s"), "stabilizer"),
        _surface(fin, 36, 9, "fin", root_y=lambda x: top_y(x) - 0.06), el_in, er_in, el_out, er_out, belly,
        names=("fuselage", "wing_left", "wing_right", "stabilizer_left", "stabilizer_right", "fin",
               "engine_left_inner", "engine_right_inner", "engine_left_outer", "engine_right_outer",
               "belly_fairing"))


def plane_pair() -> tuple[SampleMesh, SampleMesh]:
    """(light_plane(), airliner())."""
    return light_plane(), airliner()
