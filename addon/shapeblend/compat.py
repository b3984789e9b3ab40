"""The few places where Blender 3.4 and 4.x/5.x differ (see NOTES.md); everything else is
written once for all of them."""
from __future__ import annotations

import bpy

VERSION = bpy.app.version


def add_shape_key(ob, name: str):
    """A new key holding the mesh's current vertex positions, value 0 on every version
    (`from_mix` defaults to True and 5.0 gives new keys value 1)."""
    key_block = ob.shape_key_add(name=name, from_mix=False)
    key_block.value = 0.0
    return key_block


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
