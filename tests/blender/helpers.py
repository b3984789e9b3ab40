"""Small helpers of the add-on tests: enable the add-on, build objects from shapeblend.samples, read
positions back. Importing this module enables the add-on (and raises if that fails)."""
from __future__ import annotations

import importlib
import os
import pkgutil
import sys

import bpy  # first: in the bpy-module host, importing bpy is what makes addon_utils importable
import addon_utils
import numpy as np

#: The add-on's module: "shapeblend" (the legacy add-on of Blender 3.4, or the package on sys.path), or the
#: extension's "bl_ext.user_default.shapeblend" (run_in_extension_host.py sets SHAPEBLEND_ADDON).
ADDON = os.environ.get("SHAPEBLEND_ADDON", "shapeblend")
#: The built extension file when the tests run in an extension host (None otherwise).
EXTENSION = os.environ.get("SHAPEBLEND_EXTENSION") if ADDON != "shapeblend" else None


def enable_addon():
    """Enables the add-on like the preferences do (without saving the preferences); raises with
    the reason when that fails, so a broken build or installation cannot pass silently."""
    errors = []
    module = addon_utils.enable(ADDON, default_set=False, handle_error=errors.append)
    if module is None or errors:
        reason = repr(errors[0]) if errors else "the module was not found on sys.path or in the add-on folders"
        raise RuntimeError(f"addon_utils.enable({ADDON!r}) failed: {reason}") from (errors[0] if errors else None)
    if not hasattr(bpy.types.Scene, "shapeblend"):
        raise RuntimeError(f"{ADDON!r} was enabled but did not register bpy.types.Scene.shapeblend")
    return module


def _alias_as_shapeblend(real: str):
    """Makes `import shapeblend[.x]` give the extension's own modules (bl_ext.<repo>.shapeblend[.x]): the
    tests import the add-on by its package name, and must reach the very modules Blender runs."""
    package = importlib.import_module(real)
    sys.modules["shapeblend"] = package
    for info in pkgutil.iter_modules(package.__path__):
        sys.modules[f"shapeblend.{info.name}"] = importlib.import_module(f"{real}.{info.name}")


enable_addon()
if ADDON != "shapeblend":
    _alias_as_shapeblend(ADDON)

from shapeblend import mesh_io  # noqa: E402  (imported by enabling the add-on)
from shapeblend.shape_keys import MORPH_PROPERTY  # noqa: E402


# ---- building -------------------------------------------------------------------------

def add_sample(sample, name: str, *, collection=None, location=None, rotation=None, scale=None, parent=None):
    """An object `name` with a new mesh of `sample` (a samples.SampleMesh), linked to `collection`
    (default: the scene's collection)."""
    mesh = mesh_io.new_mesh(name, sample.vertices, sample.face_indices, sample.face_offsets)
    return add_object(name, mesh, collection=collection, location=location, rotation=rotation, scale=scale,
                      parent=parent)


def add_mesh(name: str, vertices, faces, edges=(), **placement):
    """An object from plain Python lists (Mesh.from_pydata), for meshes the samples do not make."""
    mesh = bpy.data.meshes.new(name)
    mesh.from_pydata([tuple(map(float, v)) for v in vertices], list(edges), [list(f) for f in faces])
    mesh.update()
    return add_object(name, mesh, **placement)


def add_object(name, data, *, collection=None, location=None, rotation=None, scale=None, parent=None):
    ob = bpy.data.objects.new(name, data)
    (collection or bpy.context.scene.collection).objects.link(ob)
    if parent is not None:
        ob.parent = parent
    if location is not None:
        ob.location = location
    if rotation is not None:
        ob.rotation_euler = rotation
    if scale is not None:
        ob.scale = scale
    bpy.context.view_layer.update()  # matrix_world from location/rotation/scale/parent
    return ob


def select(active, *others):
    """Selects `active` and `others` only, `active` being the active object."""
    for ob in bpy.context.view_layer.objects:
        ob.select_set(False)
    for ob in (active, *others):
        if ob is not None:
            ob.select_set(True)
    bpy.context.view_layer.objects.active = active


# ---- reading --------------------------------------------------------------------------

def matrix(ob) -> np.ndarray:
    return np.array(ob.matrix_world, dtype=np.float64).reshape(4, 4)


def to_world(co: np.ndarray, m: np.ndarray) -> np.ndarray:
    return co.astype(np.float64) @ m[:3, :3].T + m[:3, 3]


def to_local(co: np.ndarray, m: np.ndarray) -> np.ndarray:
    inverse = np.linalg.inv(m)
    return co.astype(np.float64) @ inverse[:3, :3].T + inverse[:3, 3]


def mesh_vertices(mesh) -> np.ndarray:
    """(V, 3) float32 positions of a mesh's vertices (the base mesh, not the evaluated one)."""
    co = np.empty(len(mesh.vertices) * 3, dtype=np.float32)
    mesh.vertices.foreach_get("co", co)
    return co.reshape(-1, 3)


def key_vertices(key_block) -> np.ndarray:
    co = np.empty(len(key_block.data) * 3, dtype=np.float32)
    key_block.data.foreach_get("co", co)
    return co.reshape(-1, 3)


def evaluated_vertices(ob) -> np.ndarray:
    """(V, 3) float32 local positions of `ob` as the depsgraph evaluates it now (modifiers, shape keys,
    drivers applied)."""
    depsgraph = bpy.context.evaluated_depsgraph_get()
    evaluated = ob.evaluated_get(depsgraph)
    mesh = evaluated.to_mesh()
    try:
        return mesh_vertices(mesh).copy()
    finally:
        evaluated.to_mesh_clear()


def run_morph(source: str, target: str, **options):
    """bpy.ops.shapeblend.morph by names; returns the new object (the active one afterwards: a second
    morph of the same pair is called "…_to_….001")."""
    result = bpy.ops.shapeblend.morph(source=source, target=target, **options)
    assert result == {'FINISHED'}
    ob = bpy.context.view_layer.objects.active
    assert ob.name.split(".")[0] == f"{source}_to_{target}"
    return ob


def set_morph(ob, w: float):
    """Moves the slider. Writing an ID property does not tag the depsgraph: tag and update by hand."""
    ob[MORPH_PROPERTY] = float(w)
    ob.update_tag()
    bpy.context.view_layer.update()


def read(name: str, part_source: str = 'AUTO', use_modifiers: bool = True):
    """mesh_io.read_model of the object or collection `name`; its new mesh is removed right away."""
    model = mesh_io.find_model(name, "source")
    read_model = mesh_io.read_model(bpy.context, model, part_source, use_modifiers)
    bpy.data.meshes.remove(read_model.mesh)
    return read_model


def reference_sequence(source: str, target: str, **options):
    """The MorphSequence the operator should write for `source` -> `target`, computed independently
    through mesh_io and shapeblend.morph (default options: the operator's defaults)."""
    import shapeblend
    part_source = options.pop("part_source", 'AUTO')
    use_modifiers = options.pop("use_modifiers", True)
    source_read = read(source, part_source, use_modifiers)
    target_read = read(target, part_source, use_modifiers)
    return shapeblend.morph(source_read.shape, target_read.shape, **options)


def snapshot(ob) -> dict:
    """What the user sees of an object, to check that a morph leaves it as it was."""
    mesh = ob.data
    state = {
        "name": ob.name, "mesh": mesh.name, "users": mesh.users,
        "matrix": matrix(ob).tolist(),
        "vertices": mesh_vertices(mesh).tobytes(),  # bit for bit (NaN included)
        "polygons": len(mesh.polygons), "edges": len(mesh.edges), "loops": len(mesh.loops),
        "materials": [m.name if m else None for m in mesh.materials],
        "modifiers": [(m.name, m.type, m.show_viewport) for m in ob.modifiers],
        "vertex_groups": [g.name for g in ob.vertex_groups],
        "vertex_select": [v.select for v in mesh.vertices],
        "polygon_select": [p.select for p in mesh.polygons],
        "shape_keys": None,
        "evaluated": evaluated_vertices(ob).tobytes(),
    }
    if mesh.shape_keys:
        key = mesh.shape_keys
        state["shape_keys"] = {
            "use_relative": key.use_relative,
            "blocks": [(b.name, b.value, b.mute, key_vertices(b).tobytes()) for b in key.key_blocks],
        }
    return state


def ids() -> dict:
    """Names of the data-blocks a morph may create or leave behind."""
    return {kind: sorted(getattr(bpy.data, kind).keys()) for kind in ("objects", "meshes", "shape_keys", "actions")}


# ---- shape analysis -------------------------------------------------------------------

def run_analysis(target: str = "", **options):
    """bpy.ops.shapeblend.analyze (of `target`, else of the selection); returns the panel's record of the
    active analysed model (props.ShapeblendAnalysedModel), whose from_cache says where it came from."""
    result = bpy.ops.shapeblend.analyze(target=target, **options)
    assert result == {'FINISHED'}
    settings = bpy.context.scene.shapeblend.analysis
    name = target.split(";")[0].strip() if target else None
    return settings.models[name] if name else settings.models[settings.active_model]


def face_colours(mesh, attribute: str) -> np.ndarray:
    """(F, 4) colour of each face from a corner colour attribute (asserting one colour per face)."""
    corners = np.empty(len(mesh.loops) * 4, dtype=np.float32)
    mesh.color_attributes[attribute].data.foreach_get("color", corners)
    corners = corners.reshape(-1, 4)
    starts = np.empty(len(mesh.polygons), dtype=np.int32)
    sizes = np.empty(len(mesh.polygons), dtype=np.int32)
    mesh.polygons.foreach_get("loop_start", starts)
    mesh.polygons.foreach_get("loop_total", sizes)
    faces = corners[starts]
    assert np.array_equal(np.repeat(faces, sizes, axis=0), corners[np.concatenate(
        [np.arange(s, s + n) for s, n in zip(starts, sizes)])]), "a face has corners of different colours"
    return faces


def all_ids() -> dict:
    """ids() plus the other data-blocks an analysis may create (cache texts, collections, materials)."""
    kinds = ("objects", "meshes", "shape_keys", "actions", "texts", "collections", "materials")
    return {kind: sorted(getattr(bpy.data, kind).keys()) for kind in kinds}


# ---- panels -----------------------------------------------------------------------------

class FakeLayout:
    """Records what a panel or list row draws (draw() in background has no real UILayout to draw
    into) and checks that every property and list it shows exists."""

    def __init__(self, log):
        self.log = log

    def column(self, **_):
        return FakeLayout(self.log)

    row = box = column

    def label(self, **kwargs):
        self.log.append(("label", kwargs.get("text")))

    def prop(self, data, name, **_):
        if name.startswith('["'):
            assert name[2:-2] in data, name
        else:
            assert name in data.bl_rna.properties, name
        self.log.append(("prop", name))

    def template_list(self, list_id, _list_name, data, propname, active_data, active_propname, **_):
        assert propname in data.bl_rna.properties and active_propname in active_data.bl_rna.properties
        self.log.append(("list", list_id, propname))

    def operator(self, idname, **_):
        self.log.append(("operator", idname))
        return FakeOperatorProperties(self.log, idname)

    def separator(self, **_):
        pass

    def menu(self, menu_id, **_):
        assert hasattr(bpy.types, menu_id), menu_id
        self.log.append(("menu", menu_id))


def operator_properties(idname: str) -> dict:
    module, name = idname.split(".")
    rna = getattr(getattr(bpy.ops, module), name).get_rna_type()
    return {p.identifier: p for p in rna.properties if p.identifier != "rna_type"}


class FakeOperatorProperties:
    """The operator properties a panel sets on a button: each must exist and get a valid value."""

    def __init__(self, log, idname):
        object.__setattr__(self, "log", log)
        object.__setattr__(self, "properties", operator_properties(idname))

    def __setattr__(self, name, value):
        assert name in self.properties, f"the operator has no property {name!r}"
        prop = self.properties[name]
        if prop.type == 'ENUM':
            assert value in {item.identifier for item in prop.enum_items}, (name, value)
        elif prop.type == 'INT':
            assert isinstance(value, int) and prop.hard_min <= value <= prop.hard_max, (name, value)
        elif prop.type == 'FLOAT':
            assert isinstance(value, float) and prop.hard_min <= value <= prop.hard_max, (name, value)
        elif prop.type == 'BOOLEAN':
            assert isinstance(value, bool), (name, value)
        else:
            assert isinstance(value, str), (name, value)
        self.log.append(("set", name, value))


def draw_panel(panel_class) -> list:
    log = []
    panel = type("PanelStandIn", (), {"layout": FakeLayout(log)})()  # draw() only uses self.layout
    panel_class.draw(panel, bpy.context)
    return log
