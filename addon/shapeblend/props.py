"""Settings of a morph: one definition shared by the operator and the panel's PropertyGroup."""
from __future__ import annotations

import bpy

from .mesh_io import PART_SOURCES

METHOD_ITEMS = (
    ('VERTEX_BLEND', "Vertex Blend",
     "Fast part-pair blend (seed 000 §5.1): keeps the source's mesh, moves it towards the target"),
)
ALIGNMENT_ITEMS = (
    ('PCA', "Principal Axes", "Match centres and sizes and align the principal axes (seed 000 §3)"),
    ('CENTRES', "Centres", "Match centres and sizes, keep both orientations"),
    ('WORLD', "World", "Leave the target where it stands in the world"),
)


def morph_options():
    """The operator's options (also the panel's settings), with the engine's defaults."""
    return {
        "method": bpy.props.EnumProperty(name="Method", items=METHOD_ITEMS, default='VERTEX_BLEND'),
        "key_count": bpy.props.IntProperty(name="Keys", default=6, min=2, max=256,
                                           description="Shape keys from source to target, both included"),
        "part_source": bpy.props.EnumProperty(name="Parts", items=PART_SOURCES, default='AUTO',
                                              description="What makes a part"),
        "alignment": bpy.props.EnumProperty(name="Alignment", items=ALIGNMENT_ITEMS, default='PCA'),
        "similarity_threshold": bpy.props.FloatProperty(
            name="Match Threshold", default=0.25, min=0.001, max=2.0, precision=3,
            description="Parts match only when their Hausdorff distance is below this fraction of the "
                        "model size (θ of seed 000 §4)"),
        "use_modifiers": bpy.props.BoolProperty(
            name="Use Modifiers", default=True,
            description="Read the meshes as shown (modifiers and shape keys applied); off: the base meshes"),
        "relink": bpy.props.BoolProperty(name="Re-link Parts", default=True,
                                         description="Keep connected parts connected (seed 000 §6)"),
        "blend_parts": bpy.props.StringProperty(
            name="Blend Only", default="",
            description="Names of the source parts that blend, separated by ';' (empty: all matched parts)"),
        "keyframe": bpy.props.BoolProperty(name="Animate", default=False,
                                           description="Keyframe the morph slider over a frame range"),
        "frame_start": bpy.props.IntProperty(name="Start", default=1),
        "frame_end": bpy.props.IntProperty(name="End", default=100),
    }


def _poll_model(_self, ob):
    return ob.type in {'MESH', 'EMPTY'}


class ShapeblendSettings(bpy.types.PropertyGroup):
    """The panel's choices (scene.shapeblend)."""
    __annotations__ = {
        "source_object": bpy.props.PointerProperty(name="Source", type=bpy.types.Object, poll=_poll_model,
                                                   description="Source object (empty: the active object)"),
        "source_collection": bpy.props.PointerProperty(name="Source Collection", type=bpy.types.Collection,
                                                       description="Use a collection as the source instead"),
        "target_object": bpy.props.PointerProperty(name="Target", type=bpy.types.Object, poll=_poll_model,
                                                   description="Target object (empty: the other selected object)"),
        "target_collection": bpy.props.PointerProperty(name="Target Collection", type=bpy.types.Collection,
                                                       description="Use a collection as the target instead"),
        **morph_options(),
    }

    def model_name(self, role: str) -> str:
        collection = getattr(self, f"{role}_collection")
        ob = getattr(self, f"{role}_object")
        return collection.name if collection else (ob.name if ob else "")
