"""The recombination morph in Blender (Jain et al. 2012 §3.2, §4): the models' analyses from the
cache, one engine call, the result object with the parts of every model; the object brush that
swaps chosen parts for their matched target parts on that result."""
from __future__ import annotations

import json

import bpy
import numpy as np

from . import analysis_cache, live_preview, mesh_io, shape_keys
from ._core import Error, InvalidInputError
from .compat import poll_message
from .jobs import Work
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


def look_up_chain(context, chain: list) -> list:
    """analysis_cache.look_up of every model with the scene's analysis settings (the Analysis panel): the
    models read, their cached analyses found (main thread). The callers own the reads' meshes."""
    settings = context.scene.shapeblend.analysis
    lookups = []
    try:
        for model in chain:
            lookups.append(analysis_cache.look_up(context, model, settings, use_file=settings.cache_next_to_blend))
    except BaseException:
        release(lookups)
        raise
    return lookups


def analyse_missing(lookups: list, progress=None):
    """The engine's analysis of the models the cache lacks, as the first half of `progress` (any thread)."""
    for number, lookup in enumerate(lookups):
        def step(fraction, _stage, number=number):
            return progress is None or progress(0.5 * (number + fraction) / len(lookups), "analysis")
        analysis_cache.analyze_missing(lookup, step)


def analyse_chain(context, chain: list, progress=None) -> list:
    """The cached analyses (analysis_cache.CachedAnalysis) of every model, analysed where the cache has
    none, in one go. The callers own the returned reads' meshes."""
    lookups = look_up_chain(context, chain)
    try:
        analyse_missing(lookups, progress)
        return [analysis_cache.settle(lookup) for lookup in lookups]
    except BaseException:
        release(lookups)
        raise


def release(cached: list):
    for item in cached:
        if item.read.mesh.users == 0:
            bpy.data.meshes.remove(item.read.mesh)


def recombine_sequence(shapes: list, analyses: list, recipe: dict, progress=None) -> MorphSequence:
    """The engine call for `recipe` (the operator's settings: key_count, alignment, placement, size, order,
    symmetric_switch, enforce_contacts, brush labels), as the second half of `progress`."""
    return morph(shapes[0], shapes[1:], method="recombine", key_count=recipe["key_count"],
                 alignment=recipe["alignment"].lower(), analyses=analyses,
                 # a recipe saved before issue 12 (no placement, size) was made with the full turn at world size
                 placement=recipe.get("placement", 'PCA').lower(), size=recipe.get("size", 'WORLD').lower(),
                 order=recipe["order"].lower(), symmetric_switch=recipe["symmetric_switch"],
                 brush=recipe["brush"] or None, enforce_contacts=recipe["enforce_contacts"],
                 progress=None if progress is None else lambda f, stage: progress(0.5 + 0.5 * f, stage))


def parse_brush(text: str) -> list[int]:
    try:
        return sorted({int(token) for token in text.replace(";", " ").replace(",", " ").split()})
    except ValueError:
        raise InvalidInputError(f"Swapped Parts must be part labels (integers) separated by spaces, got "
                                f"{text!r}") from None


def prepare_recombine(operator, context, result_collection=None) -> Work:
    """SHAPEBLEND_OT_morph.prepare for method RECOMBINE: the chain read and looked up in the analysis
    cache here; the missing analyses and the recombination on the worker; the result object at the end."""
    chain = pick_chain(context, operator.source, operator.target, operator.targets)
    recipe = {"models": [model.name for model in chain], "key_count": operator.key_count,
              "alignment": operator.alignment, "placement": operator.placement, "size": operator.size,
              "order": operator.order,
              "symmetric_switch": operator.symmetric_switch, "enforce_contacts": operator.enforce_contacts,
              "brush": parse_brush(operator.brush)}
    lookups = look_up_chain(context, chain)
    collection = None if result_collection is None else result_collection(context, chain[0])
    live = operator.live_preview

    def compute(progress):
        analyse_missing(lookups, progress)
        shapes = [lookup.read.shape for lookup in lookups]
        return recombine_sequence(shapes, [lookup.analysis for lookup in lookups], recipe, progress)

    def finish(sequence):
        try:
            cached = [analysis_cache.settle(lookup) for lookup in lookups]
            name = "_to_".join(recipe["models"])
            ob = shape_keys.write_recombined_object(
                context, sequence, [item.read for item in cached], name, collection=collection,
                info={"method": 'RECOMBINE', "source": recipe["models"][0], "target": recipe["models"][-1],
                      "chain": recipe["models"], "weights": [float(w) for w in sequence.weights]})
            ob[RECIPE_PROPERTY] = json.dumps({**recipe, "slots": slot_table(sequence)})
            if live:
                live_preview.attach(ob, sequence.plan)
        except Error as error:
            operator.report({'ERROR'}, str(error))
            return {'CANCELLED'}
        finally:
            release(lookups)
        operator._finish(context, ob)
        from_cache = sum(item.from_cache for item in cached)
        operator.report({'INFO'}, f"Recombined {' → '.join(recipe['models'])}: {len(sequence.weights)} keys, "
                                  f"{len(sequence.report.get('slots', []))} matched nodes, analyses {from_cache} of "
                                  f"{len(cached)} from the cache, engine {sequence.report['timings_ms']['total']:.0f} ms")
        return {'FINISHED'}

    return Work(f"Recombination of {' → '.join(recipe['models'])}", compute, finish, lambda: release(lookups))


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
        if ob is None or ob.type != 'MESH' or RECIPE_PROPERTY not in ob:
            poll_message(cls, "Select a result of Create Morph with the method Recombine")
            return False
        return True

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
            sequence = recombine_sequence([item.read.shape for item in cached], [item.analysis for item in cached],
                                          recipe)
            live = live_preview.is_showing(ob)
            live_preview.forget(ob)  # the plan of the old brush
            shape_keys.rewrite_keys(ob, sequence)
            if live:
                live_preview.attach(ob, sequence.plan)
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
