"""shapeblend.morph with method "vertex_blend" (seed 000 §3-§7, DESIGN.md conventions):
keys, weights, placement, interpolation, the report, partial blends, options and progress."""
from __future__ import annotations

import time

import numpy as np
import pytest

import shapeblend
from shapeblend import samples

from oracles import fan_triangles, surface_frame, vertex_correspondence

F32 = dict(rtol=0, atol=2e-6)  # float32 keys of coordinates of magnitude ~1-10


def scaled_source(source: shapeblend.Shape, report: dict, w: float) -> np.ndarray:
    """The source where it stands with its overall size interpolated from the source's to the
    target's (what vertex blend does to parts that do not blend and are not re-linked)."""
    a = report["alignment"]
    size = (1.0 - w) * a["source_size"] + w * a["target_size"]
    return a["source_centre"] + (source.vertices - a["source_centre"]) * (size / a["source_size"])


def part_vertices(shape: shapeblend.Shape, part: int) -> np.ndarray:
    """Vertex ids used by the faces of part index `part`."""
    corner_part = np.repeat(shape.parts, np.diff(shape.face_offsets))
    return np.unique(shape.face_indices[corner_part == part])


# ------------------------------------------------------------------------------ output model

def test_keys_weights_and_topology_of_the_sequence(table, table3):
    seq = shapeblend.morph(table, table3)
    assert isinstance(seq, shapeblend.MorphSequence)
    assert seq.keys.shape == (6, table.vertex_count, 3) and seq.keys.dtype == np.float32
    assert seq.keys.flags.c_contiguous and np.isfinite(seq.keys).all()
    np.testing.assert_array_equal(seq.weights, np.linspace(0.0, 1.0, 6))
    assert seq.weights.dtype == np.float64 and seq.vertex_count == table.vertex_count
    # vertex blend keeps the source's polygons (DESIGN.md table of methods)
    np.testing.assert_array_equal(seq.face_indices, table.face_indices)
    np.testing.assert_array_equal(seq.face_offsets, table.face_offsets)
    np.testing.assert_array_equal(seq.vertex_shape, np.zeros(table.vertex_count))
    np.testing.assert_array_equal(seq.vertex_index, np.arange(table.vertex_count))
    np.testing.assert_array_equal(seq.face_shape, np.zeros(table.face_count))
    np.testing.assert_array_equal(seq.face_index, np.arange(table.face_count))


@pytest.mark.parametrize("key_count", [2, 3, 11])
def test_weights_default_to_key_count_evenly_spaced(box, moved, box_mesh, key_count):
    seq = shapeblend.morph(box, moved(box_mesh, 2.0), key_count=key_count)
    np.testing.assert_array_equal(seq.weights, np.linspace(0, 1, key_count))
    assert seq.keys.shape == (key_count, 8, 3)


def test_explicit_weights_are_used_as_given(table, table3):
    w = [0.0, 0.05, 0.5, 0.93]
    seq = shapeblend.morph(table, table3, weights=np.array(w, np.float32))
    np.testing.assert_array_equal(seq.weights, np.array(w, np.float32).astype(np.float64))
    with pytest.raises(shapeblend.InvalidInputError, match="either weights or key_count"):
        shapeblend.morph(table, table3, weights=w, key_count=4)
    assert shapeblend.morph(table, table3, weights=(x for x in w)).weights.tolist() == w
    assert seq.keys.shape[0] == 4


@pytest.mark.parametrize("alignment", ["pca", "centres", "world"])
def test_key_zero_is_the_source_exactly(plane_pair, alignment):
    light, airliner = plane_pair
    seq = shapeblend.morph(light, airliner, alignment=alignment, weights=[0.0, 0.5, 1.0])
    np.testing.assert_array_equal(seq.keys[0], light.vertices.astype(np.float32))


def test_report_centre_and_size_follow_the_placement_convention(table, table3):
    seq = shapeblend.morph(table, table3)
    a = seq.report["alignment"]
    for shape, centre, size in ((table, a["source_centre"], a["source_size"]),
                                (table3, a["target_centre"], a["target_size"])):
        expected_centre, expected_size = surface_frame(shape.vertices, fan_triangles(shape)[0])
        np.testing.assert_allclose(centre, expected_centre, atol=1e-12)
        assert size == pytest.approx(expected_size, rel=1e-12)


# --------------------------------------------------------------------------------- placement

@pytest.mark.parametrize("alignment", ["pca", "centres"])
def test_last_key_is_the_target_at_the_source_centroid_with_its_own_size(box, box_mesh, moved, alignment):
    target = moved(box_mesh, 2.5, (4.0, -1.0, 7.0))
    seq = shapeblend.morph(box, target, alignment=alignment)
    centre_s, _ = surface_frame(box.vertices, fan_triangles(box)[0])
    centre_t, _ = surface_frame(target.vertices, fan_triangles(target)[0])
    np.testing.assert_allclose(seq.keys[-1], target.vertices - centre_t + centre_s, **F32)
    np.testing.assert_allclose(np.ptp(seq.keys[-1], axis=0), 2.5 * np.array([1.0, 2.0, 3.0]), rtol=1e-6)
    assert seq.report["alignment"]["mode"] == alignment
    assert seq.report["alignment"]["target_size"] / seq.report["alignment"]["source_size"] == pytest.approx(2.5)


@pytest.mark.parametrize("alignment", ["pca", "centres"])
def test_a_moved_and_scaled_aircraft_is_reached_at_the_source_centroid(plane_meshes, plane_pair, moved, alignment):
    light_mesh, _ = plane_meshes
    light = plane_pair[0]
    target = moved(light_mesh, 1.7, (3.0, -2.0, 5.0))
    seq = shapeblend.morph(light, target, alignment=alignment)
    a = seq.report["alignment"]
    np.testing.assert_allclose(seq.keys[-1], target.vertices - a["target_centre"] + a["source_centre"], atol=2e-6)
    centre_t, size_t = surface_frame(target.vertices, fan_triangles(target)[0])
    np.testing.assert_allclose(a["target_centre"], centre_t, atol=1e-9)
    assert a["target_size"] == pytest.approx(size_t, rel=1e-9)
    assert len(seq.report["matching"]["pairs"]) == light.part_count
    assert max(d["max_distance"] for d in seq.report["deviations"]) < 1e-9  # every part lands on its copy


@pytest.mark.parametrize("scale", [0.5, 1.0, 1.1])
def test_world_alignment_leaves_the_target_where_it_stands(box, box_mesh, moved, scale):
    target = moved(box_mesh, scale, (5.0, 0.0, -2.0))
    seq = shapeblend.morph(box, target, alignment="world")
    np.testing.assert_allclose(seq.keys[-1], target.vertices, **F32)
    a = seq.report["alignment"]
    assert a["mode"] == "world" and a["candidate"] == "world"
    np.testing.assert_array_equal(a["matching_rotation"], np.eye(3))
    np.testing.assert_array_equal(a["placement_rotation"], np.eye(3))
    centre_t, _ = surface_frame(target.vertices, fan_triangles(target)[0])
    np.testing.assert_allclose(a["target_centre"], centre_t, atol=1e-9)  # the output travels to the target's centre


def test_world_alignment_reaches_a_twice_as_large_copy(box, box_mesh, moved):
    target = moved(box_mesh, 2.0, (5.0, 0.0, 0.0))
    seq = shapeblend.morph(box, target, alignment="world")
    np.testing.assert_allclose(seq.keys[-1], target.vertices, **F32)


def test_world_alignment_reaches_a_slightly_moved_aircraft_exactly(plane_meshes, plane_pair, moved):
    light_mesh, _ = plane_meshes
    target = moved(light_mesh, 1.0, (0.01, 0.02, 0.0))
    seq = shapeblend.morph(plane_pair[0], target, alignment="world")
    np.testing.assert_allclose(seq.keys[-1], target.vertices, atol=2e-6)


def test_pca_alignment_turns_a_tilted_target_back_and_reports_the_rotation(plane_meshes, plane_pair, moved, rotate_z):
    light_mesh, _ = plane_meshes
    R = rotate_z(20.0)
    target = moved(light_mesh, 1.0, (3.0, -2.0, 5.0), R)
    seq = shapeblend.morph(plane_pair[0], target)
    a = seq.report["alignment"]
    assert a["candidate"] == "pca 20°"
    np.testing.assert_allclose(a["matching_rotation"] @ R, np.eye(3), atol=1e-6)  # the inverse of the tilt
    # a turn about +Z (the up axis): the upright placement turns it back the whole way too
    np.testing.assert_allclose(a["placement_rotation"], a["matching_rotation"], atol=1e-12)
    np.testing.assert_allclose(seq.keys[-1], plane_pair[0].vertices, atol=2e-6)  # tilted copy: back to the source
    np.testing.assert_allclose(seq.keys[-1], (target.vertices - a["target_centre"]) @ a["placement_rotation"].T
                               + a["source_centre"], atol=2e-6)


def test_max_rotation_zero_keeps_the_tilt(plane_meshes, plane_pair, moved, rotate_z):
    target = moved(plane_meshes[0], 1.0, (0.0, 0.0, 0.0), rotate_z(20.0))
    a = shapeblend.morph(plane_pair[0], target, max_rotation=0.0).report["alignment"]
    assert a["candidate"] == "identity"
    np.testing.assert_array_equal(a["matching_rotation"], np.eye(3))
    np.testing.assert_array_equal(a["placement_rotation"], np.eye(3))


def test_a_moved_copy_of_a_cube_keeps_its_size_through_the_morph(moved):
    cube = samples.box()
    source = shapeblend.Shape.from_polygons(cube.vertices, cube.face_indices, cube.face_offsets)
    seq = shapeblend.morph(source, moved(cube, 1.0, (0.3, 0.3, 0.3)), alignment="centres")
    a = seq.report["alignment"]
    assert a["target_size"] == pytest.approx(a["source_size"], rel=1e-9)
    for key in seq.keys:
        np.testing.assert_allclose(key, source.vertices, atol=1e-5)


# --------------------------------------------------------------------------- interpolation

def test_single_translated_box_interpolates_linearly(box, box_mesh, moved):
    target = moved(box_mesh, 1.0, (3.0, -1.0, 0.5))
    w = np.array([0.0, 0.1, 0.35, 0.5, 0.9, 1.0])
    seq = shapeblend.morph(box, target, weights=w, alignment="world")
    for k, wk in enumerate(w):
        np.testing.assert_allclose(seq.keys[k], (1 - wk) * box.vertices + wk * target.vertices, **F32,
                                   err_msg=f"key {k} (w = {wk})")


def test_a_scaled_box_grows_linearly_about_the_source_centre(box, box_mesh, moved):
    seq = shapeblend.morph(box, moved(box_mesh, 3.0, (10.0, 0.0, 0.0)), weights=[0, 0.25, 0.5, 1], size="world")
    for k, w in enumerate(seq.weights):
        np.testing.assert_allclose(seq.keys[k], box.vertices * ((1 - w) + 3.0 * w), atol=1e-5)


def test_keys_follow_eq_7_with_the_interpolated_size(plane_pair):
    # without re-linking, key(w) = c_s + ((1 - w) v + w v_ave) * ((1 - w) size_s + w size_t), where
    # v = (source - c_s) / size_s and v_ave the mean of the vertex's corresponding target vertices in the
    # normalized space (seed 000 eq. 4-7), computed here from the shapes alone (oracles.vertex_correspondence)
    source, target = plane_pair
    seq = shapeblend.morph(source, target, weights=np.linspace(0, 1, 9), relink=False, size="world",
                           placement="pca")  # the paper's placement: the matching turn, the size blended linearly
    a = seq.report["alignment"]
    c, ss, st, R = a["source_centre"], a["source_size"], a["target_size"], np.asarray(a["matching_rotation"])
    v = (source.vertices - c) / ss
    Vt = (target.vertices - a["target_centre"]) @ R.T / st  # the target in the normalized space
    s_tri, s_face = fan_triangles(source)
    t_tri, t_face = fan_triangles(target)
    v_ave, checked = v.copy(), np.zeros(len(v), bool)
    for s_parts, t_parts, _ in seq.report["matching"]["pairs"]:  # a group: the unions of its parts (issue 12 item 1)
        average, ambiguous = vertex_correspondence(v, s_tri[np.isin(source.parts[s_face], s_parts)],
                                                   Vt, t_tri[np.isin(target.parts[t_face], t_parts)])
        for vertex, position in average.items():
            v_ave[vertex] = position
            checked[vertex] = vertex not in ambiguous
    assert checked.mean() > 0.8, f"only {checked.mean():.0%} of the vertices have an unambiguous correspondence"
    for k, w in enumerate(seq.weights):
        expected = c + ((1 - w) * v + w * v_ave) * ((1 - w) * ss + w * st)
        np.testing.assert_allclose(seq.keys[k][checked], expected[checked], atol=2e-5, err_msg=f"key {k} (w = {w})")


def test_at_interpolates_linearly_between_keys_and_clamps(table, table3):
    seq = shapeblend.morph(table, table3, weights=[0.0, 0.2, 1.0])
    for k, w in enumerate(seq.weights):
        np.testing.assert_array_equal(seq.at(w), seq.keys[k])
    np.testing.assert_allclose(seq.at(0.1), 0.5 * (seq.keys[0].astype(float) + seq.keys[1]), atol=1e-6)
    np.testing.assert_allclose(seq.at(0.6), 0.5 * (seq.keys[1].astype(float) + seq.keys[2]), atol=1e-6)
    np.testing.assert_allclose(seq.at(0.8), 0.25 * seq.keys[1].astype(float) + 0.75 * seq.keys[2], atol=1e-6)
    np.testing.assert_array_equal(seq.at(-3.0), seq.keys[0])
    np.testing.assert_array_equal(seq.at(7.0), seq.keys[-1])
    assert seq.at(0.5).dtype == np.float32 and seq.at(0.5).shape == seq.keys[0].shape


def test_at_clamps_to_weights_that_do_not_span_zero_to_one(table, table3):
    seq = shapeblend.morph(table, table3, weights=[0.25, 0.75])
    np.testing.assert_array_equal(seq.at(0.0), seq.keys[0])
    np.testing.assert_array_equal(seq.at(1.0), seq.keys[1])


def test_at_with_a_single_key_returns_a_copy(table, table3):
    seq = shapeblend.morph(table, table3, weights=[0.4])
    out = seq.at(0.9)
    np.testing.assert_array_equal(out, seq.keys[0])
    out[:] = 0
    assert np.any(seq.keys[0] != 0)


@pytest.mark.parametrize("w", [np.nan, np.inf, "heavy", None])
def test_at_rejects_weights_that_are_not_finite_numbers(table, table3, w):
    seq = shapeblend.morph(table, table3, weights=[0, 1])
    with pytest.raises(shapeblend.InvalidInputError, match="weight"):
        seq.at(w)


# -------------------------------------------------------------------------------- matching

def test_report_lists_pairs_and_unmatched_parts_by_label(table_mesh, table3):
    labels = table_mesh.parts * 10 + 100  # labels 100 (top), 110, ..., 140: not 0..P-1
    source = shapeblend.Shape.from_polygons(table_mesh.vertices, table_mesh.face_indices, table_mesh.face_offsets,
                                            labels, part_names={100: "top"})
    seq = shapeblend.morph(source, table3)
    m = seq.report["matching"]
    matched_s = [s for group, _, _ in m["pairs"] for s in group]
    matched_t = [t for _, group, _ in m["pairs"] for t in group]
    assert sorted(matched_s + m["unmatched_source"]) == [100, 110, 120, 130, 140]
    assert sorted(matched_t + m["unmatched_target"]) == [0, 1, 2, 3]
    assert ([100], [0]) in [(s, t) for s, t, _ in m["pairs"]]  # top matches top
    distances = [d for _, _, d in m["pairs"]]
    assert distances == sorted(distances) and all(0 <= d < 0.25 for d in distances)  # greedy order, below θ
    assert seq.report["blended_parts"] == sorted(matched_s)
    assert seq.report["part_names"] == {"source": {100: "top"}, "target": {0: "top", 1: "leg_0", 2: "leg_1",
                                                                          3: "leg_2"}}
    assert seq.report["method"] == "vertex_blend"


def test_aircraft_parts_match_their_counterparts(plane_pair):
    light, airliner = plane_pair
    m = shapeblend.morph(light, airliner).report["matching"]
    # parts with good counterparts stay one-to-one under the groups rule (no group covers clearly better)
    assert all(len(s) == 1 and len(t) == 1 for s, t, _ in m["pairs"]), m["pairs"]
    names = {(light.part_names[s], airliner.part_names[t]) for (s,), (t,), _ in m["pairs"]}
    assert ("fuselage", "fuselage") in names and ("fin", "fin") in names
    assert {airliner.part_names[t] for t in m["unmatched_target"]} >= {"engine_left_inner", "engine_right_inner"}


def test_one_part_shapes_always_match_even_beyond_the_threshold(box):
    far = samples.uv_sphere(center=(50.0, 0.0, 0.0), radius=0.3)
    target = far.to_shape("sphere")
    seq = shapeblend.morph(box, target, alignment="world", similarity_threshold=1e-6)
    (pair,) = seq.report["matching"]["pairs"]
    assert pair[:2] == ([0], [0]) and pair[2] > 0.1  # a box is no sphere: far beyond θ = 1e-6
    assert seq.report["blended_parts"] == [0]
    assert np.linalg.norm(seq.keys[-1].mean(0) - [50.0, 0, 0]) < 0.1  # it went all the way


def test_one_part_source_against_a_many_part_target(box, table):
    seq = shapeblend.morph(box, table, size="world")
    assert seq.keys.shape == (6, 8, 3) and np.isfinite(seq.keys).all()
    m = seq.report["matching"]
    assert m["pairs"] == [] and m["unmatched_source"] == [0] and m["unmatched_target"] == [0, 1, 2, 3, 4]
    for k, w in enumerate(seq.weights):  # nothing matched: the source, only its size interpolates
        np.testing.assert_allclose(seq.keys[k], scaled_source(box, seq.report, w), atol=2e-6)
    loose = shapeblend.morph(box, table, similarity_threshold=10.0, size="world")  # now the box finds a part
    assert len(loose.report["matching"]["pairs"]) == 1 and loose.report["blended_parts"] == [0]
    assert not np.allclose(loose.keys[-1], scaled_source(box, loose.report, 1.0), atol=1e-3)


def test_many_part_source_against_a_one_part_target(table, box):
    seq = shapeblend.morph(table, box, similarity_threshold=10.0)
    assert seq.keys.shape == (6, table.vertex_count, 3) and np.isfinite(seq.keys).all()
    assert len(seq.report["matching"]["pairs"]) == 1 and len(seq.report["matching"]["unmatched_source"]) == 4


def test_tiny_threshold_matches_nothing_and_every_key_is_the_scaled_source(table, table3):
    seq = shapeblend.morph(table, table3, similarity_threshold=1e-9, size="world")
    assert seq.report["matching"]["pairs"] == [] and seq.report["blended_parts"] == []
    assert seq.report["deviations"] == []
    a = seq.report["alignment"]
    sizes = [surface_frame(s.vertices, fan_triangles(s)[0])[1] for s in (table, table3)]
    assert a["target_size"] / a["source_size"] == pytest.approx(sizes[1] / sizes[0], rel=1e-9)  # the taller table
    assert sizes[1] / sizes[0] > 1.05
    for k, w in enumerate(seq.weights):
        np.testing.assert_allclose(seq.keys[k], scaled_source(table, seq.report, w), atol=2e-6, err_msg=f"key {k}")


def test_deviations_measure_how_far_w1_lies_from_the_reference_part(table, table3, table_mesh, moved):
    seq = shapeblend.morph(table, table3)
    d = seq.report["deviations"]
    assert [x["source_part"] for x in d] == seq.report["blended_parts"]
    pairs = {s: t for group, t, _ in seq.report["matching"]["pairs"] for s in group}
    assert all(pairs[x["source_part"]] == x["target_parts"] for x in d)
    assert all(0.0 <= x["mean_distance"] <= x["max_distance"] < 0.5 for x in d)
    same = shapeblend.morph(table, moved(table_mesh, 2.0, (1.0, 2.0, 3.0))).report["deviations"]
    assert len(same) == 5 and max(x["max_distance"] for x in same) < 1e-9


# ------------------------------------------------------------------------- partial blends (§7)

def test_partial_blend_keeps_the_other_parts_as_in_the_source(table, table3):
    full = shapeblend.morph(table, table3, relink=False, similarity_threshold=0.2, size="world")  # legs 3, 4 unmatched
    part = shapeblend.morph(table, table3, blend_parts=[1], relink=False, similarity_threshold=0.2, size="world")
    assert part.report["blended_parts"] == [1] and full.report["blended_parts"] == [0, 1, 2]
    leg = np.zeros(table.vertex_count, bool)
    leg[part_vertices(table, 1)] = True
    for k, w in enumerate(part.weights):
        expected = scaled_source(table, part.report, w)
        np.testing.assert_allclose(part.keys[k][~leg], expected[~leg], atol=2e-6)
        np.testing.assert_array_equal(part.keys[k][leg], full.keys[k][leg])  # the blended leg as in a full blend
    assert np.abs(part.keys[-1][leg] - scaled_source(table, part.report, 1.0)[leg]).max() > 0.05


def test_partial_blend_with_relinking_only_translates_the_other_parts(table, table3):
    seq = shapeblend.morph(table, table3, blend_parts=[0], size="world")
    for label in (1, 2, 3, 4):
        v = part_vertices(table, label)
        for k, w in enumerate(seq.weights):
            expected = scaled_source(table, seq.report, w)[v]
            got = seq.keys[k][v].astype(np.float64)
            np.testing.assert_allclose(got - got.mean(0), expected - expected.mean(0), atol=2e-6)


def test_blend_parts_takes_the_callers_labels(table_mesh, table3):
    source = shapeblend.Shape.from_polygons(table_mesh.vertices, table_mesh.face_indices, table_mesh.face_offsets,
                                            table_mesh.parts + 7)
    assert shapeblend.morph(source, table3, blend_parts=[8]).report["blended_parts"] == [8]
    with pytest.raises(shapeblend.InvalidInputError, match="part 1, which the source does not have"):
        shapeblend.morph(source, table3, blend_parts=[1])


def test_blending_only_unmatched_parts_changes_nothing_but_the_size(table, table3):
    seq = shapeblend.morph(table, table3, blend_parts=[3, 4], relink=False, similarity_threshold=0.2)
    assert seq.report["blended_parts"] == []
    np.testing.assert_allclose(seq.keys[-1], scaled_source(table, seq.report, 1.0), atol=2e-6)


# ------------------------------------------------------------------------------- re-linking (§6)

@pytest.mark.parametrize("basic_part", ["largest", "central"])
def test_relinking_tree_of_the_table(table, table3, basic_part):
    r = shapeblend.morph(table, table3, basic_part=basic_part).report
    rl = r["relinking"]
    assert rl["basic_part"] == 0  # the top is both the largest and the middlemost part
    assert sorted(child for _, child, _ in rl["connections"]) == [1, 2, 3, 4]
    # gap: closest vertex distance, normalized: a leg's corner lies (0.05, 0, 0.05) from the top's
    for parent, _, gap in rl["connections"]:
        assert parent == 0 and gap == pytest.approx(0.05 * np.sqrt(2) / r["alignment"]["source_size"], rel=1e-9)


def test_no_relinking_when_switched_off_or_for_one_part(table, table3, box, box_mesh, moved):
    assert shapeblend.morph(table, table3, relink=False).report["relinking"] == {"basic_part": None,
                                                                                "connections": []}
    assert shapeblend.morph(box, moved(box_mesh, 2.0)).report["relinking"]["connections"] == []


def test_timings_are_the_stages_wall_clock_milliseconds(table, table3):
    start = time.perf_counter()
    t = shapeblend.morph(table, table3).report["timings_ms"]
    wall_ms = 1000.0 * (time.perf_counter() - start)
    assert set(t) == {"preprocess", "match", "correspond", "relink", "keys", "total"}
    assert all(v > 0 for v in t.values()), t  # every stage ran and was timed
    stages = sum(v for k, v in t.items() if k != "total")
    assert stages * 0.99 <= t["total"] <= wall_ms, (t, wall_ms)  # the stages within the total, the total within the call


def test_alignment_report_is_complete(table, table3):
    a = shapeblend.morph(table, table3).report["alignment"]
    assert set(a) == {"mode", "candidate", "residual", "matching_rotation", "placement_rotation", "placement", "up",
                      "source_centre", "target_centre", "source_size", "target_size"}
    assert a["placement"] == "upright"
    np.testing.assert_array_equal(a["up"], [0.0, 0.0, 1.0])
    for R in (a["matching_rotation"], a["placement_rotation"]):
        np.testing.assert_allclose(R @ R.T, np.eye(3), atol=1e-12)
        assert np.linalg.det(R) == pytest.approx(1.0)
    assert a["residual"] >= 0 and a["source_size"] > 0 and a["target_size"] > 0


def test_the_same_inputs_give_the_same_keys(plane_pair):
    a = shapeblend.morph(*plane_pair, seed=3)
    b = shapeblend.morph(*plane_pair, seed=3)
    np.testing.assert_array_equal(a.keys, b.keys)
    assert a.report["matching"] == b.report["matching"]


# ------------------------------------------------------------------------------- robustness

def awkward_shapes(box_mesh):
    """Shapes real models contain (DESIGN.md "Robustness by method")."""
    V, P = box_mesh.vertices, box_mesh.polygons()
    degenerate = shapeblend.Shape(np.vstack([V, [[0.5, 0.5, 0.5], [1.5, 1.5, 1.5]]]),
                                  P + [[0, 0, 1], [0, 8, 9], [3, 3, 3, 3], [0, 1, 0]], name="degenerate")
    book = shapeblend.Shape([[0, 0, 0], [0, 1, 0], [1, 0, 0], [1, 1, 0], [-1, 0, 0], [-1, 1, 0], [0, 0, 1], [0, 1, 1]],
                            [[0, 2, 3, 1], [0, 1, 5, 4], [0, 6, 7, 1]], name="non-manifold")  # 3 faces share 0-1
    open_box = shapeblend.Shape(V, P[:-1], name="open")
    sliver = shapeblend.Shape([[0, 0, 0], [1, 0, 0], [2, 0, 0], [0, 0, 3], [1, 1, 3], [0, 1, 3]],
                              [[0, 1, 2], [3, 4, 5]], name="sliver + triangle")  # a zero-area part
    collinear = shapeblend.Shape([[0, 0, 0], [1, 0, 0], [3, 0, 0]], [[0, 1, 2]], name="collinear")
    loose_vertex = shapeblend.Shape(np.vstack([V, [[9, 9, 9]]]), P, name="loose vertex")
    return [degenerate, book, open_box, sliver, collinear, loose_vertex]


@pytest.mark.parametrize("alignment", ["pca", "centres", "world"])
def test_degenerate_non_manifold_and_open_parts_give_finite_keys(box_mesh, table, alignment):
    shapes = awkward_shapes(box_mesh)
    for a in shapes:
        for b in shapes + [table]:
            if a is b:
                continue
            for source, target in ((a, b), (b, a)):
                seq = shapeblend.morph(source, target, alignment=alignment, weights=[0, 0.5, 1])
                assert np.isfinite(seq.keys).all(), f"{source.name} -> {target.name}"
                np.testing.assert_array_equal(seq.keys[0], source.vertices.astype(np.float32))
                assert all(np.isfinite([d["max_distance"], d["mean_distance"]]).all() for d in seq.report["deviations"])


def test_core_refuses_coordinates_float32_keys_cannot_hold(box_mesh):
    from shapeblend import _core
    for scale in (1e39, 1e100):
        with pytest.raises(shapeblend.InvalidInputError, match="float32"):
            _core.Shape("huge", box_mesh.vertices * scale, box_mesh.face_indices.astype(np.int64),
                        box_mesh.face_offsets.astype(np.int64), None)


def test_nearly_degenerate_triangles_do_not_kill_the_process():
    # Found by test_fuzz.py: with the engine's first deviation code (a CGAL AABB tree over the
    # reference part), a triangle with a 1e-227 offset passed CGAL::collinear, the inexact
    # closest-point construction gave NaN and the exact fallback handed it to GMP, which raised
    # SIGFPE and killed the interpreter. Run in process on purpose: a regression kills pytest.
    source = shapeblend.Shape([[1e-9, 1e-9, 0.0], [0.0, 0.0, 0.0]], [[1, 0, 1, 1, 1, 0]])
    target = shapeblend.Shape([[0.0, 1e-9, 0.0], [0.0, 3.6043309683874583, 0.0], [0.0, 23.28428589993024, 1e-9],
                               [0.0, 0.0, 0.0], [1.3096877283360825e-227, 0.0, 0.0], [0.0, 0.0, 0.0], [0.0, 0.0, 0.0]],
                              [[5, 0, 2], [6, 6, 1], [4, 4, 2, 3, 4, 0], [4, 1, 1, 4], [5, 3, 4]])
    for alignment in ("pca", "centres", "world"):
        seq = shapeblend.morph(source, target, weights=[0.0, 5e-324, 1.6e-302, 0.088, 0.217], alignment=alignment)
        assert np.isfinite(seq.keys).all()
        assert all(np.isfinite(d["max_distance"]) for d in seq.report["deviations"])


def test_a_sliver_reference_triangle_gives_a_finite_deviation():
    source = shapeblend.Shape([[0.0, 0, 0], [0, 1, 0], [1, 0, 0]], [[0, 1, 2]])
    sliver = shapeblend.Shape([[0.0, 0, 0], [1e-200, 1.0, 0], [0, 1e-200, 1e-200]], [[0, 1, 2]], name="sliver")
    seq = shapeblend.morph(source, sliver)
    assert np.isfinite(seq.keys).all()
    (deviation,) = seq.report["deviations"]
    assert np.isfinite(deviation["max_distance"])


def test_a_far_loose_vertex_stays_finite(box):
    source = shapeblend.Shape([[0, 0, 0], [1e-20, 0, 0], [0, 1e-20, 0], [1e20, 0, 0]], [[0, 1, 2]])
    seq = shapeblend.morph(source, box)
    assert np.isfinite(seq.keys).all()


def test_a_shape_collapsed_to_one_point_is_refused(box):
    flat = shapeblend.Shape([[1, 1, 1]] * 3, [[0, 1, 2]], name="Dot")
    with pytest.raises(shapeblend.InvalidInputError, match="Dot: all faces lie on one point"):
        shapeblend.morph(flat, box)
    with pytest.raises(shapeblend.InvalidInputError, match="Dot: all faces lie on one point"):
        shapeblend.morph(box, flat)


# ---------------------------------------------------------------------------- rejected input

def test_unknown_method_is_invalid_input(table, table3):
    for method in ("vertexblend", "VERTEX_BLEND", "", None, 3):
        with pytest.raises(shapeblend.InvalidInputError, match="available: vertex_blend"):
            shapeblend.morph(table, table3, method=method)


@pytest.mark.parametrize("weights, match", [
    ([0, np.nan, 1], "weight 1 is nan"),
    ([0, np.inf], "weight 1 is inf"),
    ([-0.1, 1], r"weight 0 is -0.1.*\[0, 1\]"),
    ([0, 1.5], r"weight 1 is 1.5.*\[0, 1\]"),
    ([0, 0.6, 0.5], "strictly ascending"),
    ([0, 0.5, 0.5], "strictly ascending"),
    ([], "empty"),
    (np.zeros((2, 3)), "1-D"),
    ([[0, 1]], "1-D"),
    (0.5, "numbers"),
    (["a"], "numbers"),
    ("01", "numbers"),
    ([0, 1j], "numbers"),
    (np.array([0, 0.5j]), "numbers"),
    (np.array([False, True]), "numbers"),
    ([None, 1], "numbers"),
], ids=["nan", "inf", "negative", "above-one", "descending", "repeated", "empty", "2-D", "nested", "scalar",
        "strings", "a-string", "complex", "complex-array", "bool", "None"])
def test_bad_weights_are_invalid_input(table, table3, weights, match):
    with pytest.raises(shapeblend.InvalidInputError, match=match):
        shapeblend.morph(table, table3, weights=weights)


@pytest.mark.parametrize("key_count", [1, 0, -3, 2.0, True, "6"])
def test_bad_key_count_is_invalid_input(table, table3, key_count):
    with pytest.raises(shapeblend.InvalidInputError, match="key_count"):
        shapeblend.morph(table, table3, key_count=key_count)


@pytest.mark.parametrize("option, value, match", [
    ("alignment", "best", "alignment 'best' is not known"),
    ("basic_part", "smallest", "basic_part 'smallest' is not known"),
    ("similarity_threshold", 0.0, "similarity_threshold must be positive"),
    ("similarity_threshold", -1.0, "similarity_threshold must be positive"),
    ("similarity_threshold", np.nan, "similarity_threshold"),
    ("similarity_threshold", "big", "similarity_threshold"),
    ("max_rotation", 181.0, r"max_rotation must lie in \[0, 180\]"),
    ("max_rotation", -1.0, r"max_rotation must lie in \[0, 180\]"),
    ("max_rotation", np.nan, "max_rotation"),
    ("samples_per_part", 0, "samples_per_part"),
    ("samples_per_part", 2**40, "samples_per_part"),
    ("samples_per_part", 2.5, "samples_per_part"),
    ("set_tolerance", np.nan, "set_tolerance"),
    ("set_tolerance", -0.1, "set_tolerance"),
    ("set_tolerance", np.inf, "set_tolerance"),
    ("seed", -1, "seed"),
    ("seed", 2**64, "seed"),
    ("seed", 1.5, "seed"),
    ("blend_parts", [0.5], "blend_parts"),
    ("blend_parts", ["top"], "blend_parts"),
    ("blend_parts", [2**70], "blend_parts"),
    ("blend_parts", 3, "blend_parts"),
    ("progress", 5, "progress"),
])
def test_bad_options_are_invalid_input(table, table3, option, value, match):
    with pytest.raises(shapeblend.InvalidInputError, match=match):
        shapeblend.morph(table, table3, **{option: value})


def test_source_and_target_must_be_two_different_shapes(table, table3):
    with pytest.raises(shapeblend.InvalidInputError, match="the same shape"):
        shapeblend.morph(table, table)
    with pytest.raises(shapeblend.InvalidInputError,
                       match=r"must be shapeblend.Shape \(for recombine and smooth, target may be a list of them\), got ndarray"):
        shapeblend.morph(table.vertices, table3)


def test_equal_but_distinct_shapes_are_fine(table_mesh):
    a, b = table_mesh.to_shape("a"), table_mesh.to_shape("b")
    seq = shapeblend.morph(a, b)
    for key in seq.keys:
        np.testing.assert_allclose(key, a.vertices, atol=2e-6)


# ---------------------------------------------------------------------------------- progress

def test_progress_receives_increasing_fractions_from_zero_to_one(plane_pair):
    calls = []
    shapeblend.morph(*plane_pair, progress=lambda fraction, stage: calls.append((fraction, stage)))
    fractions = [f for f, _ in calls]
    assert len(calls) >= 6
    assert fractions[0] == 0.0 and fractions[-1] == pytest.approx(1.0)
    assert all(0.0 <= f <= 1.0 for f in fractions)
    assert all(b >= a for a, b in zip(fractions, fractions[1:]))
    stages = [s for _, s in calls]
    assert stages[0] == "preprocess" and stages[-1] == "done" and all(isinstance(s, str) for s in stages)


def test_progress_ends_at_one_for_any_weights(table, table3):
    calls = []
    shapeblend.morph(table, table3, weights=[0.0], progress=lambda f, s: calls.append(f))
    assert calls[-1] == pytest.approx(1.0)


@pytest.mark.parametrize("stop_at, stage", [(0.0, "preprocess"), (0.1, "match parts"), (0.3, "correspond vertices"),
                                            (0.85, "write keys")])
def test_returning_false_cancels(plane_pair, stop_at, stage):
    calls = []

    def progress(fraction, name):
        calls.append(fraction)
        return fraction < stop_at

    with pytest.raises(shapeblend.CancelledError, match=f"during '{stage}'") as info:
        shapeblend.morph(*plane_pair, progress=progress)
    assert isinstance(info.value, shapeblend.Error)
    assert not isinstance(info.value, (ValueError, RuntimeError))
    assert calls[-1] >= stop_at and all(f < stop_at for f in calls[:-1])


@pytest.mark.parametrize("answer", [None, True, 1, np.True_])
def test_returning_none_or_true_continues(table, table3, answer):
    seq = shapeblend.morph(table, table3, progress=lambda f, s: answer)
    assert seq.keys.shape[0] == 6


@pytest.mark.parametrize("answer", [False, 0, np.False_])
def test_returning_false_like_values_cancels(table, table3, answer):
    with pytest.raises(shapeblend.CancelledError):
        shapeblend.morph(table, table3, progress=lambda f, s: answer)


def test_an_exception_inside_the_callback_propagates(table, table3):
    class Boom(Exception):
        pass

    def progress(fraction, stage):
        if fraction >= 0.3:
            raise Boom(f"at {fraction}")

    with pytest.raises(Boom, match="at 0.3"):
        shapeblend.morph(table, table3, progress=progress)
    with pytest.raises(TypeError):  # a callback of the wrong arity is a TypeError from the call
        shapeblend.morph(table, table3, progress=lambda: None)
    assert shapeblend.morph(table, table3).keys.shape[0] == 6  # the engine is still usable


# ---------------------------------------------------------------------- the options table

def test_the_options_table_and_the_signature_name_the_same_options():
    import inspect
    from shapeblend.morph import OPTIONS
    keyword_only = [name for name, p in inspect.signature(shapeblend.morph).parameters.items()
                    if p.kind is inspect.Parameter.KEYWORD_ONLY]
    assert keyword_only == [*OPTIONS, "progress"]
    for name, option in OPTIONS.items():
        assert inspect.signature(shapeblend.morph).parameters[name].default is None, name
        assert option.methods and option.methods <= set(shapeblend.METHODS) and option.description, name
        assert name in shapeblend.morph.__doc__  # the docstring lists the table


@pytest.mark.parametrize("method, option, value", [
    ("vertex_blend", "order", "largest_first"), ("vertex_blend", "fill_holes", True), ("vertex_blend", "layers", 9),
    ("spherical", "brush", [0]), ("recombine", "relink", False), ("recombine", "similarity_threshold", 0.3),
    ("smooth", "relink", True), ("smooth", "normalize_parts", False), ("recombine", "landmarks", [[0, 0]]),
])
def test_an_option_of_another_method_is_refused(table, table3, method, option, value):
    from shapeblend.morph import OPTIONS
    owners = ", ".join(m for m in shapeblend.METHODS if m in OPTIONS[option].methods)
    with pytest.raises(shapeblend.InvalidInputError, match=f"option {option} belongs to methods? {owners}, not to "
                                                          f"'{method}'"):
        shapeblend.morph(table, table3, method=method, **{option: value})


def test_options_left_at_none_take_the_table_defaults(table, table3):
    from shapeblend.morph import OPTIONS
    explicit = {name: OPTIONS[name].default for name in shapeblend.morph.__globals__["options_of"]("vertex_blend")}
    a = shapeblend.morph(table, table3, **explicit)
    b = shapeblend.morph(table, table3, relink=None, order=None, layers=None)  # None: not given, whatever the method
    np.testing.assert_array_equal(a.keys, b.keys)


def test_the_readme_shows_every_row_of_the_options_table():
    from pathlib import Path
    from shapeblend.morph import OPTIONS
    readme = (Path(__file__).resolve().parents[2] / "README.md").read_text(encoding="utf-8")
    for name, option in OPTIONS.items():
        row = next((line for line in readme.splitlines() if line.startswith(f"| `{name}` |")), None)
        assert row is not None, f"README's options table has no row for {name}"
        marks = [cell.strip() == "✓" for cell in row.split("|")[2:2 + len(shapeblend.METHODS)]]
        assert marks == [m in option.methods for m in shapeblend.METHODS], name
