"""shapeblend.blend_contours (seed 002 §2.1): the I-mesh sequence, slices that reproduce the keys, loops that
split, join and close off, the straight and optimized scaled circle, sharp corners, the warp, and the input
errors."""
from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

import shapeblend
from shapeblend import _core
from shapeblend.contour_samples import circle, eight, eight_to_seven_middle, polygon, seven, square, star
from shapeblend.contours import corner_flags, sliceable_imesh


def point_to_loop(p, loop):
    a, b = loop, np.roll(loop, -1, axis=0)
    d = b - a
    s = np.clip(((p[:, None, :] - a) * d).sum(-1) / (d * d).sum(-1), 0, 1)
    return np.linalg.norm(a + s[..., None] * d - p[:, None, :], axis=-1).min(1)


def hausdorff(A, B):
    def one_way(X, Y):
        return max(np.min([point_to_loop(x, y) for y in Y], axis=0).max() for x in X)
    return max(one_way(A, B), one_way(B, A))


def sharp_turns(loops, degrees=45.0):
    """How many points of the closed polylines turn by more than `degrees`."""
    count = 0
    for p in loops:
        e = np.roll(p, -1, axis=0) - p
        e = e[np.linalg.norm(e, axis=1) > 0]
        f = np.roll(e, -1, axis=0)
        cos = (e * f).sum(1) / (np.linalg.norm(e, axis=1) * np.linalg.norm(f, axis=1))
        count += int(np.count_nonzero(cos < np.cos(np.radians(degrees))))
    return count


def glyph_keys():
    """Blender's built-in font's "8", "9" and "7" as the add-on reads them (data/write_glyph_contours.py)."""
    data = np.load(Path(__file__).parent / "data" / "glyph_contours_897.npz")
    return [[data[f"key{k}_loop{l}"] for l in range(3) if f"key{k}_loop{l}" in data.files] for k in range(3)]


def area(loops):
    return sum(0.5 * np.sum(c[:, 0] * np.roll(c[:, 1], -1) - np.roll(c[:, 0], -1) * c[:, 1]) for c in loops)


def test_sequence_holds_the_imesh_and_baked_slices():
    seq = shapeblend.blend_contours([[square()], [circle(30, 0.8)]], weights=[0, 0.3, 1])
    assert seq.vertices.shape[1] == 3 and seq.vertices.dtype == np.float64
    assert seq.triangles.shape[1] == 3 and seq.triangles.max() < len(seq.vertices)
    assert set(np.unique(seq.key_of)) == {-1, 0, 1}
    assert seq.vertices[:, 2].min() == 0.0 and seq.vertices[:, 2].max() == 1.0
    assert len(seq) == 3 and seq.loop_pairs == [[(0, 0)]]
    for w, baked in zip(seq.weights, seq.baked):
        again = seq.slice(w)
        assert len(again) == len(baked) and all(np.array_equal(a, b) for a, b in zip(again, baked))


def test_slice_at_each_key_reproduces_it():
    keys = [[square(1.0, 6)], [circle(40, 0.8, 0.2, 0.1), circle(12, 0.1, 0.2, 0.1)], [circle(24, 1.2, 0, 0.3)]]
    seq = shapeblend.blend_contours(keys, key_times=[0, 0.4, 1])
    for t, key in zip([0, 0.4, 1], keys):
        s = seq.slice(t)
        assert len(s) == len(key)
        assert hausdorff(s, key) < 1e-9


def test_square_into_two_circles_splits_once_and_shrinks_continuously():
    seq = shapeblend.blend_contours([square(), [circle(32, 0.4, -0.5), circle(32, 0.4, 0.5)]])
    assert len(seq.slice(0.05)) == 1 and len(seq.slice(0.95)) == 2
    areas = [area(seq.slice(w)) for w in np.linspace(0, 1, 41)]
    counts = [len(seq.slice(w)) for w in np.linspace(0, 1, 41)]
    assert areas[0] == pytest.approx(4.0) and areas[-1] == pytest.approx(2 * 0.5 * 32 * 0.16 * np.sin(2 * np.pi / 32))
    assert np.all(np.diff(areas) <= 1e-6) and np.max(-np.diff(areas)) < 0.3
    assert np.count_nonzero(np.diff(counts)) == 1


def test_eight_into_seven_through_a_topological_key_shape():
    keys = [eight(), eight_to_seven_middle(), seven()]
    seq = shapeblend.blend_contours(keys, key_times=[0, 0.5, 1])
    assert seq.loop_pairs == [[(0, 0), (1, 1)], [(0, 0)]]  # the lower hole, then the upper one, close off
    counts = [len(seq.slice(w)) for w in np.linspace(0, 1, 41)]
    assert counts[0] == 3 and counts[20] == 2 and counts[-1] == 1
    assert all(a >= b for a, b in zip(counts, counts[1:]))


def test_glyph_in_betweens_are_as_smooth_as_the_keys():
    """The README's Blender sheet (8 -> 9 -> 7, the 9 at t = 0.5): an in-between's outline turns sharply
    (> 45 degrees) at hardly more points than the keys' do (their corners). The arc-length stitching's
    staircase, alternating steps along either key, made 60-230 of about 1 700 points turn so."""
    seq = shapeblend.blend_contours(glyph_keys(), key_times=[0, 0.5, 1])
    at_keys = max(sharp_turns(seq.slice(t)) for t in (0.0, 0.5, 1.0))
    assert at_keys <= 8
    for w in np.linspace(0, 1, 17):
        assert sharp_turns(seq.slice(w)) <= at_keys + 12, w
    # the 8's lower hole shrinks to nothing by w = 1/4 (its cap), it does not stay large and vanish at once
    hole = [min(abs(area([loop])) for loop in seq.slice(w)) for w in (0.0, 0.125, 0.24)]
    assert hole[0] > hole[1] > hole[2] and hole[2] < 0.01 * hole[0]


def test_scaled_circle_straight_and_optimized():
    keys = [[circle(64, 1.0)], [circle(64, 2.0)]]
    straight = np.linalg.norm(shapeblend.blend_contours(keys, optimize=False).slice(0.5)[0], axis=1)
    assert straight.max() <= 1.5 + 1e-9 and straight.min() >= 1.5 * np.cos(np.pi / 64) - 1e-9
    r = np.linalg.norm(shapeblend.blend_contours(keys).slice(0.5)[0], axis=1)
    assert np.ptp(r) < 0.02 and 1.4 < r.mean() <= straight.mean() + 1e-9


def test_star_corners_stay_sharp():
    def top_angle(loop):
        i = np.argmax(loop[:, 1])
        u, v = loop[i] - loop[i - 1], loop[(i + 1) % len(loop)] - loop[i]
        return np.arccos(np.clip(u @ v / np.linalg.norm(u) / np.linalg.norm(v), -1, 1))
    assert corner_flags(star(), 100).tolist() == [True, False] * 5
    keys = [[star()], [circle(40, 0.7)]]
    smooth = shapeblend.blend_contours(keys)
    sharp = shapeblend.blend_contours(keys, sharp=100)
    assert sharp.report["sharp_edges"] == 20 and smooth.report["sharp_edges"] == 0
    assert top_angle(sharp.slice(0.25)[0]) > 1.5 * top_angle(smooth.slice(0.25)[0])


def test_sweep_lets_the_low_end_lead():
    keys = [[square()], [circle(40, 1.0)]]
    def remaining(loops, low):
        p = loops[0]
        p = p[p[:, 1] < -0.5] if low else p[p[:, 1] > 0.5]
        return (np.linalg.norm(p, axis=1) - 1).mean()
    u, w = shapeblend.blend_contours(keys).slice(0.4), shapeblend.blend_contours(keys, sweep=("y", 0.6)).slice(0.4)
    assert remaining(w, True) < remaining(u, True) - 0.01 and remaining(w, False) > remaining(u, False) + 0.01


@pytest.mark.parametrize("keys, key_times, message", [
    ([[circle(8, 1)]], None, "at least two key shapes"),
    ([[circle(8, 1)], [np.array([[0.0, 0.0], [1.0, 0.0]])]], None, "open polyline"),
    ([[circle(8, 1)], [np.array([[0, 0], [1, 1], [1, 0], [0, 1]], float)]], None, "crosses itself"),
    ([[circle(8, 1)], [np.array([[0, 0], [1, 0], [2, 0]], float)]], None, "no area"),
    ([[circle(8, 1)], [circle(8, 1)], [circle(8, 1)]], [0, 0.7, 0.5], "strictly increasing"),
    ([[circle(8, 1)], [circle(8, 1)]], [0, 0.5], "end at 1"),
    ([[circle(8, 1)], [np.zeros((5, 3))]], None, "(n, 2)"),
])
def test_bad_input_says_what_is_wrong(keys, key_times, message):
    with pytest.raises(shapeblend.InvalidInputError, match=message.replace("(", r"\(").replace(")", r"\)")):
        shapeblend.blend_contours(keys, key_times)


def test_loops_that_split_and_join_at_once_ask_for_a_key_shape():
    wide = [polygon([(-1, -0.6), (1, -0.6), (1, -0.1), (-1, -0.1)], 4), polygon([(-1, 0.1), (1, 0.1), (1, 0.6), (-1, 0.6)], 4)]
    tall = [polygon([(-0.6, -1), (-0.1, -1), (-0.1, 1), (-0.6, 1)], 4), polygon([(0.1, -1), (0.6, -1), (0.6, 1), (0.1, 1)], 4)]
    with pytest.raises(shapeblend.UnsupportedError, match="topological key-shape"):
        shapeblend.blend_contours([wide, tall])
    seq = shapeblend.blend_contours([wide, tall], loop_pairs=[[(0, 0), (1, 1)]])
    assert len(seq.slice(0.5)) == 2
    with pytest.raises(shapeblend.InvalidInputError, match="out of range"):
        shapeblend.blend_contours([wide, tall], loop_pairs=[[(0, 2)]])


def blob(rng, n, cx=0.0, cy=0.0, size=1.0, noise=0.15):
    """A star-shaped random loop: n sorted random angles, radii size·(1 ± noise)."""
    a = np.sort(rng.uniform(0, 2 * np.pi, n))
    r = size * (1 + noise * rng.uniform(-1, 1, n))
    return np.c_[cx + r * np.cos(a), cy + r * np.sin(a)]


@pytest.mark.parametrize("seed", range(10))
def test_random_blends_have_simple_in_betweens(seed):
    """Random star-shaped loops (8-60 vertices, radii ±15 %): one into another, and one with a hole that
    closes off. Every slice must itself be a valid key (the engine's check: simple loops that neither cross
    nor touch)."""
    rng = np.random.default_rng(seed)
    cases = [[[blob(rng, rng.integers(8, 60))], [blob(rng, rng.integers(8, 60))]],
             [[blob(rng, 40, size=1.5), blob(rng, 20, 0.3, 0.2, 0.3)], [blob(rng, 40, size=1.4)]]]
    for keys in cases:
        seq = shapeblend.blend_contours(keys)
        for w in np.linspace(0, 1, 21):
            s = seq.slice(w)
            _core.check_contours(s)  # raises InvalidInputError for a bad slice


@pytest.mark.parametrize("sweep", [None, ("y", -0.5)])
def test_a_stored_imesh_slices_as_the_sequence(sweep):
    """What the Blender add-on saves of a result (the I-mesh, key times, sweep, diagonals) slices bit for bit as before."""
    seq = shapeblend.blend_contours([eight(), eight_to_seven_middle(), seven()], sweep=sweep)
    stored = sliceable_imesh(seq.vertices.copy(), seq.triangles.copy(), seq.key_times, sweep, seq.diagonals.copy())
    for w in (0.0, 0.2, 0.5, 0.61, 1.0):
        a, b = seq.slice(w), stored.slice(w)
        assert len(a) == len(b) and all(np.array_equal(x, y) for x, y in zip(a, b)), w
    bad = seq.triangles.copy()
    bad[0, 0] = len(seq.vertices)
    with pytest.raises(shapeblend.InvalidInputError, match="outside"):
        sliceable_imesh(seq.vertices, bad, seq.key_times)


def test_a_pull_exaggerates_the_in_between_transiently():
    """§2.4.3 (Figs. 12–13): a circle into itself pulled out at (1, 0) halfway by 0.4: the in-between at
    0.5 reaches 0.4 further exactly, the keys stay, level 0 moves the far side more than level 3."""
    keys = [[circle(40, 1.0)], [circle(40, 1.0)]]
    plain = shapeblend.blend_contours(keys)
    pulled = {level: shapeblend.blend_contours(keys, pulls=[dict(t=0.5, point=(1, 0), offset=(0.4, 0), level=level)])
              for level in (0, 3)}
    reach = plain.slice(0.5)[0][:, 0].max()  # (0.995: the in-between's vertex there, on the unit circle's chords)
    assert reach == pytest.approx(1.0, abs=0.01)
    far = {}
    for level, seq in pulled.items():
        assert seq.slice(0.5)[0][:, 0].max() == pytest.approx(reach + 0.4, abs=1e-9)
        assert 1.0 < seq.slice(0.2)[0][:, 0].max() < 1.4 - 0.05
        np.testing.assert_allclose(seq.slice(0.0)[0], plain.slice(0.0)[0], atol=1e-12)
        p = seq.slice(0.5)[0]
        far[level] = np.abs(np.linalg.norm(p[p[:, 0] < -0.5], axis=1) - 1).max()
    assert far[0] > 2 * far[3]
    with pytest.raises(shapeblend.InvalidInputError, match="pulls\\[0\\]"):
        shapeblend.blend_contours(keys, pulls=[dict(t=0.5, point=(1, 0))])
    with pytest.raises(shapeblend.InvalidInputError, match="inside"):
        shapeblend.blend_contours(keys, pulls=[dict(t=0.0, point=(1, 0), offset=(0.4, 0))])


def test_the_report_names_the_in_betweens_that_cross_themselves():
    """report["invalid_slices"]: the baked weights whose slice is not a valid key shape (so the add-on can warn
    instead of showing a crossed outline silently). Very wobbly random loops (radii ±35 %, bench/contour_fuzz.py)
    give some; the glyphs give none."""
    weights = np.linspace(0, 1, 21)
    flagged = 0
    for seed in range(10):
        rng = np.random.default_rng(seed)
        keys = [[blob(rng, rng.integers(20, 60), size=1.2, noise=0.35)],
                [blob(rng, rng.integers(8, 40), -0.7, 0, 0.5, 0.35), blob(rng, rng.integers(8, 40), 0.7, 0, 0.5, 0.35)]]
        seq = shapeblend.blend_contours(keys, weights=weights)
        bad = []
        for w, loops in zip(seq.weights, seq.baked):
            try:
                _core.check_contours(loops)
            except shapeblend.InvalidInputError:
                bad.append(float(w))
        assert seq.report["invalid_slices"] == bad
        flagged += bool(bad)
    assert flagged >= 1  # the fuzz's splits at ±35 % cross (6 of 10 there): the check must see them
    assert shapeblend.blend_contours(glyph_keys(), weights=weights).report["invalid_slices"] == []
