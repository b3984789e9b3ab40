"""ShapeAnalysis -> what an animator can check in the viewport, built next to (never on) the model.

For a model `<name>` the collection `<name>_analysis` (one click hides it) holds, in world space:

* `<name>_analysis`: a copy of the model's mesh, faces coloured by part: the float corner colour
  attribute ``shapeblend_part_colour`` (shown by the material "Shapeblend Parts" in Cycles/Eevee and
  by the Solid view's "Attribute" colour) and the face attribute ``shapeblend_part`` (part index);
  highlighting a hierarchy node dims the faces of the other parts and selects the node's faces;
* `<name>_contacts`: a vertex-only mesh of the contact points (attributes ``part_a``, ``part_b``),
  drawn in front of the model through a small marker `<name>_contact_marker` instanced on its
  vertices;
* `<name>_symmetry` (unless the symmetry is "none"): a square plane in the mirror plane (local +Z is
  the plane's normal), an arrow along the translation, or a rod along the rotation axis.

Every object and the collection carry the custom property ``shapeblend_analysis`` = {model, role};
analysing the model again replaces them.
"""
from __future__ import annotations

import colorsys
from dataclasses import dataclass

import bpy
import numpy as np
from mathutils import Matrix

from . import compat

MARKER = "shapeblend_analysis"
COLOUR_ATTRIBUTE = "shapeblend_part_colour"
PART_ATTRIBUTE = "shapeblend_part"
PARTS_MATERIAL = "Shapeblend Parts"
CONTACTS_MATERIAL = "Shapeblend Contacts"
SYMMETRY_MATERIAL = "Shapeblend Symmetry"
DIMMED = np.array([0.03, 0.03, 0.03, 1.0])  # faces outside the highlighted node (linear RGB)


@dataclass
class Preview:
    collection: bpy.types.Collection
    preview: bpy.types.Object
    contacts: bpy.types.Object
    marker: bpy.types.Object | None
    symmetry: bpy.types.Object | None

    @property
    def objects(self) -> list:
        return [ob for ob in (self.preview, self.contacts, self.marker, self.symmetry) if ob is not None]


def part_colours(count: int) -> np.ndarray:
    """(count, 4) linear RGBA: hues spread by the golden angle, so neighbouring indices differ."""
    colours = np.empty((max(count, 0), 4))
    for i in range(count):
        hue = (0.02 + 0.618033988749895 * i) % 1.0
        saturation = 0.75 if (i // 7) % 2 == 0 else 0.5
        rgb = colorsys.hsv_to_rgb(hue, saturation, 0.95)
        colours[i, :3] = np.power(rgb, 2.2)  # sRGB-ish -> linear
        colours[i, 3] = 1.0
    return colours


# ---- building ---------------------------------------------------------------------------

def build(context, analysis, read, name: str, *, info: dict | None = None, colour: bool = True) -> Preview:
    """Creates the preview objects of `analysis` for the model `name` from `read` (a
    mesh_io.ReadModel whose mesh becomes the preview's); the model's previous previews are removed
    first. colour: write the part colours now (False: the caller highlights a node next). If
    building fails, everything created here (and read.mesh) is removed again."""
    remove(name)
    created = []
    mesh = read.mesh
    try:
        collection = bpy.data.collections.new(f"{name}_analysis")
        created.append(collection)
        context.scene.collection.children.link(collection)
        collection[MARKER] = {"model": name, "role": "collection"}
        preview = _preview_object(mesh, read.matrix_world, analysis, f"{name}_analysis", collection, created, colour)
        preview[MARKER] = {"model": name, "role": "preview", **(info or {})}
        centre, size = _bounds(read.shape.vertices)
        contacts, marker = _contacts_objects(analysis, name, collection, created)
        symmetry = _symmetry_object(analysis.symmetry, analysis, centre, size, name, collection, created)
        for ob, role in ((contacts, "contacts"), (marker, "contact marker"), (symmetry, "symmetry")):
            if ob is not None:
                ob[MARKER] = {"model": name, "role": role}
        if symmetry is not None:
            symmetry[MARKER]["kind"] = analysis.symmetry["kind"]
    except BaseException:
        for data in reversed(created):
            _remove_id(data)
        _remove_id(mesh)  # the preview's mesh (already gone if its object took it along)
        raise
    return Preview(collection, preview, contacts, marker, symmetry)


def _link(name, data, collection, created):
    ob = bpy.data.objects.new(name, data)
    created.append(ob)
    collection.objects.link(ob)
    return ob


def _preview_object(mesh, matrix_world, analysis, name, collection, created, colour):
    face_parts = np.asarray(analysis.face_parts, dtype=np.int64)
    if len(mesh.polygons) != len(face_parts):
        raise RuntimeError(f"the preview mesh has {len(mesh.polygons)} faces but the analysis {len(face_parts)}")
    mesh.name = name
    matrix = Matrix(np.asarray(matrix_world, dtype=np.float64).tolist())
    if not np.allclose(np.asarray(matrix_world), np.eye(4)):
        mesh.transform(matrix)  # world space: the preview, contacts and symmetry share one frame
        if matrix.determinant() < 0:
            mesh.flip_normals()
    mesh.materials.clear()
    mesh.materials.append(_parts_material())
    compat.set_face_ints(mesh, "material_index", np.zeros(len(mesh.polygons), dtype=np.int32))
    for attribute in (PART_ATTRIBUTE, COLOUR_ATTRIBUTE):
        if attribute in mesh.attributes:
            mesh.attributes.remove(mesh.attributes[attribute])
    parts = mesh.attributes.new(PART_ATTRIBUTE, 'INT', 'FACE')
    parts.data.foreach_set("value", face_parts.astype(np.int32))
    # float colours: foreach_set copies them as they are (byte colours convert each value: 12x slower)
    attribute = mesh.color_attributes.new(COLOUR_ATTRIBUTE, 'FLOAT_COLOR', 'CORNER')
    compat.make_colour_attribute_active(mesh, attribute)
    ob = _link(name, mesh, collection, created)
    if colour:
        _write_colours(mesh, face_parts, None)
    return ob


def _bounds(vertices):
    """Centre and diagonal of the model's world-space vertices."""
    low, high = vertices.min(axis=0), vertices.max(axis=0)
    return (low + high) / 2, float(np.linalg.norm(high - low)) or 1.0


def _contacts_objects(analysis, name, collection, created):
    samples = analysis.samples
    points, part_a, part_b = [], [], []
    for a, b, indices in analysis.contacts:
        indices = np.asarray(indices, dtype=np.int64)
        points.append(np.asarray(samples[a])[indices])
        part_a.append(np.full(len(indices), a, dtype=np.int32))
        part_b.append(np.full(len(indices), b, dtype=np.int32))
    points = np.concatenate(points) if points else np.zeros((0, 3))
    mesh = bpy.data.meshes.new(f"{name}_contacts")
    created.append(mesh)
    mesh.vertices.add(len(points))
    mesh.vertices.foreach_set("co", points.astype(np.float32).ravel())
    for attribute, values in (("part_a", part_a), ("part_b", part_b)):
        data = mesh.attributes.new(attribute, 'INT', 'POINT')
        if len(points):
            data.data.foreach_set("value", np.concatenate(values))
    mesh.update()
    ob = _link(f"{name}_contacts", mesh, collection, created)
    ob.show_in_front = True  # contacts lie where parts meet, mostly hidden inside the model
    if not len(points):
        return ob, None
    radius = 0.004 * float(analysis.diagonal)  # small: hundreds of contacts on an aircraft
    marker_mesh = bpy.data.meshes.new(f"{name}_contact_marker")
    created.append(marker_mesh)
    vertices, faces = _octahedron(radius)
    marker_mesh.from_pydata(vertices, [], faces)
    marker_mesh.materials.append(_flat_material(CONTACTS_MATERIAL, (1.0, 0.05, 0.02, 1.0), emission=True))
    marker_mesh.update()
    marker = _link(f"{name}_contact_marker", marker_mesh, collection, created)
    marker.parent = ob
    marker.show_in_front = True
    marker.hide_select = True
    ob.instance_type = 'VERTS'  # the marker is drawn and rendered at every contact point
    return ob, marker


def _symmetry_object(symmetry, analysis, centre, size, name, collection, created):
    kind = symmetry["kind"]
    if kind == "none":
        return None
    if kind == "reflection":
        normal = _unit(symmetry["normal"])
        point = np.asarray(symmetry["point"], dtype=np.float64)
        origin = centre - np.dot(centre - point, normal) * normal  # the model's centre, onto the plane
        half = 0.6 * size
        vertices, faces = [(-half, -half, 0), (half, -half, 0), (half, half, 0), (-half, half, 0)], [(0, 1, 2, 3)]
        direction = normal
    elif kind == "translation":
        offset = np.asarray(symmetry["offset"], dtype=np.float64)
        length = float(np.linalg.norm(offset)) or 1e-3 * size
        partners = symmetry["partner"]
        frames = analysis.frames
        first = next((p for p, q in enumerate(partners) if q >= 0 and q != p), None)
        origin = np.asarray(frames[first]["centre"]) if first is not None else centre
        radius = 0.01 * size
        vertices, faces = _revolved([(0, 0), (radius, 0), (radius, length - 4 * radius),
                                     (2.5 * radius, length - 4 * radius), (0, length)])
        direction = offset / length if np.linalg.norm(offset) > 0 else np.array([0.0, 0.0, 1.0])
    else:  # rotation about centre + t axis
        axis = _unit(symmetry["axis"])
        rotation_centre = np.asarray(symmetry["centre"], dtype=np.float64)
        origin = rotation_centre + np.dot(centre - rotation_centre, axis) * axis  # level with the model
        radius, half = 0.008 * size, 0.6 * size
        vertices, faces = _revolved([(0, -half), (radius, -half), (radius, half), (0, half)])
        direction = axis
    mesh = bpy.data.meshes.new(f"{name}_symmetry")
    created.append(mesh)
    mesh.from_pydata([tuple(map(float, v)) for v in vertices], [], faces)
    mesh.materials.append(_flat_material(SYMMETRY_MATERIAL, (0.1, 0.45, 1.0, 0.35)))
    mesh.update()
    ob = _link(f"{name}_symmetry", mesh, collection, created)
    ob.matrix_world = Matrix(_frame(direction, origin).tolist())
    ob.show_wire = True
    ob.show_transparent = True
    ob["angle"] = float(symmetry["angle"])
    ob["support"] = float(symmetry["support"])
    return ob


def _unit(v) -> np.ndarray:
    v = np.asarray(v, dtype=np.float64)
    n = float(np.linalg.norm(v))
    return v / n if n > 0 else np.array([0.0, 0.0, 1.0])


def _frame(z, origin) -> np.ndarray:
    """A 4×4 rigid matrix whose local +Z is `z` and whose origin is `origin`."""
    z = _unit(z)
    helper = np.array([1.0, 0.0, 0.0]) if abs(z[0]) < 0.9 else np.array([0.0, 1.0, 0.0])
    x = _unit(np.cross(helper, z))
    y = np.cross(z, x)
    m = np.eye(4)
    m[:3, 0], m[:3, 1], m[:3, 2], m[:3, 3] = x, y, z, origin
    return m


def _octahedron(r):
    vertices = [(r, 0, 0), (-r, 0, 0), (0, r, 0), (0, -r, 0), (0, 0, r), (0, 0, -r)]
    faces = [(0, 2, 4), (2, 1, 4), (1, 3, 4), (3, 0, 4), (2, 0, 5), (1, 2, 5), (3, 1, 5), (0, 3, 5)]
    return vertices, faces


def _revolved(profile, segments: int = 16):
    """A closed surface of revolution about local Z: `profile` is (radius, z) from bottom to top,
    radius 0 for a pole. Faces point outwards."""
    angles = 2 * np.pi * np.arange(segments) / segments
    vertices, rings = [], []
    for radius, z in profile:
        if radius == 0:
            rings.append([len(vertices)])
            vertices.append((0.0, 0.0, float(z)))
        else:
            rings.append(list(range(len(vertices), len(vertices) + segments)))
            vertices.extend((float(radius * np.cos(a)), float(radius * np.sin(a)), float(z)) for a in angles)
    faces = []
    for low, high in zip(rings, rings[1:]):
        for k in range(segments):
            k1 = (k + 1) % segments
            if len(low) == 1 and len(high) > 1:
                faces.append((low[0], high[k1], high[k]))
            elif len(high) == 1 and len(low) > 1:
                faces.append((low[k], low[k1], high[0]))
            elif len(low) > 1:
                faces.append((low[k], low[k1], high[k1], high[k]))
    return vertices, faces


# ---- materials --------------------------------------------------------------------------

def _parts_material():
    """One shared material showing the colour attribute (Cycles, Eevee and Material Preview)."""
    material = bpy.data.materials.get(PARTS_MATERIAL)
    if material is not None and material.node_tree and material.node_tree.nodes.get("Part Colour"):
        return material
    material = material or bpy.data.materials.new(PARTS_MATERIAL)
    tree = compat.node_tree(material)
    nodes, links = tree.nodes, tree.links
    nodes.clear()
    attribute = nodes.new("ShaderNodeAttribute")
    attribute.name = "Part Colour"
    attribute.attribute_type = 'GEOMETRY'
    attribute.attribute_name = COLOUR_ATTRIBUTE
    attribute.location = (-400, 0)
    shader = nodes.new("ShaderNodeBsdfPrincipled")
    shader.inputs["Roughness"].default_value = 0.6
    output = nodes.new("ShaderNodeOutputMaterial")
    output.location = (300, 0)
    links.new(attribute.outputs["Color"], shader.inputs["Base Color"])
    links.new(shader.outputs[0], output.inputs["Surface"])
    material.diffuse_color = (0.8, 0.8, 0.8, 1.0)
    return material


def _flat_material(name, rgba, emission: bool = False):
    """A plain (optionally glowing, optionally translucent) material, shared by name."""
    material = bpy.data.materials.get(name)
    if material is not None:
        return material
    material = bpy.data.materials.new(name)
    material.diffuse_color = rgba  # Solid view
    tree = compat.node_tree(material)
    nodes, links = tree.nodes, tree.links
    nodes.clear()
    output = nodes.new("ShaderNodeOutputMaterial")
    if emission:
        shader = nodes.new("ShaderNodeEmission")
        shader.inputs["Color"].default_value = rgba
        shader.inputs["Strength"].default_value = 2.0
    else:
        shader = nodes.new("ShaderNodeBsdfPrincipled")
        shader.inputs["Base Color"].default_value = rgba
        shader.inputs["Alpha"].default_value = rgba[3]
        compat.make_material_translucent(material)
    links.new(shader.outputs[0], output.inputs["Surface"])
    return material


# ---- highlighting -------------------------------------------------------------------------

def face_parts_of(mesh) -> np.ndarray:
    values = np.empty(len(mesh.polygons), dtype=np.int32)
    mesh.attributes[PART_ATTRIBUTE].data.foreach_get("value", values)
    return values


def _write_colours(mesh, face_parts, highlighted):
    """Writes the part colours (per part, then gathered per corner: no per-face float arrays)."""
    count = int(face_parts.max()) + 1 if len(face_parts) else 0
    palette = part_colours(count).astype(np.float32)
    if highlighted is not None:
        in_node = np.zeros(count, dtype=bool)
        chosen = np.asarray([p for p in highlighted if 0 <= p < count], dtype=np.int64)
        in_node[chosen] = True
        palette[~in_node] = DIMMED
        compat.set_face_selection(mesh, in_node[face_parts])
    offsets = np.empty(len(mesh.polygons) + 1, dtype=np.int32)
    mesh.polygons.foreach_get("loop_start", offsets[:-1])
    offsets[-1] = len(mesh.loops)
    corners = palette[np.repeat(face_parts, np.diff(offsets))]
    mesh.color_attributes[COLOUR_ATTRIBUTE].data.foreach_set("color", corners.ravel())
    mesh.update()


def highlight(ob, parts=None):
    """Colours the preview `ob`: every part in its colour (`parts` None), or only `parts` with the
    others dimmed (and only their faces selected)."""
    mesh = ob.data
    if mesh is None or PART_ATTRIBUTE not in mesh.attributes or COLOUR_ATTRIBUTE not in mesh.color_attributes:
        return
    if ob.mode == 'EDIT':
        return  # the edit-mesh would overwrite the change; the colours follow on the next analysis
    _write_colours(mesh, face_parts_of(mesh), None if parts is None else set(parts))


def highlight_node(item):
    """Highlights the active node of a props.ShapeblendAnalysedModel in its preview (the root
    node holds every part: all colours, every face selected)."""
    ob = item.preview
    if ob is None or not (0 <= item.active_node < len(item.nodes)):
        return
    highlight(ob, item.nodes[item.active_node].part_indices())


# ---- removing -----------------------------------------------------------------------------

def remove(name: str) -> int:
    """Removes the previews of the model `name` (the collection, its marked objects and their
    meshes); returns how many objects were removed."""
    removed = 0
    for collection in list(bpy.data.collections):
        info = collection.get(MARKER)
        if not info or info.get("model") != name:
            continue
        for ob in list(collection.all_objects):
            marker = ob.get(MARKER)
            if marker and marker.get("model") == name:
                _remove_id(ob)
                removed += 1
        if not collection.objects and not collection.children:
            bpy.data.collections.remove(collection)
    return removed


def _remove_id(data):
    try:
        if isinstance(data, bpy.types.Object):
            owned = data.data
            bpy.data.objects.remove(data)
            if isinstance(owned, bpy.types.Mesh) and owned.users == 0:
                bpy.data.meshes.remove(owned)
        elif isinstance(data, bpy.types.Mesh):
            bpy.data.meshes.remove(data)
        elif isinstance(data, bpy.types.Collection):
            bpy.data.collections.remove(data)
    except ReferenceError:  # already removed with its owner
        pass
