"""MorphSequence -> a new Blender object holding the keys, driven by one `morph` slider."""
from __future__ import annotations

import bpy
import numpy as np
from mathutils import Matrix

from . import compat, mesh_io
from .mesh_io import ReadModel
from .morph import MorphSequence

#: The custom property the slider lives in (0 = source, 1 = end of the sequence).
MORPH_PROPERTY = "morph"
#: Face attributes of a recombined object: the input each face comes from (0 = source, 1 = target,
#: 2… further targets of a chain) and its face index there.
SHAPE_ATTRIBUTE = "shapeblend_shape"
FACE_ATTRIBUTE = "shapeblend_face"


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
        _write(context, ob, mesh, sequence, source.matrix_world, collection, info)
    except BaseException:
        bpy.data.objects.remove(ob)
        bpy.data.meshes.remove(mesh)
        raise
    return ob


def write_recombined_object(context, sequence: MorphSequence, reads: list, name: str, *,
                            collection=None, info: dict | None = None):
    """Creates object `name` for a sequence whose topology holds the polygons of several models
    (`reads`, in the sequence's shape order: source first), or faces built inside theirs
    (sequence.corner_maps, the spherical blend): a new mesh with their material slots,
    UV maps (merged by name), smooth shading and the face attributes SHAPE_ATTRIBUTE and
    FACE_ATTRIBUTE, placed like the source, with the keys of write_morph_object. The reads' meshes
    stay the caller's. If writing fails, nothing is left behind."""
    matrix = np.asarray(reads[0].matrix_world, dtype=np.float64)
    indices, offsets = np.asarray(sequence.face_indices), np.asarray(sequence.face_offsets, dtype=np.int64)
    corners = None  # output corner -> the sequence's corner (None: the same)
    mirrored = np.linalg.det(matrix[:3, :3]) < 0
    if mirrored:  # the polygons face outwards in the world: so in a mirrored frame
        corners = mesh_io.reversed_corners(offsets)
        indices = indices[corners]
    local = _to_local(sequence.keys[:1], matrix)[0]
    loop_vertex = None if sequence.corner_maps else np.asarray(sequence.vertex_index)[indices]  # input vertex per loop
    edges = None if sequence.corner_maps or mirrored else _copied_edges(sequence, reads, offsets, loop_vertex)
    mesh = mesh_io.new_mesh(name, local, indices, offsets, validate=False, edges=edges)
    ob = None
    try:
        if sequence.corner_maps:
            _interpolate_attributes(mesh, sequence, reads, corners)
        else:
            _carry_attributes(mesh, sequence, reads, loop_vertex, offsets)
        ob = bpy.data.objects.new(name, mesh)
        _write(context, ob, mesh, sequence, matrix, collection, info)
    except BaseException:
        if ob is not None:
            bpy.data.objects.remove(ob)
        bpy.data.meshes.remove(mesh)
        raise
    return ob


def carry_vertex_groups(ob, sequence: MorphSequence, source: ReadModel):
    """The source object's vertex groups on a result whose first vertices are the source's in order and whose other
    vertices lie in source polygons (sequence.corner_maps[0], the spherical blend's refined source topology): the
    source vertices keep their weights, a new vertex takes the weights of its polygon's corners interpolated."""
    groups = source.model.objects[0].vertex_groups if len(source.model.objects) == 1 else ()
    if not len(groups):
        return
    count = len(source.mesh.vertices)
    weights = np.zeros((len(groups), count), dtype=np.float32)
    member = np.zeros((len(groups), count), dtype=bool)
    for v in source.mesh.vertices:
        for g in v.groups:
            weights[g.group, v.index], member[g.group, v.index] = g.weight, True
    total = int(sequence.vertex_count)
    full_weights = np.zeros((len(groups), total), dtype=np.float32)
    full_member = np.zeros((len(groups), total), dtype=bool)
    full_weights[:, :count], full_member[:, :count] = weights, member
    face, corner, weight = sequence.corner_maps[0]
    indices = np.asarray(sequence.face_indices)
    new = (indices >= count) & (face >= 0)
    if new.any():
        in_indices, in_offsets = source.polygons()
        corners = _mesh_corners(source, in_indices, in_offsets, face[new], corner[new])
        vertices = in_indices[in_offsets[face[new]][:, None] + corners]  # (C, 3) source vertices of each new corner
        full_weights[:, indices[new]] = np.einsum("ck,gck->gc", weight[new], weights[:, vertices])
        full_member[:, indices[new]] = member[:, vertices].any(axis=2)
    for g, group in enumerate(groups):
        target = ob.vertex_groups.new(name=group.name)
        for value in np.unique(full_weights[g][full_member[g]]):
            target.add(np.flatnonzero(full_member[g] & (full_weights[g] == value)).tolist(), float(value), 'REPLACE')


def _copied_edges(sequence, reads, offsets, loop_vertex):
    """The output's edges taken from the models' own (no edge search): when the output holds each model's
    polygons in its own corner order and every output vertex is one model vertex (no vertex split
    between parts). ((E, 2) pairs, (corners,) corner edges), or None when that does not hold or the
    version lacks generic edge attributes."""
    face_shape, vertex_shape = np.asarray(sequence.face_shape), np.asarray(sequence.vertex_shape)
    vertex_index = np.asarray(sequence.vertex_index)
    if np.any(np.diff(vertex_shape) < 0) or np.any(np.diff(face_shape) < 0):
        return None
    face_bounds = np.searchsorted(face_shape, np.arange(len(reads) + 1))
    pairs, corner_edges, edge_base = [], [], 0
    for s, read in enumerate(reads):
        found = compat.edges_of(read.mesh)
        if found is None:
            return None
        in_pairs, in_corner_edges = found
        f0, f1 = int(face_bounds[s]), int(face_bounds[s + 1])
        l0, l1 = int(offsets[f0]), int(offsets[f1])
        in_indices, in_offsets = read.polygons()
        if not (np.array_equal(offsets[f0:f1 + 1] - l0, in_offsets) and
                np.array_equal(sequence.face_index[f0:f1], np.arange(f1 - f0, dtype=np.int32))):
            return None  # not the model's own polygons in its own order
        if not np.array_equal(loop_vertex[l0:l1], in_indices):
            return None  # another corner order
        inverse = np.full(len(read.mesh.vertices), -1, dtype=np.int32)
        v0, v1 = np.searchsorted(vertex_shape, (s, s + 1))  # (the output vertices are grouped by shape)
        mine = np.arange(v0, v1, dtype=np.int32)
        inverse[vertex_index[v0:v1]] = mine
        if not np.array_equal(inverse[vertex_index[v0:v1]], mine):
            return None  # a vertex split between parts (it appears twice): edges change
        mapped = inverse[in_pairs]
        if (mapped < 0).any():
            return None  # an edge at a vertex no face uses (the output leaves it out)
        pairs.append(mapped)
        corner_edges.append(in_corner_edges + np.int32(edge_base))
        edge_base += len(in_pairs)
    return np.concatenate(pairs), np.concatenate(corner_edges)


def _carry_attributes(mesh, sequence, reads, loop_vertex, offsets):
    """Materials, UV maps, smooth shading and the origin attributes of every output face from the
    face of `reads` it comes from; loops are matched by vertex (the winding may differ). loop_vertex:
    the input vertex of each output loop."""
    face_shape, face_index = np.asarray(sequence.face_shape), np.asarray(sequence.face_index)
    if np.any(np.diff(face_shape) < 0):
        raise RuntimeError("the sequence's faces are not grouped by input shape")
    material = np.zeros(len(face_shape), dtype=np.int32)
    smooth = np.zeros(len(face_shape), dtype=bool)
    uv_names = []
    for read in reads:
        uv_names += [layer.name for layer in read.mesh.uv_layers if layer.name not in uv_names]
    uv = {name: np.zeros((len(loop_vertex), 2), dtype=np.float32) for name in uv_names}
    bounds = np.searchsorted(face_shape, np.arange(len(reads) + 1))
    for s, read in enumerate(reads):
        f0, f1 = int(bounds[s]), int(bounds[s + 1])
        if f0 == f1:
            continue
        l0, l1 = int(offsets[f0]), int(offsets[f1])
        found = _source_loops(read, face_index[f0:f1], offsets[f0:f1 + 1] - l0, loop_vertex[l0:l1])
        base = len(mesh.materials)
        for slot in read.mesh.materials[:] or [None]:
            mesh.materials.append(slot)
        material[f0:f1] = base + compat.face_ints(read.mesh, "material_index")[face_index[f0:f1]]
        smooth[f0:f1] = compat.smooth_faces(read.mesh)[face_index[f0:f1]]
        for layer in read.mesh.uv_layers:
            uv[layer.name][l0:l1] = compat.uv_values(read.mesh, layer)[found]
    compat.set_face_ints(mesh, "material_index", material)
    compat.set_smooth_faces(mesh, smooth)
    for name, values in uv.items():
        compat.new_uv_map(mesh, name, values)
    for attribute, values in ((SHAPE_ATTRIBUTE, face_shape), (FACE_ATTRIBUTE, face_index)):
        mesh.attributes.new(attribute, 'INT', 'FACE').data.foreach_set("value", values.astype(np.int32))


#: Face attributes of a combined (spherical) object: the target face each face lies in and its material
#: slot in the result (-1: none); the material index itself is the source face's.
TARGET_FACE_ATTRIBUTE = "shapeblend_target_face"
TARGET_MATERIAL_ATTRIBUTE = "shapeblend_target_material"
#: Blender's limit of UV maps per mesh (the source's come first).
MAX_UV_MAPS = 8


def _interpolate_attributes(mesh, sequence, reads, corners):
    """For faces that the engine built inside both models' faces (sequence.corner_maps): materials
    (each face the source face's, else the target face's), smooth shading likewise, every UV map of
    the source by name and every UV map of the target as "<name>.target" (issue 5: the target's UVs as a
    second map; further key shapes' as "<name>.key2" …, up to Blender's 8 maps), interpolated with the corners' barycentric weights; SHAPE/FACE_ATTRIBUTE and
    TARGET_FACE/MATERIAL_ATTRIBUTE."""
    first_corner = np.asarray(sequence.face_offsets[:-1], dtype=np.int64)
    material = np.zeros(len(first_corner), dtype=np.int32)
    smooth = np.zeros(len(first_corner), dtype=bool)
    decided = np.zeros(len(first_corner), dtype=bool)
    uv_maps = {}
    for s, (read, (face, corner, weight)) in enumerate(zip(reads, sequence.corner_maps)):
        if corners is not None:
            face, corner, weight = face[corners], corner[corners], weight[corners]
        in_indices, in_offsets = read.polygons()
        corner = _mesh_corners(read, in_indices, in_offsets, face, corner)
        base = len(mesh.materials)
        for slot in read.mesh.materials[:] or [None]:
            mesh.materials.append(slot)
        face_of_face = face[first_corner]  # a face's corners all lie in one input face
        here = (face_of_face >= 0) & ~decided
        slots = compat.face_ints(read.mesh, "material_index")
        material[here] = base + slots[face_of_face[here]]
        smooth[here] = compat.smooth_faces(read.mesh)[face_of_face[here]]
        decided |= here
        known = face >= 0
        loops = np.where(known[:, None], in_offsets[np.maximum(face, 0)][:, None] + corner, 0)
        for layer in read.mesh.uv_layers:
            uv = np.einsum("ck,ckd->cd", weight, compat.uv_values(read.mesh, layer)[loops])
            uv[~known] = 0.0
            uv_maps.setdefault(layer.name if s == 0 else f"{layer.name}.target" if s == 1 else f"{layer.name}.key{s}", uv)
        if s == 1:  # where each face lies in the target, and that face's material (a slot of the result)
            mesh.attributes.new(TARGET_FACE_ATTRIBUTE, 'INT', 'FACE').data.foreach_set(
                "value", face_of_face.astype(np.int32))
            target_material = np.where(face_of_face >= 0, base + slots[np.maximum(face_of_face, 0)], -1)
            mesh.attributes.new(TARGET_MATERIAL_ATTRIBUTE, 'INT', 'FACE').data.foreach_set(
                "value", target_material.astype(np.int32))
    compat.set_face_ints(mesh, "material_index", material)
    compat.set_smooth_faces(mesh, smooth)
    for name, values in list(uv_maps.items())[:MAX_UV_MAPS]:
        compat.new_uv_map(mesh, name, values)
    for attribute, values in ((SHAPE_ATTRIBUTE, sequence.face_shape), (FACE_ATTRIBUTE, sequence.face_index)):
        mesh.attributes.new(attribute, 'INT', 'FACE').data.foreach_set("value", np.asarray(values, dtype=np.int32))


def _mesh_corners(read, in_indices, in_offsets, face, corner) -> np.ndarray:
    """The corner maps' corners (positions in the engine's polygons, i.e. read.shape's) as positions in
    read.mesh's polygons: the same, or reversed where the reader reversed the winding (a mirrored frame)."""
    shape_indices = np.asarray(read.shape.face_indices)
    if np.array_equal(shape_indices, in_indices):
        return corner
    if np.array_equal(shape_indices, mesh_io.reversed_polygons(in_indices, in_offsets)):
        size = np.diff(in_offsets)[np.maximum(face, 0)][:, None]
        return size - 1 - corner
    raise RuntimeError(f"'{read.model.name}': the model's polygons differ from the ones the engine received")


def _source_loops(read, faces, offsets, wanted):
    """For output polygons that are `faces` of read.mesh (their loops at `offsets`, relative), the
    read.mesh loop of each output loop: the one of its face holding the same vertex (`wanted`); an
    index array, or slice(None) when they are read.mesh's loops in order."""
    in_indices, in_offsets = read.polygons()  # topology only: no 2.5 M-vertex position copy
    if (len(faces) == len(in_offsets) - 1 and np.array_equal(faces, np.arange(len(faces), dtype=faces.dtype))
            and np.array_equal(offsets, in_offsets) and np.array_equal(in_indices, wanted)):
        return slice(None)  # the usual case: the same polygons in the same order (every loop as it is)
    sizes = np.diff(offsets)
    loop_face = np.repeat(np.arange(len(sizes)), sizes)
    corner = np.arange(len(wanted)) - offsets[loop_face]
    start, size = in_offsets[faces][loop_face], np.diff(in_offsets)[faces][loop_face]
    found = np.full(len(wanted), -1, dtype=np.int64)
    # The engine keeps each polygon's corner order; a mirrored frame reverses it (the output's
    # reversal, the reader's, Blender's flip_normals): try those maps first, then search.
    guesses = [corner, size - 1 - corner, (size - corner) % size]
    guesses += [np.full(len(wanted), k) for k in range(int(size.max()))]
    for guess in guesses:
        left = np.flatnonzero((found < 0) & (guess < size))
        if not len(left):
            continue
        candidate = start[left] + guess[left]
        hit = in_indices[candidate] == wanted[left]
        found[left[hit]] = candidate[hit]
        if (found >= 0).all():
            return found
    raise RuntimeError(f"'{read.model.name}': {int((found < 0).sum())} corners of the result have no "
                       "counterpart in the model's mesh")


def rewrite_keys(ob, sequence: MorphSequence):
    """Replaces the positions of `ob`'s keys (written by write_recombined_object for a sequence of the
    same topology and weights) with `sequence`'s, key 0 and the mesh included (object mode only)."""
    key = ob.data.shape_keys
    blocks = key.key_blocks
    if len(blocks) != len(sequence.weights) or len(ob.data.vertices) != sequence.vertex_count:
        raise RuntimeError(f"'{ob.name}' has {len(blocks)} keys and {len(ob.data.vertices)} vertices, the new "
                           f"sequence {len(sequence.weights)} and {sequence.vertex_count}")
    local = _to_local(sequence.keys, np.asarray(ob.matrix_world, dtype=np.float64))
    for k in range(len(blocks)):
        compat.write_key_positions(blocks[k], local[k])
    compat.set_positions(ob.data, local[0])
    ob.data.update()


def _write(context, ob, mesh, sequence, matrix_world, collection, info):
    matrix = _placement(ob, mesh, matrix_world)
    (collection or context.collection).objects.link(ob)
    write_keys(ob, _to_local(sequence.keys, matrix), sequence.weights)
    if info:
        ob["shapeblend"] = info


def write_keys(ob, local: np.ndarray, weights):
    """Writes (K, N, 3) float32 local positions as absolute shape keys of `ob` (replacing any it has),
    key k at weight weights[k], driven by ob["morph"]. Key 0 is the mesh as it is (local[0] is
    overwritten with it: the source, bit for bit)."""
    mesh = ob.data
    if mesh.shape_keys is not None:
        ob.shape_key_clear()
    basis = compat.positions(mesh)
    local[0] = basis
    compat.add_shape_key(ob, "Basis")
    for k in range(1, len(weights)):  # the fast path: set positions, then add the key (it copies them)
        compat.set_positions(mesh, local[k])
        compat.add_shape_key(ob, f"w {weights[k]:.3f}")
    compat.set_positions(mesh, basis)
    mesh.update()

    key = mesh.shape_keys
    key.use_relative = False
    for block in key.key_blocks:
        block.interpolation = 'KEY_LINEAR'
    _drive_timeline(ob, key, weights)


def baked_key_blocks(ob) -> list:
    """The baked keys of a result (its shape keys without the live preview's)."""
    from .live_preview import LIVE_KEY
    key = ob.data.shape_keys
    return [] if key is None else [block for block in key.key_blocks if block.name != LIVE_KEY]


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
    if np.array_equal(inverse, np.eye(4)):
        return keys.astype(np.float32, copy=True)
    return mesh_io.transformed(keys, inverse, np.float32)  # float32: the keys are


def _drive_timeline(ob, key, weights: np.ndarray):
    """eval_time = f(morph): a driver reads ob["morph"]; its F-curve maps each weight w_k to the
    frame of key k (linear in between), so uneven weights scrub correctly."""
    if MORPH_PROPERTY not in ob:  # (baking again keeps the slider where it is)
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
    while curve.keyframe_points:  # (5.0's new driver curves come with keyframes of their own)
        curve.keyframe_points.remove(curve.keyframe_points[0])
    frames = [block.frame for block in key.key_blocks]
    curve.keyframe_points.add(len(weights))
    for point, w, frame in zip(curve.keyframe_points, weights, frames):
        point.co = (float(w), float(frame))
        point.interpolation = 'LINEAR'
    curve.extrapolation = 'CONSTANT'
    curve.update()
