"""Hausdorff distance (seed 000 eq. 1-2) and greedy part matching (§4) of the engine,
against numpy brute force."""
from __future__ import annotations

import numpy as np
import pytest
from hypothesis import HealthCheck, assume, event, given, settings
from hypothesis import strategies as st
from hypothesis.extra import numpy as hnp

import shapeblend
from shapeblend import _core

from oracles import directed_hausdorff, greedy_matching, hausdorff

SETTINGS = settings(derandomize=True, deadline=None, database=None, max_examples=150,
                    suppress_health_check=[HealthCheck.too_slow, HealthCheck.filter_too_much])


def cloud(seed: int, n: int, centre=(0.0, 0.0, 0.0), spread: float = 1.0) -> np.ndarray:
    return np.random.default_rng(seed).normal(size=(n, 3)) * spread + np.asarray(centre, float)


# ----------------------------------------------------------------------------------- eq. 1-2

def test_hausdorff_of_two_single_points_is_their_distance():
    assert _core.hausdorff_distance(np.array([[0.0, 0, 0]]), np.array([[3.0, 4, 12]])) == 13.0


def test_hausdorff_is_the_larger_of_the_two_directed_distances():
    X = np.array([[0.0, 0, 0], [1, 0, 0]])
    Y = np.array([[0.0, 0, 0], [1, 0, 0], [5, 0, 0]])  # h(X, Y) = 0, h(Y, X) = 4
    assert directed_hausdorff(X, Y) == 0.0 and directed_hausdorff(Y, X) == 4.0
    assert _core.hausdorff_distance(X, Y) == 4.0
    assert _core.hausdorff_distance(Y, X) == 4.0


def test_hausdorff_of_a_set_with_itself_is_zero():
    X = cloud(1, 200)
    assert _core.hausdorff_distance(X, X.copy()) == 0.0


@pytest.mark.parametrize("seed", range(5))
def test_hausdorff_equals_numpy_brute_force(seed):
    rng = np.random.default_rng(seed)
    X = rng.normal(size=(rng.integers(1, 300), 3))
    Y = rng.normal(size=(rng.integers(1, 300), 3)) * rng.uniform(0.1, 3) + rng.normal(size=3)
    assert _core.hausdorff_distance(X, Y) == pytest.approx(hausdorff(X, Y), rel=1e-12, abs=1e-15)


points = hnp.arrays(np.float64, st.tuples(st.integers(1, 40), st.just(3)),
                    elements=st.floats(-1e3, 1e3, allow_nan=False, allow_infinity=False))


@SETTINGS
@given(points, points)
def test_hausdorff_equals_brute_force_on_any_point_sets(X, Y):
    d = _core.hausdorff_distance(X, Y)
    assert d == pytest.approx(hausdorff(X, Y), rel=1e-9, abs=1e-9)
    assert d == _core.hausdorff_distance(Y, X)  # symmetric (eq. 2)


def test_hausdorff_rejects_empty_and_badly_shaped_sets():
    X = cloud(0, 5)
    with pytest.raises(shapeblend.InvalidInputError, match="non-empty"):
        _core.hausdorff_distance(X, np.zeros((0, 3)))
    for bad in (np.zeros((5, 2)), np.zeros(15), np.asfortranarray(cloud(1, 5)), cloud(1, 5).astype(np.float32)):
        with pytest.raises(TypeError):
            _core.hausdorff_distance(X, bad)


def test_hausdorff_rejects_nan():
    X = np.array([[np.nan, 0.0, 0.0], [1.0, 2.0, 3.0]])
    with pytest.raises(shapeblend.InvalidInputError):
        _core.hausdorff_distance(X, cloud(0, 50))


# ---------------------------------------------------------------------------------- greedy §4

def test_greedy_takes_the_globally_smallest_distance_first():
    # source part 0 is closest to target 0 (d = 1), but source 1 is even closer to it (d = 0.5):
    # the greedy rule gives target 0 to source 1, then source 0 takes target 1 (d = 2).
    s0, s1 = np.array([[0.0, 0, 0]]), np.array([[1.5, 0, 0]])
    t0, t1 = np.array([[1.0, 0, 0]]), np.array([[0.0, 2.0, 0]])
    assert _core.match_parts([s0, s1], [t0, t1], 10.0) == [(1, 0, 0.5), (0, 1, 2.0)]
    assert greedy_matching([s0, s1], [t0, t1], 10.0) == [(1, 0, 0.5), (0, 1, 2.0)]


def test_pairs_at_or_beyond_the_threshold_stay_unmatched():
    s = [np.array([[0.0, 0, 0]]), np.array([[10.0, 0, 0]])]
    t = [np.array([[0.0, 1.0, 0]]), np.array([[10.0, 3.0, 0]])]
    assert _core.match_parts(s, t, 3.0) == [(0, 0, 1.0)]  # d = 3 is not below θ = 3
    assert _core.match_parts(s, t, 3.0 + 1e-9) == [(0, 0, 1.0), (1, 1, 3.0)]


def test_one_part_shapes_always_match():
    assert _core.match_parts([cloud(0, 10)], [cloud(1, 10, centre=(100, 0, 0))], 1e-6)[0][:2] == (0, 0)
    assert _core.match_parts([cloud(0, 10)], [cloud(1, 10, centre=(100, 0, 0)), cloud(2, 10)], 1e-6) == []


def test_empty_part_lists_match_nothing():
    assert _core.match_parts([], [], 0.2) == []
    assert _core.match_parts([cloud(0, 4)], [], 0.2) == []
    assert _core.match_parts([], [cloud(0, 4), cloud(1, 4)], 0.2) == []


def test_match_parts_rejects_bad_input():
    with pytest.raises(shapeblend.InvalidInputError, match="at least one finite point"):
        _core.match_parts([np.zeros((0, 3))], [cloud(0, 3)], 0.2)
    with pytest.raises(shapeblend.InvalidInputError, match="at least one finite point"):
        _core.match_parts([cloud(0, 3)], [np.array([[np.nan, 0, 0]])], 0.2)
    for theta in (0.0, -1.0, np.nan):
        with pytest.raises(shapeblend.InvalidInputError, match="threshold must be positive"):
            _core.match_parts([cloud(0, 3)], [cloud(1, 3)], theta)


@pytest.mark.parametrize("seed", range(8))
def test_greedy_matching_equals_brute_force_on_random_clouds(seed):
    rng = np.random.default_rng(seed)
    source = [cloud(seed * 100 + i, rng.integers(1, 30), rng.uniform(-2, 2, 3), rng.uniform(0.05, 0.5))
              for i in range(rng.integers(1, 7))]
    target = [cloud(seed * 100 + 50 + i, rng.integers(1, 30), rng.uniform(-2, 2, 3), rng.uniform(0.05, 0.5))
              for i in range(rng.integers(1, 7))]
    theta = rng.uniform(0.5, 3.0)
    got = _core.match_parts(source, target, theta)
    expected = greedy_matching(source, target, theta)
    assert [(s, t) for s, t, _ in got] == [(s, t) for s, t, _ in expected]
    np.testing.assert_allclose([d for _, _, d in got], [d for _, _, d in expected], rtol=1e-12)


@st.composite
def part_sets(draw):
    """Random part point sets; coordinates from a random generator seeded by hypothesis, so
    exact distance ties (a matter of tie-breaking, tested separately) do not occur."""
    seed = draw(st.integers(0, 2**32 - 1))
    rng = np.random.default_rng(seed)

    def parts(count):
        return [rng.normal(size=(draw(st.integers(1, 25)), 3)) * draw(st.floats(0.01, 1.0))
                + rng.uniform(-draw(st.floats(0.0, 3.0)), 1.0, size=3) for _ in range(count)]

    source = parts(draw(st.integers(0, 6)))
    target = parts(draw(st.integers(0, 6)))
    theta = draw(st.floats(1e-3, 10.0))
    return source, target, theta


@SETTINGS
@given(part_sets())
def test_greedy_matching_equals_brute_force(case):
    source, target, theta = case
    D = np.array([hausdorff(s, t) for s in source for t in target])
    if len(D) > 1:  # the brute force breaks ties by ids; ties are tested on their own below
        gaps = np.diff(np.sort(D))
        assume(gaps.min() > 1e-9 * max(1.0, D.max()))
    assume(np.all(np.abs(D - theta) > 1e-9))
    got = _core.match_parts(source, target, theta)
    event(f"{min(len(got), 3)} pairs")
    expected = greedy_matching(source, target, theta)
    assert [(s, t) for s, t, _ in got] == [(s, t) for s, t, _ in expected]
    np.testing.assert_allclose([d for _, _, d in got], [d for _, _, d in expected], rtol=1e-9)
    # the pairs are one-to-one, in ascending distance, and below θ unless both shapes have one part
    assert len({s for s, _, _ in got}) == len(got) == len({t for _, t, _ in got})
    assert [d for _, _, d in got] == sorted(d for _, _, d in got)
    if not (len(source) == 1 and len(target) == 1):
        assert all(d < theta for _, _, d in got)


def test_exact_ties_are_broken_by_part_ids():
    t0 = np.array([[0.0, 0, 0]])
    s0, s1 = np.array([[5.0, 0, 0]]), np.array([[3.0, 4, 0]])
    assert greedy_matching([s0, s1], [t0], 10.0) == [(0, 0, 5.0)]
    assert _core.match_parts([s0, s1], [t0], 10.0) == [(0, 0, 5.0)]
