"""A contact sheet of a morph: the in-betweens rendered with Cycles on the CPU, tiled into one PNG."""
from __future__ import annotations

import math
import os
import tempfile

import bpy
import numpy as np
from mathutils import Vector

from . import compat
from .shape_keys import MORPH_PROPERTY


def render_contact_sheet(context, ob, path: str, weights, *, tile=(480, 320), columns: int = 3,
                         samples: int = 24, direction=(1.0, -1.3, 0.9)) -> str:
    """Renders `ob` at each morph value in `weights` and writes a PNG grid to `path`.

    The camera is orthographic and frames every key; the scene's camera, lights and render
    settings are restored afterwards, and everything created here is removed.
    """
    scene = context.scene
    context.view_layer.update()  # matrix_world of objects moved since the last update
    saved = _save_render_settings(scene)
    morph_before = ob.get(MORPH_PROPERTY, 0.0)
    animation = ob.animation_data.action if ob.animation_data else None
    if animation:  # keyframes on `morph` would override the values set below
        ob.animation_data.action = None
    created = _stage(scene, ob, direction, tile[0] / tile[1])
    tiles = []
    try:
        scene.render.engine = 'CYCLES'
        scene.cycles.device = 'CPU'
        scene.cycles.samples = samples
        scene.cycles.use_denoising = False
        scene.render.resolution_x, scene.render.resolution_y = tile
        scene.render.resolution_percentage = 100
        scene.render.film_transparent = False
        scene.render.image_settings.file_format = 'PNG'
        scene.render.image_settings.color_mode = 'RGBA'
        with tempfile.TemporaryDirectory() as folder:
            for i, w in enumerate(weights):
                ob[MORPH_PROPERTY] = float(w)
                ob.update_tag()
                context.view_layer.update()
                scene.render.filepath = os.path.join(folder, f"tile_{i:03d}.png")
                bpy.ops.render.render(write_still=True)
                image = bpy.data.images.load(scene.render.filepath)
                pixels = np.empty(tile[0] * tile[1] * 4, dtype=np.float32)
                image.pixels.foreach_get(pixels)
                tiles.append(pixels.reshape(tile[1], tile[0], 4))
                bpy.data.images.remove(image)
    finally:
        for data in created:
            _remove(data)
        _restore_render_settings(scene, saved)
        ob[MORPH_PROPERTY] = morph_before
        if animation:
            ob.animation_data.action = animation
        ob.update_tag()
        context.view_layer.update()
    _write_grid(tiles, columns, path)
    return path


def _stage(scene, ob, direction, aspect: float = 1.0):
    """An orthographic camera framing every key of `ob` in a tile `aspect` = width / height, a sun and
    a sky; returns what it made."""
    corners = _key_bounds(ob)
    centre = (corners[0] + corners[1]) / 2
    size = float(np.linalg.norm(corners[1] - corners[0]))
    camera_data = bpy.data.cameras.new("shapeblend_camera")
    camera_data.type = 'ORTHO'
    camera_data.ortho_scale = 1.05 * size * max(aspect, 1.0)  # the scale spans the tile's wider side
    camera = bpy.data.objects.new("shapeblend_camera", camera_data)
    d = Vector(direction).normalized()
    camera.location = Vector(centre.tolist()) + d * 2.0 * size
    camera.rotation_euler = (-d).to_track_quat('-Z', 'Y').to_euler()
    camera_data.clip_end = 10.0 * size
    sun_data = bpy.data.lights.new("shapeblend_sun", 'SUN')
    sun_data.energy = 3.0
    sun = bpy.data.objects.new("shapeblend_sun", sun_data)
    sun.rotation_euler = (math.radians(35), math.radians(-20), math.radians(40))
    world = bpy.data.worlds.new("shapeblend_world")
    background = compat.node_tree(world).nodes["Background"]
    background.inputs["Color"].default_value = (0.78, 0.82, 0.88, 1.0)
    background.inputs["Strength"].default_value = 0.6
    for thing in (camera, sun):
        scene.collection.objects.link(thing)
    scene.camera = camera
    scene.world = world
    return [camera, sun, camera_data, sun_data, world]


def _key_bounds(ob):
    """World-space bounding box (lower, upper) over all shape keys of `ob` (a contour result: over the
    points of its baked key curves)."""
    m = np.array(ob.matrix_world, dtype=np.float64)
    lower, upper = np.full(3, np.inf), np.full(3, -np.inf)
    if ob.type == 'CURVE':
        blocks = [spline.points for key in ob.children if key.type == 'CURVE' for spline in key.data.splines]
        width = 4  # (x, y, z, w)
    else:
        blocks = [block.data for block in ob.data.shape_keys.key_blocks]
        width = 3
    for points in blocks:
        co = np.empty(len(points) * width, dtype=np.float32)
        points.foreach_get("co", co)
        world = co.reshape(-1, width)[:, :3] @ m[:3, :3].T + m[:3, 3]
        lower, upper = np.minimum(lower, world.min(0)), np.maximum(upper, world.max(0))
    return lower, upper


def _write_grid(tiles, columns: int, path: str):
    height, width = tiles[0].shape[:2]
    rows = math.ceil(len(tiles) / columns)
    grid = np.ones((rows * height, columns * width, 4), dtype=np.float32)
    for i, pixels in enumerate(tiles):  # Blender's pixel rows run bottom-up: row 0 of the grid is its bottom
        r, c = rows - 1 - i // columns, i % columns
        grid[r * height:(r + 1) * height, c * width:(c + 1) * width] = pixels
    image = bpy.data.images.new("shapeblend_contact_sheet", columns * width, rows * height, alpha=True)
    image.pixels.foreach_set(grid.ravel())
    image.filepath_raw = path
    image.file_format = 'PNG'
    image.save()
    bpy.data.images.remove(image)


#: Every render setting render_contact_sheet changes, restored in this order afterwards (the file
#: format before the colour mode: a format without alpha refuses 'RGBA').
_RENDER_SETTINGS = (
    ("render", "engine"), ("render", "filepath"), ("render", "resolution_x"), ("render", "resolution_y"),
    ("render", "resolution_percentage"), ("render", "film_transparent"),
    ("render.image_settings", "file_format"), ("render.image_settings", "color_mode"),
    ("cycles", "device"), ("cycles", "samples"), ("cycles", "use_denoising"),
)


def _owner(scene, path: str):
    owner = scene
    for name in path.split("."):
        owner = getattr(owner, name)
    return owner


def _save_render_settings(scene):
    saved = {"camera": scene.camera, "world": scene.world}
    for path, name in _RENDER_SETTINGS:
        owner = _owner(scene, path)
        saved[path, name] = getattr(owner, name)
    return saved


def _restore_render_settings(scene, saved):
    scene.camera = saved["camera"]
    scene.world = saved["world"]
    for path, name in _RENDER_SETTINGS:
        setattr(_owner(scene, path), name, saved[path, name])


def _remove(data):
    for kind, collection in ((bpy.types.Object, bpy.data.objects), (bpy.types.Camera, bpy.data.cameras),
                             (bpy.types.Light, bpy.data.lights), (bpy.types.World, bpy.data.worlds)):
        if isinstance(data, kind):
            collection.remove(data)
            return
