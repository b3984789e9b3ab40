"""Operators: thin wrappers that read the models, call the engine once and write the result."""
from __future__ import annotations

import time

import bpy
import numpy as np

from . import analysis_cache, analysis_preview, live_preview, mesh_io, shape_keys
from ._core import CancelledError, Error, InvalidInputError
from .compat import poll_message
from .contour_ops import prepare_contour
from .jobs import EngineOperator, Work
from .morph import morph
from .props import CHAIN_METHODS, analysis_options, morph_options, shown_options
from .recombine_ops import prepare_recombine
from .smooth_ops import landmark_vertices, prepare_smooth


class SHAPEBLEND_OT_morph(EngineOperator, bpy.types.Operator):
    """Make a new object that morphs the source model into the target model, driven by one Morph slider"""
    bl_idname = "shapeblend.morph"
    bl_label = "Create Morph"
    bl_options = {'REGISTER', 'UNDO'}

    __annotations__ = {
        "source": bpy.props.StringProperty(
            name="Source", description="The model the morph starts from: an object or collection name (empty: the "
                                       "active object)"),
        "target": bpy.props.StringProperty(
            name="Target", description="The model the morph ends at: an object or collection name (empty: the other "
                                       "selected object)"),
        **morph_options(),
    }

    @classmethod
    def poll(cls, context):
        if context.mode not in {'OBJECT', 'EDIT_MESH'}:
            poll_message(cls, "Switch to Object Mode to create a morph")
            return False
        return cls.poll_engine(context)

    def draw(self, context):
        """The redo panel (F9): the chosen method's settings only."""
        column = self.layout.column()
        for name in ("source", "target", "targets", *shown_options(self)):
            if name != "targets" or self.method in CHAIN_METHODS:
                column.prop(self, name)
        if self.keyframe:
            row = column.row(align=True)
            row.prop(self, "frame_start")
            row.prop(self, "frame_end")

    def prepare(self, context) -> Work:
        if self.method == 'RECOMBINE':
            return prepare_recombine(self, context, _result_collection)
        if self.method == 'SMOOTH':
            return prepare_smooth(self, context, _result_collection)
        if self.method == 'CONTOUR':
            return prepare_contour(self, context, _result_collection)
        return self._prepare_pair(context)

    def _prepare_pair(self, context) -> Work:
        """VERTEX_BLEND, SPHERICAL: both models read here; the engine call; the result object."""
        start = time.perf_counter()
        # a new mesh made of both models' faces (their UVs, materials); the source topology keeps the source's mesh
        source_topology = self.method == 'SPHERICAL' and self.topology == 'SOURCE'
        combined = self.method == 'SPHERICAL' and not source_topology
        source_model, target_model = mesh_io.pick_models(context, self.source, self.target)
        reads = [mesh_io.read_model(context, source_model, self.part_source, self.use_modifiers)]
        try:
            reads.append(mesh_io.read_model(context, target_model, self.part_source, self.use_modifiers))
            source, target = reads
            keywords = dict(
                key_count=self.key_count, alignment=self.alignment.lower(),
                placement=self.placement.lower(), size=self.size.lower(),
                similarity_threshold=self.similarity_threshold, matching=self.matching.lower(),
                pairs=mesh_io.part_pairs_named(source, target, self.part_pairs),
                blend_parts=mesh_io.part_labels_named(source, self.blend_parts), relink=self.relink)
            if combined:
                keywords.update(fill_holes=self.fill_holes, vertex_blend_fallback=self.vertex_blend_fallback)
            elif source_topology:
                marks = [landmark_vertices(read) for read in reads]
                landmarks = [[marks[0][name], marks[1][name]] for name in sorted(set(marks[0]) & set(marks[1]))]
                keywords.update(topology="source", vertex_blend_fallback=self.vertex_blend_fallback,
                                landmarks=landmarks or None)
            else:
                bpy.data.meshes.remove(reads.pop().mesh)  # only its shape is needed
        except BaseException:
            for read in reads:
                bpy.data.meshes.remove(read.mesh)
            raise
        method = self.method.lower()
        names = (source_model.name, target_model.name)
        collection = _result_collection(context, source_model)

        def compute(progress):
            return morph(source.shape, target.shape, method=method, progress=progress, **keywords)

        def release():
            for read in reads:
                if read.mesh.users == 0:
                    bpy.data.meshes.remove(read.mesh)
            reads.clear()

        def finish(sequence):
            name = f"{names[0]}_to_{names[1]}"
            info = {"method": self.method, "source": names[0], "target": names[1],
                    "weights": [float(w) for w in sequence.weights]}
            try:
                if combined or sequence.corner_maps:  # (a refined source topology: new faces in the source's)
                    ob = shape_keys.write_recombined_object(context, sequence, reads[:1] if source_topology else reads,
                                                            name, collection=collection, info=info)
                    if source_topology:
                        shape_keys.carry_vertex_groups(ob, sequence, source)
                else:
                    ob = shape_keys.write_morph_object(context, sequence, source, name, collection=collection,
                                                       info=info)
            except Error as error:
                self.report({'ERROR'}, str(error))
                return {'CANCELLED'}
            finally:
                release()
            self._finish(context, ob)
            self.report({'INFO'}, summary(sequence, source, target, time.perf_counter() - start))
            return {'FINISHED'}

        label = f"{self.method.replace('_', ' ').title()} morph of '{names[0]}' into '{names[1]}'"
        return Work(label, compute, finish, release)

    def _finish(self, context, ob):
        """Animates the result if asked and makes it the selected, active object."""
        if self.keyframe:
            shape_keys.keyframe_morph(ob, self.frame_start, self.frame_end)
        if context.mode == 'OBJECT':  # in edit mode, leave the object being edited active
            for other in context.selected_objects:
                other.select_set(False)
            context.view_layer.objects.active = ob
            ob.select_set(True)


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


def group_names(report, source, target) -> str:
    """The groups of report["matching"]["pairs"] (pairs with several parts on a side) by part name, e.g.
    " as groups body → fuselage + wing + tail"; empty when every pair is one-to-one."""
    def names(read, labels, shown=4):  # (a status line: at most `shown` names per side, 3 groups)
        named = " + ".join(read.part_names.get(label, str(label)) for label in labels[:shown])
        return named + (f" + {len(labels) - shown} more" if len(labels) > shown else "")
    groups = [f"{names(source, s)} → {names(target, t)}" for s, t, _ in report["matching"]["pairs"]
              if len(s) > 1 or len(t) > 1]
    more = f"; {len(groups) - 3} more groups" if len(groups) > 3 else ""
    return f" as groups {'; '.join(groups[:3])}{more}" if groups else ""


def summary(sequence, source, target, seconds: float) -> str:
    """One line for the status bar: what matched, how the target was placed, how close w = 1 got."""
    report = sequence.report
    pairs = report["matching"]["pairs"]
    matched = sum(len(source_parts) for source_parts, _, _ in pairs)
    if report["method"] == "spherical" and report.get("topology") == "source":
        fallbacks = sum(pair["vertex_blend"] for pair in report["pairs"])
        added = sequence.vertex_count - source.shape.vertex_count
        detail = (f"the source's mesh{f' with {added} vertices added' if added else ''}, w=1 within "
                  f"{100 * report['hausdorff']:.2g} % of the target's size"
                  + (f", {fallbacks} pair(s) by the vertex blend" if fallbacks else ""))
    elif report["method"] == "spherical":
        fallbacks = sum(pair["vertex_blend"] for pair in report["pairs"])
        detail = (f"{sequence.vertex_count} vertices in the combined meshes"
                  + (f", {fallbacks} pair(s) by the vertex blend" if fallbacks else ""))
    else:
        worst = max((d["max_distance"] for d in report["deviations"]), default=0.0)
        detail = f"w=1 within {worst:.3g} of the target parts"
    return (f"Morph '{source.model.name}' → '{target.model.name}': {len(sequence.weights)} keys, "
            f"{matched} of {source.shape.part_count} parts matched{group_names(report, source, target)} "
            f"({len(report['blended_parts'])} blend), "
            f"alignment {report['alignment']['candidate']}, {detail}, "
            f"engine {report['timings_ms']['total']:.0f} ms, total {1000 * seconds:.0f} ms")


# ---- shape analysis (Jain et al. 2012 §3.1) --------------------------------------------

class SHAPEBLEND_OT_analyze(EngineOperator, bpy.types.Operator):
    """Find the parts of the selected models, how they touch, their symmetry and part hierarchy (needed by
    Recombine); the result is kept in the file and shown on a coloured copy next to each model"""
    bl_idname = "shapeblend.analyze"
    bl_label = "Analyze"
    bl_options = {'REGISTER', 'UNDO'}

    __annotations__ = {
        "target": bpy.props.StringProperty(
            name="Models", description="Names of the objects or collections to analyse, separated by ';' (empty: "
                                       "the selected objects)"),
        **analysis_options(),
    }

    @classmethod
    def poll(cls, context):
        if context.mode not in {'OBJECT', 'EDIT_MESH'}:
            poll_message(cls, "Switch to Object Mode to analyse models")
            return False
        return cls.poll_engine(context)

    def draw(self, context):
        column = self.layout.column()
        column.prop(self, "target")
        for name in analysis_options():
            if name != "part_count" or self.part_source == 'AUTOMATIC':
                column.prop(self, name)

    def prepare(self, context) -> Work:
        start = time.perf_counter()
        models, skipped = pick_analysis_models(context, self.target)
        use_file = context.scene.shapeblend.analysis.cache_next_to_blend
        lookups, failures = [], list(skipped)
        try:
            for model in models:
                try:
                    lookups.append(analysis_cache.look_up(context, model, self, use_file=use_file))
                except Error as error:
                    failures.append(_failure(model, error))
        except BaseException:
            _release(lookups)
            raise

        failed: list = []  # lookups whose analysis failed: their read copies are removed on the main thread

        models_read = tuple(lookups)  # (release() may empty `lookups` while the worker still runs)

        def compute(progress):
            analysed = []
            for number, lookup in enumerate(models_read):
                def step(fraction, stage, number=number):
                    return progress((number + fraction) / len(models_read), stage)
                try:
                    analysed.append(analysis_cache.analyze_missing(lookup, step))
                except CancelledError:
                    raise
                except Error as error:  # this model fails, the others go on
                    failures.append(_failure(lookup.model, error))
                    failed.append(lookup)
            return analysed

        def release():
            _release(lookups)

        def finish(analysed):
            _release(failed)
            return self._finish(context, [analysis_cache.settle(lookup) for lookup in analysed], failures, start)

        return Work(f"Analysis of {len(lookups)} model{'s' if len(lookups) != 1 else ''}", compute, finish, release)

    def _finish(self, context, results: list, failures: list, start: float):
        settings = context.scene.shapeblend.analysis
        if not results:
            self.report({'ERROR'}, "; ".join(failures))
            return {'CANCELLED'}
        _forget_deleted_models(settings)
        lines = []
        for number, cached in enumerate(results):
            name = cached.read.model.name
            try:
                preview = analysis_preview.build(context, cached.analysis, cached.read, name, colour=False,
                                                 info={"from_cache": cached.from_cache, "cache_key": cached.key})
            except BaseException:
                for later in results[number + 1:]:
                    bpy.data.meshes.remove(later.read.mesh)
                raise
            levels = cached.analysis.hierarchy  # (a copy of every node: fetched once)
            line = analysis_summary(name, cached, len(levels))
            record_analysis(settings, name, cached, preview, line, time.perf_counter() - start, levels)
            lines.append(line)
        settings.active_model = settings.models.find(results[0].read.model.name)  # the active object's model
        for failure in failures:
            self.report({'WARNING'}, f"not analysed: {failure}")
        self.report({'INFO'}, " | ".join(lines) + f" ({1000 * (time.perf_counter() - start):.0f} ms in all)")
        return {'FINISHED'}


def _failure(model, error) -> str:
    return f"'{model.name}': {error}" if model.name not in str(error) else str(error)


def _release(lookups: list):
    """Removes the read copies of models whose analysis is not going to be used."""
    for lookup in lookups:
        if lookup.read.mesh is not None and lookup.read.mesh.users == 0:
            bpy.data.meshes.remove(lookup.read.mesh)
    lookups.clear()


class SHAPEBLEND_OT_clear_analysis_cache(bpy.types.Operator):
    """Forget the cached analyses (of the named model, or all of them): the next Analyze recomputes"""
    bl_idname = "shapeblend.clear_analysis_cache"
    bl_label = "Clear Analysis Cache"
    bl_options = {'REGISTER', 'UNDO'}

    __annotations__ = {
        "target": bpy.props.StringProperty(name="Model", description="Model name (empty: every cached analysis)"),
    }

    def execute(self, context):
        removed = analysis_cache.clear(self.target or None)
        self.report({'INFO'}, f"removed {removed} cached analys{'i' if removed == 1 else 'e'}s")
        return {'FINISHED'}


def pick_analysis_models(context, names: str = "") -> tuple[list, list]:
    """The models to analyse and the reasons for what was left out.

    names: object or collection names separated by ';' (each must exist and hold meshes). Without
    names: the selected objects, a selected hierarchy being one model (children of a selected
    object belong to it) and a selected preview standing for its model; selected objects that are
    neither meshes nor parents of meshes are left out, and an error is raised when nothing is left."""
    if names.strip():
        models = [mesh_io.find_model(name.strip(), "model") for name in names.split(";") if name.strip()]
        return _distinct(models), []
    selected = list(context.selected_objects or [])
    active = context.active_object
    if active in selected:  # the active model first (the panel shows it)
        selected.remove(active)
        selected.insert(0, active)
    if not selected:
        raise InvalidInputError("nothing is selected: select the objects to analyse (a mesh, a parent of meshes), "
                                "or give their names")
    models, skipped, taken = [], [], set()
    for ob in _preview_models(selected):
        if isinstance(ob, str):  # a preview: its model, by name
            if ob in bpy.data.objects or ob in bpy.data.collections:
                models.append(mesh_io.find_model(ob, "model"))
            continue
        if any(parent in selected for parent in _parents(ob)):
            continue  # part of a selected hierarchy
        try:
            models.append(mesh_io.model_of_object(ob, "selected object"))
        except InvalidInputError as error:
            skipped.append(str(error))
    distinct = []
    for model in _distinct(models):  # an object picked both alone and within a picked hierarchy: once
        if not set(model.objects) & taken:
            taken.update(model.objects)
            distinct.append(model)
    models = distinct
    if not models:
        raise InvalidInputError("; ".join(skipped) or "nothing to analyse among the selected objects")
    return models, skipped


def _preview_models(selected):
    """`selected` with preview objects replaced by their model's name (once)."""
    seen = set()
    for ob in selected:
        marker = ob.get(analysis_preview.MARKER)
        if marker is not None and "model" in marker:
            name = str(marker["model"])
            if name not in seen:
                seen.add(name)
                yield name
        else:
            yield ob


def _parents(ob):
    while ob.parent is not None:
        ob = ob.parent
        yield ob


def _distinct(models):
    out, names = [], set()
    for model in models:
        if model.name not in names:
            names.add(model.name)
            out.append(model)
    return out


def analysis_summary(name: str, cached, level_count: int | None = None) -> str:
    """One line per model: parts, contacts, symmetry, hierarchy, where the analysis came from."""
    a = cached.analysis
    symmetry = a.symmetry
    pairs = sum(len(touching) for touching in a.adjacency) // 2
    kind = symmetry["kind"]
    sym = "no symmetry" if kind == "none" else f"{kind} symmetry (support {100 * symmetry['support']:.0f} %)"
    timings = a.timings_ms
    engine = (f"sampling {timings['sampling']:.0f}, contacts {timings['contacts']:.0f}, symmetry "
              f"{timings['symmetry']:.0f}, hierarchy {timings['hierarchy']:.0f} ms")
    if cached.from_cache:
        source = (f"from cache ({'file next to the .blend' if cached.where == 'file' else '.blend'}, "
                  f"{1000 * cached.seconds:.0f} ms; analysed in {timings['total']:.0f} ms: {engine})")
    else:
        source = f"analysed in {timings['total']:.0f} ms ({engine})"
    return (f"'{name}': {a.part_count} parts, {pairs} contacts, {sym}, {len(a.hierarchy) if level_count is None else level_count} hierarchy levels, "
            f"{source}")


def record_analysis(settings, name: str, cached, preview, summary_line: str, seconds: float, levels=None):
    """Fills the panel's browsing state (props.ShapeblendAnalysedModel) for the model `name`."""
    a = cached.analysis
    item = settings.models.get(name)
    if item is None:
        item = settings.models.add()
        item.name = name
    item.preview = preview.preview
    item.collection = preview.collection
    item.cache_key = cached.key
    item.from_cache = cached.from_cache
    item.engine_ms = float(a.timings_ms["total"])
    item.analysis_ms = 1000.0 * cached.seconds
    item.total_ms = 1000.0 * seconds
    item.summary = summary_line
    item.part_count = a.part_count
    symmetry = a.symmetry
    item.symmetry = _symmetry_label(symmetry)
    names = part_display_names(a)
    item.nodes.clear()
    levels = a.hierarchy if levels is None else levels
    for level, nodes in enumerate(levels):
        for index, node in enumerate(nodes):
            row = item.nodes.add()
            row.name = f"{level}.{index}"
            row.level, row.index, row.parent = level, index, int(node["parent"])
            row.children = " ".join(str(c) for c in node["children"])
            row.parts = " ".join(str(p) for p in node["parts"])
            row.part_names = _names_label([names[p] for p in node["parts"]])
            row.symmetry = _symmetry_label(node["symmetry"])
            row.area = float(node["area"])
    item.level_count = len(levels)
    if item.level > max(len(levels) - 1, 0):
        item.level = max(len(levels) - 1, 0)
    first = next((i for i, node in enumerate(item.nodes) if node.level == item.level), 0)
    if item.active_node != first:
        item.active_node = first  # its update colours the preview, the first node of the level highlighted
    else:
        analysis_preview.highlight_node(item)
    return item


def _forget_deleted_models(settings):
    """Drops the panel's records, and the previews, of models deleted or renamed since they were analysed."""
    for index in reversed(range(len(settings.models))):
        name = settings.models[index].name
        if name not in bpy.data.objects and name not in bpy.data.collections:
            analysis_preview.remove(name)
            settings.models.remove(index)


def part_display_names(analysis) -> list[str]:
    """A name for every part: the model's (objects, materials, vertex groups) or "part <p>"."""
    names = analysis.part_names
    return [names.get(int(label), f"part {p}") for p, label in enumerate(analysis.part_labels)]


def _names_label(names: list[str], shown: int = 8) -> str:
    """Up to `shown` names, then how many more (a root node may hold thousands of parts)."""
    if len(names) <= shown:
        return ", ".join(names)
    return ", ".join(names[:shown]) + f" and {len(names) - shown} more"


def _symmetry_label(symmetry) -> str:
    kind = symmetry["kind"]
    if kind == "none":
        return "none"
    detail = f" {symmetry['angle'] * 57.29577951308232:.0f}°" if kind == "rotation" else ""
    return f"{kind}{detail} {100 * symmetry['support']:.0f} %"


# ---- live preview (recombination, smooth) -----------------------------------------------

def _live_result(cls, context):
    """The active object if it is a result whose plan is in memory (else None, with the poll message)."""
    ob = context.active_object
    if ob is None or "shapeblend" not in ob:
        poll_message(cls, "Select a morph result (an object made by Create Morph)")
        return None
    if live_preview.plan_of(ob) is None:
        poll_message(cls, "This morph has no live preview in memory (only Recombine and Smooth have one, "
                                    "and only until the file is closed): run Create Morph again")
        return None
    if context.mode != 'OBJECT':
        poll_message(cls, "Switch to Object Mode")
        return None
    return ob


class SHAPEBLEND_OT_live_preview(bpy.types.Operator):
    """Show the exact in-between at the Morph value (on), or the mix of the stored shape keys (off)"""
    bl_idname = "shapeblend.live_preview"
    bl_label = "Live Preview"
    bl_options = {'REGISTER', 'UNDO'}

    __annotations__ = {
        "enable": bpy.props.BoolProperty(name="Enable", default=True,
                                         description="On: the exact in-between; off: the mix of the stored keys"),
    }

    @classmethod
    def poll(cls, context):
        return _live_result(cls, context) is not None

    def execute(self, context):
        live_preview.set_showing(context.active_object, self.enable)
        return {'FINISHED'}


class SHAPEBLEND_OT_bake_keys(bpy.types.Operator):
    """Store the morph's exact in-betweens as its shape keys (as many as Keys, evenly spaced) and show them;
    the live preview ends"""
    bl_idname = "shapeblend.bake_keys"
    bl_label = "Bake Keys"
    bl_options = {'REGISTER', 'UNDO'}

    __annotations__ = {
        "key_count": bpy.props.IntProperty(name="Keys", default=6, min=2, max=256,
                                           description="Shape keys from source to target, both included"),
    }

    @classmethod
    def poll(cls, context):
        ob = _live_result(cls, context)
        if ob is not None and ob.type == 'CURVE':
            poll_message(cls, "A contour morph's keys are baked when it is made: run Create Morph with more Keys")
            return False
        return ob is not None

    def invoke(self, context, event):
        if not self.properties.is_property_set("key_count"):
            self.key_count = max(len(shape_keys.baked_key_blocks(context.active_object)), 2)
        return self.execute(context)

    def execute(self, context):
        ob = context.active_object
        weights = np.linspace(0.0, 1.0, self.key_count)
        local = np.stack([live_preview.local_positions(ob, w).copy() for w in weights])
        live_preview.forget(ob)
        shape_keys.write_keys(ob, local, weights)
        info = ob.get("shapeblend")
        if info is not None:
            info["weights"] = [float(w) for w in weights]
        ob.update_tag()
        self.report({'INFO'}, f"'{ob.name}': {self.key_count} keys baked from the live preview")
        return {'FINISHED'}
