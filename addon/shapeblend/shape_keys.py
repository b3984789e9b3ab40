"""MorphSequence -> a new Blender object holding the keys, driven by one `morph` slider."""
from __future__ import annotations

import bpy
import numpy as np
from mathutils import Matrix

from . import compat
from .mesh_io import ReadModel
from .morph import MorphSequence

#: The custom property the slider lives in (0 = source, 1 = end of the sequence).
MORPH_PROPERTY = "morph"


def write_morph_object(context, sequence: MorphSequence, source: ReadModel, name: str, *,
                       collection=None, info: dict | None = None):
    """Creates object `name` with `source.mesh` (now owned by the object) and one absolute shape
    key per weight; a driver maps the object's `morph` property to the key timeline piecewise
    linearly, so morph = w reproduces the key of weight w. Returns the object; if writing fails,
    the object and the mesh are removed again before the error propagates."""
    mesh = source.mesh
    mesh.name = name
    ob = bpy.data.objects.new(name, mesh)
    try:
        _write(context, ob, mesh, sequence, source, collection, info)
    except BaseException:
        bpy.data.objects.remove(ob)
        bpy.data.meshes.remove(mesh)
        raise
    return ob


def _write(context, ob, mesh, sequence, source, collection, info):
    matrix = _placement(ob, mesh, source.matrix_world)
    (collection or context.collection).objects.link(ob)

    basis = np.empty(len(mesh.vertices) * 3, dtype=np.float32)
    mesh.vertices.foreach_get("co", basis)
    local = _to_local(sequence.keys, matrix)
    local[0] = basis.reshape(-1, 3)  # key 0 is the source exactly, bit for bit
    compat.add_shape_key(ob, "Basis")
    for k in range(1, len(sequence.weights)):  # the fast path: set positions, then add the key
        mesh.vertices.foreach_set("co", local[k].ravel())
        compat.add_shape_key(ob, f"w {sequence.weights[k]:.3f}")
    mesh.vertices.foreach_set("co", basis)
    mesh.update()

    key = mesh.shape_keys
    key.use_relative = False
    for block in key.key_blocks:
        block.interpolation = 'KEY_LINEAR'
    _drive_timeline(ob, key, sequence.weights)
    if info:
        ob["shapeblend"] = info


def _placement(ob, mesh, matrix_world: np.ndarray) -> np.ndarray:
    """Gives `ob` the source's world matrix and returns the matrix it really has. An object's own
    transform is location, rotation and scale: a sheared matrix (a child rotated under a non-uniformly
    scaled parent) has no such form, so what is left over is applied to the mesh instead."""
    ob.matrix_world = Matrix(matrix_world.tolist())
    actual = np.array(ob.matrix_basis, dtype=np.float64)  # recomposed from location/rotation/scale
    scale = max(1.0, float(np.abs(matrix_world).max()))
    if np.allclose(actual, matrix_world, rtol=0.0, atol=1e-6 * scale):
        return matrix_world  # representable: the mesh stays as the source has it
    mesh.transform(Matrix((np.linalg.inv(actual) @ matrix_world).tolist()))
    ob.matrix_world = Matrix(actual.tolist())
    return actual


def keyframe_morph(ob, frame_start: int, frame_end: int):
    """Animates `morph` from 0 at frame_start to 1 at frame_end, linearly."""
    ob[MORPH_PROPERTY] = 0.0
    ob.keyframe_insert(f'["{MORPH_PROPERTY}"]', frame=frame_start)
    ob[MORPH_PROPERTY] = 1.0
    ob.keyframe_insert(f'["{MORPH_PROPERTY}"]', frame=frame_end)
    for curve in compat.action_fcurves(ob.animation_data.action):
        for point in curve.keyframe_points:
            point.interpolation = 'LINEAR'
    ob[MORPH_PROPERTY] = 0.0


def _to_local(keys: np.ndarray, matrix_world: np.ndarray) -> np.ndarray:
    """(K, N, 3) world positions -> the object's local coordinates, float32."""
    inverse = np.linalg.inv(matrix_world)
    return (keys.astype(np.float64) @ inverse[:3, :3].T + inverse[:3, 3]).astype(np.float32)


def _drive_timeline(ob, key, weights: np.ndarray):
    """eval_time = f(morph): a driver reads ob["morph"]; its F-curve maps each weight w_k to the
    frame of key k (linear in between), so uneven weights scrub correctly."""
    ob[MORPH_PROPERTY] = 0.0
    ui = ob.id_properties_ui(MORPH_PROPERTY)
    ui.update(min=0.0, max=1.0, soft_min=0.0, soft_max=1.0,
              description="Morph: 0 is the source, 1 the end of the sequence")
    curve = key.driver_add("eval_time")
    driver = curve.driver
    driver.type = 'AVERAGE'
    variable = driver.variables.new()
    variable.type = 'SINGLE_PROP'
    variable.targets[0].id_type = 'OBJECT'
    variable.targets[0].id = ob
    variable.targets[0].data_path = f'["{MORPH_PROPERTY}"]'
    while curve.modifiers:
        curve.modifiers.remove(curve.modifiers[0])
    frames = [block.frame for block in key.key_blocks]
    curve.keyframe_points.add(len(weights))
    for point, w, frame in zip(curve.keyframe_points, weights, frames):
        point.co = (float(w), float(frame))
        point.interpolation = 'LINEAR'
    curve.extrapolation = 'CONSTANT'
    curve.update()
