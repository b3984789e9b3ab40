"""morph(method="spherical"): seed 000 §5.2 end to end through the binding. Key 0 and the last key
lie on the two surfaces, every input vertex is in the combined mesh, volumes change monotonically
between convex shapes, UVs travel through the corner maps, one-to-null parts follow §7, and parts
that are not closed genus 0 get the clear error (or the vertex-blend fallback)."""
from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

import shapeblend
from shapeblend import samples

from conftest import _shape
from oracles import euler_characteristic, point_surface_distance

ORGANIC = Path(__file__).resolve().parents[2].parent / "shared" / "data" / "organic"


def _volume(V, indices):
    T = np.asarray(indices).reshape(-1, 3)
    return float(np.einsum("ij,ij->i", V[T[:, 0]], np.cross(V[T[:, 1]], V[T[:, 2]])).sum() / 6.0)


def _triangles(shape):
    idx, off = np.asarray(shape.face_indices), np.asarray(shape.face_offsets)
    return np.array([(idx[o], idx[o + k], idx[o + k + 1]) for o, e in zip(off[:-1], off[1:])
                     for k in range(1, e - o - 1)])


def _torus(R=1.0, r=0.35, n=24, m=12):
    u, v = np.meshgrid(2 * np.pi * np.arange(n) / n, 2 * np.pi * np.arange(m) / m, indexing="ij")
    V = np.stack([(R + r * np.cos(v)) * np.cos(u), r * np.sin(v), (R + r * np.cos(v)) * np.sin(u)], -1).reshape(-1, 3)
    i, j = np.meshgrid(np.arange(n), np.arange(m), indexing="ij")
    quads = np.stack([i * m + j, i * m + (j + 1) % m, ((i + 1) % n) * m + (j + 1) % m, ((i + 1) % n) * m + j], -1)
    return shapeblend.Shape.from_polygons(V, quads.reshape(-1), np.arange(0, 4 * n * m + 1, 4), name="torus")


@pytest.fixture(scope="module")
def cube_to_sphere():
    cube = _shape(samples.box(size=(1, 1, 1), subdivisions=4), "cube")
    sphere = _shape(samples.uv_sphere(center=(3.0, 1.0, 0.0), radius=0.9, segments=24, rings=12), "sphere")
    return cube, sphere, shapeblend.morph(cube, sphere, method="spherical", key_count=11, alignment="world")


def test_key0_is_the_source_surface_and_every_source_vertex_is_in_it(cube_to_sphere):
    cube, _, seq = cube_to_sphere
    V = np.asarray(cube.vertices)
    diagonal = np.linalg.norm(V.max(0) - V.min(0))
    key0 = seq.keys[0].astype(np.float64)
    src = seq.vertex_shape == 0
    assert np.array_equal(np.sort(seq.vertex_index[src]), np.arange(cube.vertex_count))
    assert np.array_equal(seq.keys[0][src], V[seq.vertex_index[src]].astype(np.float32))
    T = seq.face_indices.reshape(-1, 3)
    centroids = key0[T].mean(1)
    on_source = point_surface_distance(np.vstack([key0, centroids]), V, _triangles(cube))
    assert on_source.max() <= 1e-6 * diagonal
    # and the other way: the source's face centroids lie on key 0's surface
    assert point_surface_distance(V[_triangles(cube)].mean(1), key0, T).max() <= 1e-6 * diagonal


def test_last_key_is_the_target_surface_with_every_target_vertex(cube_to_sphere):
    _, sphere, seq = cube_to_sphere
    V = np.asarray(sphere.vertices)
    diagonal = np.linalg.norm(V.max(0) - V.min(0))
    last = seq.keys[-1].astype(np.float64)
    tgt = seq.vertex_shape == 1
    assert np.array_equal(np.sort(seq.vertex_index[tgt]), np.arange(sphere.vertex_count))
    np.testing.assert_allclose(last[tgt], V[seq.vertex_index[tgt]], atol=1e-6 * diagonal)
    T = seq.face_indices.reshape(-1, 3)
    assert point_surface_distance(np.vstack([last, last[T].mean(1)]), V, _triangles(sphere)).max() <= 1e-6 * diagonal
    assert point_surface_distance(V[_triangles(sphere)].mean(1), last, T).max() <= 1e-6 * diagonal


def test_combined_mesh_is_a_closed_sphere(cube_to_sphere):
    _, _, seq = cube_to_sphere
    pair = seq.report["pairs"][0]
    assert euler_characteristic(seq.face_indices, seq.face_offsets) == 2
    edges = np.stack([seq.face_indices.reshape(-1, 3), np.roll(seq.face_indices.reshape(-1, 3), -1, 1)], -1).reshape(-1, 2)
    _, counts = np.unique(edges, axis=0, return_counts=True)
    assert (counts == 1).all(), "every directed edge once: closed, consistently oriented"
    assert pair["source_inverted"] == pair["target_inverted"] == pair["combined_inverted"] == 0
    assert pair["combined_vertices"] == seq.vertex_count == 98 + 266 + pair["crossings"]


@pytest.mark.parametrize("target", ["sphere", "cylinder"])
def test_volume_changes_monotonically(target):
    if target == "sphere":  # the sphere through the cube's corners: every point moves outwards
        a = samples.box(size=(1, 1, 1), subdivisions=4)
        b = samples.uv_sphere(radius=0.5 * np.sqrt(3.0), segments=24, rings=12)
    else:                   # a box into the cylinder through its vertical edges
        a = samples.box(size=(1, 1, 2), subdivisions=4)
        b = samples.cylinder(radius=np.sqrt(0.5), height=2.0, segments=24, rings=4, axis=2)
    seq = shapeblend.morph(_shape(a, "a"), _shape(b, "b"), method="spherical", key_count=11)
    volumes = [_volume(k.astype(np.float64), seq.face_indices) for k in seq.keys]
    assert np.all(np.diff(volumes) > 0), volumes
    assert volumes[0] == pytest.approx(_volume(a.vertices, _triangles(_shape(a, "a"))), rel=1e-6)


def test_uvs_interpolate_through_the_corner_maps(cube_to_sphere):
    """A UV map that is a linear function of position (u, v) = (x, y) comes out of the corner maps
    equal to key 0's (x, y) for the source and the last key's for the target: the barycentric
    weights are the ones of the positions."""
    cube, sphere, seq = cube_to_sphere
    corners = seq.face_indices
    for shape, key, (face, corner, weight) in ((cube, seq.keys[0], seq.corner_maps[0]),
                                               (sphere, seq.keys[-1], seq.corner_maps[1])):
        assert (face >= 0).all() and np.allclose(weight.sum(1), 1.0, atol=1e-6)
        loops = np.asarray(shape.face_offsets)[face][:, None] + corner
        uv = np.einsum("ck,ckd->cd", weight, np.asarray(shape.vertices)[np.asarray(shape.face_indices)[loops]][..., :2])
        np.testing.assert_allclose(uv, key[corners][:, :2], atol=2e-5)


def test_one_to_null_parts_follow_section_7():
    """A source with a body and an unmatched small block far away, a target with only a body: the
    block is itself for w <= 0.5 and collapsed to one point for w > 0.5."""
    source = samples.combine(samples.box(size=(2, 1, 1), subdivisions=3, name="body"),
                             samples.box(center=(0.0, 0.5 + 0.2, 0.0), size=(0.3, 0.4, 0.3), name="chimney"))
    target = samples.ellipsoid(radii=(1.2, 0.6, 0.6), segments=20, rings=10)
    src = _shape(source, "house")
    seq = shapeblend.morph(src, _shape(target, "egg"), method="spherical", weights=[0, 0.4, 0.5, 0.6, 1.0],
                           similarity_threshold=0.2)
    assert seq.report["source_only"] == [1] and seq.report["target_only"] == []
    faces = np.asarray(seq.face_shape) == 0
    chimney_vertices = np.unique(seq.face_indices[np.repeat(
        np.isin(seq.face_index, np.flatnonzero(np.asarray(source.parts) == 1)) & faces,
        np.diff(seq.face_offsets))])
    assert len(chimney_vertices) == 8  # the block's own vertices, once
    np.testing.assert_array_equal(seq.keys[0][chimney_vertices],
                                  np.asarray(source.vertices, np.float32)[seq.vertex_index[chimney_vertices]])
    for k, w in enumerate(seq.weights):
        extent = np.ptp(seq.keys[k][chimney_vertices], axis=0).max()
        assert (extent > 0.1) == (w <= 0.5), (w, extent)
    # the other way round the block is target-only: collapsed for w <= 0.5, itself for w > 0.5
    back = shapeblend.morph(_shape(target, "egg"), src, method="spherical", weights=[0, 0.5, 0.6, 1.0],
                            alignment="world", similarity_threshold=0.2)
    assert back.report["target_only"] == [1] and back.report["source_only"] == []
    block = np.unique(back.face_indices[np.repeat(np.asarray(back.face_shape) == 1, np.diff(back.face_offsets))])
    assert len(block) == 8
    for k, w in enumerate(back.weights):
        extent = np.ptp(back.keys[k][block], axis=0).max()
        assert (extent > 0.1) == (w > 0.5), (w, extent)
    np.testing.assert_allclose(back.keys[-1][block], np.asarray(source.vertices)[back.vertex_index[block]], atol=1e-5)


def test_genus_one_part_gets_a_clear_error_or_the_fallback():
    torus, sphere = _torus(), _shape(samples.uv_sphere(segments=16, rings=8), "sphere")
    with pytest.raises(shapeblend.UnsupportedError, match=r"source part 0 of 'torus'.*genus 1.*fallback"):
        shapeblend.morph(torus, sphere, method="spherical")
    seq = shapeblend.morph(torus, sphere, method="spherical", vertex_blend_fallback=True)
    pair = seq.report["pairs"][0]
    assert pair["vertex_blend"] and "genus 1" in pair["reason"]
    assert seq.vertex_count == torus.vertex_count
    np.testing.assert_array_equal(seq.keys[0], np.asarray(torus.vertices, dtype=np.float32))


def test_open_part_is_closed_by_hole_filling():
    box = samples.box(size=(1, 1, 1), subdivisions=3)
    keep = np.ones(box.num_faces, bool)
    keep[0] = False  # one quad removed: one boundary loop
    polys = [p for p, k in zip(box.polygons(), keep) if k]
    open_box = shapeblend.Shape.from_polygons(box.vertices, np.concatenate(polys),
                                              np.concatenate([[0], np.cumsum([len(p) for p in polys])]), name="open")
    sphere = _shape(samples.uv_sphere(segments=16, rings=8), "sphere")
    seq = shapeblend.morph(open_box, sphere, method="spherical")
    assert seq.report["pairs"][0]["source_holes"] == 1
    assert euler_characteristic(seq.face_indices, seq.face_offsets) == 2
    fill = seq.corner_maps[0][0] < 0  # corners in the hole's fill have no source face
    assert 0 < fill.sum() < len(fill)
    with pytest.raises(shapeblend.UnsupportedError, match="not closed"):
        shapeblend.morph(open_box, sphere, method="spherical", fill_holes=False)


def test_bad_options_are_refused(cube_to_sphere):
    cube, sphere, _ = cube_to_sphere
    with pytest.raises(shapeblend.InvalidInputError, match="ascending"):
        shapeblend.morph(cube, sphere, method="spherical", weights=[0.5, 0.2])
    with pytest.raises(shapeblend.InvalidInputError, match="relaxation_sweeps"):
        shapeblend.morph(cube, sphere, method="spherical", relaxation_sweeps=-1)


def _organic(name):
    path = ORGANIC / f"{name}.off"
    if not path.is_file():
        pytest.skip(f"{path} is absent")
    return shapeblend.read_mesh(path)


def test_cow_into_camel_and_the_elk_error():
    cow, camel = _organic("cow"), _organic("camel")
    seq = shapeblend.morph(cow, camel, method="spherical")
    pair = seq.report["pairs"][0]
    assert pair["source_inverted"] == pair["target_inverted"] == pair["combined_inverted"] == 0
    assert euler_characteristic(seq.face_indices, seq.face_offsets) == 2
    own = seq.vertex_shape == 0
    assert np.array_equal(seq.keys[0][own], np.asarray(cow.vertices, np.float32)[seq.vertex_index[own]])
    with pytest.raises(shapeblend.UnsupportedError, match="genus 1"):
        shapeblend.morph(_organic("elk"), cow, method="spherical")
