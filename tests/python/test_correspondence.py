"""The correspondence engine through the binding (shapeblend.correspondence, issue 13 item 1): a shape against
itself is the identity, a re-posed copy keeps its features, layouts are bijective (0 inverted triangles, area 2),
bad input is refused with the package's errors."""
from __future__ import annotations

import numpy as np
import pytest

import shapeblend
from shapeblend import samples
from shapeblend.correspondence import cross_parameterize


def _shape(mesh, name):
    return shapeblend.Shape.from_polygons(mesh.vertices, mesh.face_indices, mesh.face_offsets, name=name)


@pytest.fixture(scope="module")
def ellipsoid():
    """A closed ellipsoid of quads and triangle fans (polygons: the engine fan-triangulates them)."""
    return _shape(samples.ellipsoid(radii=(1.0, 0.6, 0.4), segments=24, rings=12), "ellipsoid")


def test_a_shape_against_itself_is_the_identity(ellipsoid):
    c = cross_parameterize(ellipsoid, ellipsoid)
    np.testing.assert_allclose(c.a_to_b_positions(), ellipsoid.vertices, atol=1e-9)
    np.testing.assert_allclose(c.b_to_a_positions(), ellipsoid.vertices, atol=1e-9)
    d = c.report["diagnostics"]
    for side in ("layout_a", "layout_b"):
        assert d[side]["inverted_triangles"] == 0
        assert d[side]["total_area"] == pytest.approx(2.0, abs=1e-9)
        assert d[side]["min_area"] > 0
    assert all(p["a"] == p["b"] for p in c.pairs)
    assert sum(p["cone"] for p in c.pairs) == 4
    assert set(c.report["timings_ms"]) >= {"features", "matching", "embed", "flow", "map", "total"}


def test_triangles_cover_the_polygons_and_the_layouts_are_per_corner(ellipsoid):
    c = cross_parameterize(ellipsoid, ellipsoid)
    faces = np.asarray(ellipsoid.face_offsets)
    assert len(c.triangles_a) == int(np.sum(np.diff(faces) - 2))
    assert c.triangle_face_a.max() == ellipsoid.face_count - 1
    layout = c.layout_a
    assert layout.shape == (len(c.triangles_a), 3, 2)
    a, b, d = layout[:, 0], layout[:, 1], layout[:, 2]
    area = 0.5 * ((b - a)[:, 0] * (d - a)[:, 1] - (b - a)[:, 1] * (d - a)[:, 0])
    assert (area > 0).all()
    assert area.sum() == pytest.approx(2.0, abs=1e-9)


def test_surface_points_map_to_themselves_on_the_same_shape(ellipsoid):
    c = cross_parameterize(ellipsoid, ellipsoid)
    rng = np.random.default_rng(1)
    tri = rng.integers(0, len(c.triangles_a), 100)
    w = rng.random((100, 3))
    w /= w.sum(1, keepdims=True)
    mapped_tri, mapped_w = c.map_points(tri, w, to="b")
    V, T = np.asarray(ellipsoid.vertices), c.triangles_a
    before = np.einsum("pk,pkd->pd", w, V[T[tri]])
    after = np.einsum("pk,pkd->pd", mapped_w, V[c.triangles_b[mapped_tri]])
    np.testing.assert_allclose(after, before, atol=1e-9)


def test_a_turned_copy_with_landmarks_corresponds_vertex_by_vertex(ellipsoid):
    R = np.array([[0.0, -1.0, 0.0], [1.0, 0.0, 0.0], [0.0, 0.0, 1.0]])  # 90° about z: positions alone mislead
    V = np.asarray(ellipsoid.vertices)
    turned = shapeblend.Shape.from_polygons(V @ R.T + 5.0, ellipsoid.face_indices, ellipsoid.face_offsets)
    landmarks = [(0, 0), (40, 40), (130, 130), (200, 200)]
    c = cross_parameterize(ellipsoid, turned, landmarks, match_threshold=0.0)
    np.testing.assert_allclose(c.a_to_b_positions(), V @ R.T + 5.0, atol=1e-9)
    assert [(p["a"], p["b"]) for p in c.pairs[:4]] == landmarks
    assert all(p["landmark"] for p in c.pairs[:4])


def test_vertex_and_face_pairs_are_accepted(ellipsoid):
    V = np.asarray(ellipsoid.vertices)
    c = cross_parameterize(ellipsoid, (V * 2.0, [list(f) for f in _faces(ellipsoid)]))
    np.testing.assert_allclose(c.a_to_b_positions(), V * 2.0, atol=1e-9)


def _faces(shape):
    idx, off = np.asarray(shape.face_indices), np.asarray(shape.face_offsets)
    return [idx[off[f]:off[f + 1]] for f in range(len(off) - 1)]


def test_bad_input_is_refused(ellipsoid):
    with pytest.raises(shapeblend.InvalidInputError):
        cross_parameterize(ellipsoid, ellipsoid, [(0, 1, 2)])
    with pytest.raises(shapeblend.InvalidInputError):
        cross_parameterize(ellipsoid, ellipsoid, [(0, 10 ** 6)])
    with pytest.raises(shapeblend.InvalidInputError):
        cross_parameterize(ellipsoid, ellipsoid, weights="cotangent")
    with pytest.raises(shapeblend.InvalidInputError):
        cross_parameterize(ellipsoid, "not a shape")
    open_box = shapeblend.Shape(samples.box().vertices, _faces(_shape(samples.box(), "box"))[:-1])
    with pytest.raises(shapeblend.UnsupportedError, match="not closed"):
        cross_parameterize(ellipsoid, open_box)
    c = cross_parameterize(ellipsoid, ellipsoid)
    with pytest.raises(shapeblend.InvalidInputError):
        c.map_points([0], [[0.5, 0.5]], to="b")
    with pytest.raises(shapeblend.InvalidInputError):
        c.map_points([0], [[1.0, 0.0, 0.0]], to="c")


def test_progress_reports_and_cancels(ellipsoid):
    stages = []
    cross_parameterize(ellipsoid, ellipsoid, progress=lambda f, s: stages.append((f, s)))
    assert stages[0][0] == 0.0 and stages[-1][0] == 1.0
    assert [f for f, _ in stages] == sorted(f for f, _ in stages)
    with pytest.raises(shapeblend.CancelledError):
        cross_parameterize(ellipsoid, ellipsoid, progress=lambda f, s: f < 0.3)
