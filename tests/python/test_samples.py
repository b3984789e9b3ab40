"""Tests of shapeblend.samples: validity, closedness and orientation of every sample part."""

import math

import numpy as np
import pytest

from shapeblend import samples


# ----------------------------------------------------------------------------- independent helpers

def polygons(mesh):
    off = mesh.face_offsets
    return [mesh.face_indices[off[f]:off[f + 1]] for f in range(len(off) - 1)]


def part_polygons(mesh, p):
    return [poly for poly, label in zip(polygons(mesh), mesh.parts) if label == p]


def fan(polys):
    """(T, 3) fan triangles of a list of polygons."""
    return np.array([(poly[0], poly[k], poly[k + 1]) for poly in polys for k in range(1, len(poly) - 1)])


def signed_volume(vertices, polys):
    v = vertices[fan(polys)]
    return float(np.sum(v[:, 0] * np.cross(v[:, 1], v[:, 2])) / 6.0)


def polygon_area(vertices, poly):
    q = vertices[poly]
    return 0.5 * float(np.linalg.norm(np.cross(q, np.roll(q, -1, axis=0)).sum(axis=0)))


def winding_numbers(points, vertices, tris):
    """Generalized winding number of each point (P, 3) w.r.t. the closed triangle mesh (~1 inside, ~0 outside)."""
    out = []
    for chunk in np.array_split(points, max(1, len(points) // 64)):
        a, b, c = (vertices[tris[:, i]][None] - chunk[:, None] for i in range(3))
        la, lb, lc = (np.linalg.norm(x, axis=-1) for x in (a, b, c))
        det = np.einsum("pti,pti->pt", a, np.cross(b, c))
        den = (la * lb * lc + np.einsum("pti,pti->pt", a, b) * lc + np.einsum("pti,pti->pt", b, c) * la
               + np.einsum("pti,pti->pt", c, a) * lb)
        out.append(np.arctan2(det, den).sum(axis=1) / (2 * np.pi))
    return np.concatenate(out)


def assert_valid(mesh):
    """Structure, closedness, orientation and face quality of every part of mesh."""
    V = len(mesh.vertices)
    assert mesh.vertices.dtype == np.float64 and mesh.vertices.shape == (V, 3)
    for arr in (mesh.face_indices, mesh.face_offsets, mesh.parts):
        assert arr.dtype == np.int32 and arr.ndim == 1
    off = mesh.face_offsets
    assert off[0] == 0 and off[-1] == len(mesh.face_indices)
    assert np.all(np.diff(off) >= 3)
    assert mesh.face_indices.min() >= 0 and mesh.face_indices.max() < V
    assert len(mesh.parts) == len(off) - 1
    assert set(np.unique(mesh.parts)) == set(range(len(mesh.part_names)))
    assert np.all(np.isfinite(mesh.vertices))
    owner = np.full(V, -1)
    for p in range(len(mesh.part_names)):
        polys = part_polygons(mesh, p)
        used = np.unique(np.concatenate(polys))
        assert np.all(owner[used] == -1), "vertex shared between parts"
        owner[used] = p
        # every undirected edge used exactly twice, once in each direction
        a = np.concatenate(polys).astype(np.int64)
        b = np.concatenate([np.roll(poly, -1) for poly in polys]).astype(np.int64)
        directed = a * V + b
        assert len(np.unique(directed)) == len(directed), f"{mesh.part_names[p]}: repeated directed edge"
        assert np.array_equal(np.sort(directed), np.sort(b * V + a)), f"{mesh.part_names[p]}: open or flipped"
        assert np.all(a != b)
        for poly in polys:
            assert len(np.unique(poly)) == len(poly)
        assert signed_volume(mesh.vertices, polys) > 0, f"{mesh.part_names[p]}: inward"
        scale = np.ptp(mesh.vertices[used], axis=0).max()
        areas = np.array([polygon_area(mesh.vertices, poly) for poly in polys])
        assert areas.min() > 1e-10 * scale**2, f"{mesh.part_names[p]}: degenerate face"
        keys = {tuple(sorted(poly.tolist())) for poly in polys}
        assert len(keys) == len(polys), f"{mesh.part_names[p]}: duplicate face"
    assert np.all(owner >= 0), "unused vertices"


def assert_mirror_symmetric(vertices, tol=1e-9):
    """Reflection z -> -z maps the vertex set onto itself (nearest-neighbour check)."""
    mirrored = vertices * [1.0, 1.0, -1.0]
    for chunk in np.array_split(mirrored, max(1, len(mirrored) // 256)):
        d2 = ((chunk[:, None, :] - vertices[None, :, :]) ** 2).sum(-1)
        assert np.sqrt(d2.min(axis=1)).max() < tol


def aabb(mesh, p):
    v = mesh.vertices[np.unique(np.concatenate(part_polygons(mesh, p)))]
    return v.min(axis=0), v.max(axis=0)


def box_gap(a, b):
    """Euclidean distance between two axis-aligned boxes (lo, hi)."""
    d = np.maximum(0.0, np.maximum(a[0] - b[1], b[0] - a[1]))
    return float(np.linalg.norm(d))


# ----------------------------------------------------------------------------- primitives

@pytest.mark.parametrize("n", [1, 2, 5])
def test_box(n):
    m = samples.box(center=(1.0, -2.0, 0.5), size=(2.0, 3.0, 0.5), subdivisions=n)
    assert_valid(m)
    assert m.part_names == ("box",)
    assert m.num_faces == 6 * n * n
    assert len(m.vertices) == 6 * n * n + 2  # welded
    assert all(len(p) == 4 for p in polygons(m))
    assert signed_volume(m.vertices, polygons(m)) == pytest.approx(3.0, rel=1e-12)
    np.testing.assert_allclose(m.vertices.min(0), [0.0, -3.5, 0.25])
    np.testing.assert_allclose(m.vertices.max(0), [2.0, -0.5, 0.75])


def test_uv_sphere():
    r = 1.5
    m = samples.uv_sphere(center=(0.5, 0.0, -1.0), radius=r, segments=64, rings=32)
    assert_valid(m)
    assert len(m.vertices) == 64 * 31 + 2
    sizes = np.diff(m.face_offsets)
    assert set(sizes.tolist()) == {3, 4}
    vol = signed_volume(m.vertices, polygons(m))
    assert vol == pytest.approx(4 / 3 * math.pi * r**3, rel=0.02)
    np.testing.assert_allclose(np.linalg.norm(m.vertices - [0.5, 0.0, -1.0], axis=1), r)
    assert_valid(samples.uv_sphere())


def test_cylinder_has_ngon_caps():
    m = samples.cylinder(center=(0, 1, 0), radius=0.5, height=2.0, segments=24, rings=3)
    assert_valid(m)
    sizes = np.diff(m.face_offsets)
    assert np.sum(sizes == 24) == 2 and np.sum(sizes == 4) == 24 * 3
    assert signed_volume(m.vertices, polygons(m)) == pytest.approx(
        0.5 * 24 * 0.25 * math.sin(2 * math.pi / 24) * 2.0, rel=1e-9)
    for axis in range(3):
        c = samples.cylinder(axis=axis, height=3.0)
        assert_valid(c)
        assert np.ptp(c.vertices[:, axis]) == pytest.approx(3.0)


def test_ellipsoid_and_loft():
    e = samples.ellipsoid(radii=(3.0, 1.0, 2.0), segments=48, rings=24)
    assert_valid(e)
    assert signed_volume(e.vertices, polygons(e)) == pytest.approx(4 / 3 * math.pi * 6.0, rel=0.02)
    ring = np.array([[0, 0, 0], [1, 0, 0], [1, 1, 0], [0, 1, 0]], float)
    rings = np.stack([ring + [0, 0, z] for z in (0.0, 1.0, 2.0)])
    for start, end in ((None, None), ((0.5, 0.5, -1.0), None), ((0.5, 0.5, -1.0), (0.5, 0.5, 3.0))):
        m = samples.loft(rings, start, end)
        assert_valid(m)
    assert signed_volume(m.vertices, polygons(m)) == pytest.approx(2.0 + 2 / 3)


def test_combine():
    a = samples.box(subdivisions=2)
    b = samples.table(legs=3)
    c = samples.combine(a, b)
    assert_valid(c)
    assert c.part_names == ("box", "top", "leg_0", "leg_1", "leg_2")
    assert len(c.vertices) == len(a.vertices) + len(b.vertices)
    np.testing.assert_array_equal(c.parts[: a.num_faces], 0)
    np.testing.assert_array_equal(c.parts[a.num_faces:], b.parts + 1)
    d = samples.combine(a, a, names=("one", "two"))
    assert d.part_names == ("one", "two")
    assert len(d.vertices) == 2 * len(a.vertices)  # not welded
    with pytest.raises(ValueError):
        samples.combine(a, a, names=("only",))


@pytest.mark.parametrize("legs", [1, 3, 4, 6])
def test_table(legs):
    m = samples.table(legs=legs)
    assert_valid(m)
    assert m.part_names == ("top",) + tuple(f"leg_{i}" for i in range(legs))
    top = aabb(m, 0)
    boxes = [aabb(m, p) for p in range(1, legs + 1)]
    for lo, hi in boxes:
        assert hi[1] == top[0][1]  # leg top face coplanar with the top's underside
        assert np.all(lo[[0, 2]] >= top[0][[0, 2]]) and np.all(hi[[0, 2]] <= top[1][[0, 2]])
        assert box_gap((lo, hi), top) == 0.0
        assert lo[1] == 0.0
    for i in range(legs):
        for j in range(i):
            assert box_gap(boxes[i], boxes[j]) > 0.0


def test_table_corners():
    m = samples.table(legs=4, top_size=(2.0, 0.1, 1.0), inset=0.0, leg_width=0.1)
    top = aabb(m, 0)
    corners = {(float(np.sign(lo[0] + hi[0])), float(np.sign(lo[2] + hi[2]))) for lo, hi in
               (aabb(m, p) for p in range(1, 5))}
    assert len(corners) == 4
    lo, hi = np.array([aabb(m, p)[0] for p in range(1, 5)]), np.array([aabb(m, p)[1] for p in range(1, 5)])
    assert lo[:, 0].min() == pytest.approx(top[0][0]) and hi[:, 2].max() == pytest.approx(top[1][2])


# ----------------------------------------------------------------------------- aircraft

LIGHT = ("fuselage", "wing_left", "wing_right", "stabilizer_left", "stabilizer_right", "fin", "propeller")
AIRLINER_FIXED = ("fuselage", "wing_left", "wing_right", "stabilizer_left", "stabilizer_right", "fin",
                  "engine_left_inner", "engine_right_inner", "engine_left_outer", "engine_right_outer")


@pytest.fixture(scope="module")
def planes():
    return samples.plane_pair()


def test_plane_pair_matches_functions(planes):
    lp, al = planes
    for a, b in ((lp, samples.light_plane()), (al, samples.airliner())):
        np.testing.assert_array_equal(a.vertices, b.vertices)  # deterministic
        np.testing.assert_array_equal(a.face_indices, b.face_indices)
        np.testing.assert_array_equal(a.parts, b.parts)


def test_light_plane_parts(planes):
    lp = planes[0]
    assert_valid(lp)
    assert lp.part_names == LIGHT
    assert 0.85 * 5000 <= len(lp.vertices) <= 1.15 * 5000
    lo, hi = lp.vertices.min(0), lp.vertices.max(0)
    assert 7.0 < hi[0] - lo[0] < 9.0  # length along X
    assert 10.0 < hi[2] - lo[2] < 12.0  # span along Z


def test_airliner_parts(planes):
    al = planes[1]
    assert_valid(al)
    assert len(al.part_names) == 11 and al.part_names[:10] == AIRLINER_FIXED
    assert 0.85 * 6200 <= len(al.vertices) <= 1.15 * 6200
    lo, hi = al.vertices.min(0), al.vertices.max(0)
    assert 36.0 < hi[0] - lo[0] < 44.0
    assert 34.0 < hi[2] - lo[2] < 42.0
    # low wing, engines below the wings, left parts on -Z
    names = al.part_names
    wing = aabb(al, names.index("wing_right"))
    fus = aabb(al, names.index("fuselage"))
    assert wing[0][1] < 0.5 * (fus[0][1] + fus[1][1])
    for side, sign in (("left", -1), ("right", 1)):
        for pos in ("inner", "outer"):
            e = aabb(al, names.index(f"engine_{side}_{pos}"))
            assert sign * e[0][2] > 0
            assert e[0][1] < aabb(al, names.index(f"wing_{side}"))[0][1] + 2.0


@pytest.mark.parametrize("which", [0, 1])
def test_mirror_symmetry(planes, which):
    mesh = planes[which]
    assert_mirror_symmetric(mesh.vertices)
    # each left part is the mirror image of its right part; centred parts are symmetric themselves
    for p, name in enumerate(mesh.part_names):
        v = mesh.vertices[np.unique(np.concatenate(part_polygons(mesh, p)))]
        if "left" in name:
            q = mesh.part_names.index(name.replace("left", "right"))
            w = mesh.vertices[np.unique(np.concatenate(part_polygons(mesh, q)))]
            assert v[:, 2].max() <= 0.0 and w[:, 2].min() >= 0.0
            np.testing.assert_allclose(np.sort(v * [1, 1, -1], axis=0), np.sort(w, axis=0), atol=1e-9)
        elif "right" not in name:
            assert_mirror_symmetric(v)


@pytest.mark.parametrize("which", [0, 1])
def test_attached_parts(planes, which):
    """Wings, tail surfaces and fairings reach into the fuselage, engines into the wings."""
    mesh = planes[which]
    names = mesh.part_names

    def verts(p):
        return mesh.vertices[np.unique(np.concatenate(part_polygons(mesh, p)))]

    def inside(p, q):
        tris = fan(part_polygons(mesh, q))
        return winding_numbers(verts(p), mesh.vertices, tris) > 0.5

    fus = names.index("fuselage")
    for p, name in enumerate(names):
        if p == fus:
            continue
        host = names.index("wing_" + name.split("_")[1]) if name.startswith("engine") else fus
        flags = inside(p, host)
        assert flags.any(), f"{name} does not reach into {names[host]}"
        assert not flags.all(), f"{name} is hidden inside {names[host]}"


def test_aircraft_mostly_quads(planes):
    for mesh in planes:
        sizes = np.diff(mesh.face_offsets)
        assert np.mean(sizes == 4) > 0.85
