"""Registration of the add-on's Blender classes (imported by shapeblend.register)."""
import bpy

from .ops import SHAPEBLEND_OT_analyze, SHAPEBLEND_OT_clear_analysis_cache, SHAPEBLEND_OT_morph
from .props import (ShapeblendAnalysedModel, ShapeblendAnalysisNode, ShapeblendAnalysisSettings,
                    ShapeblendChainTarget, ShapeblendSettings)
from .recombine_ops import SHAPEBLEND_OT_chain_edit, SHAPEBLEND_OT_swap_parts, SHAPEBLEND_UL_chain
from .ui import SHAPEBLEND_PT_analysis, SHAPEBLEND_PT_morph, SHAPEBLEND_UL_hierarchy

CLASSES = (ShapeblendAnalysisNode, ShapeblendAnalysedModel, ShapeblendAnalysisSettings, ShapeblendChainTarget,
           ShapeblendSettings, SHAPEBLEND_OT_morph, SHAPEBLEND_OT_swap_parts, SHAPEBLEND_OT_chain_edit,
           SHAPEBLEND_UL_chain, SHAPEBLEND_OT_analyze, SHAPEBLEND_OT_clear_analysis_cache,
           SHAPEBLEND_PT_morph, SHAPEBLEND_UL_hierarchy, SHAPEBLEND_PT_analysis)


def register():
    for cls in CLASSES:
        bpy.utils.register_class(cls)
    bpy.types.Scene.shapeblend = bpy.props.PointerProperty(type=ShapeblendSettings)


def unregister():
    del bpy.types.Scene.shapeblend
    for cls in reversed(CLASSES):
        bpy.utils.unregister_class(cls)
