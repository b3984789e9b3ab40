"""shapeblend.Shape: accepted inputs, loose parts, label renumbering and rejected inputs
(DESIGN.md "Shape input")."""
from __future__ import annotations

import numpy as np
import pytest

import shapeblend
from shapeblend import _core

from oracles import loose_parts, polygons, renumbered


# ------------------------------------------------------------------------------- accepted input

@pytest.mark.parametrize("dtype", [np.int8, np.int32, np.int64, np.uint16, np.uint64, np.float16, np.float32,
                                   np.float64, np.longdouble])
def test_vertices_of_any_real_dtype_become_float64(box_mesh, dtype):
    V = np.rint(box_mesh.vertices * 2 + 3).astype(dtype)  # exact in every dtype listed
    shape = shapeblend.Shape(V, box_mesh.polygons())
    assert shape.vertices.dtype == np.float64 and shape.vertices.shape == (8, 3)
    np.testing.assert_array_equal(shape.vertices, V.astype(np.float64))


def test_vertices_as_nested_python_lists_of_ints_and_floats():
    shape = shapeblend.Shape([[0, 0, 0], [1, 0, 0], [0.5, 2.5, 0]], [[0, 1, 2]])
    np.testing.assert_array_equal(shape.vertices, [[0, 0, 0], [1, 0, 0], [0.5, 2.5, 0]])
    assert (shape.vertex_count, shape.face_count, shape.part_count) == (3, 1, 1)


def test_non_contiguous_and_fortran_arrays_are_copied_correctly(box_mesh):
    V = np.asfortranarray(box_mesh.vertices)
    wide = np.repeat(box_mesh.vertices, 2, axis=1)[:, ::2]  # a strided view
    F = np.array(box_mesh.polygons())
    for vertices, faces in ((V, np.asfortranarray(F)), (wide, F[:, ::-1][:, ::-1])):
        shape = shapeblend.Shape(vertices, faces)
        np.testing.assert_array_equal(shape.vertices, box_mesh.vertices)
        np.testing.assert_array_equal(shape.face_indices, F.ravel())


@pytest.mark.parametrize("dtype", [np.int8, np.uint8, np.int16, np.int32, np.int64, np.uint32, np.uint64])
def test_faces_as_an_integer_array(box_mesh, dtype):
    F = np.array(box_mesh.polygons()).astype(dtype)
    shape = shapeblend.Shape(box_mesh.vertices, F)
    assert shape.face_count == 6
    np.testing.assert_array_equal(shape.face_indices, F.ravel())
    np.testing.assert_array_equal(shape.face_offsets, np.arange(7) * 4)


def test_triangles_as_an_f_by_3_array():
    V = np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0], [0, 0, 1]], float)
    F = np.array([[0, 2, 1], [0, 1, 3], [0, 3, 2], [1, 2, 3]])
    shape = shapeblend.Shape(V, F)
    assert (shape.face_count, shape.part_count) == (4, 1)
    np.testing.assert_array_equal(shape.face_offsets, [0, 3, 6, 9, 12])


def test_faces_as_a_list_of_ngons_of_mixed_sizes():
    # a square pyramid: one quad base and four triangles, plus a pentagon elsewhere
    V = [[0, 0, 0], [1, 0, 0], [1, 0, 1], [0, 0, 1], [0.5, 1, 0.5],
         [5, 0, 0], [6, 0, 0], [6.5, 1, 0], [5.5, 2, 0], [4.5, 1, 0]]
    faces = [[0, 1, 2, 3], (0, 4, 1), np.array([1, 4, 2]), range(2, 5), [3, 4, 0], [5, 6, 7, 8, 9]]
    shape = shapeblend.Shape(V, faces)
    np.testing.assert_array_equal(shape.face_offsets, [0, 4, 7, 10, 13, 16, 21])
    np.testing.assert_array_equal(shape.face_indices, [0, 1, 2, 3, 0, 4, 1, 1, 4, 2, 2, 3, 4, 3, 4, 0, 5, 6, 7, 8, 9])
    np.testing.assert_array_equal(shape.parts, [0, 0, 0, 0, 0, 1])  # two loose parts
    assert shape.face_indices.dtype == np.int32 and shape.face_offsets.dtype == np.int32


@pytest.mark.parametrize("n", [1, 2, 3, 7])
def test_n_disjoint_boxes_give_n_loose_parts(boxes, n):
    mesh = boxes(n)
    shape = shapeblend.Shape(mesh.vertices, mesh.polygons())  # parts=None
    assert shape.part_count == n
    np.testing.assert_array_equal(shape.parts, np.repeat(np.arange(n), 6))
    np.testing.assert_array_equal(shape.part_labels, np.arange(n))


def test_loose_parts_join_through_a_single_shared_vertex(box_mesh):
    # a triangle touching the box at vertex 0 only: one loose part; a detached one: a second part
    V = np.vstack([box_mesh.vertices, [[5, 5, 5], [6, 5, 5], [9, 9, 9], [9, 8, 9], [8, 9, 9]]])
    faces = box_mesh.polygons() + [[0, 8, 9], [10, 11, 12]]
    shape = shapeblend.Shape(V, faces)
    np.testing.assert_array_equal(shape.parts, [0] * 7 + [1])
    np.testing.assert_array_equal(shape.parts, loose_parts(len(V), faces))


def test_loose_parts_follow_face_order_not_vertex_order(boxes):
    mesh = boxes(3)
    polys = mesh.polygons()
    order = [12, 0, 6, 1, 13, 7, 2, 3, 4, 5, 8, 9, 10, 11, 14, 15, 16, 17]  # box 2 first, then 0, 1
    shape = shapeblend.Shape(mesh.vertices, [polys[i] for i in order])
    np.testing.assert_array_equal(shape.parts, loose_parts(len(mesh.vertices), [polys[i] for i in order]))
    assert list(shape.parts[:3]) == [0, 1, 2]


def test_part_labels_are_renumbered_in_ascending_order(boxes):
    mesh = boxes(3)
    labels = np.repeat([40, -7, 2**62], 6)
    shape = shapeblend.Shape(mesh.vertices, mesh.polygons(), labels)
    index, unique = renumbered(labels)
    np.testing.assert_array_equal(shape.part_labels, [-7, 40, 2**62])
    np.testing.assert_array_equal(shape.part_labels, unique)
    np.testing.assert_array_equal(shape.parts, index)
    assert shape.parts.dtype == np.int32 and shape.part_labels.dtype == np.int64


def test_labels_may_split_a_connected_mesh_and_join_disjoint_ones(boxes):
    mesh = boxes(2)
    labels = [5] * 3 + [9] * 3 + [5] * 6  # box 0 split in two parts, box 1 joins the first
    shape = shapeblend.Shape(mesh.vertices, mesh.polygons(), labels)
    assert shape.part_count == 2
    np.testing.assert_array_equal(shape.parts, [0, 0, 0, 1, 1, 1] + [0] * 6)


@pytest.mark.parametrize("dtype", [np.int8, np.uint8, np.int32, np.uint64, np.int64])
def test_label_dtypes(box_mesh, dtype):
    labels = np.array([3, 1, 3, 1, 2, 2], dtype=dtype)
    shape = shapeblend.Shape(box_mesh.vertices, box_mesh.polygons(), labels)
    np.testing.assert_array_equal(shape.part_labels, [1, 2, 3])
    np.testing.assert_array_equal(shape.parts, [2, 0, 2, 0, 1, 1])


def test_unused_vertices_are_kept(box_mesh):
    V = np.vstack([box_mesh.vertices, [[10, 10, 10]]])
    shape = shapeblend.Shape(V, box_mesh.polygons())
    assert shape.vertex_count == 9 and shape.part_count == 1  # a loose vertex is not a part


def test_from_polygons_equals_the_list_path(plane_meshes):
    for mesh in plane_meshes:
        fast = shapeblend.Shape.from_polygons(mesh.vertices, mesh.face_indices, mesh.face_offsets, mesh.parts)
        slow = shapeblend.Shape(mesh.vertices, [list(p) for p in mesh.polygons()], list(mesh.parts))
        for attribute in ("vertices", "face_indices", "face_offsets", "parts", "part_labels"):
            np.testing.assert_array_equal(getattr(fast, attribute), getattr(slow, attribute), err_msg=attribute)
        loose_fast = shapeblend.Shape.from_polygons(mesh.vertices, mesh.face_indices.astype(np.int64),
                                                    mesh.face_offsets.tolist())
        loose_slow = shapeblend.Shape(mesh.vertices, mesh.polygons())
        np.testing.assert_array_equal(loose_fast.parts, loose_slow.parts)
        assert loose_fast.part_count >= mesh.num_parts  # loose parts split at least as fine as the labels


def test_sample_to_shape_keeps_names_and_parts(table_mesh):
    shape = table_mesh.to_shape("my table")
    assert shape.name == "my table"
    assert shape.part_names == {0: "top", 1: "leg_0", 2: "leg_1", 3: "leg_2", 4: "leg_3"}
    np.testing.assert_array_equal(shape.parts, table_mesh.parts)
    assert [list(p) for p in polygons(shape)] == [list(p) for p in table_mesh.polygons()]
    assert "my table" in repr(shape) and "5 parts" in repr(shape)


def test_shape_properties_are_copies(box):
    v = box.vertices
    v[:] = 99.0
    assert not np.any(box.vertices == 99.0)


def test_raw_core_shape_takes_exact_dtypes_only(box_mesh):
    V = box_mesh.vertices
    idx = box_mesh.face_indices.astype(np.int64)
    off = box_mesh.face_offsets.astype(np.int64)
    core = _core.Shape("raw", V, idx, off, None)
    assert (core.vertex_count, core.face_count, core.part_count) == (8, 6, 1)
    with pytest.raises(TypeError):  # noconvert: int32 indices are refused, not silently copied
        _core.Shape("raw", V, box_mesh.face_indices, off, None)
    with pytest.raises(TypeError):
        _core.Shape("raw", V.astype(np.float32), idx, off, None)


# ------------------------------------------------------------------------------- rejected input

def rejects(match: str, *args, **kwargs):
    with pytest.raises(shapeblend.InvalidInputError, match=match) as info:
        shapeblend.Shape(*args, **kwargs)
    assert isinstance(info.value, ValueError) and isinstance(info.value, shapeblend.Error)
    return str(info.value)


def test_errors_are_value_errors_and_name_the_shape(box_mesh):
    message = rejects("no faces", box_mesh.vertices, [], name="Cube.001")
    assert message.startswith("Cube.001:")


@pytest.mark.parametrize("vertices", [np.zeros((0, 3)), [], np.zeros((0, 3), np.int32)], ids=["array", "list", "int"])
def test_rejects_empty_vertices(vertices):
    rejects("no vertices", vertices, [[0, 1, 2]])


@pytest.mark.parametrize("faces", [[], np.zeros((0, 3), int), np.zeros((0, 4), np.int32), ()],
                         ids=["list", "array", "quads", "tuple"])
def test_rejects_no_faces(box_mesh, faces):
    message = rejects("no faces", box_mesh.vertices, faces)
    assert "8 vertices" in message


@pytest.mark.parametrize("bad", [np.nan, np.inf, -np.inf])
def test_rejects_nan_and_infinity_and_names_the_vertex(box_mesh, bad):
    V = box_mesh.vertices.copy()
    V[5, 1] = bad
    message = rejects("NaN or infinity", V, box_mesh.polygons())
    assert "vertex: 5" in message


def test_rejects_float64_overflow_from_wider_floats(box_mesh):
    V = box_mesh.vertices.astype(np.longdouble)
    V[2, 0] = np.longdouble(10) ** 400 if np.finfo(np.longdouble).max > 1e400 else np.inf
    with np.errstate(over="ignore"):
        rejects("NaN or infinity", V, box_mesh.polygons())


def test_rejects_coordinates_beyond_the_float32_keys(box_mesh):
    # shape keys are float32 (DESIGN.md "output model"): 1e39 cannot be stored in a key
    rejects("float32", box_mesh.vertices * 1e39, box_mesh.polygons())


@pytest.mark.parametrize("dtype", [np.complex64, np.complex128, np.str_, np.bytes_, object, bool],
                         ids=["complex64", "complex128", "str", "bytes", "object", "bool"])
def test_rejects_non_real_vertex_dtypes(box_mesh, dtype):
    message = rejects("real numbers", box_mesh.vertices.astype(dtype), box_mesh.polygons())
    assert f"dtype {np.asarray(box_mesh.vertices.astype(dtype)).dtype}" in message  # says what it received


def test_rejects_python_complex_and_string_entries(box_mesh):
    rejects("real numbers", [[0, 0, 1j], [1, 0, 0], [0, 1, 0]], [[0, 1, 2]])
    rejects("real numbers", [["0", "0", "0"], [1, 0, 0], [0, 1, 0]], [[0, 1, 2]])
    rejects("real numbers", None, [[0, 1, 2]])


@pytest.mark.parametrize("shape", [(8, 2), (8, 4), (24,), (1, 8, 3), (2, 4, 3), (), (3, 8)])
def test_rejects_wrong_vertex_array_shapes(shape):
    message = rejects(r"\(V, 3\)", np.ones(shape), [[0, 1, 2]])
    assert str(shape) in message  # says what it received


def test_rejects_ragged_vertex_lists():
    rejects(r"\(V, 3\)", [[0, 0, 0], [1, 1], [2, 2, 2]], [[0, 1, 2]])


@pytest.mark.parametrize("dtype", [np.float32, np.float64, np.complex128, bool, object],
                         ids=["float32", "float64", "complex", "bool", "object"])
def test_rejects_non_integer_face_arrays(box_mesh, dtype):
    F = np.array(box_mesh.polygons()).astype(dtype)
    rejects("integers", box_mesh.vertices, F)


def test_rejects_float_indices_in_polygon_lists(box_mesh):
    faces = box_mesh.polygons()
    faces[3] = [0.0, 1.0, 2.0]
    message = rejects("integers", box_mesh.vertices, faces)
    assert "face 3" in message


@pytest.mark.parametrize("bad", [8, 9, 2**31, 2**40, 2**63 - 1])
def test_rejects_out_of_range_indices(box_mesh, bad):
    F = np.array(box_mesh.polygons(), dtype=np.int64)
    F[2, 1] = bad
    message = rejects("out of range", box_mesh.vertices, F)
    assert str(bad) in message and "8 vertices" in message


@pytest.mark.parametrize("bad", [-1, -8, -2**63])
def test_rejects_negative_indices(box_mesh, bad):
    F = np.array(box_mesh.polygons(), dtype=np.int64)
    F[0, 0] = bad
    rejects("out of range", box_mesh.vertices, F)
    faces = box_mesh.polygons()
    faces[4] = [bad, 1, 2]
    rejects("out of range", box_mesh.vertices, faces)


def test_rejects_unsigned_indices_beyond_int64(box_mesh):
    F = np.array(box_mesh.polygons(), dtype=np.uint64)
    F[0, 0] = 2**64 - 1
    rejects("int64", box_mesh.vertices, F)


def test_rejects_python_ints_beyond_int64(box_mesh):
    faces = box_mesh.polygons()
    faces[0] = [2**70, 1, 2]
    rejects("integers", box_mesh.vertices, faces)


@pytest.mark.parametrize("polygon", [[], [0], [0, 1]])
def test_rejects_polygons_with_fewer_than_three_vertices(box_mesh, polygon):
    faces = box_mesh.polygons() + [polygon]
    message = rejects("at least 3", box_mesh.vertices, faces)
    assert f"face 6 has {len(polygon)} vertices" in message


@pytest.mark.parametrize("k", [0, 1, 2])
def test_rejects_face_arrays_with_fewer_than_three_columns(box_mesh, k):
    rejects("at least 3", box_mesh.vertices, np.zeros((6, k), int))


@pytest.mark.parametrize("faces", [np.arange(24), np.zeros((1, 6, 4), int)], ids=["1-D", "3-D"])
def test_rejects_face_arrays_that_are_not_2d(box_mesh, faces):
    rejects("2-D", box_mesh.vertices, faces)


@pytest.mark.parametrize("faces", [None, 5, 2.5, (i for i in range(3))], ids=["None", "int", "float", "generator"])
def test_rejects_faces_that_are_not_arrays_or_lists(box_mesh, faces):
    rejects("faces must be", box_mesh.vertices, faces)


def test_rejects_nested_polygons(box_mesh):
    rejects("1-D", box_mesh.vertices, [[[0, 1, 2]]])


@pytest.mark.parametrize("labels", [[0], [0] * 5, [0] * 7, []], ids=["1", "5", "7", "0"])
def test_rejects_wrong_number_of_part_labels(box_mesh, labels):
    message = rejects("label", box_mesh.vertices, box_mesh.polygons(), labels)
    assert f"{len(labels)} part labels for 6 faces" in message


@pytest.mark.parametrize("labels", [np.zeros(6), np.zeros(6, bool), np.zeros((6, 1), int), ["a"] * 6, [0.5] * 6],
                         ids=["float", "bool", "2-D", "str", "fractional"])
def test_rejects_labels_that_are_not_1d_integers(box_mesh, labels):
    rejects("parts must be", box_mesh.vertices, box_mesh.polygons(), labels)


def test_rejects_unsigned_labels_beyond_int64(box_mesh):
    rejects("int64", box_mesh.vertices, box_mesh.polygons(), np.full(6, 2**63, np.uint64))


def test_from_polygons_rejects_inconsistent_offsets(box_mesh):
    V, idx = box_mesh.vertices, box_mesh.face_indices
    cases = [
        ([0, 4, 8], "last face offset is 8 but there are 24"),
        ([1, 4, 8, 12, 16, 20, 24], "must start at 0"),
        ([0, 4, 8, 4, 16, 20, 24], "face 2 has -4 vertices"),
        ([0, 2, 24], "face 0 has 2 vertices"),
        ([0, 2**40], r"face offsets must lie in \[0, 24\]"),
        ([0, -5, 24], r"face offsets must lie in \[0, 24\]"),
        (np.arange(7.0) * 4, "integers"),
        ([[0, 24]], "1-D"),
    ]
    for offsets, match in cases:
        with pytest.raises(shapeblend.InvalidInputError, match=match):
            shapeblend.Shape.from_polygons(V, idx, offsets)
    for offsets in ([], [0]):
        with pytest.raises(shapeblend.InvalidInputError, match="no faces"):
            shapeblend.Shape.from_polygons(V, [], offsets)


def test_from_polygons_rejects_offsets_whose_differences_overflow(box_mesh):
    # 0 -> +A -> -A -> 12: every step "increases by >= 3" in wrapped int64 arithmetic. The
    # engine crashed on this (see test_core_make_shape_survives_offsets_whose_differences_overflow).
    A = int(2**62 * 1.9)
    with pytest.raises(shapeblend.InvalidInputError, match=r"face offsets must lie in \[0, 12\]"):
        shapeblend.Shape.from_polygons(box_mesh.vertices, np.arange(12) % 8, [0, A, -A, 12])


def test_read_mesh_rejects_unknown_part_mode(tmp_path):
    with pytest.raises(shapeblend.InvalidInputError, match="'groups' or 'loose'"):
        shapeblend.read_mesh(tmp_path / "x.obj", parts="faces")


# ---------------------------------------------------------------------- raw engine, same checks

def core_shape(V, idx, off, parts=None):
    as64 = lambda a: None if a is None else np.ascontiguousarray(a, dtype=np.int64)  # noqa: E731
    return _core.Shape("raw", np.ascontiguousarray(V, dtype=np.float64), as64(idx), as64(off), as64(parts))


def test_core_shape_validates_without_the_python_layer(box_mesh):
    V, idx, off = box_mesh.vertices, box_mesh.face_indices, box_mesh.face_offsets
    bad = V.copy()
    bad[1, 1] = np.nan
    for args, match in [((np.zeros((0, 3)), idx, off), "no vertices"),
                        ((bad, idx, off), "NaN"),
                        ((V, idx, [0]), "no faces"),
                        ((V, idx + 1, off), "out of range"),
                        ((V, idx, off, [1, 2]), "2 part labels for 6 faces")]:
        with pytest.raises(shapeblend.InvalidInputError, match=match):
            core_shape(*args)


def test_core_shape_rejects_an_empty_label_array(box_mesh):
    with pytest.raises(shapeblend.InvalidInputError, match="0 part labels"):
        core_shape(box_mesh.vertices, box_mesh.face_indices, box_mesh.face_offsets, np.zeros(0))


CRASH_SCRIPT = """
import numpy as np
from shapeblend import _core
A = int(2**62 * 1.9)
V = np.eye(3)
try:
    _core.Shape("x", V, np.zeros(12, np.int64), np.array([0, A, -A, 12], np.int64), None).face_count
except ValueError:
    pass
"""


def test_core_make_shape_survives_offsets_whose_differences_overflow():
    import subprocess
    import sys
    result = subprocess.run([sys.executable, "-c", CRASH_SCRIPT], capture_output=True, timeout=60)
    assert result.returncode == 0, f"the interpreter died (return code {result.returncode})"
