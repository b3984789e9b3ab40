"""The few places where Blender 3.4 and 4.x/5.x differ (see NOTES.md); everything else is
written once for all of them."""
from __future__ import annotations

import bpy
import numpy as np

VERSION = bpy.app.version


def add_shape_key(ob, name: str):
    """A new key holding the mesh's current vertex positions, value 0 on every version
    (`from_mix` defaults to True and 5.0 gives new keys value 1)."""
    key_block = ob.shape_key_add(name=name, from_mix=False)
    key_block.value = 0.0
    return key_block


def node_tree(idblock):
    """The shader node tree of a material or world: `use_nodes` switched on up to 4.x; from 5.0
    every material and world has its tree (`use_nodes` is deprecated there)."""
    if VERSION < (5, 0, 0):
        idblock.use_nodes = True
    return idblock.node_tree


def action_fcurves(action):
    """F-curves of an action: `Action.fcurves` up to 4.x, the layered channel bags from 5.0."""
    if hasattr(action, "fcurves"):
        return list(action.fcurves)
    curves = []
    for layer in action.layers:
        for strip in layer.strips:
            for bag in strip.channelbags:
                curves.extend(bag.fcurves)
    return curves


def make_colour_attribute_active(mesh, attribute):
    """Makes `attribute` the colour the Solid view ("Attribute") and the renderers show:
    `active_color` and `render_color_index` exist from 3.2, the *_name forms only later."""
    colours = mesh.color_attributes
    colours.active_color = attribute
    index = list(colours).index(attribute) if attribute in list(colours) else -1
    if hasattr(colours, "render_color_index") and index >= 0:
        colours.render_color_index = index
    if hasattr(colours, "default_color_name"):  # 4.0+
        colours.default_color_name = attribute.name


def make_material_translucent(material):
    """Alpha blending in Eevee: `blend_method` up to 4.1, `surface_render_method` from 4.2 (Cycles
    blends by the shader's alpha in every version)."""
    if hasattr(material, "surface_render_method"):
        material.surface_render_method = 'BLENDED'
    else:
        material.blend_method = 'BLEND'
        if hasattr(material, "shadow_method"):
            material.shadow_method = 'NONE'


def write_key_positions(key_block, positions):
    """Writes (N, 3) float32 positions into a shape key: `ShapeKey.points` (the fast path, 4.1+) or the
    generic `ShapeKey.data` (3.x)."""
    flat = positions.reshape(-1)
    if hasattr(key_block, "points"):
        key_block.points.foreach_set("co", flat)
    else:
        key_block.data.foreach_set("co", flat)


def poll_message(cls, message: str):
    """The reason a poll() failed, shown on the disabled button and in F3 search (Blender 3.0+)."""
    if hasattr(cls, "poll_message_set"):
        cls.poll_message_set(message)


# ---- mesh arrays: the generic attribute (raw, fast) where the version has it, the legacy RNA path else ----
# Measured at 1.2 M faces / 5 M corners in bpy 4.5: `.corner_vert` 7 ms against `loops.vertex_index` 1.3 s,
# `position` 3 ms against `vertices.co` 0.2 s, a UV map written as its FLOAT2 attribute 6 ms against 0.8 s.

def _attribute(mesh, name: str, data_type: str | None = None):
    attribute = mesh.attributes.get(name)
    return attribute if attribute is not None and (data_type is None or attribute.data_type == data_type) else None


def positions(mesh) -> "np.ndarray":
    """(V, 3) float32 vertex positions."""
    out = np.empty(3 * len(mesh.vertices), dtype=np.float32)
    attribute = _attribute(mesh, "position", 'FLOAT_VECTOR')  # 3.5+
    if attribute is not None:
        attribute.data.foreach_get("vector", out)
    else:
        mesh.vertices.foreach_get("co", out)
    return out.reshape(-1, 3)


def set_positions(mesh, values):
    flat = np.ascontiguousarray(values, dtype=np.float32).reshape(-1)
    attribute = _attribute(mesh, "position", 'FLOAT_VECTOR')
    if attribute is not None:
        attribute.data.foreach_set("vector", flat)
    else:
        mesh.vertices.foreach_set("co", flat)


def corner_vertices(mesh) -> "np.ndarray":
    """(corners,) int32: the vertex of every face corner (loop)."""
    out = np.empty(len(mesh.loops), dtype=np.int32)
    attribute = _attribute(mesh, ".corner_vert", 'INT')  # 3.6+
    if attribute is not None:
        attribute.data.foreach_get("value", out)
    else:
        mesh.loops.foreach_get("vertex_index", out)
    return out


def set_corner_vertices(mesh, values):
    values = np.ascontiguousarray(values, dtype=np.int32)
    attribute = _attribute(mesh, ".corner_vert", 'INT')
    if attribute is not None:
        attribute.data.foreach_set("value", values)
    else:
        mesh.loops.foreach_set("vertex_index", values)


def face_ints(mesh, name: str) -> "np.ndarray":
    """(F,) int32 of a face property that became an attribute (material_index: 3.4+)."""
    out = np.zeros(len(mesh.polygons), dtype=np.int32)
    attribute = _attribute(mesh, name, 'INT')
    if attribute is not None and attribute.domain == 'FACE':
        attribute.data.foreach_get("value", out)
    return out  # (absent: 0 everywhere, as RNA reports too)


def set_face_ints(mesh, name: str, values):
    values = np.ascontiguousarray(values, dtype=np.int32)
    attribute = _attribute(mesh, name, 'INT')
    if attribute is None and VERSION >= (4, 0, 0):
        attribute = mesh.attributes.new(name, 'INT', 'FACE')
    if attribute is not None:
        attribute.data.foreach_set("value", values)
    else:
        mesh.polygons.foreach_set(name, values)


def smooth_faces(mesh) -> "np.ndarray":
    """(F,) bool: smooth shading of every face (the `sharp_face` attribute from 4.1, use_smooth before)."""
    sharp = _attribute(mesh, "sharp_face", 'BOOLEAN')
    out = np.empty(len(mesh.polygons), dtype=bool)
    if sharp is not None:
        sharp.data.foreach_get("value", out)
        return ~out
    if VERSION >= (4, 1, 0):  # no sharp_face attribute: every face smooth
        out[:] = True
        return out
    mesh.polygons.foreach_get("use_smooth", out)
    return out


def set_smooth_faces(mesh, smooth):
    smooth = np.ascontiguousarray(smooth, dtype=bool)
    if VERSION >= (4, 1, 0):
        sharp = _attribute(mesh, "sharp_face", 'BOOLEAN') or mesh.attributes.new("sharp_face", 'BOOLEAN', 'FACE')
        sharp.data.foreach_set("value", ~smooth)
    else:
        mesh.polygons.foreach_set("use_smooth", smooth)


def uv_values(mesh, layer) -> "np.ndarray":
    """(corners, 2) float32 of a UV map (its FLOAT2 attribute from 3.5, MeshUVLoopLayer.data before)."""
    out = np.empty(2 * len(mesh.loops), dtype=np.float32)
    attribute = _attribute(mesh, layer.name, 'FLOAT2')
    if attribute is not None and attribute.domain == 'CORNER':
        attribute.data.foreach_get("vector", out)
    else:
        layer.data.foreach_get("uv", out)
    return out.reshape(-1, 2)


def new_uv_map(mesh, name: str, values):
    """A new UV map `name` holding (corners, 2) values."""
    flat = np.ascontiguousarray(values, dtype=np.float32).reshape(-1)
    layer = mesh.uv_layers.new(name=name)
    attribute = _attribute(mesh, layer.name, 'FLOAT2')
    if attribute is not None and attribute.domain == 'CORNER':
        attribute.data.foreach_set("vector", flat)
    else:
        layer.data.foreach_set("uv", flat)
    return layer


def edges_of(mesh):
    """((E, 2) int32 vertex pairs, (corners,) int32 edge of each corner), or None before 3.6 (no generic
    edge attributes: the legacy paths are slower than letting Blender find the edges)."""
    pairs, corners = _attribute(mesh, ".edge_verts", 'INT32_2D'), _attribute(mesh, ".corner_edge", 'INT')
    if pairs is None or corners is None:
        return None
    out_pairs = np.empty(2 * len(mesh.edges), dtype=np.int32)
    pairs.data.foreach_get("value", out_pairs)
    out_corners = np.empty(len(mesh.loops), dtype=np.int32)
    corners.data.foreach_get("value", out_corners)
    return out_pairs.reshape(-1, 2), out_corners


def set_edges(mesh, pairs, corner_edges):
    """Writes edges_of's arrays into a mesh whose edges were just added (3.6+)."""
    _attribute(mesh, ".edge_verts", 'INT32_2D').data.foreach_set("value", np.ascontiguousarray(pairs, np.int32).ravel())
    _attribute(mesh, ".corner_edge", 'INT').data.foreach_set("value", np.ascontiguousarray(corner_edges, np.int32))


def set_face_selection(mesh, selected):
    """Selects exactly the faces `selected` ((F,) bool): the `.select_poly` attribute (3.4+) or RNA."""
    selected = np.ascontiguousarray(selected, dtype=bool)
    attribute = _attribute(mesh, ".select_poly", 'BOOLEAN')
    if attribute is not None:
        attribute.data.foreach_set("value", selected)
    else:
        mesh.polygons.foreach_set("select", selected)
