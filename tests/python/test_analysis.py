"""shapeblend.analyze (Jain et al. 2012 §3.1 through Python): parts, samples, frames, contacts,
symmetry, hierarchy; the cached binary form (round trip, invalidation, fuzzing); option checks;
unusual input; the real aircraft of ../shared/data/planes (skipped when absent)."""
from __future__ import annotations

import os
from collections import deque
from pathlib import Path

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

import shapeblend
from shapeblend import _core, samples

DATA = Path(__file__).resolve().parents[2].parent / "shared" / "data"
PLANES = DATA / "planes"
ORGANIC = DATA / "organic"
SCALE = float(os.environ.get("SHAPEBLEND_FUZZ_SCALE", "1"))


def fuzz(examples: int):
    return settings(derandomize=True, max_examples=max(1, int(examples * SCALE)), deadline=None, database=None,
                    suppress_health_check=list(HealthCheck))


@pytest.fixture(scope="module")
def table() -> shapeblend.Shape:
    return samples.table().to_shape("table")


@pytest.fixture(scope="module")
def table_analysis(table) -> shapeblend.ShapeAnalysis:
    return shapeblend.analyze(table)


@pytest.fixture(scope="module")
def small(table):
    """A quick analysis (few samples) and its bytes, for the byte-level tests."""
    analysis = shapeblend.analyze(table, min_samples=16, max_samples=16)
    return analysis, analysis.to_bytes()


def connected(parts, adjacency) -> bool:
    """Whether `parts` form one connected set in the contact graph."""
    parts = set(parts)
    start = next(iter(parts))
    seen, queue = {start}, deque([start])
    while queue:
        for q in adjacency[queue.popleft()]:
            if q in parts and q not in seen:
                seen.add(q)
                queue.append(q)
    return seen == parts


def assert_same(a: shapeblend.ShapeAnalysis, b: shapeblend.ShapeAnalysis, timings=True):
    for name in ("face_parts", "part_labels", "areas", "sample_spacing"):
        np.testing.assert_array_equal(getattr(a, name), getattr(b, name), err_msg=name)
    assert a.diagonal == b.diagonal and a.mesh_hash == b.mesh_hash and a.part_names == b.part_names
    for x, y in zip(a.samples, b.samples, strict=True):
        np.testing.assert_array_equal(x, y)
    for x, y in zip(a.sample_triangles, b.sample_triangles, strict=True):
        np.testing.assert_array_equal(x, y)
    for x, y in zip(a.frames, b.frames, strict=True):
        for key in ("centre", "rotation", "singular_values"):
            np.testing.assert_array_equal(x[key], y[key])
    assert [(p, q) for p, q, _ in a.contacts] == [(p, q) for p, q, _ in b.contacts]
    for (_, _, x), (_, _, y) in zip(a.contacts, b.contacts):
        np.testing.assert_array_equal(x, y)
    assert a.adjacency == b.adjacency
    assert_same_tree(a.symmetry, b.symmetry)
    assert_same_tree(a.hierarchy, b.hierarchy)
    if timings:
        assert a.timings_ms == b.timings_ms
        assert a.options == b.options


def assert_same_tree(x, y):
    """Equality of nested dicts / lists holding numpy arrays."""
    if isinstance(x, dict):
        assert x.keys() == y.keys()
        for key in x:
            assert_same_tree(x[key], y[key])
    elif isinstance(x, (list, tuple)):
        assert len(x) == len(y)
        for p, q in zip(x, y):
            assert_same_tree(p, q)
    else:
        np.testing.assert_array_equal(x, y)


# ------------------------------------------------------------------------------ the table

def test_table_has_five_parts_with_their_areas_and_samples(table, table_analysis):
    a = table_analysis
    assert isinstance(a, shapeblend.ShapeAnalysis) and a.part_count == 5
    np.testing.assert_array_equal(a.face_parts, table.parts)
    np.testing.assert_array_equal(a.part_labels, np.arange(5))
    assert a.part_names == {0: "top", 1: "leg_0", 2: "leg_1", 3: "leg_2", 4: "leg_3"}
    assert a.areas.shape == (5,) and a.areas.dtype == np.float64
    np.testing.assert_allclose(a.areas[0], 2 * (1.2 * 0.05 + 1.2 * 0.8 + 0.05 * 0.8), rtol=1e-12)
    np.testing.assert_allclose(a.areas[1:], 4 * 0.06 * 0.7 + 2 * 0.06**2, rtol=1e-12)
    lo, hi = table.vertices.min(0), table.vertices.max(0)
    assert a.diagonal == pytest.approx(np.linalg.norm(hi - lo), rel=1e-12)
    assert len(a.samples) == len(a.sample_triangles) == len(a.frames) == 5
    for p, (points, triangles) in enumerate(zip(a.samples, a.sample_triangles)):
        assert points.shape == (len(triangles), 3) and points.dtype == np.float64 and triangles.dtype == np.int32
        assert 8 <= len(points) <= 4096
        assert np.all((triangles >= 0) & (triangles < a.triangle_count))
        # every sample lies inside its part's bounding box
        part_vertices = table.vertices[np.unique(table.face_indices[np.repeat(table.parts, np.diff(table.face_offsets)) == p])]
        assert np.all(points >= part_vertices.min(0) - 1e-12) and np.all(points <= part_vertices.max(0) + 1e-12)
    assert a.mesh_hash == _core.shape_hash(table._core)
    assert set(a.timings_ms) == {"segmentation", "sampling", "contacts", "symmetry", "hierarchy", "total"}
    assert a.options["segmentation"] == "given" and a.options["max_samples"] == 4096
    assert "5 parts" in repr(a)


def test_table_legs_touch_the_top_and_not_each_other(table_analysis):
    a = table_analysis
    assert a.adjacency == [[1, 2, 3, 4], [0], [0], [0], [0]]
    pairs = sorted((p, q) for p, q, _ in a.contacts)
    assert pairs == sorted([(0, leg) for leg in range(1, 5)] + [(leg, 0) for leg in range(1, 5)])
    y_underside = 0.75 - 0.05
    for p, _, indices in a.contacts:
        assert indices.dtype == np.int32 and len(indices) > 0
        np.testing.assert_array_less(np.abs(a.samples[p][indices, 1] - y_underside), 1e-3 * a.diagonal)


def test_table_has_a_reflective_symmetry_through_its_middle(table_analysis):
    s = table_analysis.symmetry
    assert s["kind"] == "reflection" and s["support"] >= 0.8
    n = s["normal"]
    assert n.shape == (3,) and abs(np.linalg.norm(n) - 1) < 1e-9
    assert max(abs(n[0]), abs(n[2])) > 0.999  # the plane x = 0 or z = 0 (Y is up)
    assert abs(n @ s["point"]) < 0.01
    assert len(s["partner"]) == 5 and sorted(s["partner"]) == list(range(5))


def test_table_frames_recover_the_box_axes(table_analysis):
    top = table_analysis.frames[0]
    assert top["rotation"].shape == (3, 3) and top["centre"].shape == (3,) and top["singular_values"].shape == (3,)
    np.testing.assert_allclose(np.abs(top["rotation"]), np.eye(3)[[0, 2, 1]], atol=2e-3)  # x 1.2, z 0.8, y 0.05
    np.testing.assert_allclose(top["rotation"] @ top["rotation"].T, np.eye(3), atol=1e-12)
    assert top["centre"][1] == pytest.approx(0.725, abs=5e-3)
    for leg in table_analysis.frames[1:]:
        assert abs(leg["rotation"][0, 1]) > 0.999  # legs are longest along y


def test_hierarchy_levels_cover_every_part_once_with_connected_nodes(table_analysis):
    a = table_analysis
    levels = a.hierarchy
    assert len(levels) >= 2 and len(levels[0]) == 1
    root = levels[0][0]
    assert root["parts"] == [0, 1, 2, 3, 4] and root["parent"] == -1
    assert root["area"] == pytest.approx(a.areas.sum())
    assert root["symmetry"]["kind"] == "reflection"
    for k, level in enumerate(levels):
        assert sorted(p for node in level for p in node["parts"]) == list(range(5)), k
        for i, node in enumerate(level):
            assert connected(node["parts"], a.adjacency), (k, node["parts"])
            assert set(node["frame"]) == {"centre", "rotation", "singular_values"}
            for c in node["children"]:
                assert levels[k + 1][c]["parent"] == i


def test_the_same_seed_gives_the_same_analysis(table, table_analysis):
    assert_same(shapeblend.analyze(table), table_analysis, timings=False)
    other = shapeblend.analyze(table, seed=5)
    assert not np.array_equal(other.samples[0], table_analysis.samples[0])
    assert other.adjacency == table_analysis.adjacency


def test_loose_and_automatic_segmentations_give_new_labels(table):
    one_piece = samples.table()
    shape = shapeblend.Shape.from_polygons(one_piece.vertices, one_piece.face_indices, one_piece.face_offsets,
                                           np.zeros(one_piece.num_faces, np.int64), name="one label",
                                           part_names={0: "table"})
    assert shapeblend.analyze(shape).part_count == 1
    assert shapeblend.analyze(shape).part_names == {0: "table"}
    loose = shapeblend.analyze(shape, segmentation="loose")
    assert loose.part_count == 5 and loose.part_names == {}
    np.testing.assert_array_equal(loose.face_parts, table.parts)


def test_automatic_segmentation_cuts_a_one_piece_mesh():
    mesh = samples.dumbbell()
    shape = mesh.to_shape("dumbbell")
    assert shapeblend.analyze(shape, max_samples=64).part_count == 1  # one piece, one label
    auto = shapeblend.analyze(shape, segmentation="automatic", part_count=3, max_samples=64)
    assert auto.part_count == 3 and auto.options["segmentation"] == "automatic"
    np.testing.assert_array_equal(auto.part_labels, np.arange(3))
    # the two balls and the bar: every face around y = 2.5, 0 and -2.5 in one part, three different parts
    face_y = np.array([mesh.vertices[poly, 1].mean() for poly in mesh.polygons()])
    near = [set(np.asarray(auto.face_parts)[np.abs(face_y - y) < 0.5].tolist()) for y in (2.5, 0.0, -2.5)]
    assert all(len(parts) == 1 for parts in near) and len(set.union(*near)) == 3, near


def test_progress_reports_the_stages_and_cancels(table):
    stages = []
    shapeblend.analyze(table, min_samples=16, max_samples=16, progress=lambda f, s: stages.append((f, s)))
    assert [s for _, s in stages] == ["segmentation", "sampling", "contacts", "symmetry", "hierarchy", "done"]
    assert stages[0][0] == 0.0 and stages[-1][0] == 1.0
    with pytest.raises(shapeblend.CancelledError):
        shapeblend.analyze(table, min_samples=16, max_samples=16, progress=lambda f, s: s != "symmetry")


# ------------------------------------------------------------------------------ the cache

def test_round_trip_equals_field_by_field(table, table_analysis):
    data = table_analysis.to_bytes()
    assert isinstance(data, bytes) and data[:4] == b"SBAN" and int.from_bytes(data[4:8], "little") == 3
    assert int.from_bytes(data[8:16], "little") == table_analysis.mesh_hash
    loaded = shapeblend.load_analysis(data, table)
    assert_same(loaded, table_analysis)
    assert loaded.to_bytes() == data
    assert_same(shapeblend.load_analysis(bytearray(data), table), table_analysis)
    assert_same(shapeblend.load_analysis(memoryview(data), table), table_analysis)


def test_a_changed_mesh_refuses_the_cache(table, small):
    _, data = small
    vertices = table.vertices.copy()
    vertices[7, 0] += 1e-7
    edited = shapeblend.Shape.from_polygons(vertices, table.face_indices, table.face_offsets, table.parts)
    assert _core.shape_hash(edited._core) != _core.shape_hash(table._core)
    with pytest.raises(shapeblend.InvalidInputError, match="made for another mesh.*analyse again"):
        shapeblend.load_analysis(data, edited)
    relabelled = shapeblend.Shape.from_polygons(table.vertices, table.face_indices, table.face_offsets,
                                                np.where(table.parts == 4, 3, table.parts))
    with pytest.raises(shapeblend.InvalidInputError, match="another mesh"):
        shapeblend.load_analysis(data, relabelled)
    renamed = shapeblend.Shape.from_polygons(table.vertices, table.face_indices, table.face_offsets, table.parts,
                                             name="renamed")
    assert shapeblend.load_analysis(data, renamed).part_count == 5  # the name is not part of the mesh


@pytest.mark.parametrize("data, message", [
    (b"", "not a shapeblend analysis"),
    (b"SBA", "not a shapeblend analysis"),
    (b"PK\x03\x04" + bytes(100), "not a shapeblend analysis"),
    (b"SBAN\x03\x00\x00\x00", "truncated"),
    (b"SBAN\x02\x00\x00\x00" + bytes(100), "format version 2; this shapeblend reads version 3"),
])
def test_foreign_and_other_version_bytes_are_refused(table, data, message):
    with pytest.raises(shapeblend.InvalidInputError, match=message):
        shapeblend.load_analysis(data, table)


def test_load_analysis_checks_its_arguments(table, small):
    _, data = small
    with pytest.raises(shapeblend.InvalidInputError, match="got str"):
        shapeblend.load_analysis(data.decode("latin-1"), table)
    with pytest.raises(shapeblend.InvalidInputError, match="got NoneType"):
        shapeblend.load_analysis(None, table)
    with pytest.raises(shapeblend.InvalidInputError, match="shapeblend.Shape"):
        shapeblend.load_analysis(data, table._core)


def _fnv1a(data: bytes) -> int:
    h = 0xcbf29ce484222325
    for byte in data:
        h = ((h ^ byte) * 0x100000001b3) & 0xFFFFFFFFFFFFFFFF
    return h


def _reseal(data: bytes) -> bytes:
    """The documented trailer: FNV-1a of everything before the last 8 bytes."""
    body = data[:-8]
    return body + _fnv1a(body).to_bytes(8, "little")


@fuzz(60)
@given(st.binary(max_size=512))
def test_random_bytes_are_invalid_input(table, junk):
    for data in (junk, b"SBAN" + junk, b"SBAN\x03\x00\x00\x00" + junk):
        with pytest.raises(shapeblend.InvalidInputError):
            shapeblend.load_analysis(data, table)


@fuzz(80)
@given(st.data())
def test_truncated_and_bit_flipped_bytes_are_invalid_input(table, small, data):
    _, original = small
    if data.draw(st.booleans(), label="truncate"):
        corrupt = original[:data.draw(st.integers(0, len(original) - 1), label="size")]
    else:
        corrupt = bytearray(original)
        for bit in data.draw(st.lists(st.integers(0, 8 * len(original) - 1), min_size=1, max_size=4, unique=True),
                             label="bits"):
            corrupt[bit // 8] ^= 1 << (bit % 8)
        corrupt = bytes(corrupt)
    with pytest.raises(shapeblend.InvalidInputError):
        shapeblend.load_analysis(corrupt, table)


@fuzz(80)
@given(st.data())
def test_resealed_corruption_is_invalid_input_or_a_consistent_analysis(table, small, data):
    """Past the checksum every field check is reached; only InvalidInputError may come out."""
    _, original = small
    body = bytearray(original[:-8])
    for _ in range(data.draw(st.integers(1, 3), label="edits")):
        at = data.draw(st.integers(16, len(body) - 1), label="at")
        kind = data.draw(st.sampled_from(["byte", "u32", "cut", "insert"]), label="kind")
        if kind == "byte":
            body[at] = data.draw(st.integers(0, 255), label="value")
        elif kind == "u32":
            value = data.draw(st.sampled_from([0, 1, 2**31 - 1, 2**31, 2**32 - 1]), label="u32")
            body[at:at + 4] = value.to_bytes(4, "little")
        elif kind == "cut":
            del body[at:at + data.draw(st.integers(1, 16), label="length")]
        else:
            body[at:at] = data.draw(st.binary(min_size=1, max_size=16), label="inserted")
    corrupt = _reseal(bytes(body) + bytes(8))
    try:
        loaded = shapeblend.load_analysis(corrupt, table)
    except shapeblend.InvalidInputError:
        return
    assert loaded.part_count == 5 and len(loaded.samples) == 5


# ------------------------------------------------------------------------------ options

@pytest.mark.parametrize("options, quoted", [
    ({"segmentation": "random"}, "'random'"),
    ({"segmentation": 1}, "got 1"),
    ({"part_count": 0}, "got 0"),
    ({"part_count": 65}, "got 65"),
    ({"part_count": 2.0}, "got 2.0"),
    ({"smoothing": -0.1}, "got -0.1"),
    ({"smoothing": "0.3"}, "got '0.3'"),
    ({"spacing": 0.0}, "got 0.0"),
    ({"spacing": float("nan")}, "got nan"),
    ({"spacing": 2}, "got 2"),
    ({"min_samples": 0}, "got 0"),
    ({"min_samples": True}, "got True"),
    ({"max_samples": 4, "min_samples": 8}, "got 4"),
    ({"max_samples": 2**21}, "got 2097152"),
    ({"contact_distance": -1e-3}, "got -0.001"),
    ({"contact_distance": float("inf")}, "got inf"),
    ({"symmetry_support": 1.5}, "got 1.5"),
    ({"symmetry_trials": 0}, "got 0"),
    ({"symmetry_trials": None}, "got None"),
    ({"seed": -1}, "got -1"),
    ({"seed": 2**64}, "got 18446744073709551616"),
    ({"progress": 3}, "got int"),
])
def test_bad_options_are_invalid_input_quoting_what_was_received(table, options, quoted):
    name = next(iter(k for k in options if k != "min_samples" or len(options) == 1))
    with pytest.raises(shapeblend.InvalidInputError) as error:
        shapeblend.analyze(table, **options)
    assert name in str(error.value) and quoted in str(error.value)


def test_non_shapes_and_unknown_options_are_refused(table):
    with pytest.raises(shapeblend.InvalidInputError, match="shapeblend.Shape, got dict"):
        shapeblend.analyze({"vertices": []})
    with pytest.raises(TypeError):
        shapeblend.analyze(table, colour="red")
    assert shapeblend.analyze(table, seed=np.uint64(2**64 - 1), min_samples=16, max_samples=np.int32(16)).part_count == 5


# ------------------------------------------------------------------------------ unusual input

def test_a_one_part_shape_has_no_contacts_no_symmetry_and_one_node_per_level():
    a = shapeblend.analyze(samples.box(size=(1.0, 2.0, 3.0)).to_shape("box"))
    assert a.part_count == 1 and a.contacts == [] and a.adjacency == [[]]
    assert a.symmetry["kind"] == "none"
    assert all(len(level) == 1 and level[0]["parts"] == [0] for level in a.hierarchy)


def test_a_part_of_zero_area_gets_its_corners():
    flat = samples.SampleMesh(np.array([[0, 2, 0], [0.5, 2, 0], [1, 2, 0]], float), np.array([0, 1, 2]),
                              np.array([0, 3]), np.array([0]), ("sliver",))
    a = shapeblend.analyze(samples.combine(samples.table(), flat).to_shape("table and sliver"))
    assert a.part_count == 6 and a.areas[5] == 0.0
    assert len(a.samples[5]) == 3 and a.sample_spacing[5] == 0.0  # its distinct corners
    assert np.all(np.isfinite(a.frames[5]["singular_values"])) and np.all(a.frames[5]["singular_values"] > 0)
    assert a.adjacency[5] == []
    for level in a.hierarchy:
        assert sorted(p for node in level for p in node["parts"]) == list(range(6))


def test_coincident_duplicate_parts_are_kept_and_touch():
    box = samples.box(size=(1.0, 2.0, 3.0))
    a = shapeblend.analyze(samples.combine(box, box).to_shape("twins"))
    assert a.part_count == 2 and a.adjacency == [[1], [0]]
    np.testing.assert_allclose(a.areas, [22.0, 22.0])


def test_huge_coordinates_give_the_same_structure(table_analysis):
    mesh = samples.table()
    scale = 1e25
    huge = shapeblend.Shape.from_polygons(mesh.vertices * scale + [3e25, 0, -1e25], mesh.face_indices,
                                          mesh.face_offsets, mesh.parts, name="huge table")
    a = shapeblend.analyze(huge)
    assert a.diagonal / scale == pytest.approx(table_analysis.diagonal, rel=1e-9)
    np.testing.assert_allclose(a.areas / scale**2, table_analysis.areas, rtol=1e-9)
    assert a.adjacency == table_analysis.adjacency
    assert a.symmetry["kind"] == "reflection"
    assert [len(s) for s in a.samples] == [len(s) for s in table_analysis.samples]


def test_thousands_of_tiny_parts_analyse():
    rng = np.random.default_rng(0)
    dust = samples.combine(*[samples.box(center=tuple(rng.uniform(-10, 10, 3)), size=(0.01, 0.02, 0.03))
                             for _ in range(2000)]).to_shape("dust")
    a = shapeblend.analyze(dust, symmetry_trials=20)  # 400 trials: ~5 s per 1000 such parts
    assert a.part_count == 2000 and a.contacts == [] and a.symmetry["kind"] == "none"
    assert all(len(s) == 32 for s in a.samples)  # min_samples each
    for level in a.hierarchy:
        assert sorted(p for node in level for p in node["parts"]) == list(range(2000))
    assert shapeblend.load_analysis(a.to_bytes(), dust).part_count == 2000


def test_a_mesh_without_extent_is_invalid_input():
    dot = shapeblend.Shape(np.ones((3, 3)), [[0, 1, 2]], name="dot")
    with pytest.raises(shapeblend.InvalidInputError, match="dot: the faces have no extent"):
        shapeblend.analyze(dot)


# ------------------------------------------------------------------------------ real aircraft

def _planes():
    return sorted(PLANES.glob("*.obj")) if PLANES.is_dir() else []


@pytest.mark.parametrize("path", _planes() or [None], ids=lambda p: p.stem if p else "absent")
def test_every_plane_analyses_and_mirrors_about_a_plane_through_the_fuselage(path):
    if path is None:
        pytest.skip(f"{PLANES} is absent")
    shape = shapeblend.read_mesh(path)
    a = shapeblend.analyze(shape)  # defaults: small parts (struts, doors, lights) get 32 samples
    assert a.part_count == shape.part_count
    assert a.part_names == {label: shape.part_names[label] for label in shape.part_labels}
    s = a.symmetry
    assert s["kind"] == "reflection", (path.name, s["kind"], s["support"])
    # Y up, X along the fuselage: the mirror plane holds both, so its normal is the span axis Z
    assert abs(s["normal"] @ [0.0, 0.0, 1.0]) > 0.95, (path.name, s["normal"])
    for level in a.hierarchy:
        assert sorted(p for node in level for p in node["parts"]) == list(range(a.part_count))
    assert_same(shapeblend.load_analysis(a.to_bytes(), shape), a)


# ------------------------------------------------------------------------------ characters

def _organic(name: str) -> shapeblend.Shape:
    path = ORGANIC / f"{name}.off"
    if not path.is_file():
        pytest.skip(f"{path} is absent")
    return shapeblend.read_mesh(path)


def test_the_man_is_cut_into_head_body_arms_and_legs():
    man = _organic("man")  # Z up, X across the body, feet at z = -0.5
    a = shapeblend.analyze(man, segmentation="automatic", part_count=6)
    assert a.part_count == 6
    centres = np.array([frame["centre"] for frame in a.frames])
    share = np.asarray(a.areas) / np.sum(a.areas)
    head, body = int(np.argmax(centres[:, 2])), int(np.argmax(share))
    assert centres[head, 2] > 0.35 and share[head] < 0.15  # a small part at the top
    assert abs(centres[body, 0]) < 0.05 and -0.1 < centres[body, 2] < 0.35  # the largest in the middle
    limbs = [p for p in range(6) if p not in (head, body)]
    arms = [p for p in limbs if centres[p, 2] > 0.0]
    legs = [p for p in limbs if centres[p, 2] < 0.0]
    assert len(arms) == 2 and len(legs) == 2
    for pair in (arms, legs):  # one on each side
        assert np.sign(centres[pair[0], 0]) == -np.sign(centres[pair[1], 0])
        assert min(abs(centres[pair, 0])) > 0.08


def test_the_hand_part_count_controls_how_finely_it_is_cut():
    hand = _organic("hand")
    fist = shapeblend.analyze(hand, segmentation="automatic", max_samples=64)  # CGAL's smoothing 0.26
    fingers = shapeblend.analyze(hand, segmentation="automatic", part_count=6, smoothing=0.1, max_samples=64)
    few = shapeblend.analyze(hand, segmentation="automatic", part_count=2, smoothing=0.1, max_samples=64)
    assert 3 <= fist.part_count <= 6 and fingers.part_count == 6 and few.part_count == 2
    assert np.array_equal(fingers.face_parts, shapeblend.analyze(
        hand, segmentation="automatic", part_count=6, smoothing=0.1, max_samples=64).face_parts)
