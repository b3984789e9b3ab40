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
