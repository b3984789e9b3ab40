"""The sidebar panel (View3D > Sidebar > Shapeblend)."""
from __future__ import annotations

import bpy

from .ops import SHAPEBLEND_OT_morph
from .props import morph_options
from .shape_keys import MORPH_PROPERTY


class SHAPEBLEND_PT_morph(bpy.types.Panel):
    bl_label = "Shapeblend"
    bl_space_type = 'VIEW_3D'
    bl_region_type = 'UI'
    bl_category = "Shapeblend"

    def draw(self, context):
        layout = self.layout
        settings = context.scene.shapeblend
        for role in ("source", "target"):
            column = layout.column(align=True)
            column.prop(settings, f"{role}_object")
            column.prop(settings, f"{role}_collection", text="or Collection")
        column = layout.column()
        for name in ("method", "key_count", "part_source", "alignment", "similarity_threshold",
                     "use_modifiers", "relink", "blend_parts", "keyframe"):
            column.prop(settings, name)
        if settings.keyframe:
            row = column.row(align=True)
            row.prop(settings, "frame_start")
            row.prop(settings, "frame_end")
        op = layout.operator(SHAPEBLEND_OT_morph.bl_idname, icon='SHAPEKEY_DATA')
        op.source = settings.model_name("source")
        op.target = settings.model_name("target")
        for name in morph_options():
            setattr(op, name, getattr(settings, name))

        ob = context.active_object
        if ob is not None and MORPH_PROPERTY in ob and "shapeblend" in ob:
            box = layout.box()
            info = ob["shapeblend"]
            box.label(text=f"{info['source']} → {info['target']}", icon='SHAPEKEY_DATA')
            box.prop(ob, f'["{MORPH_PROPERTY}"]', text="Morph", slider=True)
