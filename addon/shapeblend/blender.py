"""Registration of the add-on's Blender classes (imported by shapeblend.register)."""
import bpy

from .ops import SHAPEBLEND_OT_morph
from .props import ShapeblendSettings
from .ui import SHAPEBLEND_PT_morph

CLASSES = (ShapeblendSettings, SHAPEBLEND_OT_morph, SHAPEBLEND_PT_morph)


def register():
    for cls in CLASSES:
        bpy.utils.register_class(cls)
    bpy.types.Scene.shapeblend = bpy.props.PointerProperty(type=ShapeblendSettings)


def unregister():
    del bpy.types.Scene.shapeblend
    for cls in reversed(CLASSES):
        bpy.utils.unregister_class(cls)
