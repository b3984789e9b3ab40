"""The source topology of the spherical and smooth blends (issue 13 item 2): morph(..., topology="source") keeps
the source's own mesh, carries the target onto it through the feature-aligned orbifold cross-parameterization and
refines it where the source is too coarse to carry the target within 0.5 % of the diagonal."""
from __future__ import annotations

import functools

import numpy as np
import pytest

import shapeblend
from shapeblend import _core, quality, quality_pairs as qp, samples

COARSE = 2.0  # × the creatures' default edge length (under 1 k vertices), as test_quality_aims.py
TOLERANCE = 0.005  # the refinement's aim: the last key within 0.5 % of the target's diagonal

#: The methods with a source topology: the spherical blend's eq. 7 and the smooth interpolator's I-mesh over it.
METHODS = ("spherical", "smooth")

CREATURES = {
    "quadruped_biped": lambda: (qp.quadruped(edge=0.037 * COARSE), qp.biped(edge=0.028 * COARSE)),
    "hand_quadruped": lambda: (qp.hand(edge=0.023 * COARSE), qp.quadruped(edge=0.037 * COARSE)),
}


@functools.lru_cache(maxsize=None)
def creature_pair(name: str) -> tuple:
    a, b = CREATURES[name]()
    return a.to_shape(f"{name}:source"), b.to_shape(f"{name}:target")


@functools.lru_cache(maxsize=None)
def morphed(name: str, method: str = "spherical"):
    source, target = creature_pair(name)
    seq = shapeblend.morph(source, target, method=method, topology="source", key_count=6)
    return seq, quality.measure_sequence(seq, source, target)


def sphere(segments: int, rings: int, name: str) -> shapeblend.Shape:
    return samples.uv_sphere(segments=segments, rings=rings, name=name).to_shape(name)


def blob(name: str = "blob") -> shapeblend.Shape:
    return samples.blob(segments=48, rings=24, bumps=0.25, name=name).to_shape(name)


@pytest.mark.parametrize("method", METHODS)
@pytest.mark.parametrize("name", sorted(CREATURES))
def test_key_0_is_the_source_bit_for_bit_and_its_mesh_comes_first(name, method):
    source, _ = creature_pair(name)
    seq, _ = morphed(name, method)
    V = source.vertex_count
    assert np.array_equal(seq.keys[0][:V], source.vertices.astype(np.float32))
    assert np.array_equal(seq.vertex_shape[:V], np.zeros(V)) and np.array_equal(seq.vertex_index[:V], np.arange(V))
    assert (seq.vertex_index[V:] == -1).all() and (seq.vertex_shape[V:] == -1).all()
    assert seq.report["topology"] == "source"


@pytest.mark.parametrize("method", METHODS)
@pytest.mark.parametrize("name, within", [("quadruped_biped", TOLERANCE), ("hand_quadruped", None)])
def test_the_last_key_lies_on_the_target_within_the_reported_distance(name, within, method):
    """The report's Hausdorff distance is the measured one (an independent Metro-style measurement of the last key
    against the placed target); quadruped → biped comes within 0.5 %. Hand → quadruped does not yet (about 5 %: a
    leg of the quadruped is squeezed into a few source triangles that ten rounds of refinement do not open up)."""
    seq, q = morphed(name, method)
    reported = seq.report["hausdorff"]
    assert q.target_hausdorff == pytest.approx(reported, rel=0.25, abs=5e-4)
    if within is not None:
        assert reported <= within


@pytest.mark.parametrize("method", METHODS)
@pytest.mark.parametrize("name", sorted(CREATURES))
def test_creature_in_betweens_do_not_cut_themselves(name, method):
    """Today's combined-topology blend of these pairs has up to +20 points of crossing triangles (test_quality_aims)."""
    _, q = morphed(name, method)
    assert max(k.self_intersection_points for k in q.keys) <= quality.AIMS.self_intersection_points


@pytest.mark.parametrize("method", METHODS)
@pytest.mark.parametrize("name", sorted(CREATURES))
def test_the_report_holds_the_correspondence(name, method):
    seq, q = morphed(name, method)
    (c,) = seq.report["correspondence"]
    assert len(c["pairs"]) >= 4 and len(set(c["cones"])) == 4
    assert c["diagnostics"]["layout_a"]["inverted_triangles"] == 0 == c["diagnostics"]["layout_b"]["inverted_triangles"]
    assert {"features", "embed", "flow", "map", "total"} <= set(c["timings_ms"])
    assert c["added_vertices"] == seq.vertex_count - creature_pair(name)[0].vertex_count
    if method == "spherical":
        assert seq.report["pairs"][0]["combined_vertices"] == seq.vertex_count  # one part: the whole output
    else:
        assert seq.report["shared_vertices"] == seq.vertex_count and seq.report["crossings"] == 0
    assert q.vertex_ratio <= quality.AIMS.output_vertices


@pytest.mark.parametrize("method", METHODS)
def test_a_coarse_source_is_refined_until_it_carries_the_target(method):
    """A 62-vertex sphere against a bumpy blob: without refinement the last key misses the bumps by several per
    cent; refined, the new vertices lie on the source (key 0 keeps its surface) and the last key comes within 0.5 %."""
    source, target = sphere(8, 5, "coarse sphere"), blob()
    if method == "spherical":
        plain = _core.morph_spherical(source._core, target._core, [0.0, 1.0], topology="source", refinement_rounds=0)
    else:  # (a tolerance too large to refine anything)
        plain = _core.morph_smooth([source._core, target._core], [0.0, 1.0], topology="source", refinement_tolerance=1.0)
    assert plain["report"]["hausdorff"] > 2 * TOLERANCE
    refined = shapeblend.morph(source, target, method=method, topology="source", weights=[0, 1])
    V = source.vertex_count
    assert refined.vertex_count > V
    assert refined.report["correspondence"][0]["added_vertices"] == refined.vertex_count - V
    triangles, _ = quality.triangulate(source.face_indices, source.face_offsets)
    on_source = quality.hausdorff(refined.keys[0], quality.triangulate(refined.face_indices, refined.face_offsets)[0],
                                  source.vertices, triangles)
    assert on_source <= 1e-6 * np.linalg.norm(np.ptp(source.vertices, axis=0))
    assert np.array_equal(refined.keys[0][:V], source.vertices.astype(np.float32))
    measured = quality.measure_sequence(refined, source, target)
    assert refined.report["hausdorff"] <= TOLERANCE
    assert measured.target_hausdorff <= 1.5 * TOLERANCE


@pytest.mark.parametrize("method", METHODS)
def test_refined_polygons_carry_the_source_uvs(method):
    """A refined polygon becomes triangles whose corners name the source polygon and weights summing to 1."""
    source, target = sphere(8, 5, "coarse sphere"), blob()
    seq = shapeblend.morph(source, target, method=method, topology="source", weights=[0, 1])
    face, corners, weights = seq.corner_maps[0]
    assert len(face) == len(seq.face_indices) and (face >= 0).all()
    np.testing.assert_allclose(weights.sum(axis=1), 1.0, atol=1e-6)
    # every output corner sits where its barycentric weights put it on the source polygon, at key 0
    offsets = source.face_offsets[face]
    positions = np.einsum("ck,ckd->cd", weights, source.vertices[source.face_indices[offsets[:, None] + corners]])
    np.testing.assert_allclose(seq.keys[0][seq.face_indices], positions, atol=1e-5)


@pytest.mark.parametrize("method", METHODS)
def test_landmarks_are_kept_together(method):
    """A landmark pair (source vertex, target vertex) lands exactly: the source vertex's last key is the placed target
    vertex."""
    source, target = creature_pair("quadruped_biped")
    s, t = int(np.argmax(source.vertices[:, 0])), int(np.argmin(target.vertices[:, 2]))  # an unlikely pair
    seq = shapeblend.morph(source, target, method=method, topology="source", weights=[0, 1], landmarks=[[s, t]])
    placed = quality.placed_target(seq, target)
    diagonal = np.linalg.norm(np.ptp(placed, axis=0))
    assert np.linalg.norm(seq.keys[-1][s] - placed[t]) <= 1e-4 * diagonal
    (c,) = seq.report["correspondence"]
    assert c["pairs"][0]["landmark"] and (c["pairs"][0]["a"], c["pairs"][0]["b"]) == (s, t)


def test_a_part_that_is_not_genus_0_is_named_or_falls_back():
    open_box = samples.box(size=(1, 2, 3))
    keep = np.ones(open_box.num_faces, bool)
    keep[0] = False  # one side missing: an open part
    starts, ends = open_box.face_offsets[:-1][keep], open_box.face_offsets[1:][keep]
    faces = [open_box.face_indices[a:b] for a, b in zip(starts, ends)]
    source = shapeblend.Shape(open_box.vertices, faces, name="open box")
    target = sphere(16, 8, "sphere")
    with pytest.raises(shapeblend.UnsupportedError, match="source part 0 of 'open box'"):
        shapeblend.morph(source, target, method="spherical", topology="source", weights=[0, 1])
    with pytest.raises(shapeblend.UnsupportedError, match="closed genus-0 .*key shape 'open box'"):
        shapeblend.morph(source, target, method="smooth", topology="source", weights=[0, 1])
    seq = shapeblend.morph(source, target, method="spherical", topology="source", weights=[0, 1],
                           vertex_blend_fallback=True)
    assert seq.report["pairs"][0]["vertex_blend"] and seq.report["pairs"][0]["reason"]
    assert seq.vertex_count == source.vertex_count and seq.report["correspondence"] == []


@pytest.mark.parametrize("options, message", [
    ({"method": "vertex_blend", "topology": "source"}, "belongs to methods spherical, smooth"),
    ({"method": "recombine", "topology": "source"}, "belongs to methods spherical, smooth"),
    ({"method": "smooth", "topology": "source", "fill_holes": True}, "combined topology"),
    ({"method": "spherical", "topology": "mine"}, "topology must be one of"),
    ({"method": "spherical", "topology": "source", "fill_holes": True}, "combined topology"),
    ({"method": "spherical", "topology": "source", "relaxation_sweeps": 10}, "combined topology"),
    ({"method": "spherical", "landmarks": [[0, 0]]}, "need topology='source'"),
    ({"method": "spherical", "topology": "source", "landmarks": [[0, 1, 2]]}, "one vertex of the source"),
    ({"method": "spherical", "topology": "source", "landmarks": [[10**6, 0]]}, "landmarks"),
])
def test_options_are_strict(options, message):
    source, target = sphere(8, 5, "a"), sphere(10, 6, "b")
    with pytest.raises(shapeblend.InvalidInputError, match=message):
        shapeblend.morph(source, target, weights=[0, 1], **options)
