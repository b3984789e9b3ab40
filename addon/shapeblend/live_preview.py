"""Live preview: while `morph` is dragged or frames play, a recombination or smooth result shows the
in-between its method computes for that weight (MorphSequence.plan.evaluate: the node swaps and the
contact enforcement at w, the I-mesh's slice at w), not only Blender's linear mix of the baked keys.

How: the plan stays in memory (this session only); the result gets one more shape key, LIVE_KEY,
after its baked keys, shown alone (the object's shape-key pin, `show_only_shape_key`). Before every
depsgraph evaluation (depsgraph_update_pre: a slider drag or a script's `ob["morph"] = w`) a handler
compares each live object's `morph` with the weight it shows and, when they differ, evaluates the plan
into that key and tags the mesh, so that this very evaluation shows it: one pass over the mesh per
change. After every update and frame change (post) the same check reads the *evaluated* `morph`
(keyframes and drivers are only known then) and writes what the first pass could not know, so that
Blender's second pass of that update shows it. The baked keys keep their values and mute flags (the
pin makes Blender copy the live key alone; muting them saves nothing, measured). Saving removes the
live key and the pin first (save_pre) and puts them back afterwards (save_post), so a saved file
holds only the baked keys and the driver:
it shows them when reopened, with or without the add-on. Loading a file ends every live preview of
the objects in it (their plans are not saved).

A contour result (contour_ops: a Curve object whose slices change topology, so no shape keys) goes the
same way with its curve instead of a live key: the plan is its stored I-mesh (slice(w) -> loops), shown
by writing the slice as the curve's splines and setting SHOWING_PROPERTY to 1, which its baked key
children's visibility drivers read (they hide then). Saving empties the curve and sets 0, so the file
shows the baked children; a reopened file's contour results are made live again from their I-mesh
objects (they hold everything the slice needs).
"""
from __future__ import annotations

import math
import random
from dataclasses import dataclass
from typing import Any

import bpy
import numpy as np
from bpy.app.handlers import persistent

from . import compat, curve_io
from ._core import Error

#: The custom property naming a live object's plan (this session's token; not written to files).
LIVE_PROPERTY = "shapeblend_live"
#: The shape key a live object shows (pinned), after its baked keys.
LIVE_KEY = "shapeblend live"
MORPH_PROPERTY = "morph"
#: On a contour result: 1 while its curve shows the live slice (its baked key children hide), else 0.
SHOWING_PROPERTY = "shapeblend_live_shown"


@dataclass
class _Live:
    plan: Any                   # _core.RecombinePlan or _core.SmoothPlan: evaluate(w, out, matrix) -> (N, 3) float32;
                                # for a curve _core.ContourBlend: slice(w) -> [(n, 2) loops]
    name: str                   # the object's name when it was made live (found again by token if renamed)
    local_from_world: Any       # (4, 4): world -> the object's local frame, as its keys were written (None: curve)
    local: Any                  # (N, 3) float32 buffer (None: curve)
    shown: float = math.nan     # the weight the live key holds
    saving: bool = False        # save_pre took the live key out
    was_showing: bool = False   # ... while it was shown


_PLANS: dict[int, _Live] = {}
_next_token = [random.randrange(1, 2**30)]  # IDProperty ints are 32-bit; random: autosaved files carry old tokens


def attach(ob, plan) -> bool:
    """Makes `ob`, a result written by shape_keys from the sequence of `plan` (or a contour result and its
    stored I-mesh), show plan's in-betweens. Its keys are in the local frame of its world matrix now.
    Returns False (nothing changed) without a plan or shape keys."""
    curve = ob.type == 'CURVE'
    if plan is None or (not curve and ob.data.shape_keys is None):
        return False
    if curve:
        live = _Live(plan, ob.name, None, None)
    else:
        count = len(ob.data.vertices)
        if plan.vertex_count != count:
            raise RuntimeError(f"the plan has {plan.vertex_count} vertices, '{ob.name}' {count}")
        live = _Live(plan, ob.name, np.linalg.inv(np.array(ob.matrix_world, dtype=np.float64)),
                     np.empty((count, 3), np.float32))
    forget(ob)
    token = _next_token[0]
    _next_token[0] = token % (2**31 - 2) + 1
    _forget_unused()
    _PLANS[token] = live
    ob[LIVE_PROPERTY] = token
    set_showing(ob, True)
    return True


def set_showing(ob, on: bool):
    """Shows the plan's in-betweens on `ob` (on) or its baked keys (off); the plan stays available."""
    if on and plan_of(ob) is None:
        raise RuntimeError(f"'{ob.name}' has no plan in memory")
    if on:
        _add_live_key(ob)
        _PLANS[ob[LIVE_PROPERTY]].shown = math.nan
        show(ob, _weight(ob))
    else:
        _remove_live_key(ob)
    ob.update_tag()


def forget(ob) -> bool:
    """Ends the live preview of `ob` for good (it shows its baked keys; the plan is dropped)."""
    token = ob.get(LIVE_PROPERTY)
    if token is None:
        return False
    _remove_live_key(ob)
    del ob[LIVE_PROPERTY]
    _PLANS.pop(token, None)
    return True


def plan_of(ob):
    """The plan of `ob`, or None (not a live result, or its plan is not in memory: a reopened file)."""
    live = _PLANS.get(ob.get(LIVE_PROPERTY, -1))
    return None if live is None else live.plan


def is_showing(ob) -> bool:
    """Whether `ob` shows its plan's in-betweens now."""
    return plan_of(ob) is not None and _shows_live(ob)


def show(ob, w: float):
    """Writes the plan's in-between at w (clamped to [0, 1]) into the live key and tags the mesh."""
    live = _PLANS[ob[LIVE_PROPERTY]]
    w = min(max(float(w), 0.0), 1.0)
    if ob.type == 'CURVE':
        curve_io.write_loops(ob.data, live.plan.slice(w))
    else:
        compat.write_key_positions(_live_key(ob), local_positions(ob, w))
    ob.data.update_tag()
    live.shown = w


def local_positions(ob, w: float) -> np.ndarray:
    """(N, 3) float32: the plan's in-between at w in `ob`'s local frame, as its keys (a buffer reused by
    the next call)."""
    live = _PLANS[ob[LIVE_PROPERTY]]
    return live.plan.evaluate(w, live.local, live.local_from_world)


def _weight(ob, depsgraph=None) -> float:
    source = ob.evaluated_get(depsgraph) if depsgraph is not None else ob
    value = source.get(MORPH_PROPERTY, ob.get(MORPH_PROPERTY, 0.0))
    try:
        return float(value)
    except (TypeError, ValueError):
        return 0.0


def _live_key(ob):
    key = ob.data.shape_keys
    return None if key is None else key.key_blocks.get(LIVE_KEY)


def _shows_live(ob) -> bool:
    """Whether the live key is in place (a curve: its live slice)."""
    return ob.get(SHOWING_PROPERTY, 0) == 1 if ob.type == 'CURVE' else _live_key(ob) is not None


def _add_live_key(ob):
    """Puts the live key in place (a curve: flags it as showing the live slice, written by show())."""
    if ob.type == 'CURVE':
        ob[SHOWING_PROPERTY] = 1
        return
    block = _live_key(ob) or compat.add_shape_key(ob, LIVE_KEY)  # holds the mesh's positions until written
    ob.active_shape_key_index = list(ob.data.shape_keys.key_blocks).index(block)
    ob.show_only_shape_key = True


def _remove_live_key(ob):
    """Takes the live key out (a curve: empties it; its baked key children show)."""
    if ob.type == 'CURVE':
        ob[SHOWING_PROPERTY] = 0
        curve_io.clear_loops(ob.data)
        ob.update_tag()
        return
    block = _live_key(ob)
    if block is not None:
        ob.shape_key_remove(block)
    ob.show_only_shape_key = False
    ob.active_shape_key_index = 0


def _objects():
    """(object, live) of every live object in this file (found by its token when renamed)."""
    found = []
    for token, live in list(_PLANS.items()):
        ob = bpy.data.objects.get(live.name)
        if ob is None or ob.get(LIVE_PROPERTY) != token:
            ob = next((o for o in bpy.data.objects if o.get(LIVE_PROPERTY) == token), None)
            if ob is None:
                continue  # deleted, or undone (undo may bring it back)
            live.name = ob.name
        found.append((ob, live))
    return found


def _forget_unused():
    """Drops the plans of objects that no longer exist (keeping memory bounded)."""
    used = {ob.get(LIVE_PROPERTY) for ob in bpy.data.objects if LIVE_PROPERTY in ob}
    for token in [t for t in _PLANS if t not in used]:
        del _PLANS[token]


def _show_current(depsgraph):
    """Shows each live object's current weight: the evaluated `morph` of `depsgraph`, or (None) the
    object's own property, as set before the evaluation."""
    for ob, live in _objects():
        if live.saving or ob.mode == 'EDIT' or not _shows_live(ob):
            continue
        if live.local is not None and len(ob.data.vertices) != live.local.shape[0]:
            forget(ob)  # its mesh was edited: the plan no longer fits
            continue
        w = min(max(_weight(ob, depsgraph), 0.0), 1.0)
        if w != live.shown:
            show(ob, w)


@persistent
def _on_update_pre(*_args):
    """depsgraph_update_pre: the weight just set goes into the live key before Blender evaluates the mesh
    (the handler gets no depsgraph here, and needs none: the property is read from the object)."""
    _show_current(None)


@persistent
def _on_update(scene, depsgraph=None):
    """depsgraph_update_post, frame_change_post: the evaluated weight (animated, driven) where it differs."""
    _show_current(depsgraph)


@persistent
def _on_undo(*_args):
    """undo_post, redo_post: the restored live key may hold another weight's in-between than `shown`."""
    for live in _PLANS.values():
        live.shown = math.nan


@persistent
def _on_save_pre(*_args):
    for ob, live in _objects():
        live.saving, live.was_showing = True, _shows_live(ob)
        _remove_live_key(ob)
        del ob[LIVE_PROPERTY]


@persistent
def _on_save_post(*_args):
    for token, live in _PLANS.items():
        if live.saving:
            live.saving = False
            ob = bpy.data.objects.get(live.name)
            if ob is not None and LIVE_PROPERTY not in ob:
                ob[LIVE_PROPERTY] = token
                if live.was_showing:
                    set_showing(ob, True)


@persistent
def _on_load_post(*_args):
    """A file was opened: its objects' plans are not in memory (and old tokens may come from an autosave)."""
    _PLANS.clear()
    for ob in bpy.data.objects:
        if LIVE_PROPERTY in ob:
            if ob.type in {'MESH', 'CURVE'}:
                _remove_live_key(ob)
            del ob[LIVE_PROPERTY]
    from . import contour_ops  # (it imports this module)
    for ob in bpy.data.objects:  # contour results slice their stored I-mesh again
        if contour_ops.is_contour_result(ob) and ob["shapeblend"].get("live_preview", True):
            try:
                attach(ob, contour_ops.stored_plan(ob))
            except Error as error:  # (an edited I-mesh: its baked keys still show)
                print(f"shapeblend: no live slice for '{ob.name}': {error}")


HANDLERS = (("depsgraph_update_pre", _on_update_pre), ("depsgraph_update_post", _on_update),
            ("frame_change_post", _on_update), ("undo_post", _on_undo), ("redo_post", _on_undo),
            ("save_pre", _on_save_pre), ("save_post", _on_save_post), ("load_post", _on_load_post))


def register():
    for name, handler in HANDLERS:
        handlers = getattr(bpy.app.handlers, name)
        if handler not in handlers:
            handlers.append(handler)


def unregister():
    for name, handler in HANDLERS:
        handlers = getattr(bpy.app.handlers, name)
        if handler in handlers:
            handlers.remove(handler)
