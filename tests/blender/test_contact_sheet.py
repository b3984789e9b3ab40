"""contact_sheet.render_contact_sheet: Cycles on the CPU, one tile per morph value, one PNG."""
import bpy
import numpy as np
import pytest

from shapeblend import contact_sheet
from shapeblend.shape_keys import MORPH_PROPERTY

TILE = (64, 48)


def data_names():
    """Names of the data-blocks a contact sheet may create ("Render Result" is Blender's own, made by
    any render)."""
    return {kind: sorted(n for n in getattr(bpy.data, kind).keys() if n != "Render Result")
            for kind in ("objects", "cameras", "lights", "worlds", "images", "meshes", "actions")}


def render_settings(scene):
    r, c = scene.render, scene.cycles
    return {"engine": r.engine, "camera": scene.camera, "world": scene.world, "filepath": r.filepath,
            "resolution": (r.resolution_x, r.resolution_y, r.resolution_percentage),
            "film_transparent": r.film_transparent, "file_format": r.image_settings.file_format,
            "color_mode": r.image_settings.color_mode, "samples": c.samples, "device": c.device,
            "use_denoising": c.use_denoising}


def load_pixels(path):
    image = bpy.data.images.load(path)
    try:
        width, height = image.size
        pixels = np.empty(width * height * image.channels, dtype=np.float32)
        image.pixels.foreach_get(pixels)
        return pixels.reshape(height, width, image.channels)
    finally:
        bpy.data.images.remove(image)


@pytest.fixture
def morph_object(box_and_sphere):
    assert bpy.ops.shapeblend.morph(source="Box", target="Sphere", key_count=3, keyframe=True,
                                    frame_start=1, frame_end=21) == {'FINISHED'}
    for ob in box_and_sphere:
        ob.hide_render = True
    return bpy.data.objects["Box_to_Sphere"]


def test_contact_sheet_has_one_tile_per_weight_and_the_tiles_differ(morph_object, tmp_path):
    scene = bpy.context.scene
    scene.render.image_settings.file_format = 'JPEG'  # settings of the user's own, to be restored
    scene.render.film_transparent = True
    scene.cycles.samples = 7
    scene.frame_set(11)
    assert morph_object[MORPH_PROPERTY] == pytest.approx(0.5)
    before = render_settings(scene)
    ids_before = data_names()
    path = str(tmp_path / "sheet.png")

    returned = contact_sheet.render_contact_sheet(bpy.context, morph_object, path, [0.0, 0.5, 1.0], tile=TILE,
                                                  columns=2, samples=1)
    assert returned == path
    pixels = load_pixels(path)
    assert pixels.shape[:2] == (2 * TILE[1], 2 * TILE[0])  # 3 tiles in 2 columns: 2 rows
    # tile i sits at row i // 2, column i % 2, counted from the top (Blender's pixel rows run bottom-up)
    tiles = [pixels[pixels.shape[0] - (i // 2 + 1) * TILE[1]:pixels.shape[0] - (i // 2) * TILE[1],
                    (i % 2) * TILE[0]:(i % 2 + 1) * TILE[0], :3] for i in range(4)]
    for i, tile in enumerate(tiles[:3]):
        assert tile.std() > 0.01, f"tile {i} is blank"
    for a in range(3):
        for b in range(a + 1, 3):
            assert np.abs(tiles[a] - tiles[b]).mean() > 1e-3, f"tiles {a} and {b} are the same"
    np.testing.assert_allclose(tiles[3], 1.0)  # the unused cell stays white

    assert render_settings(scene) == before  # the user's render settings are back
    assert data_names() == ids_before  # nothing left behind
    assert morph_object[MORPH_PROPERTY] == pytest.approx(0.5)  # the slider where it was
    # the animation of the slider is back and still drives the morph
    assert morph_object.animation_data.action is not None
    scene.frame_set(21)
    assert morph_object[MORPH_PROPERTY] == pytest.approx(1.0)
    scene.frame_set(6)
    assert morph_object[MORPH_PROPERTY] == pytest.approx(0.25)


def test_contact_sheet_default_columns(morph_object, tmp_path):
    path = str(tmp_path / "row.png")
    contact_sheet.render_contact_sheet(bpy.context, morph_object, path, [0.0, 1.0], tile=TILE, samples=1)
    pixels = load_pixels(path)
    assert pixels.shape[:2] == (TILE[1], 3 * TILE[0])  # three columns by default, one row
    assert np.abs(pixels[:, :TILE[0], :3] - pixels[:, TILE[0]:2 * TILE[0], :3]).mean() > 1e-3
