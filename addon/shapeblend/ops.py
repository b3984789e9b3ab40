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
        except BaseException as error:  # whatever went wrong, leave no mesh behind
            if source is not None:
                bpy.data.meshes.remove(source.mesh)
            if not isinstance(error, Error):
                raise
            self.report({'ERROR'}, str(error))
            return {'CANCELLED'}
        finally:
            wm.progress_end()
        name = f"{source_model.name}_to_{target_model.name}"
        collection = _result_collection(context, source_model)
        ob = shape_keys.write_morph_object(
            context, sequence, source, name, collection=collection,
            info={"method": self.method, "source": source_model.name, "target": target_model.name,
                  "weights": [float(w) for w in sequence.weights]})
        if self.keyframe:
            shape_keys.keyframe_morph(ob, self.frame_start, self.frame_end)
        if context.mode == 'OBJECT':  # in edit mode, leave the object being edited active
            for other in context.selected_objects:
                other.select_set(False)
            context.view_layer.objects.active = ob
            ob.select_set(True)
        self.report({'INFO'}, summary(sequence, source, target, time.perf_counter() - start))
        return {'FINISHED'}


def _result_collection(context, model):
    """The source object's first collection that this view layer shows (the result must be
    selectable), else the active collection; None (the active collection) for a group model."""
    if model.is_group:
        return None
    for collection in model.objects[0].users_collection:
        if _shown(context.view_layer.layer_collection, collection):
            return collection
    return None


def _shown(layer_collection, collection) -> bool:
    """Whether `collection` is reached from `layer_collection` through collections not excluded."""
    if layer_collection.collection == collection:
        return True
    return any(not child.exclude and _shown(child, collection) for child in layer_collection.children)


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
