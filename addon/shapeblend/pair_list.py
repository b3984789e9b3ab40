"""The panel's part pair list (issue 12 item 1): explicit correspondences of source parts and target parts,
passed to the morph as its `part_pairs` (shapeblend.morph's `pairs`)."""
from __future__ import annotations

import bpy

#: The methods that take part pairs (morph's `pairs`).
PAIR_LIST_METHODS = {'VERTEX_BLEND', 'SPHERICAL', 'SMOOTH'}


def _selected_in(context, collection) -> str:
    """Names of the selected objects of `collection` (a model made of objects), separated by ', '."""
    if collection is None:
        return ""
    return ", ".join(sorted(ob.name for ob in context.selected_objects if ob.name in collection.all_objects))


class SHAPEBLEND_OT_pair_edit(bpy.types.Operator):
    """Edit the panel's part pairs: add a row (the selected objects of the source and target collections
    filled in), or remove the active row"""
    bl_idname = "shapeblend.pair_edit"
    bl_label = "Edit Part Pairs"
    bl_options = {'REGISTER', 'UNDO'}

    __annotations__ = {
        "action": bpy.props.EnumProperty(items=(('ADD', "Add", "Add a pair: the selected objects of the source "
                                                               "and target collections, or an empty row"),
                                                ('REMOVE', "Remove", "Remove the active pair"))),
    }

    def execute(self, context):
        settings = context.scene.shapeblend
        pairs, index = settings.pair_list, settings.active_pair
        if self.action == 'ADD':
            row = pairs.add()
            row.source = _selected_in(context, settings.source_collection)
            row.target = _selected_in(context, settings.target_collection)
            settings.active_pair = len(pairs) - 1
        elif not 0 <= index < len(pairs):
            self.report({'WARNING'}, "no part pair is active")
            return {'CANCELLED'}
        else:
            pairs.remove(index)
            settings.active_pair = min(index, len(pairs) - 1)
        return {'FINISHED'}


class SHAPEBLEND_UL_pairs(bpy.types.UIList):
    """Explicit part pairs: source parts ↔ target parts (names or labels, separated by ',')."""
    bl_idname = "SHAPEBLEND_UL_pairs"

    def draw_item(self, context, layout, data, item, icon, active_data, active_propname, index=0, flt_flag=0):
        row = layout.row(align=True)
        row.prop(item, "source", text="", emboss=True)
        row.label(text="", icon='FORWARD')
        row.prop(item, "target", text="", emboss=True)


def draw(layout, settings):
    """The pair list with its buttons, under the method's settings."""
    layout.label(text="Part Pairs (empty: paired automatically):")
    row = layout.row()
    row.template_list(SHAPEBLEND_UL_pairs.bl_idname, "", settings, "pair_list", settings, "active_pair", rows=2)
    buttons = row.column(align=True)
    for action, icon in (('ADD', 'ADD'), ('REMOVE', 'REMOVE')):
        buttons.operator(SHAPEBLEND_OT_pair_edit.bl_idname, text="", icon=icon).action = action
