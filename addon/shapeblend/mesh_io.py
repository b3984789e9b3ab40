"""Blender objects -> shapeblend.Shape: what the user picked, read as the user sees it.

A *model* is one mesh object, or several (a collection, or an object with its mesh
descendants). Geometry is read in world space from the evaluated mesh (modifiers and shape
keys applied) or from the base mesh, with numpy and ``foreach_get``; the user's objects are
never modified.
"""
from __future__ import annotations

from dataclasses import dataclass, field

import bmesh
import bpy
import numpy as np

from . import compat
from ._core import InvalidInputError
from .shape import Shape

#: Where the parts come from (the panel's "Parts" choice).
PART_SOURCES = (
    ('AUTO', "Auto", "Objects for a collection or hierarchy, loose parts for one object"),
    ('LOOSE', "Loose Parts", "Connected pieces of the mesh"),
    ('OBJECTS', "Objects", "Each object of a collection or hierarchy is a part"),
    ('MATERIALS', "Materials", "Faces with the same material slot form a part"),
    ('VERTEX_GROUPS', "Vertex Groups", "Each face joins the vertex group most of its vertices belong to"),
)


@dataclass
class Model:
    """What the user picked: `objects` are mesh objects (the picked one first)."""
    name: str
    objects: list
    is_group: bool  # a collection or a hierarchy: parts default to objects, the result has no transform


@dataclass
class ReadModel:
    """A model read into the engine's input plus the data the result object is built from."""
    model: Model
    shape: Shape
    mesh: bpy.types.Mesh  # a new mesh (local coordinates of `matrix_world`); remove it when unused
    matrix_world: np.ndarray  # (4, 4) local -> world of the result object
    part_names: dict = field(default_factory=dict)  # label -> name
    corners: tuple | None = None  # polygons_of(mesh), once read (the writers use it again)

    def polygons(self):
        """polygons_of(self.mesh): flat corner vertices and (F+1,) offsets, read once."""
        if self.corners is None:
            self.corners = polygons_of(self.mesh)
        return self.corners


# ---- picking --------------------------------------------------------------------------

def _mesh_descendants(ob) -> list:
    return [child for child in ob.children_recursive if child.type == 'MESH']


def _ancestors(ob) -> list:
    parents = []
    while ob.parent is not None:
        ob = ob.parent
        parents.append(ob)
    return parents


def find_model(name: str, role: str) -> Model:
    """The object or collection called `name` (an object wins when both exist)."""
    ob = bpy.data.objects.get(name)
    if ob is not None:
        return model_of_object(ob, role)
    collection = bpy.data.collections.get(name)
    if collection is not None:
        objects = [o for o in collection.all_objects if o.type == 'MESH']
        if not objects:
            raise InvalidInputError(f"{role} collection '{name}' holds no mesh objects")
        return Model(name, objects, True)
    raise InvalidInputError(f"there is no object or collection named '{name}' (given as {role})")


def model_of_object(ob, role: str) -> Model:
    descendants = _mesh_descendants(ob)
    if ob.type == 'MESH':
        return Model(ob.name, [ob] + descendants, bool(descendants))
    if descendants:  # an empty (or any non-mesh parent) with mesh children
        return Model(ob.name, descendants, True)
    hint = " (Curve and Text objects morph with the method Contour)" if ob.type in {'CURVE', 'FONT'} else ""
    raise InvalidInputError(f"{role} '{ob.name}' is a {ob.type.lower()} object, not a mesh; "
                            f"pick a mesh object, a parent of meshes or a collection{hint}")


def pick_models(context, source: str = "", target: str = "") -> tuple[Model, Model]:
    """Models by name; without names the active object is the source and the other selected
    object the target."""
    selected = [ob for ob in (context.selected_objects or [])]
    active = context.active_object
    if not source:
        if active is None:
            raise InvalidInputError("nothing is selected: select the source (active) and the target object, "
                                    "or give their names")
        source_model = model_of_object(active, "source")
    else:
        source_model = find_model(source, "source")
    if not target:
        taken = set(source_model.objects) | ({active} if not source else set())
        others = [ob for ob in selected if ob not in taken]
        # a selected hierarchy is one model: leave out what has a selected ancestor
        others = [ob for ob in others if not any(parent in others for parent in _ancestors(ob))]
        if len(others) != 1:
            raise InvalidInputError(f"select exactly one target object besides the active source "
                                    f"'{source_model.name}' (found {len(others)}), or give the target's name")
        target_model = model_of_object(others[0], "target")
    else:
        target_model = find_model(target, "target")
    if set(source_model.objects) & set(target_model.objects):
        raise InvalidInputError(f"source '{source_model.name}' and target '{target_model.name}' share objects; "
                                "pick two different models")
    return source_model, target_model


# ---- reading --------------------------------------------------------------------------

def _matrix(m) -> np.ndarray:
    return np.array(m, dtype=np.float64).reshape(4, 4)


def transformed(points: np.ndarray, matrix: np.ndarray, dtype=np.float32) -> np.ndarray:
    """(..., 3) points with the 4x4 `matrix` applied (x -> R x + t), in `dtype`, one coordinate at a time:
    numpy's (N, 3) @ (3, 3) goes through BLAS, whose threads cost more than they give for 3x3 products
    (13x slower for six 2.5 M-vertex keys on a busy 2-core machine)."""
    R = np.asarray(matrix, dtype=np.float64)[:3, :3].astype(dtype)
    t = np.asarray(matrix, dtype=np.float64)[:3, 3].astype(dtype)
    out = np.empty(points.shape, dtype=dtype)
    column = np.empty(points.shape[:-1], dtype=dtype)
    for i in range(3):
        np.multiply(points[..., 0], R[i, 0], out=column, casting="unsafe")
        for j in (1, 2):
            np.multiply(points[..., j], R[i, j], out=out[..., i], casting="unsafe")
            np.add(column, out[..., i], out=column)
        np.add(column, t[i], out=out[..., i])
    return out


def _new_mesh(ob, depsgraph, evaluated: bool):
    """A new mesh of `ob` in its local coordinates (evaluated: modifiers and shape keys applied)."""
    if not evaluated:
        return bpy.data.meshes.new_from_object(ob, preserve_all_data_layers=True)
    ob_eval = ob.evaluated_get(depsgraph)
    if not ob_eval.is_evaluated and (ob.modifiers or ob.data.shape_keys):
        raise InvalidInputError(
            f"'{ob.name}' is disabled in viewports or in an excluded collection, so Blender does not evaluate "
            "its modifiers and shape keys; enable it, or turn off Use Modifiers to morph its base mesh")
    return bpy.data.meshes.new_from_object(ob_eval, preserve_all_data_layers=True, depsgraph=depsgraph)


def polygon_arrays(mesh):
    """(V, 3) float64 positions, flat int64 polygon indices and (F+1,) offsets of `mesh`."""
    return (compat.positions(mesh).astype(np.float64), *polygons_of(mesh))


def polygons_of(mesh):
    """Flat int64 polygon indices and (F+1,) offsets of `mesh` (no positions), in corner order."""
    offsets = np.empty(len(mesh.polygons) + 1, dtype=np.int32)
    mesh.polygons.foreach_get("loop_start", offsets[:-1])
    offsets[-1] = len(mesh.loops)
    if np.all(np.diff(offsets) >= 3):  # faces store their corners one after the other (4.0+: always)
        return compat.corner_vertices(mesh).astype(np.int64), offsets.astype(np.int64)
    sizes = np.empty(len(mesh.polygons), dtype=np.int32)  # (3.x meshes may order their corners otherwise)
    mesh.polygons.foreach_get("loop_total", sizes)
    indices = np.empty(int(sizes.sum()), dtype=np.int32)
    mesh.polygons.foreach_get("vertices", indices)
    offsets = np.zeros(len(sizes) + 1, dtype=np.int64)
    np.cumsum(sizes, out=offsets[1:])
    return indices.astype(np.int64), offsets


def reversed_polygons(indices, offsets):
    """Each polygon's indices in reverse order (the winding a mirroring transform needs)."""
    return indices[reversed_corners(offsets)]


def reversed_corners(offsets) -> np.ndarray:
    """(sum of sizes,) the corner order that reverses every polygon: corner k of the reversed polygon
    is corner reversed_corners(offsets)[k] of the original."""
    sizes = np.diff(offsets)
    starts = np.repeat(offsets[:-1], sizes)
    ends = np.repeat(offsets[1:], sizes)
    return ends - 1 - (np.arange(int(offsets[-1])) - starts)


def _material_labels(mesh, ob):
    labels = compat.face_ints(mesh, "material_index")
    names = {i: (slot.material.name if slot.material else f"slot {i}") for i, slot in enumerate(ob.material_slots)}
    return labels.astype(np.int64), names


def _vertex_group_labels(mesh, ob, indices, offsets, group_ids: dict):
    """Each face's part: the vertex group (by name) most of its vertices belong to most strongly;
    faces of ungrouped vertices get label -1 ("no group")."""
    best = np.full(len(mesh.vertices), -1, dtype=np.int64)
    for v in mesh.vertices:
        if v.groups:
            g = max(v.groups, key=lambda item: item.weight)
            name = ob.vertex_groups[g.group].name
            best[v.index] = group_ids.setdefault(name, len(group_ids))
    per_corner = best[indices]
    labels = np.full(len(offsets) - 1, -1, dtype=np.int64)
    for f in range(len(offsets) - 1):  # majority vote (ties: the smaller label)
        values = per_corner[offsets[f]:offsets[f + 1]]
        values = values[values >= 0]
        if len(values):
            counts = np.bincount(values)
            labels[f] = int(np.argmax(counts))
    return labels


def read_model(context, model: Model, part_source: str = 'AUTO', evaluated: bool = True) -> ReadModel:
    """Reads `model` into a Shape in world coordinates and a new mesh for the result object.

    One object: the mesh stays in the object's local frame (the result takes its transform).
    Several objects: their meshes are joined in world space (the result has no transform);
    UV maps merge by name, material slots are concatenated.
    """
    if part_source not in {item[0] for item in PART_SOURCES}:
        raise InvalidInputError(f"unknown part source {part_source!r}")
    if part_source == 'AUTO':
        part_source = 'OBJECTS' if model.is_group else 'LOOSE'
    if part_source == 'OBJECTS' and not model.is_group:
        part_source = 'LOOSE'  # a single object is one "object part" per loose piece
    for ob in model.objects:
        if ob.mode == 'EDIT':  # edits live in the edit-mesh until synced: read what the user sees
            ob.update_from_editmode()
    depsgraph = context.evaluated_depsgraph_get()
    meshes = []
    try:
        for ob in model.objects:
            meshes.append(_new_mesh(ob, depsgraph, evaluated))
        return _read(model, meshes, part_source)
    except Exception:
        for mesh in meshes:
            if mesh.users == 0:
                bpy.data.meshes.remove(mesh)
        raise


def _read(model: Model, meshes: list, part_source: str) -> ReadModel:
    vertices, indices, sizes, labels, names = [], [], [], [], {}
    group_ids: dict = {}
    material_base = start = 0
    for number, (ob, mesh) in enumerate(zip(model.objects, meshes)):
        if len(mesh.vertices) == 0:
            raise InvalidInputError(f"'{ob.name}' has an empty mesh; delete it or pick another model")
        if len(mesh.polygons) == 0:
            raise InvalidInputError(f"'{ob.name}' has no faces ({len(mesh.vertices)} vertices, "
                                    f"{len(mesh.edges)} edges); morphing needs polygons")
        co, idx, off = polygon_arrays(mesh)
        read_corners = (idx, off)
        m = _matrix(ob.matrix_world)
        if np.linalg.det(m[:3, :3]) < 0:  # mirrored: keep the polygons facing outwards in world space
            idx = reversed_polygons(idx, off)
        if part_source == 'OBJECTS':
            labels.append(np.full(len(off) - 1, number, dtype=np.int64))
            names[number] = ob.name
        elif part_source == 'MATERIALS':
            material, slot_names = _material_labels(mesh, ob)
            labels.append(material + material_base)
            names.update({material_base + i: n for i, n in slot_names.items()})
            material_base += max(1, len(ob.material_slots))
        elif part_source == 'VERTEX_GROUPS':
            labels.append(_vertex_group_labels(mesh, ob, idx, off, group_ids))
        with np.errstate(invalid="ignore", over="ignore"):  # NaN/inf: the engine names the first bad vertex
            vertices.append(co if np.array_equal(m, np.eye(4)) else transformed(co, m, np.float64))
        indices.append(idx + start if start else idx)
        sizes.append(np.diff(off))
        start += len(co)
    if part_source == 'VERTEX_GROUPS':
        names = {i: n for n, i in group_ids.items()}
        names[-1] = "(no group)"
    if len(meshes) == 1:  # (no copies to join)
        vertices, indices, offsets, labels = vertices[0], indices[0], read_corners[1], labels[0] if labels else None
    else:
        offsets = np.zeros(sum(len(s) for s in sizes) + 1, dtype=np.int64)
        np.cumsum(np.concatenate(sizes), out=offsets[1:])
        vertices, indices = np.concatenate(vertices), np.concatenate(indices)
        labels = np.concatenate(labels) if labels else None
    shape = Shape.from_polygons(vertices, indices, offsets, labels, name=model.name, part_names=names)
    if len(meshes) == 1:
        return ReadModel(model, shape, meshes[0], _matrix(model.objects[0].matrix_world), names, read_corners)
    return ReadModel(model, shape, _joined(model, meshes), np.eye(4), names)


def _joined(model: Model, meshes: list):
    """One mesh of all `meshes` in world space (bmesh appends them in order, so vertex order
    matches the Shape's); material slots concatenated; the inputs are removed."""
    bm = bmesh.new()
    material_index, materials = [], []
    for ob, mesh in zip(model.objects, meshes):
        m = ob.matrix_world
        mesh.transform(m)
        if m.determinant() < 0:
            mesh.flip_normals()
        material_index.append(compat.face_ints(mesh, "material_index") + len(materials))
        materials.extend(mesh.materials[:] or [None])
        bm.from_mesh(mesh)
    joined = bpy.data.meshes.new(model.name)
    bm.to_mesh(joined)
    bm.free()
    for material in materials:
        joined.materials.append(material)
    compat.set_face_ints(joined, "material_index", np.concatenate(material_index))
    for mesh in meshes:
        bpy.data.meshes.remove(mesh)
    return joined


def part_labels_named(read: ReadModel, names: str) -> list[int] | None:
    """Labels of the parts named in `names` (separated by ';'); None when `names` is empty."""
    wanted = [n.strip() for n in names.split(";") if n.strip()]
    if not wanted:
        return None
    by_name = {name: label for label, name in read.part_names.items()}
    missing = [n for n in wanted if n not in by_name]
    if missing:
        known = ", ".join(sorted(by_name)) or "none (the parts are loose pieces without names)"
        raise InvalidInputError(f"no part named {', '.join(missing)} in '{read.model.name}'; its parts: {known}")
    return [by_name[n] for n in wanted]


def part_pairs_named(source: ReadModel, target: ReadModel, text: str) -> list | None:
    """The explicit part pairs of `text` ("a, b = c; d = e": per pair source parts '=' target parts, names or
    labels separated by ',', pairs by ';') as [([source labels], [target labels])]; None when `text` is empty."""
    rows = [row.strip() for row in text.split(";") if row.strip()]
    if not rows:
        return None
    pairs, missing = [], []
    for row in rows:
        if row.count("=") != 1:
            raise InvalidInputError(f"part pair '{row}' must be source parts '=' target parts, e.g. 'body = fuselage, "
                                    f"wing'")
        sides = []
        for read, names in zip((source, target), row.split("=")):
            by_name = {name: label for label, name in read.part_names.items()}
            labels = []
            for name in (n.strip() for n in names.split(",") if n.strip()):
                if name in by_name:
                    labels.append(by_name[name])
                elif name.lstrip("-").isdigit() and int(name) in {int(label) for label in read.shape.part_labels}:
                    labels.append(int(name))
                else:
                    missing.append(f"'{name}' in '{read.model.name}'")
            sides.append(labels)
        pairs.append(tuple(sides))
    if missing:
        raise InvalidInputError(f"part pairs name parts the models do not have: {', '.join(missing)} (names of the "
                                f"parts, e.g. their object names, or labels)")
    return pairs


def new_mesh(name: str, vertices, face_indices, face_offsets, validate: bool = True, edges=None):
    """A new Blender mesh from (V, 3) positions and polygons as flat indices + (F+1,) offsets.
    validate: let Blender repair invalid polygons (off: the polygons are kept as given, for
    topologies that must stay index for index what the engine wrote). edges: None (Blender finds
    them: the slowest step for large meshes), or (E, 2) vertex pairs and (corners,) the edge of each
    corner (Blender 3.6+: generic attributes), known to be the mesh's edges."""
    vertices = np.ascontiguousarray(vertices, dtype=np.float32).reshape(-1, 3)
    face_indices = np.ascontiguousarray(face_indices, dtype=np.int32)
    face_offsets = np.asarray(face_offsets, dtype=np.int64)
    mesh = bpy.data.meshes.new(name)
    mesh.vertices.add(len(vertices))
    compat.set_positions(mesh, vertices)
    mesh.loops.add(len(face_indices))
    compat.set_corner_vertices(mesh, face_indices)
    mesh.polygons.add(len(face_offsets) - 1)
    mesh.polygons.foreach_set("loop_start", face_offsets[:-1].astype(np.int32))
    if bpy.app.version < (3, 6, 0):  # loop_total became read-only (derived from loop_start) in 3.6
        mesh.polygons.foreach_set("loop_total", np.diff(face_offsets).astype(np.int32))
    if edges is not None:
        pairs, corner_edges = edges
        mesh.edges.add(len(pairs))
        compat.set_edges(mesh, pairs, corner_edges)
    mesh.update(calc_edges=edges is None)
    if validate:
        mesh.validate()
    return mesh
