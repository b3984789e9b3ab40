"""Registration of the add-on's Blender classes (imported by shapeblend.register)."""
import bpy

from . import live_preview
from .pair_list import SHAPEBLEND_OT_pair_edit, SHAPEBLEND_UL_pairs
from .ops import (SHAPEBLEND_OT_analyze, SHAPEBLEND_OT_bake_keys, SHAPEBLEND_OT_clear_analysis_cache,
                  SHAPEBLEND_OT_live_preview, SHAPEBLEND_OT_morph)
from .props import (ShapeblendAnalysedModel, ShapeblendAnalysisNode, ShapeblendAnalysisSettings,
                    ShapeblendChainTarget, ShapeblendPartPair, ShapeblendSettings)
from .recombine_ops import SHAPEBLEND_OT_chain_edit, SHAPEBLEND_OT_swap_parts, SHAPEBLEND_UL_chain
from .ui import (SHAPEBLEND_MT_object, SHAPEBLEND_PT_analysis, SHAPEBLEND_PT_morph, SHAPEBLEND_UL_hierarchy,
                 draw_object_menu)

CLASSES = (ShapeblendAnalysisNode, ShapeblendAnalysedModel, ShapeblendAnalysisSettings, ShapeblendChainTarget,
           ShapeblendPartPair, ShapeblendSettings, SHAPEBLEND_OT_pair_edit, SHAPEBLEND_UL_pairs, SHAPEBLEND_OT_morph, SHAPEBLEND_OT_swap_parts, SHAPEBLEND_OT_chain_edit,
           SHAPEBLEND_UL_chain, SHAPEBLEND_OT_analyze, SHAPEBLEND_OT_clear_analysis_cache, SHAPEBLEND_OT_live_preview,
           SHAPEBLEND_OT_bake_keys, SHAPEBLEND_PT_morph, SHAPEBLEND_UL_hierarchy, SHAPEBLEND_PT_analysis,
           SHAPEBLEND_MT_object)


def register():
    for cls in CLASSES:
        bpy.utils.register_class(cls)
    bpy.types.Scene.shapeblend = bpy.props.PointerProperty(type=ShapeblendSettings)
    bpy.types.VIEW3D_MT_object.append(draw_object_menu)
    live_preview.register()


def unregister():
    live_preview.unregister()
    bpy.types.VIEW3D_MT_object.remove(draw_object_menu)
    del bpy.types.Scene.shapeblend
    for cls in reversed(CLASSES):
        bpy.utils.unregister_class(cls)
