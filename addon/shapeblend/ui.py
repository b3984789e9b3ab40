"""The sidebar panel (View3D > Sidebar > Shapeblend)."""
from __future__ import annotations

import bpy

from . import analysis_preview, live_preview, pair_list
from .ops import (SHAPEBLEND_OT_analyze, SHAPEBLEND_OT_bake_keys, SHAPEBLEND_OT_clear_analysis_cache,
                  SHAPEBLEND_OT_live_preview, SHAPEBLEND_OT_morph)
from .curve_io import CURVE_TYPES
from .props import CHAIN_METHODS, analysis_options, morph_options, shown_options
from .recombine_ops import SHAPEBLEND_OT_chain_edit, SHAPEBLEND_OT_swap_parts, SHAPEBLEND_UL_chain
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
        # Curve and Text sources morph with the Contour method (the only one that reads them)
        source = settings.source_object or (None if settings.source_collection else context.active_object)
        method = 'CONTOUR' if source is not None and source.type in CURVE_TYPES else settings.method
        if method in CHAIN_METHODS:
            column.label(text="Further Targets (source → target → these, in order):")
            row = column.row()
            row.template_list(SHAPEBLEND_UL_chain.bl_idname, "", settings, "chain", settings, "active_chain_target",
                              rows=2)
            buttons = row.column(align=True)
            for action, icon in (('ADD', 'ADD'), ('REMOVE', 'REMOVE'), ('UP', 'TRIA_UP'), ('DOWN', 'TRIA_DOWN')):
                buttons.operator(SHAPEBLEND_OT_chain_edit.bl_idname, text="", icon=icon).action = action
        names = shown_options(settings, method)
        for name in names:
            if name == "part_pairs":  # the pair list below stands for it
                continue
            if name == "method" and method != settings.method:
                column.label(text="Method: Contour (Curve and Text objects)", icon='OUTLINER_OB_FONT')
            else:
                column.prop(settings, name)
        if method in pair_list.PAIR_LIST_METHODS:
            pair_list.draw(column, settings)
        if settings.keyframe:
            row = column.row(align=True)
            row.prop(settings, "frame_start")
            row.prop(settings, "frame_end")
        op = layout.operator(SHAPEBLEND_OT_morph.bl_idname, icon='SHAPEKEY_DATA')
        op.source = settings.model_name("source")
        for name in morph_options():
            setattr(op, name, getattr(settings, name))
        op.method = method
        if method in pair_list.PAIR_LIST_METHODS:
            op.part_pairs = settings.pair_text()
        target, chain = settings.model_name("target"), settings.chain_names()
        if method in CHAIN_METHODS and chain:  # the chain: the Target, then the list
            op.target, op.targets = "", ";".join(filter(None, (target, chain)))
        else:
            op.target = target

        ob = context.active_object
        if ob is not None and MORPH_PROPERTY in ob and "shapeblend" in ob:
            box = layout.box()
            info = ob["shapeblend"]
            box.label(text=f"{info['source']} → {info['target']}", icon='SHAPEKEY_DATA')
            box.prop(ob, f'["{MORPH_PROPERTY}"]', text="Morph", slider=True)
            if live_preview.plan_of(ob) is not None:
                row = box.row(align=True)
                showing = live_preview.is_showing(ob)
                row.operator(SHAPEBLEND_OT_live_preview.bl_idname, text="Live Preview", icon='PLAY' if showing else 'PAUSE',
                             depress=showing).enable = not showing
                if ob.type != 'CURVE':  # (a contour result's keys are its children, baked when it is made)
                    row.operator(SHAPEBLEND_OT_bake_keys.bl_idname, icon='SHAPEKEY_DATA')
            if SHAPEBLEND_OT_swap_parts.poll(context):
                box.operator(SHAPEBLEND_OT_swap_parts.bl_idname, icon='BRUSH_DATA')


# ---- shape analysis ---------------------------------------------------------------------

def active_analysed_model(context):
    """The props.ShapeblendAnalysedModel of the active object (the model itself, one of its
    objects, or one of its previews), else the last analysed model; None if there is none."""
    settings = context.scene.shapeblend.analysis
    models = settings.models
    ob = context.active_object
    if ob is not None:
        marker = ob.get(analysis_preview.MARKER)
        names = [str(marker["model"])] if marker is not None and "model" in marker else []
        names.append(ob.name)
        parent = ob.parent
        while parent is not None:
            names.append(parent.name)
            parent = parent.parent
        names.extend(collection.name for collection in ob.users_collection)
        for name in names:
            item = models.get(name)
            if item is not None:
                return item
    if 0 <= settings.active_model < len(models):
        return models[settings.active_model]
    return None


class SHAPEBLEND_UL_hierarchy(bpy.types.UIList):
    """The nodes of one level of an analysed model's part hierarchy: their parts and symmetry."""
    bl_idname = "SHAPEBLEND_UL_hierarchy"

    def draw_item(self, context, layout, data, item, icon, active_data, active_propname, index=0, flt_flag=0):
        row = layout.row(align=True)
        leaf = not item.children
        row.label(text=item.part_names or item.parts, icon='MESH_CUBE' if leaf else 'OUTLINER_COLLECTION')
        row.label(text=item.symmetry, icon='MOD_MIRROR' if item.symmetry != "none" else 'BLANK1')

    def filter_items(self, context, data, propname):
        nodes = getattr(data, propname)
        flags = [self.bitflag_filter_item if node.level == data.level else 0 for node in nodes]
        return flags, []


class SHAPEBLEND_PT_analysis(bpy.types.Panel):
    """Shape analysis (Jain et al. 2012 §3.1): settings, the Analyze button, the part hierarchy."""
    bl_label = "Analysis"
    bl_space_type = 'VIEW_3D'
    bl_region_type = 'UI'
    bl_category = "Shapeblend"
    bl_parent_id = "SHAPEBLEND_PT_morph"

    def draw(self, context):
        layout = self.layout
        settings = context.scene.shapeblend.analysis
        column = layout.column()
        column.prop(settings, "part_source")
        if settings.part_source == 'AUTOMATIC':
            column.prop(settings, "part_count")
        for name in ("sample_spacing", "contact_distance", "symmetry_support", "seed", "use_modifiers",
                     "cache_next_to_blend"):
            column.prop(settings, name)
        row = layout.row(align=True)
        op = row.operator(SHAPEBLEND_OT_analyze.bl_idname, icon='VIEWZOOM')
        for name in analysis_options():
            setattr(op, name, getattr(settings, name))
        row.operator(SHAPEBLEND_OT_clear_analysis_cache.bl_idname, text="", icon='TRASH')

        item = active_analysed_model(context)
        if item is None:
            return
        box = layout.box()
        box.label(text=item.name, icon='FILE_CACHE' if item.from_cache else 'CHECKMARK')
        box.label(text=f"{item.part_count} parts, symmetry {item.symmetry}, {item.level_count} levels")
        if item.collection is not None:
            box.prop(item.collection, "hide_viewport", text="Hide Preview")
        box.prop(item, "level")
        box.template_list(SHAPEBLEND_UL_hierarchy.bl_idname, "", item, "nodes", item, "active_node", rows=4)
        if 0 <= item.active_node < len(item.nodes):
            node = item.nodes[item.active_node]
            column = box.column(align=True)
            column.label(text=f"Node {node.level}.{node.index}: {node.part_names}")
            column.label(text=f"Symmetry {node.symmetry}, area {node.area:.4g}")
        space = context.space_data
        if space is not None and getattr(space, "type", None) == 'VIEW_3D' and space.shading.type == 'SOLID':
            box.prop(space.shading, "color_type", text="Solid Colours")


class SHAPEBLEND_MT_object(bpy.types.Menu):
    """Object ▸ Shapeblend: the operators, so that F3 search finds them"""
    bl_idname = "SHAPEBLEND_MT_object"
    bl_label = "Shapeblend"

    def draw(self, context):
        layout = self.layout
        layout.operator(SHAPEBLEND_OT_morph.bl_idname, icon='SHAPEKEY_DATA')
        layout.operator(SHAPEBLEND_OT_analyze.bl_idname, icon='VIEWZOOM')
        layout.separator()
        layout.operator(SHAPEBLEND_OT_live_preview.bl_idname)
        layout.operator(SHAPEBLEND_OT_bake_keys.bl_idname)
        layout.operator(SHAPEBLEND_OT_swap_parts.bl_idname)


def draw_object_menu(self, context):
    """Appended to the 3D view's Object menu."""
    self.layout.separator()
    self.layout.menu(SHAPEBLEND_MT_object.bl_idname)
