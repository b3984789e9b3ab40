"""2D contour blending in Blender (seed 002 §2.1, issue 15): Curve and Text key shapes in, a Curve result
out whose slice changes topology.

What the operator makes (`<source>_to_<target>`, in the source's collection, at its transform):

* the result, a Curve object with the `morph` slider (0..1), filled as Blender fills 2D curves and with
  the source's bevel, extrude, offset, resolution and materials. While the add-on runs it holds the
  I-mesh's exact slice at `morph` (live_preview re-slices on every change);
* its children `<name> key <k>`, one Curve object per baked weight w_k holding that slice; a driver on
  each one's hide_viewport and hide_render shows it exactly while `morph` is nearer to w_k than to any
  other baked weight and the live slice is off (`live or not (lo <= morph < hi)`: a simple expression,
  evaluated without Python, so it also works in a file opened without the add-on or with scripts off);
* its child `<name> I-mesh`, the I-mesh as a mesh (the paper's Fig. 1c: z = t times the contours' size,
  hidden), which also keeps the exact (x, y, t) in float64, the key times and the sweep: the live
  slice is computed from it, so a saved file reopened with the add-on slices again.
"""
from __future__ import annotations

import time

import bpy
import numpy as np

from . import compat, curve_io, live_preview, mesh_io
from ._core import Error, InvalidInputError
from .contours import SWEEP_AXES, blend_contours, sliceable_imesh
from .jobs import Work
from .live_preview import SHOWING_PROPERTY
from .shape_keys import MORPH_PROPERTY

#: A contour result's child, marked with its role: {"role": "key", "weight": w} or {"role": "imesh"}.
CHILD_PROPERTY = "shapeblend_contour"
#: On the I-mesh's mesh: the exact (N·3) float64 x, y, t; the key times; the sweep (axis, strength).
IMESH_XYT, IMESH_KEY_TIMES, IMESH_SWEEP = "shapeblend_xyt", "shapeblend_key_times", "shapeblend_sweep"
IMESH_DIAGONALS = "shapeblend_diagonals"
#: Curve settings carried from the source to the result and its keys (where both have them).
CARRIED = ("resolution_u", "render_resolution_u", "fill_mode", "extrude", "bevel_depth", "bevel_resolution",
           "offset", "bevel_mode", "use_fill_caps", "use_fill_deform", "taper_radius_mode", "twist_mode",
           "twist_smooth", "bevel_factor_start", "bevel_factor_end", "use_map_taper")


def pick_contour_chain(context, source: str, target: str, targets: str) -> list:
    """[source, target, …] objects: by name (targets: names separated by ';', the middle keys first),
    or the active object and the other selected one. Every one must be a Curve or Text object."""
    names = [name.strip() for name in targets.split(";") if name.strip()]
    if names and target and target != names[0]:
        raise InvalidInputError(f"give the targets either as target ('{target}') or as the list targets "
                                f"('{targets}'), not both")
    chain = [_named(source, "source") if source else context.active_object]
    if chain[0] is None:
        raise InvalidInputError("nothing is selected: select the source (active) and the target curve, or give "
                                "their names")
    if names:
        chain += [_named(name, f"target {i + 1}") for i, name in enumerate(names)]
    elif target:
        chain.append(_named(target, "target"))
    else:
        others = [ob for ob in context.selected_objects or [] if ob is not chain[0]]
        if len(others) != 1:
            raise InvalidInputError(f"select exactly one target curve besides the active source '{chain[0].name}' "
                                    f"(found {len(others)}), or give the target's name")
        chain.append(others[0])
    for i, ob in enumerate(chain):
        if not curve_io.is_curve_object(ob):
            raise InvalidInputError(f"'{ob.name}' is a {ob.type.lower()} object: the Contour method morphs Curve and "
                                    "Text objects only (do not mix them with meshes; use another method for meshes)")
        if ob in chain[:i]:
            raise InvalidInputError(f"'{ob.name}' is given twice: every key shape must be a different object")
    return chain


def _named(name: str, role: str):
    ob = bpy.data.objects.get(name)
    if ob is None:
        raise InvalidInputError(f"there is no object named '{name}' (given as {role})")
    return ob


def contour_keywords(operator) -> dict:
    """blend_contours' keywords for the operator's (or the panel's) settings."""
    sweep = None
    if operator.transition == 'SWEEP':
        sign, axis = operator.sweep_axis[0], operator.sweep_axis[1].lower()
        if axis not in ("x", "y"):
            raise InvalidInputError(f"a contour sweep runs along X or Y (the curves' plane), not {operator.sweep_axis}")
        sweep = (axis, operator.sweep_strength if sign == '+' else -operator.sweep_strength)
    return dict(subdivision=operator.contour_subdivision, optimize=True, key_count=operator.key_count,
                sharp=operator.sharp_angle if operator.sharp_angle > 0 else None, sweep=sweep)


def prepare_contour(operator, context, result_collection=None) -> Work:
    """SHAPEBLEND_OT_morph.prepare for method CONTOUR: the key curves read here (nothing is made), the
    engine on the worker, the result objects at the end."""
    start = time.perf_counter()
    chain = pick_contour_chain(context, operator.source, operator.target, operator.targets)
    keys = [curve_io.object_loops(context, ob) for ob in chain]
    keywords = contour_keywords(operator)
    names = [ob.name for ob in chain]
    source = chain[0]
    collection = None if result_collection is None else result_collection(context, mesh_io.Model(source.name, [source],
                                                                                                  False))
    live = operator.live_preview

    def compute(_progress):  # (one engine call of some ms: no progress to report)
        return blend_contours(keys, **keywords)

    def finish(sequence):
        try:
            ob = write_contour_result(context, sequence, source, "_to_".join(names), collection,
                                      info={"method": 'CONTOUR', "source": names[0], "target": names[-1],
                                            "chain": names, "weights": [float(w) for w in sequence.weights],
                                            "live_preview": bool(live)}, sweep=keywords["sweep"])
            if live:
                live_preview.attach(ob, stored_plan(ob))
        except Error as error:
            operator.report({'ERROR'}, str(error))
            return {'CANCELLED'}
        operator._finish(context, ob)
        loops = [len(s) for s in sequence.baked]
        report = sequence.report
        operator.report({'INFO'}, f"Contour morph {' → '.join(names)}: {len(sequence.weights)} keys (loops "
                                  f"{' '.join(map(str, loops))}), I-mesh {report['vertices']} vertices, engine "
                                  f"{report['timings_ms']['total']:.0f} ms, total "
                                  f"{1000 * (time.perf_counter() - start):.0f} ms")
        if report["invalid_slices"]:
            operator.report({'WARNING'}, "the in-betweens at w = " + ", ".join(f"{w:g}" for w in report["invalid_slices"])
                            + " cross themselves (outlines too different for the blend's correspondence): add a "
                              "middle key curve (Targets) closer to both")
        return {'FINISHED'}

    return Work(f"Contour morph of {' → '.join(names)}", compute, finish)


# ---- writing -------------------------------------------------------------------------

def write_contour_result(context, sequence, source, name: str, collection, info: dict, sweep=None):
    """The result curve, its baked key curves (driven visibility) and its I-mesh object; returns the result."""
    target_collection = collection or context.collection
    curve = _new_curve(name, source)
    ob = bpy.data.objects.new(name, curve)
    target_collection.objects.link(ob)
    ob.matrix_world = source.matrix_world.copy()
    ob[MORPH_PROPERTY] = 0.0
    ob.id_properties_ui(MORPH_PROPERTY).update(min=0.0, max=1.0, soft_min=0.0, soft_max=1.0,
                                               description="Morph: 0 is the source, 1 the end of the sequence")
    ob[SHOWING_PROPERTY] = 0
    info = dict(info, key_times=[float(t) for t in sequence.key_times])
    if sweep is not None:
        info["sweep"] = {"axis": sweep[0], "strength": float(sweep[1])}
    ob["shapeblend"] = info
    weights = np.asarray(sequence.weights, np.float64)
    bounds = np.r_[-np.inf, (weights[1:] + weights[:-1]) / 2, np.inf]
    for k, (w, loops) in enumerate(zip(weights, sequence.baked)):
        key = bpy.data.objects.new(f"{name} key {k}", _new_curve(f"{name} key {k}", source, loops))
        key[CHILD_PROPERTY] = {"role": "key", "weight": float(w)}
        _link_child(key, ob, target_collection)
        for path in ("hide_viewport", "hide_render"):
            _drive_hidden(key, path, ob, bounds[k], bounds[k + 1])
    _link_child(_imesh_object(f"{name} I-mesh", sequence, sweep), ob, target_collection)
    return ob  # (its curve stays empty, the key children showing, until the live slice takes over)


def _new_curve(name: str, source, loops=()):
    """A 2D curve with the source's settings and materials, holding `loops` as closed poly splines."""
    curve = bpy.data.curves.new(name, 'CURVE')
    curve.dimensions = '2D'
    data = source.data
    for attribute in CARRIED:
        if hasattr(data, attribute) and hasattr(curve, attribute):
            try:
                setattr(curve, attribute, getattr(data, attribute))
            except (TypeError, AttributeError, ValueError):
                pass  # (a text's value a curve does not take)
    for material in data.materials:
        curve.materials.append(material)
    curve_io.write_loops(curve, loops)
    return curve


def _link_child(child, parent, collection):
    collection.objects.link(child)
    child.parent = parent  # (identity parent inverse: the child sits exactly on the result)


def _drive_hidden(ob, path: str, result, lo: float, hi: float):
    """ob.<path> = live or not (lo <= morph < hi), driven by the result's properties (a simple expression)."""
    driver = ob.driver_add(path).driver
    curve = ob.animation_data.drivers.find(path)
    while curve.modifiers:  # pass the expression's value through unchanged
        curve.modifiers.remove(curve.modifiers[0])
    while curve.keyframe_points:  # (5.0's new driver curves come with keyframes of their own)
        curve.keyframe_points.remove(curve.keyframe_points[0])
    driver.type = 'SCRIPTED'
    for variable_name, prop in (("morph", MORPH_PROPERTY), ("live", SHOWING_PROPERTY)):
        variable = driver.variables.new()
        variable.name, variable.type = variable_name, 'SINGLE_PROP'
        variable.targets[0].id_type = 'OBJECT'
        variable.targets[0].id = result
        variable.targets[0].data_path = f'["{prop}"]'
    tests = ([f"morph < {lo!r}"] if np.isfinite(lo) else []) + ([f"morph >= {hi!r}"] if np.isfinite(hi) else [])
    driver.expression = " or ".join(["live > 0.5", *tests])


def _imesh_object(name: str, sequence, sweep):
    """The I-mesh as a hidden mesh object: (x, y, t · size), plus its exact float64 data on the mesh."""
    xyt = np.asarray(sequence.vertices, np.float64)
    size = float(np.linalg.norm(np.ptp(xyt[:, :2], axis=0))) or 1.0
    shown = xyt.copy()
    shown[:, 2] *= size
    triangles = np.asarray(sequence.triangles, np.int64)
    mesh = mesh_io.new_mesh(name, shown.astype(np.float32), triangles.ravel(),
                            np.arange(0, 3 * len(triangles) + 1, 3, dtype=np.int64), validate=False)
    mesh[IMESH_XYT] = xyt.ravel().tolist()
    mesh[IMESH_KEY_TIMES] = [float(t) for t in sequence.key_times]
    mesh[IMESH_DIAGONALS] = np.asarray(sequence.diagonals, np.int32).tolist()
    mesh[IMESH_SWEEP] = [-1.0, 0.0] if sweep is None else [float(SWEEP_AXES[sweep[0]]), float(sweep[1])]
    ob = bpy.data.objects.new(name, mesh)
    ob[CHILD_PROPERTY] = {"role": "imesh", "t_scale": size}
    ob.hide_viewport = ob.hide_render = True
    ob.display_type = 'WIRE'
    return ob


def children(result, role: str) -> list:
    """The result's children of `role` ("key", in weight order, or "imesh")."""
    found = [c for c in result.children if CHILD_PROPERTY in c and c[CHILD_PROPERTY]["role"] == role]
    return sorted(found, key=lambda c: c[CHILD_PROPERTY].get("weight", 0.0))


def stored_plan(result):
    """The sliceable I-mesh of a contour result, from its I-mesh object (None without one): an object
    with slice(w) -> list of (n, 2) loops, the blend that made it bit for bit."""
    imesh = children(result, "imesh")
    if not imesh:
        return None
    mesh = imesh[0].data
    if IMESH_XYT not in mesh:
        return None
    xyt = np.asarray(mesh[IMESH_XYT].to_list(), np.float64).reshape(-1, 3)
    if len(xyt) != len(mesh.vertices):
        raise InvalidInputError(f"the I-mesh of '{result.name}' was edited: its live slice cannot be computed "
                                "(run the morph again)")
    axis, strength = mesh[IMESH_SWEEP]
    sweep = None if axis < 0 else ("xy"[int(axis)], float(strength))
    diagonals = mesh[IMESH_DIAGONALS].to_list() if IMESH_DIAGONALS in mesh else ()
    return sliceable_imesh(xyt, compat.corner_vertices(mesh).reshape(-1, 3), list(mesh[IMESH_KEY_TIMES]), sweep,
                           diagonals)


def is_contour_result(ob) -> bool:
    info = ob.get("shapeblend") if ob is not None else None
    return ob is not None and ob.type == 'CURVE' and info is not None and info.get("method") == 'CONTOUR'
