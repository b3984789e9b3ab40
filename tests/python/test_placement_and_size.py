"""Issue 12 items 3 and 4 on every method that places a target: the target keeps its up direction (the
default placement turns it only about `up`; the PCA turn stays for matching and as placement="pca"), and
shape and size change apart (the size s(w) = s0^(1-w) s1^w, the shape evenly; size="world": the old blend).
"""
from __future__ import annotations

import functools

import numpy as np
import pytest

import shapeblend
from shapeblend import quality, quality_pairs as qp, samples

METHODS = ("vertex_blend", "spherical", "smooth", "recombine")
TILT = 40.0  # degrees about +X, a horizontal axis


def rotation_x(degrees: float) -> np.ndarray:
    t = np.radians(degrees)
    return np.array([[1.0, 0.0, 0.0], [0.0, np.cos(t), -np.sin(t)], [0.0, np.sin(t), np.cos(t)]])


def morph(source, target, method, **options):
    if method == "recombine":
        options["analyses"] = [shapeblend.analyze(source), shapeblend.analyze(target)]
    return shapeblend.morph(source, target, method=method, key_count=6, **options)


@functools.lru_cache(maxsize=None)
def tilted_pair():
    """A closed 1 x 2 x 3 box (distinct principal axes) and its copy turned 40° about +X, 1.5 x as large, moved."""
    mesh = samples.box(size=(1.0, 2.0, 3.0), subdivisions=3)
    source = shapeblend.Shape.from_polygons(mesh.vertices, mesh.face_indices, mesh.face_offsets, name="box")
    V = mesh.vertices @ rotation_x(TILT).T * 1.5 + [4.0, -1.0, 2.0]
    target = shapeblend.Shape.from_polygons(V, mesh.face_indices, mesh.face_offsets, name="tilted box")
    return source, target


def last_key_against_target(seq, target, rotation):
    """Largest distance of the last key's target vertices (those that come from the target: vertex_shape 1; the
    vertex blend's are the source's, which land on the target's copy) from the target placed by `rotation`."""
    a = seq.report["alignment"] if "alignment" in seq.report else seq.report["keys"][-1]["alignment"]
    placed = (target.vertices - a["target_centre"]) @ np.asarray(rotation).T + a["source_centre"]
    if seq.report["method"] == "vertex_blend":
        return np.abs(seq.keys[-1] - placed).max()
    mine = seq.vertex_shape == 1
    return np.abs(seq.keys[-1][mine] - placed[seq.vertex_index[mine]]).max()


# ---- item 4: upright by default ------------------------------------------------------------------------

@pytest.mark.parametrize("method", METHODS)
def test_a_model_tilted_about_a_horizontal_axis_stays_tilted_by_default_and_is_turned_back_with_pca(method):
    source, target = tilted_pair()
    upright = morph(source, target, method)
    a = upright.report["alignment"] if "alignment" in upright.report else upright.report["keys"][-1]["alignment"]
    # the matching turns the tilt back (the whole PCA turn) ...
    np.testing.assert_allclose(a["matching_rotation"], rotation_x(-TILT), atol=1e-6)
    # ... the placement keeps the target's up direction: no turn about +Z is needed here, so none at all
    np.testing.assert_allclose(a["placement_rotation"], np.eye(3), atol=1e-6)
    assert a["placement"] == "upright"
    assert last_key_against_target(upright, target, np.eye(3)) < 1e-4  # the last key is the target as it stands
    R, _ = quality.target_placement(upright)
    np.testing.assert_allclose(R, a["placement_rotation"])

    pca = morph(source, target, method, placement="pca")
    b = pca.report["alignment"] if "alignment" in pca.report else pca.report["keys"][-1]["alignment"]
    np.testing.assert_allclose(b["placement_rotation"], b["matching_rotation"], atol=1e-12)
    assert last_key_against_target(pca, target, rotation_x(-TILT)) < 1e-4  # turned back upright: the old behaviour
    # key 0 is the source either way (recombine: its target parts lie collapsed where they would grow from)
    shown = upright.vertex_shape == 0 if method == "recombine" else slice(None)
    np.testing.assert_array_equal(upright.keys[0][shown], pca.keys[0][shown])


def test_the_upright_placement_keeps_the_turn_about_up():
    """A copy turned 30° about +Z and tilted 20° about +X: the placement undoes the 30° and keeps the tilt."""
    source, _ = tilted_pair()
    turn = np.array([[np.cos(np.radians(30)), -np.sin(np.radians(30)), 0], [np.sin(np.radians(30)), np.cos(np.radians(30)), 0],
                     [0, 0, 1]])
    R = turn @ rotation_x(20.0)
    target = shapeblend.Shape.from_polygons(source.vertices @ R.T, source.face_indices, source.face_offsets)
    a = shapeblend.morph(source, target).report["alignment"]
    np.testing.assert_allclose(a["matching_rotation"], R.T, atol=1e-6)
    np.testing.assert_allclose(a["placement_rotation"], turn.T, atol=1e-6)
    # another up axis: +X is the tilt's own axis, so about it the whole tilt is undone and the turn about Z kept
    b = shapeblend.morph(source, target, up=(1.0, 0.0, 0.0)).report["alignment"]
    np.testing.assert_allclose(b["placement_rotation"] @ [1.0, 0.0, 0.0], [1.0, 0.0, 0.0], atol=1e-12)
    np.testing.assert_allclose(b["up"], [1.0, 0.0, 0.0])


@pytest.mark.parametrize("bad, message", [({"placement": "tilted"}, "placement 'tilted' is not known"),
                                          ({"up": (0, 0, 0)}, "up must be a direction"),
                                          ({"up": (0, 1)}, "up must be a direction"),
                                          ({"size": "bigger"}, "size 'bigger' is not known")])
def test_bad_placement_options_are_refused(bad, message):
    source, target = tilted_pair()
    with pytest.raises(shapeblend.InvalidInputError, match=message):
        shapeblend.morph(source, target, **bad)


# ---- item 3: even change -------------------------------------------------------------------------------

@functools.lru_cache(maxsize=None)
def two_scales():
    a, b = qp.two_scales_pair()
    return a.to_shape("small"), b.to_shape("large")


@functools.lru_cache(maxsize=None)
def two_scales_morph(method: str, size: str = "shape"):
    source, target = two_scales()
    return morph(source, target, method, size=size)


def sizes(seq) -> np.ndarray:
    triangles, _ = quality.triangulate(seq.face_indices, seq.face_offsets)
    return np.array([quality.measure(key, triangles).size for key in np.asarray(seq.keys, dtype=np.float64)])


@pytest.mark.parametrize("method", ("vertex_blend", "spherical", "smooth", "recombine"))
def test_the_size_follows_the_geometric_track_at_every_key(method):
    seq = two_scales_morph(method)
    source, target = two_scales()
    s0, s1 = quality.measure_shape(source).size, quality.measure_shape(target).size
    assert s1 / s0 > 15  # 1.2 against 20 units
    w = np.asarray(seq.weights)
    measured = sizes(seq)
    if method == "vertex_blend":  # its last key only approximates the box (eq. 7): the track runs to that key
        assert measured[-1] == pytest.approx(s1, rel=0.15)
        s1 = measured[-1]
    np.testing.assert_allclose(measured, s0 ** (1 - w) * s1 ** w, rtol=0.01)


@pytest.mark.parametrize("method", ("vertex_blend", "spherical", "smooth"))
def test_the_shape_changes_evenly(method):
    q = quality.measure_sequence(two_scales_morph(method), *two_scales())
    assert q.worst("evenness") <= 0.1


@pytest.mark.parametrize("method", METHODS)
def test_the_ends_are_those_of_the_world_blend_bit_for_bit(method):
    shape, world = two_scales_morph(method), two_scales_morph(method, "world")
    np.testing.assert_array_equal(shape.keys[0], world.keys[0])
    np.testing.assert_array_equal(shape.keys[-1], world.keys[-1])
    assert np.abs(shape.keys[1] - world.keys[1]).max() > 1e-3 * np.ptp(world.keys[-1], axis=0).max()


def test_world_size_keeps_the_old_blend_of_the_vertex_blend():
    """size="world": eq. 7 in the normalized space placed at the linearly blended size (before issue 12):
    key(w) = ((1 - w) v + w v1) ((1 - w) s0 + w s1) + c0, v and v1 the normalized first and last keys."""
    seq = two_scales_morph("vertex_blend", "world")
    a = seq.report["alignment"]
    s0, s1, c0 = a["source_size"], a["target_size"], a["source_centre"]
    v, v1 = (seq.keys[0] - c0) / s0, (seq.keys[-1] - c0) / s1
    for w, key in zip(seq.weights, seq.keys):
        np.testing.assert_allclose(key, ((1 - w) * v + w * v1) * ((1 - w) * s0 + w * s1) + c0, atol=2e-5 * s1)


def test_world_size_lets_the_larger_model_dominate_the_smooth_blend():
    """The issue's finding, kept as the option's behaviour: in world size the smooth blend of 1.2 against 20
    units is most of the way at w = 0.2; in the default the shape is 0.2 of the way."""
    source, target = two_scales()
    world = quality.measure_sequence(two_scales_morph("smooth", "world"), source, target)
    even = quality.measure_sequence(two_scales_morph("smooth"), source, target)
    assert world.keys[1].evenness > 0.4
    assert abs(even.keys[1].evenness) <= 0.1


def test_the_smooth_plan_slices_where_the_keys_are():
    """The live preview (SmoothPlan.evaluate) and the keys agree: both are placed at s(w)."""
    seq = two_scales_morph("smooth")
    for w, key in zip(seq.weights, seq.keys):
        np.testing.assert_array_equal(seq.evaluate(w), key)
    s0, s1 = sizes(seq)[[0, -1]]
    triangles, _ = quality.triangulate(seq.face_indices, seq.face_offsets)
    size = quality.measure(seq.evaluate(0.3).astype(np.float64), triangles).size
    assert size == pytest.approx(s0 ** 0.7 * s1 ** 0.3, rel=0.01)
