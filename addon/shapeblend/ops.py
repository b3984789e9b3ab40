"""Operators: thin wrappers that read the models, call the engine once and write the result."""
from __future__ import annotations

import time

import bpy

from . import mesh_io, shape_keys
from ._core import Error
from .morph import morph
from .props import morph_options


class SHAPEBLEND_OT_morph(bpy.types.Operator):
    """Create a shape-key morph from the source model to the target model"""
    bl_idname = "shapeblend.morph"
    bl_label = "Create Morph"
    bl_options = {'REGISTER', 'UNDO'}

    __annotations__ = {
        "source": bpy.props.StringProperty(
            name="Source", description="Object or collection name (empty: the active object)"),
        "target": bpy.props.StringProperty(
            name="Target", description="Object or collection name (empty: the other selected object)"),
        **morph_options(),
    }

    def execute(self, context):
        start = time.perf_counter()
        source = None
        wm = context.window_manager
        wm.progress_begin(0, 100)
        try:
            source_model, target_model = mesh_io.pick_models(context, self.source, self.target)
            source = mesh_io.read_model(context, source_model, self.part_source, self.use_modifiers)
            target = mesh_io.read_model(context, target_model, self.part_source, self.use_modifiers)
            bpy.data.meshes.remove(target.mesh)
            sequence = morph(
                source.shape, target.shape, method=self.method.lower(), key_count=self.key_count,
                alignment=self.alignment.lower(), similarity_threshold=self.similarity_threshold,
                blend_parts=mesh_io.part_labels_named(source, self.blend_parts), relink=self.relink,
                progress=lambda fraction, _stage: wm.progress_update(int(100 * fraction)) or True)
        except Error as error:
            if source is not None:
                bpy.data.meshes.remove(source.mesh)
            self.report({'ERROR'}, str(error))
            return {'CANCELLED'}
        finally:
            wm.progress_end()
        name = f"{source_model.name}_to_{target_model.name}"
        collection = source_model.objects[0].users_collection[0] if not source_model.is_group else None
        ob = shape_keys.write_morph_object(
            context, sequence, source, name, collection=collection,
            info={"method": self.method, "source": source_model.name, "target": target_model.name,
                  "weights": [float(w) for w in sequence.weights]})
        if self.keyframe:
            shape_keys.keyframe_morph(ob, self.frame_start, self.frame_end)
        for other in context.selected_objects:
            other.select_set(False)
        context.view_layer.objects.active = ob
        ob.select_set(True)
        self.report({'INFO'}, summary(sequence, source, target, time.perf_counter() - start))
        return {'FINISHED'}


def summary(sequence, source, target, seconds: float) -> str:
    """One line for the status bar: what matched, how the target was placed, how close w = 1 got."""
    report = sequence.report
    pairs = report["matching"]["pairs"]
    deviations = report["deviations"]
    worst = max((d["max_distance"] for d in deviations), default=0.0)
    return (f"Morph '{source.model.name}' → '{target.model.name}': {len(sequence.weights)} keys, "
            f"{len(pairs)} of {source.shape.part_count} parts matched ({len(report['blended_parts'])} blend), "
            f"alignment {report['alignment']['candidate']}, w=1 within {worst:.3g} of the target parts, "
            f"engine {report['timings_ms']['total']:.0f} ms, total {1000 * seconds:.0f} ms")
