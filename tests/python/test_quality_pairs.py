"""The failure-mode pairs of shapeblend.quality_pairs (issues 12 and 13): what each is built to show."""
from __future__ import annotations

import numpy as np
import pytest

from shapeblend import _core, quality, quality_pairs as qp


def _edges(triangles: np.ndarray) -> np.ndarray:
    e = np.sort(np.concatenate([triangles[:, [0, 1]], triangles[:, [1, 2]], triangles[:, [2, 0]]]), axis=1)
    return np.unique(e, axis=0, return_counts=True)


def _signed_volume(mesh) -> float:
    V, T = mesh.vertices, mesh.triangles()
    return float(np.einsum("ij,ij->i", V[T[:, 0]], np.cross(V[T[:, 1]], V[T[:, 2]])).sum() / 6)


@pytest.fixture(scope="module")
def creatures():
    return {"quadruped": qp.quadruped(), "biped": qp.biped(), "hand": qp.hand()}


@pytest.fixture(scope="module")
def reposed():
    return qp.reposed_copy("quadruped")


@pytest.mark.parametrize("kind", ["quadruped", "biped", "hand"])
def test_creatures_are_closed_one_piece_genus_zero_and_clean(creatures, kind):
    mesh = creatures[kind]
    T = mesh.triangles()
    edges, uses = _edges(T)
    assert (uses == 2).all()  # closed manifold
    assert len(mesh.vertices) - len(edges) + len(T) == 2  # genus 0
    assert _signed_volume(mesh) > 0  # outward
    q = quality.measure(mesh.vertices, T)
    assert (q.pieces, q.intersecting_triangles) == (1, 0)
    assert 2000 <= len(mesh.vertices) <= 10000


def test_creatures_stand_on_the_ground_with_z_up(creatures):
    for kind, mesh in creatures.items():
        lo, hi = mesh.vertices.min(0), mesh.vertices.max(0)
        assert lo[2] == pytest.approx(0.0, abs=0.06), kind
    extent = {k: m.vertices.max(0) - m.vertices.min(0) for k, m in creatures.items()}
    assert np.argmax(extent["biped"]) == 2        # an upright character is tallest along Z
    assert np.argmax(extent["quadruped"]) == 0    # a quadruped is longest along X, its head at +X
    assert creatures["quadruped"].vertices[:, 0].argmax() in np.flatnonzero(creatures["quadruped"].vertices[:, 2] > 1.0)


def test_creatures_are_deterministic_and_poses_move_the_limbs():
    a, b = qp.quadruped(seed=0), qp.quadruped(seed=0)
    np.testing.assert_array_equal(a.vertices, b.vertices)
    np.testing.assert_array_equal(a.face_indices, b.face_indices)
    swung = qp.quadruped(leg_swing=30)

    def front_hooves(m):  # the mean x of the lowest points in front
        front = m.vertices[m.vertices[:, 0] > 0]
        return front[front[:, 2] < front[:, 2].min() + 0.05][:, 0].mean()
    assert front_hooves(swung) > front_hooves(a) + 0.15  # swung forward
    raised = qp.biped(arm_raise=60)
    assert raised.vertices[:, 2][np.abs(raised.vertices[:, 1]) > 0.6].mean() > \
        qp.biped().vertices[:, 2][np.abs(qp.biped().vertices[:, 1]) > 0.6].mean() + 0.2


def test_the_reposed_copy_is_another_triangulation_of_the_bent_shape(reposed):
    rest, copy = reposed.rest, reposed.copy
    assert len(copy.vertices) != len(rest.vertices)
    T_copy = copy.triangles()
    edges, uses = _edges(T_copy)
    assert (uses == 2).all() and len(copy.vertices) - len(edges) + len(T_copy) == 2
    q = quality.measure(copy.vertices, T_copy)
    assert (q.pieces, q.intersecting_triangles) == (1, 0)  # the bend did not fold the skin
    # the ground truth lies on the surfaces: copy → rest on the rest, rest → copy on the copy
    _, _, on_rest = _core.locate_on_surface(rest.vertices, rest.triangles().astype(np.int32), reposed.copy_to_rest)
    _, _, on_copy = _core.locate_on_surface(copy.vertices, T_copy.astype(np.int32), reposed.rest_to_copy)
    assert on_rest.max() < 1e-9 * q.diagonal and on_copy.max() < 1e-9 * q.diagonal
    # and it is not the identity: the bent legs and neck moved their points by up to a fifth of the diagonal
    moved = np.linalg.norm(reposed.rest_to_copy - rest.vertices, axis=1)
    assert moved.max() > 0.1 * q.diagonal
    assert np.median(moved) < 0.05 * q.diagonal  # the body stays


def test_the_reposed_copy_names_every_extremity_and_where_it_went(reposed):
    assert set(reposed.features) == {"head", "tail", "front_left_lower", "front_right_lower", "back_left_lower",
                                     "back_right_lower"}
    rest = reposed.rest.vertices
    for name, (vertex, truth) in reposed.features.items():
        np.testing.assert_allclose(truth, reposed.rest_to_copy[vertex])
    # the head's tip is the rest vertex farthest forward; a bent knee lifts and moves each hoof
    head_vertex, _ = reposed.features["head"]
    assert rest[head_vertex, 0] == pytest.approx(rest[:, 0].max(), abs=0.02)
    for leg in ("front_left_lower", "back_right_lower"):
        vertex, truth = reposed.features[leg]
        assert rest[vertex, 2] < 0.05 and np.linalg.norm(truth - rest[vertex]) > 0.1


def test_single_body_plane_pair_has_parts_of_different_granularity():
    body, split = qp.single_body_plane_pair()
    assert body.part_names == ("body", "propeller") and split.num_parts == 11
    in_body = body.parts == 0
    q = quality.measure(body.vertices, body.triangles()[np.repeat(in_body, np.diff(body.face_offsets) - 2)])
    assert q.pieces == 6  # fuselage, two wings, two stabilizers and the fin in one part


def test_two_scales_pair_is_1_2_against_20_units():
    small, large = qp.two_scales_pair()
    diagonal = lambda m: np.linalg.norm(m.vertices.max(0) - m.vertices.min(0))  # noqa: E731
    assert diagonal(small) == pytest.approx(1.2) and diagonal(large) == pytest.approx(20.0)


def test_many_part_pair_is_two_models_of_many_small_touching_parts():
    a, b = qp.many_part_pair()
    assert (a.num_parts, b.num_parts) == (55, 72)
    for mesh in (a, b):
        q = quality.measure(mesh.vertices, mesh.triangles())
        assert q.pieces == mesh.num_parts  # each part one closed piece
        assert q.clusters == 1             # and all of them touch (within 1 % of the diagonal)
        assert q.intersecting_triangles == 0
        for p in range(mesh.num_parts):
            part = mesh.part(p)
            _, uses = _edges(part.triangles())
            assert (uses == 2).all(), mesh.part_names[p]


def test_upright_quadruped_pair_and_limb_pairs():
    upright, four = qp.upright_quadruped_pair()
    assert np.ptp(upright.vertices[:, 2]) > np.ptp(upright.vertices[:, 0])
    assert np.ptp(four.vertices[:, 0]) > np.ptp(four.vertices[:, 2])
    assert set(qp.limb_pairs()) == {"quadruped→biped", "hand→quadruped", "biped→hand"}
