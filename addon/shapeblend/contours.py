"""2D contour blending (seed 002 §2.1): closed contours per key, of any topology, blended through an
I-mesh in (x, y, t). numpy only (no bpy).

Unlike `morph`, the result is not one mesh's shape keys: loops may appear, split, join and close off
between keys, so `ContourSequence` holds the I-mesh itself and slices it at any w into a list of
closed (n, 2) contours; `baked` holds the slices at `weights` for hosts without the engine.
"""
from __future__ import annotations

from collections.abc import Sequence
from typing import Optional, Union

import numpy as np

from . import _core
from ._core import InvalidInputError

SWEEP_AXES = {"x": 0, "y": 1, 0: 0, 1: 1}


class ContourSequence:
    """The I-mesh of a contour blend (the paper's Fig. 1c) and its slices.

    vertices: (N, 3) float64 (x, y, t); triangles: (F, 3) int32; diagonals: (F,) int8 (per triangle its
    edge (e, e + 1) that is a strip quad's diagonal, which slices pass over, or -1); key_of: (N,) int32 (the key a vertex
    lies on, -1 if free); key_times; loop_pairs: per span the related loops; weights: (K,) and baked:
    per weight the list of (n, 2) contours; report: sizes and timings, and "invalid_slices": the weights
    whose baked slice is not a valid key shape (a loop crossing itself or another: the limit of the
    arc-length correspondence for very different outlines, README "Limits"), empty when all are valid.
    """

    def __init__(self, blend: _core.ContourBlend, weights: np.ndarray):
        self._blend = blend
        self.vertices = blend.vertices
        self.triangles = blend.triangles
        self.diagonals = blend.diagonals
        self.key_of = blend.key_of
        self.key_times = list(blend.key_times)
        self.loop_pairs = [[tuple(p) for p in span] for span in blend.loop_pairs]
        self.weights = weights
        self.baked = [blend.slice(float(w)) for w in weights]
        self.report = dict(blend.report, method="contour",
                           invalid_slices=[float(w) for w, loops in zip(weights, self.baked) if not _valid(loops)])

    def slice(self, w: float) -> list[np.ndarray]:
        """The blended contours at w in [0, 1]: closed (n, 2) float64 loops (outer boundaries
        counter-clockwise, holes clockwise); at a key's time, that key's contours."""
        try:
            w = float(w)
        except (TypeError, ValueError):
            raise InvalidInputError(f"w must be a number in [0, 1], got {w!r}") from None
        return self._blend.slice(w)

    def __len__(self) -> int:
        return len(self.baked)

    def __getitem__(self, i: int) -> list[np.ndarray]:
        return self.baked[i]


def _valid(loops: list) -> bool:
    """Whether a slice is a valid key shape itself (the engine's key checks)."""
    try:
        _core.check_contours(loops)
    except InvalidInputError:
        return False
    return True


def _loop(value, k: int, l: int) -> np.ndarray:
    try:
        a = np.asarray(value, dtype=np.float64)
    except (TypeError, ValueError) as error:
        raise InvalidInputError(f"keys[{k}][{l}] must be an (n, 2) array of x, y, got {type(value).__name__} ({error})") from None
    if a.ndim != 2 or a.shape[1] != 2:
        raise InvalidInputError(f"keys[{k}][{l}] must be an (n, 2) array of x, y, got shape {a.shape}")
    if not np.isfinite(a).all():
        raise InvalidInputError(f"keys[{k}][{l}] has a NaN or infinite coordinate")
    if len(a) > 1 and np.array_equal(a[0], a[-1]):
        a = a[:-1]  # a closing copy of the first vertex
    if len(np.unique(a, axis=0)) < 3:
        raise InvalidInputError(f"keys[{k}][{l}] has {len(np.unique(a, axis=0))} distinct vertices: an open polyline or a "
                                "point is not a closed contour; give at least 3 vertices around the shape")
    return np.ascontiguousarray(a)


def _keys(keys) -> list[list[np.ndarray]]:
    if isinstance(keys, np.ndarray) or not isinstance(keys, Sequence):
        raise InvalidInputError("keys must be a list with one entry per key shape (each a list of (n, 2) contours)")
    if len(keys) < 2:
        raise InvalidInputError(f"contour blending needs at least two key shapes, got {len(keys)}")
    out = []
    for k, key in enumerate(keys):
        loops = [key] if isinstance(key, np.ndarray) and key.ndim == 2 else list(key)
        if not loops:
            raise InvalidInputError(f"keys[{k}] has no contour; every key shape needs at least one closed loop")
        out.append([_loop(c, k, l) for l, c in enumerate(loops)])
    return out


def _key_times(key_times, count: int) -> list[float]:
    if key_times is None:
        return list(np.linspace(0.0, 1.0, count))
    t = np.asarray(key_times, dtype=np.float64)
    if t.shape != (count,):
        raise InvalidInputError(f"key_times needs one value per key ({count}), got shape {t.shape}")
    if not np.isfinite(t).all() or (np.diff(t) <= 0).any():
        raise InvalidInputError(f"key_times must be strictly increasing, got {t.tolist()}")
    if t[0] != 0.0 or t[-1] != 1.0:
        raise InvalidInputError(f"key_times must start at 0 and end at 1 (the first and the last key), got {t.tolist()}")
    return t.tolist()


def corner_flags(loop: np.ndarray, degrees: float) -> np.ndarray:
    """(n,) bool: the vertices of a closed (n, 2) loop whose turning angle is at least `degrees`."""
    d_in = loop - np.roll(loop, 1, axis=0)
    d_out = np.roll(loop, -1, axis=0) - loop
    cos = (d_in * d_out).sum(1) / (np.linalg.norm(d_in, axis=1) * np.linalg.norm(d_out, axis=1))
    return np.degrees(np.arccos(np.clip(cos, -1.0, 1.0))) >= degrees


def _sharp(sharp, keys: list) -> Optional[list]:
    if sharp is None:
        return None
    if isinstance(sharp, (int, float)) and not isinstance(sharp, bool):
        if not 0.0 < sharp < 180.0:
            raise InvalidInputError(f"sharp as an angle must be in (0, 180) degrees, got {sharp}")
        return [[corner_flags(c, sharp) for c in key] for key in keys]
    if len(sharp) != len(keys):
        raise InvalidInputError(f"sharp needs one list per key ({len(keys)}), got {len(sharp)}")
    out = []
    for k, (flags, key) in enumerate(zip(sharp, keys)):
        flags = [] if flags is None else list(flags)
        if flags and len(flags) != len(key):
            raise InvalidInputError(f"sharp[{k}] needs one flag array per loop ({len(key)}), got {len(flags)}")
        out.append([np.asarray(f, dtype=bool) for f in flags] if flags else [np.zeros(len(c), bool) for c in key])
    return out


def _pulls(pulls) -> list:
    """(t, x, y, dx, dy, level) rows of the pulls' dicts (t, point, offset, level)."""
    if pulls is None:
        return []
    rows = []
    for i, pull in enumerate(pulls):
        try:
            extra = set(pull) - {"t", "point", "offset", "level"}
            if extra:
                raise KeyError(sorted(extra))
            (x, y), (dx, dy) = pull["point"], pull["offset"]
            level = pull.get("level", PULL_LEVEL)
            if isinstance(level, bool) or not isinstance(level, (int, np.integer)):
                raise TypeError(level)
            rows.append((float(pull["t"]), float(x), float(y), float(dx), float(dy), float(level)))
        except (TypeError, KeyError, ValueError) as error:
            raise InvalidInputError(f"pulls[{i}] must be a dict with t, point (x, y), offset (dx, dy) and an integer "
                                    f"level (0 global ... 5 local, default {PULL_LEVEL}), got {pull!r} ({error})") from None
    return rows


#: A pull's default resolution level (§2.4.3: Figs. 12–13 attach constraints at levels 1, 2 and 3).
PULL_LEVEL = 1


def blend_contours(keys, key_times: Optional[Sequence[float]] = None, loop_pairs=None, *, subdivision: int = 2,
                   optimize: bool = True, sharp: Union[None, float, Sequence] = None, sweep=None, pulls=None,
                   weights: Optional[Sequence[float]] = None, key_count: int = 6) -> ContourSequence:
    """Blends closed 2D contours through key shapes (seed 002 §2.1, Fig. 1).

    keys: per key a list of closed (n, 2) loops (outer boundaries and holes; a repeated closing vertex
    is dropped), or one (n, 2) array. key_times: strictly increasing from 0 to 1 (default evenly
    spaced). loop_pairs: per span between consecutive keys a list of (loop of the lower key, loop of
    the upper key); default: loops of the same kind that overlap, then closest vertices; a loop without
    a partner closes off halfway between its keys, one loop related to several splits (or they join).
    subdivision: levels of 1-to-4 subdivision (§2.1 step 2); optimize: the variational optimization
    (§2.3, with the keys fixed). sharp (§2.4.2): per key per loop (n,) flags, or an angle in degrees
    (corners turning at least that much). sweep (§2.4.4): (axis 'x' or 'y', strength in (-1, 1)), the
    low end of the axis leading for a positive strength. pulls (§2.4.3, Figs. 12–13, transiently
    exaggerated shapes): dicts with t in (0, 1), point (x, y) and offset (dx, dy): the in-between at t
    is pulled by offset where it passes nearest to point, the keys staying as they are; level 0
    (global: a wide region follows) to 5 (local), default 1. weights (default `key_count` evenly
    spaced from 0 to 1): where `baked` slices.
    """
    loops = _keys(keys)
    times = _key_times(key_times, len(loops))
    if isinstance(subdivision, bool) or not isinstance(subdivision, (int, np.integer)):
        raise InvalidInputError(f"subdivision must be an integer number of levels, got {subdivision!r}")
    axis, strength = -1, 0.0
    if sweep is not None:
        try:
            axis, strength = SWEEP_AXES[sweep[0]], float(sweep[1])
        except (TypeError, KeyError, IndexError, ValueError):
            raise InvalidInputError(f"sweep must be (axis 'x' or 'y', strength in (-1, 1)), got {sweep!r}") from None
    if weights is None:
        if isinstance(key_count, bool) or not isinstance(key_count, (int, np.integer)) or key_count < 2:
            raise InvalidInputError(f"key_count must be an integer >= 2, got {key_count!r}")
        w = np.linspace(0.0, 1.0, int(key_count))
    else:
        w = np.asarray(weights, dtype=np.float64)
        if w.ndim != 1 or not np.isfinite(w).all() or (w < 0).any() or (w > 1).any():
            raise InvalidInputError(f"weights must be a 1-D sequence of numbers in [0, 1], got {weights!r}")
    pairs = None
    if loop_pairs is not None:
        if len(loop_pairs) != len(loops) - 1:
            raise InvalidInputError(f"loop_pairs needs one list per span between consecutive keys ({len(loops) - 1}), "
                                    f"got {len(loop_pairs)}")
        try:
            pairs = [[(int(a), int(b)) for a, b in span] for span in loop_pairs]
        except (TypeError, ValueError):
            raise InvalidInputError(f"loop_pairs must be lists of (lower loop, upper loop) index pairs, got {loop_pairs!r}") from None
    blend = _core.blend_contours(loops, times, subdivision=int(subdivision), optimize=bool(optimize), loop_pairs=pairs,
                                 sharp=_sharp(sharp, loops), sweep_axis=axis, sweep_strength=strength,
                                 pulls=_pulls(pulls))
    return ContourSequence(blend, w)


def sliceable_imesh(vertices, triangles, key_times, sweep=None, diagonals=()) -> _core.ContourBlend:
    """A stored I-mesh made sliceable again (what a host saved of a ContourSequence: `vertices` (N, 3)
    float64 x, y, t; `triangles` (F, 3); `key_times`; the `sweep` it was made with; its `diagonals`): its slice(w) is the
    sequence's, bit for bit. The Blender add-on's contour results slice their I-mesh object this way."""
    axis, strength = (-1, 0.0) if sweep is None else (SWEEP_AXES[sweep[0]], float(sweep[1]))
    return _core.sliceable_contour_imesh(np.asarray(vertices, np.float64), np.asarray(triangles, np.int32),
                                         [float(t) for t in key_times], sweep_axis=axis, sweep_strength=strength,
                                         diagonals=np.asarray(diagonals, np.int8))
