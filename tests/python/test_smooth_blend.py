"""morph(method="smooth"): seed 002's interpolator end to end through the binding. Keys at their
times are the key shapes, paths are smooth through a middle key (against linear blending), landmark
pairs follow their lines, pulls move exactly by their offset, a sweep makes progress monotone along
its axis, the warp array and sharp edges go through, and bad input says what is wrong."""
from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

import shapeblend
from shapeblend import samples

from conftest import _shape
from oracles import point_surface_distance

ORGANIC = Path(__file__).resolve().parents[2].parent / "shared" / "data" / "organic"


def _triangles(shape):
    idx, off = np.asarray(shape.face_indices), np.asarray(shape.face_offsets)
    return np.array([(idx[o], idx[o + k], idx[o + k + 1]) for o, e in zip(off[:-1], off[1:])
                     for k in range(1, e - o - 1)])


@pytest.fixture(scope="module")
def three():
    cube = _shape(samples.box(size=(1.2, 1.2, 1.2), subdivisions=4), "cube")
    ball = _shape(samples.uv_sphere(center=(3.0, 0.0, 0.0), radius=0.8, segments=20, rings=10), "ball")
    blob = _shape(samples.blob(segments=24, rings=12), "blob")
    return cube, ball, blob


def test_keys_at_their_times_are_the_key_shapes(three):
    seq = shapeblend.morph(three[0], list(three[1:]), method="smooth", weights=[0, 0.25, 0.5, 0.75, 1],
                           alignment="world")
    assert seq.keys.shape == (5, seq.vertex_count, 3) and len(seq.corner_maps) == 3
    assert seq.report["method"] == "smooth" and seq.report["shared_inverted"] == 0
    for k, w in enumerate((0, 2, 4)):
        shape = three[k]
        V = np.asarray(shape.vertices)
        mine = seq.vertex_shape == k
        # every vertex of the key is in the shared mesh, where it stands (alignment="world")
        assert np.array_equal(np.sort(seq.vertex_index[mine]), np.arange(shape.vertex_count))
        assert np.array_equal(seq.keys[w][mine], V[seq.vertex_index[mine]].astype(np.float32))
        # and the whole slice lies on the key's surface
        diagonal = np.linalg.norm(V.max(0) - V.min(0))
        assert point_surface_distance(seq.keys[w].astype(np.float64), V, _triangles(shape)).max() < 1e-6 * diagonal


def test_paths_through_a_middle_key_bend_without_a_velocity_jump(three):
    layers = 41
    step = 1.0 / (layers - 1)
    weights = [0.0, 0.5 - step, 0.5, 0.5 + step, 1.0]
    seq = shapeblend.morph(three[0], list(three[1:]), method="smooth", weights=weights, layers=layers)
    k0, before, middle, after, k2 = (key.astype(np.float64) for key in seq.keys)
    smooth = np.linalg.norm((after - middle) / step - (middle - before) / step, axis=1).mean()
    linear = np.linalg.norm((k2 - middle) / 0.5 - (middle - k0) / 0.5, axis=1).mean()
    assert linear > 0.3
    assert smooth < 0.1 * linear
    # with no surface smoothing the paths are the per-vertex natural splines, smoother still
    plain = shapeblend.morph(three[0], list(three[1:]), method="smooth", weights=weights, layers=layers,
                             surface_smoothness=0.0, detail_transfer=False)
    b, m, a = (key.astype(np.float64) for key in plain.keys[1:4])
    assert np.linalg.norm((a - m) / step - (m - b) / step, axis=1).mean() < 0.1 * linear


def test_a_landmark_pair_follows_its_line(three):
    # (world size: the line and the bulge are in world units; the default meets them in the normalized form)
    cube, ball = three[0], three[1]
    top = int(np.argmax(np.asarray(cube.vertices)[:, 1]))
    side = int(np.argmax(np.asarray(ball.vertices)[:, 0]))
    weights = [0.0, 0.25, 0.5, 0.75, 1.0]
    seq = shapeblend.morph(cube, ball, method="smooth", weights=weights, alignment="world", size="world",
                           landmarks=[[top, side]])
    free = shapeblend.morph(cube, ball, method="smooth", weights=weights, alignment="world", size="world")
    assert seq.report["landmark_constraints"] == 8
    a, b = np.asarray(cube.vertices)[top], np.asarray(ball.vertices)[side]
    here = np.flatnonzero((seq.vertex_shape == 0) & (seq.vertex_index == top))[0]
    there = np.flatnonzero((free.vertex_shape == 0) & (free.vertex_index == top))[0]
    for k in (1, 2, 3):
        line = (1 - weights[k]) * a + weights[k] * b
        assert np.linalg.norm(seq.keys[k][here] - line) < 0.05   # the shapes are 1.2 across
        assert np.linalg.norm(free.keys[k][there] - line) > 0.25  # (where it goes without the landmark)
    # a bulge bends the line: the middle moves by the bulge
    bent = shapeblend.morph(cube, ball, method="smooth", weights=weights, alignment="world", size="world",
                            landmarks=[[top, side]], landmark_bulges=[[[0.0, 0.6, 0.0]]])
    assert np.linalg.norm(bent.keys[2][here] - (0.5 * (a + b) + [0.0, 0.6, 0.0])) < 0.05


def test_a_pull_moves_its_vertex_by_its_offset_and_its_level_sets_the_reach(three):
    # (world size: the offset exactly; the default rescales the pulled slice to the size track)
    cube, ball = three[0], three[1]
    top = int(np.argmax(np.asarray(cube.vertices) @ [0.3, 1.0, 0.2]))
    plain = shapeblend.morph(cube, ball, method="smooth", weights=[0.5], alignment="world", size="world", detail_transfer=False)
    i = np.flatnonzero((plain.vertex_shape == 0) & (plain.vertex_index == top))[0]
    moved = {}
    for level in (0, 4):
        seq = shapeblend.morph(cube, ball, method="smooth", weights=[0.5], alignment="world", size="world", detail_transfer=False,
                               pulls=[dict(vertex=top, t=0.5, offset=(0.0, 0.5, 0.0), level=level)])
        d = seq.keys[0].astype(np.float64) - plain.keys[0]
        np.testing.assert_allclose(d[i], [0.0, 0.5, 0.0], atol=1e-5)
        moved[level] = int((np.linalg.norm(d, axis=1) > 0.05).sum())
    assert moved[0] > 5 * moved[4]  # a coarse level drags a much larger region along


def test_a_sweep_makes_progress_monotone_along_its_axis(three):
    cube, ball = three[0], three[1]
    seq = shapeblend.morph(cube, ball, method="smooth", weights=[0.3, 0.5, 0.7], warp=("sweep", "y", 0.6))
    y = seq.warp_coordinates[:, 1]
    order = np.argsort(y, kind="stable")
    for k in range(3):
        p = seq.progress[k][order]
        assert (np.diff(p) <= 1e-6).all()          # non-increasing along +y: the low end leads
        assert p[0] - p[-1] > 0.2
    reverse = shapeblend.morph(cube, ball, method="smooth", weights=[0.5], warp=("sweep", "y", -0.6))
    assert (np.diff(reverse.progress[0][np.argsort(reverse.warp_coordinates[:, 1], kind="stable")]) >= -1e-6).all()
    # the full warp: the uniform control values give every vertex the slice's t
    uniform = np.broadcast_to(np.arange(4) / 3.0, (4, 4, 4, 4))
    flat = shapeblend.morph(cube, ball, method="smooth", weights=[0.5], warp=uniform)
    np.testing.assert_allclose(flat.progress[0], 0.5, atol=1e-6)
    assert seq.progress.shape == (3, seq.vertex_count) and seq.progress.dtype == np.float32


def test_sharp_edges_go_through_and_count(three):
    cube = three[0]
    box = _shape(samples.box(center=(0, 0, 0), size=(2.0, 0.8, 1.0), subdivisions=3), "slab")
    def edges(shape):
        V, idx, off = np.asarray(shape.vertices), np.asarray(shape.face_indices), np.asarray(shape.face_offsets)
        normals, seen, sharp = {}, {}, []
        for f, (s, e) in enumerate(zip(off[:-1], off[1:])):
            p = idx[s:e]
            n = np.cross(V[p[1]] - V[p[0]], V[p[2]] - V[p[0]])
            n /= np.linalg.norm(n)
            for a, b in zip(p, np.roll(p, -1)):
                key = (min(a, b), max(a, b))
                if key in seen and seen[key] @ n < 0.7:
                    sharp.append(key)
                seen.setdefault(key, n)
        return np.array(sharp)
    seq = shapeblend.morph(cube, box, method="smooth", weights=[0, 0.5, 1], sharp_edges=[edges(cube), edges(box)])
    assert seq.report["sharp_edges"] >= len(edges(cube))
    none = shapeblend.morph(cube, box, method="smooth", weights=[0, 0.5, 1], sharp_edges=[None, []])
    assert none.report["sharp_edges"] == 0


def test_a_chain_may_return_to_its_first_shape(three):
    cube, ball = three[0], three[1]
    seq = shapeblend.morph(cube, [ball, cube], method="smooth", weights=[0, 0.5, 1], alignment="world")
    np.testing.assert_array_equal(seq.keys[0], seq.keys[2])


def pair_and_trio():
    """Two shapes of several parts: a ball and a box, then an ellipsoid, a taller box and a small ball above."""
    source = _shape(samples.combine(samples.uv_sphere(center=(-2, 0, 0), radius=0.8, segments=16, rings=8),
                                    samples.box(center=(2, 0, 0), size=(1.4, 1.4, 1.4), subdivisions=3)), "pair")
    target = _shape(samples.combine(samples.ellipsoid(center=(-2, 0, 0), radii=(1.1, 0.7, 0.7), segments=12, rings=6),
                                    samples.box(center=(2, 0, 0), size=(1.2, 1.2, 2.0), subdivisions=4),
                                    samples.uv_sphere(center=(0, 0, 2.0), radius=0.3)), "trio")
    return source, target


def test_two_shapes_of_several_parts_blend_their_matched_pairs():
    source, target = pair_and_trio()
    seq = shapeblend.morph(source, target, method="smooth", weights=[0, 0.25, 0.75, 1], alignment="world",
                           size="world")  # (the default also scales the kept ball with the model)
    r = seq.report
    assert r["by_parts"] and sorted(r["part_pairs"]) == [(0, 0), (1, 1)] and r["target_only"] == [2]
    assert r["matching"]["pairs"]
    for shape, key in ((source, 0), (target, 1)):
        mine = seq.vertex_shape == key
        assert np.array_equal(np.sort(seq.vertex_index[mine]), np.arange(shape.vertex_count))
        # the slice at the key's weight lies on that key's surface (the target-only sphere, collapsed at
        # w = 0, is left out there)
        slice_ = seq.keys[0 if key == 0 else -1].astype(np.float64)
        shown = np.ones(seq.vertex_count, bool) if key == 1 else seq.vertex_shape != 1
        V = np.asarray(shape.vertices)
        diagonal = np.linalg.norm(V.max(0) - V.min(0))
        assert point_surface_distance(slice_[shown], V, _triangles(shape)).max() < 1e-6 * diagonal
        np.testing.assert_array_equal(seq.keys[-key][mine], np.asarray(shape.vertices, np.float32)[seq.vertex_index[mine]])
    extra = (seq.vertex_shape == 1) & (np.asarray(target.vertices)[np.maximum(seq.vertex_index, 0)][:, 2] > 1.5)
    assert extra.sum() > 0
    # w = 0.25: the target's extra ball collapsed to a point near its centre; w = 0.75: the ball itself,
    # moved rigidly (a little) with the blended part it sits nearest to
    np.testing.assert_allclose(seq.keys[1][extra], np.broadcast_to(seq.keys[1][extra][0], (extra.sum(), 3)), atol=1e-6)
    assert np.linalg.norm(seq.keys[1][extra][0] - [0, 0, 2.0]) < 0.3
    shift = seq.keys[2][extra] - seq.keys[3][extra]
    np.testing.assert_allclose(shift, np.broadcast_to(shift[0], shift.shape), atol=1e-5)
    assert 0 < np.linalg.norm(shift[0]) < 0.3


@pytest.mark.parametrize("kwargs, error, match", [
    (dict(key_times=[0, 0.4]), shapeblend.InvalidInputError, "key_times has 2 values for 3 key shapes"),
    (dict(key_times=[0.1, 0.5, 1]), shapeblend.InvalidInputError, "start at 0 and end at 1"),
    (dict(layers=2), shapeblend.InvalidInputError, r"layers must be an integer in \[3"),
    (dict(landmarks=[[0, 1]]), shapeblend.InvalidInputError, "landmark 0 has 2 vertices for 3 key shapes"),
    (dict(landmarks=[[0, 1, 10**6]]), shapeblend.InvalidInputError, "names vertex 1000000 of key shape 'blob'"),
    (dict(landmarks=[[0, 1, 2]], landmark_bulges=[[1, 2, 3]]), shapeblend.InvalidInputError, r"shape \(1, 2, 3\)"),
    (dict(pulls=[dict(vertex=0, t=1.5, offset=(0, 0, 1))]), shapeblend.InvalidInputError, "0 < t < 1"),
    (dict(pulls=[dict(vertex=0, offset=(0, 0, 1))]), shapeblend.InvalidInputError, "must be a dict with vertex, t"),
    (dict(pulls=[dict(vertex=0, t=0.25, offset=(0, 1))]), shapeblend.InvalidInputError, "must be 3 numbers"),
    (dict(sharp_edges=[[]]), shapeblend.InvalidInputError, "sharp_edges has 1 entries for 3 key shapes"),
    (dict(sharp_edges=[np.zeros((2, 3), int), None, None]), shapeblend.InvalidInputError, r"\(E, 2\) integer"),
    (dict(warp=("sweep", "w", 0.5)), shapeblend.InvalidInputError, "sweep axis must be one of x, y, z"),
    (dict(warp=("sweep", "x", 1.5)), shapeblend.InvalidInputError, r"strength must be in \(-1, 1\)"),
    (dict(warp=np.zeros((4, 4, 4))), shapeblend.InvalidInputError, r"\(4, 4, 4, 4\) array"),
    (dict(warp=np.full((4, 4, 4, 4), 0.5)), shapeblend.InvalidInputError, "map t = 0 to 0 and t = 1 to 1"),
    (dict(surface_smoothness=-1.0), shapeblend.InvalidInputError, "surface_smoothness must be a finite number >= 0"),
])
def test_bad_options_say_what_is_wrong(three, kwargs, error, match):
    with pytest.raises(error, match=match):
        shapeblend.morph(three[0], list(three[1:]), method="smooth", **kwargs)


def test_a_shape_that_is_not_genus_0_is_unsupported(three):
    u, v = np.meshgrid(2 * np.pi * np.arange(16) / 16, 2 * np.pi * np.arange(8) / 8, indexing="ij")
    V = np.stack([(1 + 0.35 * np.cos(v)) * np.cos(u), 0.35 * np.sin(v), (1 + 0.35 * np.cos(v)) * np.sin(u)], -1)
    i, j = np.meshgrid(np.arange(16), np.arange(8), indexing="ij")
    quads = np.stack([i * 8 + j, i * 8 + (j + 1) % 8, ((i + 1) % 16) * 8 + (j + 1) % 8, ((i + 1) % 16) * 8 + j], -1)
    ring = shapeblend.Shape.from_polygons(V.reshape(-1, 3), quads.reshape(-1), np.arange(0, 4 * 128 + 1, 4), name="ring")
    with pytest.raises(shapeblend.UnsupportedError,
                       match=r"closed genus-0 surfaces \(one per key shape, or one per matched part of two\), but key shape 'ring'"):
        shapeblend.morph(three[0], ring, method="smooth")


@pytest.mark.skipif(not ORGANIC.is_dir(), reason="../shared/data/organic is absent")
def test_real_models_hand_to_spool():
    hand, spool = (shapeblend.read_mesh(str(ORGANIC / f"{name}.off")) for name in ("hand", "spool"))
    seq = shapeblend.morph(hand, spool, method="smooth", key_count=3, alignment="world")
    assert seq.report["shared_inverted"] == 0
    for shape, key in ((hand, seq.keys[0]), (spool, seq.keys[-1])):  # each end slice on its key's surface
        V = np.asarray(shape.vertices)
        distance = point_surface_distance(key.astype(np.float64), V, _triangles(shape))
        assert distance.max() < 1e-6 * np.linalg.norm(V.max(0) - V.min(0))
    assert seq.report["timings_ms"]["total"] < 20000
    elk = shapeblend.read_mesh(str(ORGANIC / "elk.off"))
    with pytest.raises(shapeblend.UnsupportedError, match="genus"):
        shapeblend.morph(hand, elk, method="smooth")


# ---- the plan: the slice at any weight (live preview) -----------------------------------------

@pytest.mark.parametrize("warp", [None, ("sweep", "z", 0.6)])
def test_the_plan_slices_the_keys_exactly_and_any_weight_as_a_finer_sequence_would(three, warp):
    coarse = shapeblend.morph(three[0], list(three[1:]), method="smooth", key_count=3, warp=warp)
    fine = shapeblend.morph(three[0], list(three[1:]), method="smooth", weights=[0, 0.3, 0.5, 0.8, 1], warp=warp)
    plan = coarse.plan
    assert isinstance(plan, shapeblend._core.SmoothPlan) and plan.key_times == [0.0, 0.5, 1.0]
    for key, w in enumerate(coarse.weights):
        np.testing.assert_array_equal(plan.evaluate(w), coarse.keys[key])
    for key, w in enumerate(fine.weights):  # the same I-mesh, sliced where the coarse keys have none
        np.testing.assert_array_equal(coarse.evaluate(w), fine.keys[key])
    # off the keys the slice is not the linear mix of the neighbouring keys: paths bend through the middle one
    assert np.abs(coarse.evaluate(0.3) - coarse.at(0.3)).max() > 1e-3


def test_the_plan_of_parts_shows_each_unmatched_part_on_its_side_of_one_half():
    source, target = pair_and_trio()
    seq = shapeblend.morph(source, target, method="smooth", weights=[0, 0.49, 0.51, 1], alignment="world")
    extra = (seq.vertex_shape == 1) & (np.asarray(target.vertices)[np.maximum(seq.vertex_index, 0)][:, 2] > 1.5)
    for key, w in enumerate(seq.weights):
        positions = seq.plan.evaluate(w)
        np.testing.assert_array_equal(positions, seq.keys[key])
        assert (np.ptp(positions[extra], axis=0).max() > 0.3) == (w > 0.5)  # collapsed before one half
