"""The recombination morph in Blender (Jain et al. 2012 §3.2, §4): the models' analyses from the
cache, one engine call, the result object with the parts of every model; the object brush that
swaps chosen parts for their matched target parts on that result."""
from __future__ import annotations

import json

import bpy
import numpy as np

from . import analysis_cache, mesh_io, shape_keys
from ._core import Error, InvalidInputError
from .morph import MorphSequence, morph

#: The result object's custom property holding what the brush needs to recompute it (JSON).
RECIPE_PROPERTY = "shapeblend_recombine"


def pick_chain(context, source: str, target: str, targets: str) -> list:
    """[source, target, …]: `targets` (names separated by ';') is the chain after the source;
    without it the single target of mesh_io.pick_models."""
    names = [name.strip() for name in targets.split(";") if name.strip()]
    if not names:
        return list(mesh_io.pick_models(context, source, target))
    if target and target != names[0]:
        raise InvalidInputError(f"give the targets either as target ('{target}') or as the list targets "
                                f"('{targets}'), not both")
    first, second = mesh_io.pick_models(context, source, names[0])
    chain = [first, second] + [mesh_io.find_model(name, f"target {i + 2}") for i, name in enumerate(names[1:])]
    for i, model in enumerate(chain):
        for other in chain[:i]:
            if set(model.objects) & set(other.objects):
                raise InvalidInputError(f"'{model.name}' and '{other.name}' share objects; every model of the chain "
                                        "must be a different one")
    return chain


def analyse_chain(context, chain: list, progress=None) -> list:
    """The cached analyses (analysis_cache.CachedAnalysis) of every model, with the scene's
    analysis settings (the Analysis panel). The callers own the returned reads' meshes."""
    settings = context.scene.shapeblend.analysis
    cached = []
    try:
        for number, model in enumerate(chain):
            def step(fraction, _stage, number=number):
                return progress is None or progress(0.5 * (number + fraction) / len(chain), "analysis")
            cached.append(analysis_cache.get_or_analyze(context, model, settings,
                                                        use_file=settings.cache_next_to_blend, progress=step))
    except BaseException:
        release(cached)
        raise
    return cached


def release(cached: list):
    for item in cached:
        if item.read.mesh.users == 0:
            bpy.data.meshes.remove(item.read.mesh)


def recombine_sequence(cached: list, recipe: dict, progress=None) -> MorphSequence:
    """The engine call for `recipe` (the operator's settings: key_count, alignment, order,
    symmetric_switch, enforce_contacts, brush labels)."""
    shapes = [item.read.shape for item in cached]
    return morph(shapes[0], shapes[1:], method="recombine", key_count=recipe["key_count"],
                 alignment=recipe["alignment"].lower(), analyses=[item.analysis for item in cached],
                 order=recipe["order"].lower(), symmetric_switch=recipe["symmetric_switch"],
                 brush=recipe["brush"] or None, enforce_contacts=recipe["enforce_contacts"],
                 progress=None if progress is None else lambda f, stage: progress(0.5 + 0.5 * f, stage))


def parse_brush(text: str) -> list[int]:
    try:
        return sorted({int(token) for token in text.replace(";", " ").replace(",", " ").split()})
    except ValueError:
        raise InvalidInputError(f"Swapped Parts must be part labels (integers) separated by spaces, got "
                                f"{text!r}") from None


def execute_recombine(operator, context, result_collection=None) -> tuple[set, object]:
    """SHAPEBLEND_OT_morph.execute for method RECOMBINE: returns ({'FINISHED'}, the result object)
    or ({'CANCELLED'}, None) after reporting why."""
    wm = context.window_manager
    wm.progress_begin(0, 100)
    cached = []

    def progress(fraction, _stage):
        wm.progress_update(int(100 * fraction))
        return True
    try:
        chain = pick_chain(context, operator.source, operator.target, operator.targets)
        recipe = {"models": [model.name for model in chain], "key_count": operator.key_count,
                  "alignment": operator.alignment, "order": operator.order,
                  "symmetric_switch": operator.symmetric_switch, "enforce_contacts": operator.enforce_contacts,
                  "brush": parse_brush(operator.brush)}
        cached = analyse_chain(context, chain, progress)
        sequence = recombine_sequence(cached, recipe, progress)
        name = "_to_".join(model.name for model in chain)
        ob = shape_keys.write_recombined_object(
            context, sequence, [item.read for item in cached], name,
            collection=None if result_collection is None else result_collection(context, chain[0]),
            info={"method": 'RECOMBINE', "source": chain[0].name, "target": chain[-1].name,
                  "chain": [model.name for model in chain], "weights": [float(w) for w in sequence.weights]})
        ob[RECIPE_PROPERTY] = json.dumps({**recipe, "slots": slot_table(sequence)})
    except Error as error:
        operator.report({'ERROR'}, str(error))
        return {'CANCELLED'}, None
    finally:
        release(cached)
        wm.progress_end()
    from_cache = sum(item.from_cache for item in cached)
    report = sequence.report
    operator.report({'INFO'}, f"Recombined {' → '.join(recipe['models'])}: {len(sequence.weights)} keys, "
                              f"{len(report.get('slots', []))} matched nodes, analyses {from_cache} of "
                              f"{len(cached)} from the cache, engine {report['timings_ms']['total']:.0f} ms")
    return {'FINISHED'}, ob


def slot_table(sequence: MorphSequence) -> list:
    """[[source part labels], [target part labels]] per matched node (two-model blends; empty for chains)."""
    return [[slot["source_parts"], slot["target_parts"]] for slot in sequence.report.get("slots", [])]


class SHAPEBLEND_OT_swap_parts(bpy.types.Operator):
    """Object brush (Jain et al. 2012 §4): the parts of the selected faces of a recombined object come
    from the target at every weight (selected again: back to the blend); the keys are recomputed"""
    bl_idname = "shapeblend.swap_parts"
    bl_label = "Swap Selected Parts"
    bl_options = {'REGISTER', 'UNDO'}

    @classmethod
    def poll(cls, context):
        ob = context.active_object
        return ob is not None and ob.type == 'MESH' and RECIPE_PROPERTY in ob

    def execute(self, context):
        ob = context.active_object
        mode = ob.mode
        if mode == 'EDIT':
            bpy.ops.object.mode_set(mode='OBJECT')  # selection and keys live in the edit-mesh until then
        cached = []
        try:
            recipe = json.loads(ob[RECIPE_PROPERTY])
            if len(recipe["models"]) != 2:
                raise InvalidInputError("the object brush works on the blend of two models; this object is a chain "
                                        f"of {len(recipe['models'])}")
            selected = selected_parts(ob)
            if not any(len(faces) for faces in selected):
                raise InvalidInputError(f"no faces of '{ob.name}' are selected: in Edit Mode, select faces of the "
                                        "parts to swap")
            chain = [mesh_io.find_model(name, "model") for name in recipe["models"]]
            cached = analyse_chain(context, chain)
            swapped = brushed_labels(recipe, cached, selected)
            recipe["brush"] = sorted(set(recipe["brush"]) ^ swapped)
            sequence = recombine_sequence(cached, recipe)
            shape_keys.rewrite_keys(ob, sequence)
            ob[RECIPE_PROPERTY] = json.dumps({**recipe, "slots": slot_table(sequence)})
        except Error as error:
            self.report({'ERROR'}, str(error))
            return {'CANCELLED'}
        finally:
            release(cached)
            if mode == 'EDIT':
                bpy.ops.object.mode_set(mode='EDIT')
        self.report({'INFO'}, f"'{ob.name}': parts {sorted(swapped)} swapped; parts from the target at every "
                              f"weight: {recipe['brush'] or 'none'}")
        return {'FINISHED'}


def selected_parts(ob) -> list[np.ndarray]:
    """Per input model (0 source, 1 target): the indices of its faces selected on the result."""
    mesh = ob.data
    count = len(mesh.polygons)
    select = np.empty(count, dtype=bool)
    mesh.polygons.foreach_get("select", select)
    shape, face = (np.empty(count, dtype=np.int32) for _ in range(2))
    mesh.attributes[shape_keys.SHAPE_ATTRIBUTE].data.foreach_get("value", shape)
    mesh.attributes[shape_keys.FACE_ATTRIBUTE].data.foreach_get("value", face)
    return [face[select & (shape == s)] for s in range(2)]


def brushed_labels(recipe: dict, cached: list, selected: list) -> set:
    """The source part labels of every matched node holding a part of the selected faces (a target
    face stands for the source node it is matched with)."""
    touched = []
    for analysis, faces in zip((item.analysis for item in cached), selected):
        labels = np.asarray(analysis.part_labels)[np.asarray(analysis.face_parts)[faces]] if len(faces) else []
        touched.append({int(label) for label in labels})
    swapped = set()
    for source_parts, target_parts in recipe["slots"]:
        if touched[0] & set(source_parts) or touched[1] & set(target_parts):
            swapped |= set(source_parts)
    return swapped


class SHAPEBLEND_OT_chain_edit(bpy.types.Operator):
    """Edit the panel's ordered target list: add the selected objects (or an empty row), remove the
    active row, or move it up or down"""
    bl_idname = "shapeblend.chain_edit"
    bl_label = "Edit Targets"
    bl_options = {'REGISTER', 'UNDO'}

    __annotations__ = {
        "action": bpy.props.EnumProperty(items=(('ADD', "Add", "Add the selected objects other than the active "
                                                               "one, or an empty row"),
                                                ('REMOVE', "Remove", "Remove the active row"),
                                                ('UP', "Up", "Move the active row up"),
                                                ('DOWN', "Down", "Move the active row down"))),
    }

    def execute(self, context):
        settings = context.scene.shapeblend
        chain, index = settings.chain, settings.active_chain_target
        if self.action == 'ADD':
            listed = {item.object for item in chain}
            new = [ob for ob in context.selected_objects if ob != context.active_object and ob not in listed]
            for ob in new or [None]:
                item = chain.add()
                item.object = ob
            settings.active_chain_target = len(chain) - 1
        elif not 0 <= index < len(chain):
            self.report({'WARNING'}, "no target row is active")
            return {'CANCELLED'}
        elif self.action == 'REMOVE':
            chain.remove(index)
            settings.active_chain_target = min(index, len(chain) - 1)
        else:
            other = index - 1 if self.action == 'UP' else index + 1
            if 0 <= other < len(chain):
                chain.move(index, other)
                settings.active_chain_target = other
        return {'FINISHED'}


class SHAPEBLEND_UL_chain(bpy.types.UIList):
    """The ordered targets of a recombination chain."""
    bl_idname = "SHAPEBLEND_UL_chain"

    def draw_item(self, context, layout, data, item, icon, active_data, active_propname, index=0, flt_flag=0):
        row = layout.row(align=True)
        row.label(text=f"{index + 1}.")
        row.prop(item, "object", text="")
        row.prop(item, "collection", text="", icon='OUTLINER_COLLECTION')
