"""Fuzzing of the binding (hypothesis, deterministic): whatever arrays, faces, labels, weights
and options come in, Shape(...), morph(...) and the raw _core functions either succeed with
finite outputs of the documented shapes or raise a Python exception -- they never crash the
interpreter. Everything runs in this process on purpose: a crash kills pytest, and that is
the failure this file exists to catch.

Public API (shapeblend.Shape / morph): every rejection is a shapeblend.Error.
Raw _core: a ValueError, TypeError or RuntimeError subclass (wrong dtypes are pybind11 TypeErrors).
Longer or randomized runs: SHAPEBLEND_FUZZ_SCALE=20 SHAPEBLEND_FUZZ_RANDOM=1.
"""
from __future__ import annotations

import os

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from hypothesis.extra import numpy as hnp

import shapeblend
from shapeblend import _core, samples

from oracles import loose_parts, renumbered

pytestmark = pytest.mark.filterwarnings("ignore")  # junk input makes numpy warn (overflowing casts, complex parts)


SCALE = float(os.environ.get("SHAPEBLEND_FUZZ_SCALE", "1"))
RANDOM = os.environ.get("SHAPEBLEND_FUZZ_RANDOM", "0") == "1"


def fuzz(examples: int):
    return settings(derandomize=not RANDOM, max_examples=max(1, int(examples * SCALE)), deadline=None, database=None,
                    suppress_health_check=list(HealthCheck))


RAW_ERRORS = (ValueError, TypeError, RuntimeError)

BOX = samples.box(size=(1.0, 2.0, 3.0))
TABLE = samples.table()
TARGETS = {"box": BOX.to_shape("box target"), "table": TABLE.to_shape("table target")}

# ------------------------------------------------------------------------------- strategies

EXTREME_INTS = [-2**63, -2**31 - 1, -1, 2**31 - 1, 2**31, 2**32, 2**63 - 1, 2**63, 2**64 - 1, 2**70]
SPECIAL_FLOATS = [0.0, -0.0, 1e-320, 1e-300, 1e30, 3.5e38, 1e300, np.finfo(np.float64).max, np.nan, np.inf, -np.inf]

small_index = st.integers(-2, 10)
any_index = st.one_of(small_index, small_index, small_index, st.sampled_from(EXTREME_INTS))
any_float = st.one_of(st.floats(-10, 10), st.floats(allow_nan=True, allow_infinity=True),
                      st.sampled_from(SPECIAL_FLOATS))

NUMERIC_DTYPES = [np.bool_, np.int8, np.uint8, np.int16, np.int32, np.uint32, np.int64, np.uint64, np.float16,
                  np.float32, np.float64, np.longdouble, np.complex64, np.complex128]


@st.composite
def junk_array(draw, shapes=hnp.array_shapes(min_dims=0, max_dims=3, min_side=0, max_side=6)):
    """Arrays of every dtype family, any shape, any values (NaN, Inf, extremes)."""
    kind = draw(st.sampled_from(["numeric", "numeric", "object", "str"]))
    shape = draw(shapes)
    if kind == "numeric":
        return draw(hnp.arrays(draw(st.sampled_from(NUMERIC_DTYPES)), shape))
    if kind == "object":
        return draw(hnp.arrays(object, shape, elements=st.one_of(st.integers(-3, 9), st.floats(), st.none(),
                                                                 st.text(max_size=2))))
    return draw(hnp.arrays(draw(st.sampled_from(["U3", "S2"])), shape))


def to_dtype(values, dtype):
    """values as an array of dtype, or the values unchanged when they do not fit."""
    try:
        with np.errstate(all="ignore"):
            out = np.array(values, dtype=dtype)
        return out if np.array_equal(out.astype(object), np.array(values, dtype=object)) else values
    except (OverflowError, ValueError, TypeError):
        return values


@st.composite
def vertex_inputs(draw):
    kind = draw(st.sampled_from(["good", "good", "good", "special", "junk", "list"]))
    if kind == "junk":
        return draw(junk_array())
    if kind == "list":
        return draw(st.lists(st.lists(st.one_of(st.integers(-5, 5), any_float, st.none()), max_size=4), max_size=8))
    n = draw(st.integers(1, 10))
    elements = st.floats(-10, 10) if kind == "good" else any_float
    V = draw(hnp.arrays(np.float64, (n, 3), elements=elements))
    dtype = draw(st.sampled_from([np.float64, np.float64, np.float32, np.int32, np.float16, np.int64, np.uint8]))
    with np.errstate(all="ignore"):
        return V.astype(dtype) if dtype != np.float64 else V


@st.composite
def face_inputs(draw):
    kind = draw(st.sampled_from(["polygons", "polygons", "triangles", "array", "junk", "other"]))
    if kind == "junk":
        return draw(junk_array(hnp.array_shapes(min_dims=0, max_dims=3, min_side=0, max_side=5)))
    if kind == "other":
        return draw(st.sampled_from([None, 5, 2.5, "abc", b"x", (), [[]], [[[0, 1, 2]]], {0: 1}]))
    if kind == "polygons":  # ragged n-gons, sometimes as tuples / arrays
        polys = draw(st.lists(st.lists(any_index, min_size=0, max_size=6), max_size=8))
        wrap = draw(st.sampled_from([list, tuple, np.array]))
        return [to_dtype(p, np.int64) if wrap is np.array else wrap(p) for p in polys]
    k = 3 if kind == "triangles" else draw(st.integers(0, 5))
    rows = draw(st.lists(st.lists(any_index, min_size=k, max_size=k), max_size=8))
    dtype = draw(st.sampled_from([np.int64, np.int32, np.int8, np.uint64, np.uint16, np.float64, np.bool_]))
    faces = to_dtype(rows, dtype) if rows else np.zeros((0, k), dtype)
    return faces if isinstance(faces, np.ndarray) else np.array(rows, dtype=object)


@st.composite
def label_inputs(draw, face_count: int):
    kind = draw(st.sampled_from(["none", "none", "good", "good", "length", "junk"]))
    if kind == "none":
        return None
    if kind == "junk":
        return draw(junk_array(hnp.array_shapes(min_dims=0, max_dims=2, min_side=0, max_side=8)))
    n = face_count if kind == "good" else draw(st.integers(0, 10))
    labels = draw(st.lists(st.one_of(st.integers(-3, 5), st.sampled_from(EXTREME_INTS)), min_size=n, max_size=n))
    return to_dtype(labels, draw(st.sampled_from([np.int64, np.int32, np.uint64, np.int8]))) \
        if draw(st.booleans()) else labels


weight_inputs = st.one_of(
    st.none(),
    st.lists(st.floats(0, 1), min_size=1, max_size=7, unique=True).map(sorted),
    st.lists(st.floats(0, 1), min_size=1, max_size=7, unique=True).map(lambda w: [0.0] + sorted(w)),
    st.lists(any_float, max_size=6),
    hnp.arrays(np.float64, hnp.array_shapes(min_dims=0, max_dims=2, max_side=4)),
    st.sampled_from(["01", 0.5, [0, 1j], [[0, 1]], [None], [0.0, 0.0], [1.0, 0.0], np.array([False, True])]),
)

option_inputs = st.fixed_dictionaries({}, optional={
    "alignment": st.sampled_from(["pca", "centres", "world", "PCA", "", 3]),
    "max_rotation": st.one_of(st.floats(0, 180), any_float, st.sampled_from(["45", None])),
    "similarity_threshold": st.one_of(st.floats(1e-6, 2), any_float, st.just("0.2")),
    "samples_per_part": st.one_of(st.integers(-2, 500), st.sampled_from(EXTREME_INTS + [2.5, True, "400"])),
    "blend_parts": st.one_of(st.none(), st.lists(st.integers(-2, 6), max_size=4),
                             st.sampled_from([[0.5], ["top"], 3, "0", [2**70], [True]])),
    "relink": st.booleans(),
    "basic_part": st.sampled_from(["largest", "central", "smallest"]),
    "set_tolerance": st.one_of(st.floats(0, 0.5), any_float),
    "seed": st.one_of(st.integers(0, 2**64 - 1), st.sampled_from([-1, 2**64, 1.5])),
    "key_count": st.one_of(st.integers(-1, 9), st.sampled_from([2.0, True, "6"])),
    "method": st.sampled_from(["vertex_blend", "vertex_blend", "vertex_blend", "spherical", "nope"]),
})


# ------------------------------------------------------------------------------- invariants

def check_shape(shape, V_in=None, parts_in=None, loose=True):
    """A Shape (or a raw _core.Shape) that was accepted is internally consistent."""
    V = shape.vertices
    assert V.dtype == np.float64 and V.ndim == 2 and V.shape[1] == 3 and len(V) == shape.vertex_count >= 1
    assert np.isfinite(V).all()
    if V_in is not None:
        with np.errstate(all="ignore"):
            expected = np.asarray(V_in).astype(np.float64)
        if expected.shape == (3,) and isinstance(shape, _core.Shape):
            expected = expected.reshape(1, 3)  # pybind11's Eigen caster takes a 3-vector as one row (raw only)
        np.testing.assert_array_equal(V, expected)
    off, idx = shape.face_offsets, shape.face_indices
    parts = shape.face_parts if isinstance(shape, _core.Shape) else shape.parts
    labels = shape.part_labels
    assert off[0] == 0 and off[-1] == len(idx) and np.all(np.diff(off) >= 3)
    assert len(off) - 1 == shape.face_count >= 1
    assert idx.min() >= 0 and idx.max() < len(V)
    assert len(parts) == shape.face_count and len(labels) == shape.part_count >= 1
    assert parts.dtype == np.int32 and labels.dtype == np.int64
    assert parts.min() >= 0 and parts.max() < len(labels) and len(np.unique(parts)) == len(labels)
    assert np.all(labels[1:] > labels[:-1])  # ascending (np.diff could overflow for extreme labels)
    polys = [idx[off[f]:off[f + 1]] for f in range(shape.face_count)]
    if parts_in is not None and len(parts_in) > 0:
        index, unique = renumbered(parts_in)
        np.testing.assert_array_equal(parts, index)
        np.testing.assert_array_equal(labels, unique)
    elif loose:
        np.testing.assert_array_equal(parts, loose_parts(len(V), polys))


def check_sequence(keys, weights, source_vertices, report=None):
    """The arrays of a successful morph: (K, N, 3) finite float32 keys for K valid weights."""
    weights = np.asarray(weights)
    assert keys.dtype == np.float32 and keys.ndim == 3 and keys.shape == (len(weights), len(source_vertices), 3)
    assert np.isfinite(keys).all()
    assert np.all((weights >= 0) & (weights <= 1)) and np.all(np.diff(weights) > 0)
    if weights[0] == 0.0:
        np.testing.assert_array_equal(keys[0], source_vertices.astype(np.float32))


def check_report(report, source, target):
    m = report["matching"]
    s_labels, t_labels = set(source.part_labels.tolist()), set(target.part_labels.tolist())
    matched_s = [s for group, _, _ in m["pairs"] for s in group]
    matched_t = [t for _, group, _ in m["pairs"] for t in group]
    assert set(matched_s) | set(m["unmatched_source"]) == s_labels
    assert set(matched_t) | set(m["unmatched_target"]) == t_labels
    assert len(matched_s) + len(m["unmatched_source"]) == len(s_labels)  # every part in one pair at most
    assert len(matched_t) + len(m["unmatched_target"]) == len(t_labels)
    assert all(np.isfinite(d) and d >= 0 for _, _, d in m["pairs"])
    assert set(report["blended_parts"]) <= set(matched_s)
    for d in report["deviations"]:
        assert np.isfinite(d["max_distance"]) and 0 <= d["mean_distance"] <= d["max_distance"] + 1e-12
    a = report["alignment"]
    assert np.isfinite(a["matching_rotation"]).all() and np.isfinite(a["placement_rotation"]).all()
    assert a["source_size"] > 0 and a["target_size"] > 0


# ------------------------------------------------------------------------------- public API

@fuzz(1000)
@given(st.data())
def test_shape_accepts_or_rejects_any_input_with_invalid_input_error(data):
    V = data.draw(vertex_inputs(), "vertices")
    faces = data.draw(face_inputs(), "faces")
    face_count = len(faces) if isinstance(faces, (list, tuple)) or (isinstance(faces, np.ndarray) and faces.ndim) \
        else 0
    parts = data.draw(label_inputs(face_count), "parts")
    try:
        shape = shapeblend.Shape(V, faces, parts, name="fuzz")
    except shapeblend.InvalidInputError as error:
        assert str(error).startswith("fuzz: "), str(error)  # names the shape
        return
    check_shape(shape, V, None if parts is None else np.asarray(parts).astype(np.int64))


@st.composite
def valid_shapes(draw, name="shape"):
    """Valid but awkward meshes: random points (repeats, zeros, collinear sets) and random
    polygons over them (repeated corners, degenerate, non-manifold, loose vertices)."""
    n = draw(st.integers(3, 12))
    coordinate = st.one_of(st.floats(-100, 100), st.sampled_from([0.0, 1.0, -1.0, 1e-9, 1e6, 1e-227, 5e-324]))
    V = draw(hnp.arrays(np.float64, (n, 3), elements=coordinate))
    polys = draw(st.lists(st.lists(st.integers(0, n - 1), min_size=3, max_size=6), min_size=1, max_size=10))
    labels = draw(st.one_of(st.none(), st.lists(st.integers(-2, 3), min_size=len(polys), max_size=len(polys))))
    return shapeblend.Shape(V, polys, labels, name=name)


@fuzz(500)
@given(valid_shapes("source"), st.one_of(valid_shapes("target"), st.sampled_from(sorted(TARGETS))), weight_inputs,
       option_inputs, st.booleans())
def test_morph_gives_finite_keys_or_a_shapeblend_error(source, target, weights, options, swap):
    target = TARGETS[target] if isinstance(target, str) else target
    if swap:
        source, target = target, source
    try:
        seq = shapeblend.morph(source, target, weights=weights, **options)
    except shapeblend.Error as error:
        assert str(error)
        return
    check_sequence(seq.keys, seq.weights, source.vertices, seq.report)
    check_report(seq.report, source, target)
    assert np.isfinite(seq.at(0.37)).all()


@fuzz(150)
@given(st.sampled_from(sorted(TARGETS)), st.lists(st.sampled_from([None, True, False, 1, 0, "raise"]), min_size=1,
                                                  max_size=12))
def test_progress_answers_continue_cancel_or_propagate(name, answers):
    class Stop(Exception):
        pass

    calls = []

    def progress(fraction, stage):
        calls.append(fraction)
        answer = answers[min(len(calls), len(answers)) - 1]
        if answer == "raise":
            raise Stop(stage)
        return answer

    source = samples.table(legs=3).to_shape() if name == "table" else samples.box(size=(2, 1, 1)).to_shape()
    try:
        seq = shapeblend.morph(source, TARGETS[name], progress=progress)
    except shapeblend.CancelledError:
        assert answers[min(len(calls), len(answers)) - 1] in (False, 0)
        return
    except Stop:
        assert answers[min(len(calls), len(answers)) - 1] == "raise"
        return
    assert np.isfinite(seq.keys).all()
    assert all(answers[min(i, len(answers) - 1)] in (None, True, 1) for i in range(len(calls)))


# -------------------------------------------------------------------------------- raw _core

@st.composite
def raw_int64(draw, valid):
    """An int64 argument for _core: mostly a C-ordered int64 array, sometimes a view, another dtype or junk."""
    kind = draw(st.sampled_from(["valid"] * 6 + ["mutated", "mutated", "strided", "int32", "2-D", "list"]))
    a = np.asarray(valid, dtype=np.int64)
    if kind == "mutated" and a.size:
        a = a.copy()
        a[draw(st.integers(0, a.size - 1))] = draw(any_index.filter(lambda x: -2**63 <= x < 2**63))
    elif kind == "mutated":
        a = np.array(draw(st.lists(any_index.filter(lambda x: -2**63 <= x < 2**63), max_size=4)), np.int64)
    elif kind == "strided":
        a = np.repeat(a, 2)[::2]
    elif kind == "int32":
        a = a.astype(np.int32)
    elif kind == "2-D":
        a = a.reshape(1, -1)
    elif kind == "list":
        return a.tolist()
    return a


@st.composite
def raw_vertices(draw, n):
    kind = draw(st.sampled_from(["valid"] * 6 + ["special", "rows", "columns", "fortran", "float32", "shape"]))
    V = draw(hnp.arrays(np.float64, (n, 3), elements=st.floats(-50, 50) if kind != "special" else any_float))
    if kind == "rows":
        return np.repeat(V, 2, axis=0)[::2]  # a row-strided view
    if kind == "columns":
        return np.repeat(V, 2, axis=1)[:, ::2]  # column-strided
    if kind == "fortran":
        return np.asfortranarray(V)
    if kind == "float32":
        return V.astype(np.float32)
    if kind == "shape":
        return draw(hnp.arrays(np.float64, hnp.array_shapes(min_dims=1, max_dims=3, min_side=0, max_side=5)))
    return V


@st.composite
def raw_shape_arguments(draw):
    n = draw(st.integers(0, 9))
    V = draw(raw_vertices(n))
    sizes = draw(st.lists(st.integers(3, 5), min_size=0, max_size=6))
    offsets = np.concatenate([[0], np.cumsum(sizes)]).astype(np.int64)
    indices = draw(st.lists(st.integers(0, max(n - 1, 0)), min_size=int(offsets[-1]), max_size=int(offsets[-1])))
    idx = draw(raw_int64(indices))
    off = draw(raw_int64(offsets))
    parts = draw(st.one_of(st.none(), raw_int64(draw(st.lists(st.integers(-3, 3), min_size=len(sizes),
                                                                      max_size=len(sizes))))))
    return V, idx, off, parts


@fuzz(800)
@given(raw_shape_arguments())
def test_core_shape_validates_raw_arrays(arguments):
    V, idx, off, parts = arguments
    try:
        shape = _core.Shape("raw", V, idx, off, parts)
    except RAW_ERRORS:
        return
    # what the engine accepted equals what it was given (strided views included)
    np.testing.assert_array_equal(shape.face_indices, np.asarray(idx).ravel())
    np.testing.assert_array_equal(shape.face_offsets, np.asarray(off).ravel())
    parts_in = None if parts is None else np.asarray(parts).ravel()
    check_shape(shape, V, parts_in, loose=parts is None)  # an empty label array: one part (known, test_shape.py)
    if np.abs(shape.vertices).max() > shapeblend.shape.MAX_COORDINATE:
        return  # beyond float32 keys: known, test_morph.py::test_core_refuses_coordinates_float32_keys_cannot_hold
    try:
        result = _core.morph_vertex_blend(shape, TARGETS["table"]._core, [0.0, 0.5, 1.0])
    except RAW_ERRORS:
        return
    check_sequence(result["keys"], result["weights"], shape.vertices, result["report"])


raw_weights = st.one_of(st.lists(st.floats(0, 1), min_size=1, max_size=6, unique=True).map(sorted),
                        st.lists(any_float, max_size=5))

raw_options = st.fixed_dictionaries({}, optional={
    "alignment": st.sampled_from(["pca", "centres", "world", "x"]),
    "max_rotation": any_float,
    "similarity_threshold": st.one_of(st.floats(1e-9, 5), any_float),
    "samples_per_part": st.integers(-1, 300),
    "blend_parts": st.one_of(st.none(), st.lists(st.integers(-3, 4), max_size=3)),
    "relink": st.booleans(),
    "basic_part": st.sampled_from(["largest", "central", "x"]),
    "set_tolerance": any_float,
    "seed": st.integers(0, 2**64 - 1),
})


@fuzz(800)
@given(valid_shapes("source"), st.one_of(valid_shapes("target"), st.sampled_from(sorted(TARGETS))), raw_weights,
       raw_options)
def test_core_morph_gives_finite_keys_or_raises(source, target, weights, options):
    target = TARGETS[target] if isinstance(target, str) else target
    try:
        result = _core.morph_vertex_blend(source._core, target._core, weights, **options)
    except RAW_ERRORS:
        return
    check_sequence(result["keys"], result["weights"], source.vertices, result["report"])
    np.testing.assert_array_equal(result["weights"], weights)
    np.testing.assert_array_equal(result["face_offsets"], source.face_offsets)
    check_report(result["report"], source, target)
    assert np.isfinite(list(result["report"]["timings_ms"].values())).all()


@fuzz(100)
@given(valid_shapes("source"), st.one_of(valid_shapes("target"), st.sampled_from(sorted(TARGETS))),
       st.lists(st.floats(0, 1), min_size=1, max_size=4, unique=True).map(sorted))
def test_public_morph_equals_the_raw_engine_call(source, target, weights):
    target = TARGETS[target] if isinstance(target, str) else target
    try:
        raw = _core.morph_vertex_blend(source._core, target._core, weights)
    except shapeblend.InvalidInputError as error:
        with pytest.raises(shapeblend.InvalidInputError, match="lie on one point"):
            shapeblend.morph(source, target, weights=weights)
        assert "lie on one point" in str(error)
        return
    seq = shapeblend.morph(source, target, weights=weights)
    np.testing.assert_array_equal(seq.keys, raw["keys"])
    assert seq.report["matching"] == raw["report"]["matching"]


point_sets = st.one_of(hnp.arrays(np.float64, st.tuples(st.integers(0, 12), st.just(3)), elements=any_float),
                       hnp.arrays(np.float64, st.tuples(st.integers(1, 12), st.just(3)), elements=st.floats(-5, 5)),
                       junk_array())


@fuzz(300)
@given(point_sets, point_sets)
def test_core_hausdorff_never_crashes(X, Y):
    try:
        d = _core.hausdorff_distance(X, Y)
    except RAW_ERRORS:
        return
    assert isinstance(d, float) and not d < 0  # NaN input gives a number (known, test_matching.py)
    if np.isfinite(X).all() and np.isfinite(Y).all() and np.abs(X).max() < 1e150 and np.abs(Y).max() < 1e150:
        assert np.isfinite(d)


@fuzz(200)
@given(st.lists(point_sets, max_size=5), st.lists(point_sets, max_size=5), any_float)
def test_core_match_parts_never_crashes(source, target, theta):
    try:
        pairs = _core.match_parts(source, target, theta)
    except RAW_ERRORS:
        return
    assert len({s for s, _, _ in pairs}) == len(pairs) == len({t for _, t, _ in pairs})
    assert all(0 <= s < len(source) and 0 <= t < len(target) and d >= 0 for s, t, d in pairs)
