"""The quality measurements of shapeblend.quality on analytic cases: each number would change if a
metric were wrong (issue 12 item 5)."""
from __future__ import annotations

import numpy as np
import pytest

import shapeblend
from shapeblend import quality, samples
from shapeblend.morph import MorphSequence


def _sequence(mesh: samples.SampleMesh, keys, weights, method: str = "vertex_blend", **report) -> MorphSequence:
    """A MorphSequence over `mesh`'s polygons with the given keys (K, N, 3), the target left in the world."""
    n, faces = len(mesh.vertices), mesh.num_faces
    none = np.full(n, -1, np.int32)
    return MorphSequence(keys=np.asarray(keys, np.float32), weights=np.asarray(weights, float),
                         face_indices=mesh.face_indices, face_offsets=mesh.face_offsets, vertex_shape=none,
                         vertex_index=none, face_shape=np.full(faces, -1, np.int32), face_index=np.full(faces, -1, np.int32),
                         report=dict(method=method, alignment=dict(mode="world"), **report))


def _moved(mesh: samples.SampleMesh, vertices, name: str) -> shapeblend.Shape:
    return shapeblend.Shape.from_polygons(vertices, mesh.face_indices, mesh.face_offsets, mesh.parts, name=name)


@pytest.fixture(scope="module")
def sphere():
    """A unit UV sphere centred at the origin (point-symmetric: its area centroid is the origin)."""
    return samples.uv_sphere(radius=1.0, segments=32, rings=16)


WEIGHTS = np.linspace(0.0, 1.0, 6)


def test_triangles_of_one_piece_that_cross_count_and_pieces_apart_do_not():
    # triangle 1 links triangles 0 and 2 into one piece; 2 pierces 0 without sharing a vertex
    V = np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0], [2, 2, 0], [0.3, 0.3, -0.5], [0.3, 0.3, 0.5]], float)
    q = quality.measure(V, [[0, 1, 2], [1, 3, 4], [4, 5, 3]])
    assert (q.pieces, q.intersecting_triangles) == (1, 2)
    assert q.intersecting.tolist() == [True, False, True]
    assert q.self_intersection == pytest.approx(2 / 3)
    apart = quality.measure(V, [[0, 1, 2], [4, 5, 3]])  # the same crossing between two pieces
    assert (apart.pieces, apart.intersecting_triangles) == (2, 0)


def test_touching_boxes_are_one_cluster_within_one_percent_of_the_diagonal():
    def two_boxes(gap):
        mesh = samples.combine(samples.box((0.5, 0.5, 0.5)), samples.box((1.5 + gap, 0.5, 0.5)))
        return quality.measure(mesh.vertices, mesh.triangles())
    diagonal = np.sqrt(6.0)  # of the two unit cubes side by side
    assert two_boxes(0.005 * diagonal).clusters == 1
    assert two_boxes(0.02 * diagonal).clusters == 2
    assert two_boxes(0.02 * diagonal).pieces == 2


def test_sphere_area_size_and_diagonal(sphere):
    fine = samples.uv_sphere(radius=2.0, segments=256, rings=128)
    q = quality.measure(fine.vertices, fine.triangles())
    assert q.area == pytest.approx(4 * np.pi * 4, rel=1e-3)
    assert q.size == pytest.approx(4.0, rel=1e-12)
    assert q.diagonal == pytest.approx(4 * np.sqrt(3), rel=1e-3)
    assert q.normalized_area == pytest.approx(np.pi / 3, rel=2e-3)


def test_polygons_measure_as_their_triangles_and_labels_follow_their_faces():
    boxes = samples.combine(samples.box((0.5, 0.5, 0.5)), samples.box((1.5, 0.5, 0.5)))  # two quad boxes, touching
    by_triangles = quality.measure(boxes.vertices, boxes.triangles())
    by_quads = quality.measure(boxes.vertices, np.asarray(boxes.polygons()), labels=boxes.parts)
    assert (by_quads.triangles, by_quads.area, by_quads.clusters) == (24, by_triangles.area, 1)
    assert by_quads.pieces == 2
    box = samples.box()
    quads = [list(p) for p in box.polygons()]
    assert quality.measure(box.vertices, quads).pieces == 1
    assert quality.measure(box.vertices, quads, labels=[0, 0, 0, 1, 1, 1]).pieces == 2  # labels split a piece
    with pytest.raises(shapeblend.InvalidInputError):
        quality.measure(box.vertices, quads, labels=[0, 1])


def test_measure_rejects_bad_arrays():
    with pytest.raises(shapeblend.InvalidInputError):
        quality.measure(np.zeros((3, 2)), [[0, 1, 2]])
    with pytest.raises(shapeblend.InvalidInputError):
        quality.measure(np.eye(3), [[0, 1, 3]])
    with pytest.raises(shapeblend.InvalidInputError):
        quality.measure(np.eye(3), [[0, 1, 2]], labels=[0, 1])


def _blend_to_ellipsoid(sphere, schedule, sizes=(1.2, 20.0)):
    """Keys of the unit sphere → the ellipsoid of radii (0.5, 1, 0.5) sharing its poles on Y (so the
    farthest vertex, and with point symmetry the centroid, stay put: the normalized form is the blend
    itself), blended at schedule(w), scaled geometrically from sizes[0] to sizes[1] and moved around."""
    unit = sphere.vertices
    ellipsoid = unit * [0.5, 1.0, 0.5]
    keys = []
    for w in WEIGHTS:
        t = schedule(w)
        scale = sizes[0] ** (1 - w) * sizes[1] ** w
        keys.append(scale * ((1 - t) * unit + t * ellipsoid) + [3 * w, -w * w, 1.0])
    source = _moved(sphere, keys[0], "sphere")
    target = _moved(sphere, keys[-1], "ellipsoid")
    return _sequence(sphere, keys, WEIGHTS), source, target


def test_a_linear_blend_is_even_and_its_geometric_size_exact(sphere):
    seq, source, target = _blend_to_ellipsoid(sphere, lambda w: w)
    q = quality.measure_sequence(seq, source, target)
    np.testing.assert_allclose([k.evenness for k in q.keys], 0.0, atol=1e-5)  # float32 keys
    np.testing.assert_allclose([k.size_error for k in q.keys], 0.0, atol=1e-6)
    assert q.source_hausdorff < 1e-6 and q.target_hausdorff < 1e-6
    assert "evenness" not in q.misses() and "size" not in q.misses()


def test_a_blend_that_changes_early_is_uneven_by_its_schedule(sphere):
    seq, source, target = _blend_to_ellipsoid(sphere, np.sqrt)  # at w = 0.2 already 45 % of the way
    q = quality.measure_sequence(seq, source, target)
    np.testing.assert_allclose([k.evenness for k in q.keys], np.sqrt(WEIGHTS) - WEIGHTS, atol=1e-5)
    assert "evenness" in q.misses()


def test_a_rigidly_scaled_copy_blended_in_world_size_follows_the_linear_size_curve(sphere):
    lam = 20.0 / 1.2
    unit = sphere.vertices * 1.2
    keys = [((1 - w) + w * lam) * unit for w in WEIGHTS]  # positions blended in world size (issue 12 item 3)
    seq = _sequence(sphere, keys, WEIGHTS)
    q = quality.measure_sequence(seq, _moved(sphere, unit, "small"), _moved(sphere, lam * unit, "large"))
    expected = ((1 - WEIGHTS) + WEIGHTS * lam) / lam**WEIGHTS - 1
    np.testing.assert_allclose([k.size_error for k in q.keys], expected, atol=1e-6)
    assert max(expected) > 0.8  # 86 % too large at w = 0.2: what the issue saw
    np.testing.assert_allclose([k.area_ratio for k in q.keys], 1.0, atol=1e-5)  # A/d² is scale invariant
    assert all(np.isnan(k.evenness) for k in q.keys)  # the normalized form never changes: undefined
    assert q.misses() == ["size"]


def test_self_intersection_is_counted_above_the_worse_input(sphere):
    # the middle key pushes the sphere's top cap through its bottom: its triangles cut each other there
    V = sphere.vertices
    dented = V.copy()
    cap = V[:, 1] > 0.7
    dented[cap, 1] = -1.4 - (V[cap, 1] - 0.7)
    keys = [V, dented, V]
    seq = _sequence(sphere, keys, [0.0, 0.5, 1.0], method="smooth")  # aim: at most +1 point
    shape = _moved(sphere, V, "sphere")
    q = quality.measure_sequence(seq, shape, shape)
    middle = q.keys[1]
    share = middle.state.intersecting_triangles / middle.state.visible_triangles
    assert middle.state.intersecting_triangles > 20
    assert middle.self_intersection_points == pytest.approx(100 * share)
    assert q.keys[0].self_intersection_points == 0.0
    assert "self_intersection" in q.misses()
    # against an input that already cuts itself that much, the key is no worse
    q_dented = quality.measure_sequence(seq, _moved(sphere, dented, "dented"), shape)
    assert q_dented.keys[1].self_intersection_points == pytest.approx(0.0, abs=1e-12)
    assert q_dented.keys[0].self_intersection_points == pytest.approx(-100 * share)


def test_a_part_that_floats_off_is_an_extra_cluster_and_a_collapsed_one_is_left_out():
    boxes = samples.combine(samples.box((0.5, 0.5, 0.5)), samples.box((1.5, 0.5, 0.5)))  # touching unit cubes
    V = boxes.vertices
    second = np.unique(boxes.face_indices[np.repeat(boxes.parts == 1, np.diff(boxes.face_offsets))])
    away, collapsed = V.copy(), V.copy()
    away[second] += [1.0, 0.0, 0.0]
    collapsed[second] = [5.0, 0.5, 0.5]  # shrunk into a point far away: neither area nor extent
    seq = _sequence(boxes, [V, away, collapsed, V], [0.0, 0.4, 0.6, 1.0], contact_gaps=[0.0, 1.0, None, 0.0])
    shape = _moved(boxes, V, "boxes")
    q = quality.measure_sequence(seq, shape, shape)
    assert [k.clusters for k in q.keys] == [1, 2, 1, 1]
    assert [k.extra_clusters for k in q.keys] == [0, 1, 0, 0]
    assert q.keys[2].state.visible_triangles == 12
    assert q.keys[2].state.diagonal == pytest.approx(np.sqrt(3))  # with the point it would be √27
    assert q.keys[2].area_ratio == pytest.approx(1.0)  # 6/3 against 12/6
    assert q.keys[1].area_ratio == pytest.approx((12 / 11) / (12 / 6))  # 3 units long now
    assert [k.contact_gap for k in q.keys] == [0.0, 1.0, None, 0.0]
    assert "clusters" in q.misses()


def test_the_ends_hausdorff_and_the_output_size_of_a_real_morph():
    box = samples.box(size=(1.4, 1.0, 0.8), subdivisions=6).to_shape("box")
    blob = samples.blob(segments=32, rings=16).to_shape("blob")
    turned = shapeblend.Shape.from_polygons(blob.vertices @ [[0, -1, 0], [1, 0, 0], [0, 0, 1]] + [5, 1, 0],
                                            blob.face_indices, blob.face_offsets, name="turned blob")
    seq = shapeblend.morph(box, turned, method="spherical", key_count=3)
    q = quality.measure_sequence(seq, box, turned)
    assert q.source_hausdorff < 1e-6  # key 0 is the source's surface
    assert q.target_hausdorff < 1e-5  # the last key is the target where the morph placed it
    placed = quality.placed_target(seq, turned)  # turned back and moved onto the box by the PCA placement
    assert np.abs(placed - turned.vertices).max() > 1.0
    assert q.output_vertices == seq.vertex_count
    assert q.vertex_ratio == pytest.approx(seq.vertex_count / (box.vertex_count + turned.vertex_count))
    assert q.engine_ms == seq.report["timings_ms"]["total"]
    assert q.method == "spherical" and q.keys[0].weight == 0.0 and len(q.keys) == 3
    # a wrong placement shows: the last key against the target where it stands
    unplaced = dict(seq.report, alignment=dict(mode="world"))
    q_world = quality.measure_sequence(MorphSequence(**{**seq.__dict__, "report": unplaced}), box, turned)
    assert q_world.target_hausdorff > 0.1
