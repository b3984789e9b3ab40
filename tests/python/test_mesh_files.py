"""shapeblend.read_mesh: OBJ groups as parts (own reader), OFF/PLY/STL through OpenMesh."""
from __future__ import annotations

import numpy as np
import pytest

import shapeblend
from shapeblend import samples

from oracles import polygons


def write(tmp_path, name: str, text: str):
    path = tmp_path / name
    path.write_text(text.lstrip("\n"))
    return path


def write_obj(path, mesh: samples.SampleMesh):
    """OBJ with one `g` group per part (1-based indices, n-gons)."""
    lines = [f"v {float(x)!r} {float(y)!r} {float(z)!r}" for x, y, z in mesh.vertices]  # numpy 2 reprs say np.float64(…)
    polys = mesh.polygons()
    for p, name in enumerate(mesh.part_names):
        lines.append(f"g {name}")
        lines += ["f " + " ".join(str(i + 1) for i in poly) for poly, label in zip(polys, mesh.parts) if label == p]
    path.write_text("\n".join(lines) + "\n")
    return path


SQUARE_AND_TRIANGLE = """
# two groups sharing nothing
mtllib scene.mtl
v 0 0 0
v 1 0 0
v 1 1 0
v 0 1 0
v 5 0 0
v 6 0 0
v 5 1 0
vt 0 0
vn 0 0 1
o Square
usemtl red
s off
f 1/1/1 2/1/1 3/1/1 4/1/1
g Triangle part
f -3//1 -2//1 -1//1
"""


def test_obj_groups_become_parts(tmp_path):
    shape = shapeblend.read_mesh(write(tmp_path, "two.obj", SQUARE_AND_TRIANGLE))
    assert (shape.vertex_count, shape.face_count, shape.part_count) == (7, 2, 2)
    np.testing.assert_array_equal(shape.face_offsets, [0, 4, 7])
    np.testing.assert_array_equal(shape.face_indices, [0, 1, 2, 3, 4, 5, 6])  # 1-based and negative indices
    np.testing.assert_array_equal(shape.parts, [0, 1])
    assert shape.part_names == {0: "Square", 1: "Triangle part"}
    np.testing.assert_array_equal(shape.vertices[4:], [[5, 0, 0], [6, 0, 0], [5, 1, 0]])
    assert shape.name == str(tmp_path / "two.obj")


def test_obj_groups_split_a_connected_mesh(tmp_path):
    text = "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 1 1 0\ng a\nf 1 2 3\ng b\nf 2 4 3\n"
    path = write(tmp_path, "split.obj", text)
    assert shapeblend.read_mesh(path).part_count == 2
    loose = shapeblend.read_mesh(path, parts="loose")
    assert loose.part_count == 1 and loose.part_names == {}


def test_obj_faces_before_any_group_form_a_default_part(tmp_path):
    text = "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 0 1\nf 1 2 3\ng top\nf 1 2 4\n"
    shape = shapeblend.read_mesh(write(tmp_path, "default.obj", text))
    assert shape.part_names == {0: "default", 1: "top"}
    np.testing.assert_array_equal(shape.parts, [0, 1])


def test_obj_empty_groups_keep_the_names_of_the_others_right(tmp_path):
    text = "v 0 0 0\nv 1 0 0\nv 0 1 0\no Scene\ng empty\ng wing\nf 1 2 3\n"
    shape = shapeblend.read_mesh(write(tmp_path, "empty.obj", text))
    assert shape.part_count == 1
    (label,) = shape.part_labels
    assert shape.part_names[int(label)] == "wing"


def test_obj_round_trip_of_the_table(tmp_path, table_mesh):
    shape = shapeblend.read_mesh(write_obj(tmp_path / "table.obj", table_mesh))
    np.testing.assert_array_equal(shape.vertices, table_mesh.vertices)  # repr() keeps every bit
    np.testing.assert_array_equal(shape.parts, table_mesh.parts)
    assert [list(p) for p in polygons(shape)] == [list(p) for p in table_mesh.polygons()]
    assert [shape.part_names[int(label)] for label in shape.part_labels] == list(table_mesh.part_names)


def test_obj_round_trip_of_ngon_caps(tmp_path):
    mesh = samples.cylinder(segments=7)
    shape = shapeblend.read_mesh(write_obj(tmp_path / "cylinder.OBJ", mesh))  # upper-case extension
    assert sorted(set(np.diff(shape.face_offsets))) == [4, 7]
    assert shape.face_count == mesh.num_faces


def test_files_morph_like_samples(tmp_path, table_mesh):
    source = shapeblend.read_mesh(write_obj(tmp_path / "a.obj", table_mesh))
    target = shapeblend.read_mesh(write_obj(tmp_path / "b.obj", samples.table(legs=3, height=0.9)))
    seq = shapeblend.morph(source, target)
    assert seq.keys.shape == (6, table_mesh.vertices.shape[0], 3)
    np.testing.assert_array_equal(seq.keys[0], table_mesh.vertices.astype(np.float32))
    assert seq.report["part_names"]["source"][0] == "top"


@pytest.mark.parametrize("text, match", [
    ("v 0 0 0\nv 1 0\nf 1 2 3\n", r":2: bad vertex line"),
    ("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 x 3\n", r":4: bad face corner 'x'"),
    ("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 4\n", r":4: face index 4 out of range"),
    ("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 0 1 2\n", r"face index 0 out of range"),
    ("v 0 0 0\nv 1 0 0\nv 0 1 0\nf -4 1 2\n", r"face index -4 out of range"),
    ("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2\n", r"face 0 has 2 vertices"),
    ("v 0 0 0\nv 1 0 0\nv 0 1 0\n", r"no faces"),
    ("# nothing\n", r"no vertices"),
])
def test_broken_obj_files_are_invalid_input(tmp_path, text, match):
    with pytest.raises(shapeblend.InvalidInputError, match=match):
        shapeblend.read_mesh(write(tmp_path, "broken.obj", text))


def test_missing_and_unreadable_files_are_invalid_input(tmp_path):
    with pytest.raises(shapeblend.InvalidInputError, match="no such file"):
        shapeblend.read_mesh(tmp_path / "missing.obj")
    with pytest.raises(shapeblend.InvalidInputError, match="unknown format or broken file"):
        shapeblend.read_mesh(write(tmp_path, "garbage.ply", "garbage"))


TETRAHEDRON_OFF = """
OFF
4 4 0
0 0 0
1 0 0
0 1 0
0 0 1
3 0 2 1
3 0 1 3
3 0 3 2
3 1 2 3
"""

TETRAHEDRON_PLY = """
ply
format ascii 1.0
element vertex 4
property float x
property float y
property float z
element face 4
property list uchar int vertex_indices
end_header
0 0 0
1 0 0
0 1 0
0 0 1
3 0 2 1
3 0 1 3
3 0 3 2
3 1 2 3
"""

TWO_TRIANGLES_STL = """
solid square
facet normal 0 0 1
 outer loop
  vertex 0 0 0
  vertex 1 0 0
  vertex 0 1 0
 endloop
endfacet
facet normal 0 0 1
 outer loop
  vertex 1 0 0
  vertex 1 1 0
  vertex 0 1 0
 endloop
endfacet
endsolid square
"""


@pytest.mark.parametrize("name, text", [("tet.off", TETRAHEDRON_OFF), ("tet.ply", TETRAHEDRON_PLY)])
def test_off_and_ply_read_as_one_part(tmp_path, name, text):
    shape = shapeblend.read_mesh(write(tmp_path, name, text))
    np.testing.assert_array_equal(shape.vertices, [[0, 0, 0], [1, 0, 0], [0, 1, 0], [0, 0, 1]])
    assert [sorted(p) for p in polygons(shape)] == [[0, 1, 2], [0, 1, 3], [0, 2, 3], [1, 2, 3]]
    assert shape.part_count == 1 and shape.part_names == {0: "mesh"}


def test_stl_vertices_are_welded(tmp_path):
    shape = shapeblend.read_mesh(write(tmp_path, "square.stl", TWO_TRIANGLES_STL))
    assert (shape.vertex_count, shape.face_count, shape.part_count) == (4, 2, 1)


BOOK_OFF = """
OFF
8 3 0
0 0 0
0 1 0
1 0 0
1 1 0
-1 0 0
-1 1 0
0 0 1
0 1 1
4 0 2 3 1
4 0 1 5 4
4 0 6 7 1
"""


def test_non_manifold_off_keeps_its_vertices_or_is_refused(tmp_path):
    path = write(tmp_path, "book.off", BOOK_OFF)
    try:
        shape = shapeblend.read_mesh(path, parts="loose")
    except shapeblend.InvalidInputError as error:
        assert "OBJ" in str(error)
        return
    assert shape.vertex_count == 8 and shape.part_count == 1


def test_off_with_a_comment_line_is_read(tmp_path):
    text = TETRAHEDRON_OFF.replace("OFF\n", "OFF\n# made by hand\n", 1)
    shape = shapeblend.read_mesh(write(tmp_path, "commented.off", text))
    assert (shape.vertex_count, shape.face_count) == (4, 4)
