"""Live preview of recombination and smooth results: the slider and the animation show the in-between the
method computes for that weight (its plan), not only the mix of the baked keys; Live Preview off shows the
keys again; Bake Keys stores the plan's in-betweens; files saved while live reopen with the baked keys,
with and without the add-on. Also what the operators show: the redo panel, the Object menu, poll reasons."""
import inspect
import json
import os
import subprocess
import sys
import textwrap
import types

import bpy
import numpy as np
import pytest

import helpers
from shapeblend import jobs, live_preview, samples, shape_keys
from shapeblend.ops import SHAPEBLEND_OT_morph
from shapeblend.props import METHOD_SETTINGS
from shapeblend.ui import SHAPEBLEND_MT_object

FOUR = samples.table(legs=4)
SIX = samples.table(legs=6, top_size=(1.8, 0.05, 0.8), height=0.9)


@pytest.fixture
def tables():
    four = helpers.add_sample(FOUR, "Four", location=(1.0, 2.0, 0.5), rotation=(np.pi / 2, 0, 0.3))
    six = helpers.add_sample(SIX, "Six", location=(5.0, 0.0, 0.0), rotation=(np.pi / 2, 0, 0))
    return four, six


def recombined(key_count=3, **options):
    """The Four → Six recombination with keys at 0, 0.5, 1 only (few keys: the in-betweens differ most)."""
    assert bpy.ops.shapeblend.morph(source="Four", target="Six", method='RECOMBINE', key_count=key_count,
                                    **options) == {'FINISHED'}
    return bpy.data.objects["Four_to_Six"]


def planned_local(ob, w):
    """The plan's in-between at w in the object's local frame (what the live key must hold)."""
    world = live_preview.plan_of(ob).evaluate(w)
    return helpers.to_local(world, helpers.matrix(ob)).astype(np.float32)


def baked_mix(ob, w):
    """Blender's linear mix of the baked keys at morph = w (the weights are evenly spaced)."""
    keys = [helpers.key_vertices(block) for block in shape_keys.baked_key_blocks(ob)]
    weights = np.linspace(0.0, 1.0, len(keys))
    k = min(int(np.searchsorted(weights, w, side="right")) - 1, len(keys) - 2)
    t = (w - weights[k]) / (weights[k + 1] - weights[k])
    return (1 - t) * keys[k] + t * keys[k + 1]


def test_the_slider_shows_the_plans_in_between_where_the_key_mix_shows_another_shape(tables):
    ob = recombined()
    assert live_preview.is_showing(ob) and ob.show_only_shape_key
    assert len(shape_keys.baked_key_blocks(ob)) == 3
    for w in (0.0, 0.2, 0.5, 0.9, 1.0):
        helpers.set_morph(ob, w)
        np.testing.assert_allclose(helpers.evaluated_vertices(ob), planned_local(ob, w), atol=2e-5, err_msg=str(w))
    helpers.set_morph(ob, 0.2)  # the first pair of legs has swapped; the key mix shows every part in between
    assert np.abs(helpers.evaluated_vertices(ob) - baked_mix(ob, 0.2)).max() > 0.05


def test_frames_play_the_plans_in_betweens(tables):
    ob = recombined(keyframe=True, frame_start=1, frame_end=21)
    scene = bpy.context.scene
    for frame in (1, 4, 9, 15, 21):
        scene.frame_set(frame)
        w = (frame - 1) / 20
        np.testing.assert_allclose(helpers.evaluated_vertices(ob), planned_local(ob, w), atol=2e-5, err_msg=str(frame))


def key_writes(monkeypatch):
    """The handler of each write of the live key ("_on_update_pre": before Blender evaluates the mesh)."""
    writes, write = [], live_preview.compat.write_key_positions

    def recording(block, positions):
        writes.append(next((f.function for f in inspect.stack() if f.function.startswith("_on_")), "direct"))
        write(block, positions)
    monkeypatch.setattr(live_preview.compat, "write_key_positions", recording)
    return writes


def test_a_slider_change_is_written_before_blender_evaluates_the_mesh(tables, monkeypatch):
    ob = recombined()
    writes = key_writes(monkeypatch)
    for w in (0.1, 0.6):
        helpers.set_morph(ob, w)
        np.testing.assert_allclose(helpers.evaluated_vertices(ob), planned_local(ob, w), atol=2e-5, err_msg=str(w))
    assert writes == ["_on_update_pre"] * 2  # one evaluation of the mesh per change, not two
    helpers.set_morph(ob, 0.6)  # the weight it shows: nothing written
    assert len(writes) == 2


def key_state(ob, baked_only=False) -> list:
    """What a user sees of each shape key (baked_only: leaving out the live one) and of the object's pin."""
    blocks = shape_keys.baked_key_blocks(ob) if baked_only else ob.data.shape_keys.key_blocks
    return [(b.name, b.value, b.mute, b.slider_min, b.slider_max, b.relative_key.name, b.vertex_group,
             b.interpolation) for b in blocks] + [ob.show_only_shape_key, ob.active_shape_key_index]


def test_the_baked_keys_keep_their_state_while_live_after_saving_and_after_baking(tables, tmp_path):
    still = recombined(key_count=3, live_preview=False)
    still.name = "Still"
    expected = key_state(still)
    ob = recombined(key_count=3)
    assert key_state(ob, baked_only=True)[:3] == expected[:3] and ob.show_only_shape_key  # as without live preview
    helpers.set_morph(ob, 0.3)
    bpy.ops.wm.save_as_mainfile(filepath=str(tmp_path / "live.blend"))
    seen = reopen_without_the_add_on(tmp_path, tmp_path / "live.blend", 0.3)
    assert seen["state"] == [list(s) for s in expected[:3]] + expected[3:]  # (JSON: tuples as lists)
    assert live_preview.is_showing(ob) and key_state(ob, baked_only=True)[:3] == expected[:3] and ob.show_only_shape_key
    helpers.select(ob)
    assert bpy.ops.shapeblend.bake_keys(key_count=3) == {'FINISHED'}
    assert key_state(ob) == expected


def test_live_preview_off_shows_the_baked_keys_and_on_the_plan_again(tables):
    ob = recombined()
    helpers.set_morph(ob, 0.3)
    assert bpy.ops.shapeblend.live_preview(enable=False) == {'FINISHED'}
    helpers.set_morph(ob, 0.3)
    assert not live_preview.is_showing(ob) and live_preview.LIVE_KEY not in ob.data.shape_keys.key_blocks
    np.testing.assert_allclose(helpers.evaluated_vertices(ob), baked_mix(ob, 0.3), atol=2e-5)
    assert bpy.ops.shapeblend.live_preview(enable=True) == {'FINISHED'}
    np.testing.assert_allclose(helpers.evaluated_vertices(ob), planned_local(ob, 0.3), atol=2e-5)


def test_without_live_preview_the_result_has_only_its_baked_keys(tables):
    ob = recombined(live_preview=False)
    assert live_preview.plan_of(ob) is None and not ob.show_only_shape_key
    assert [b.name for b in ob.data.shape_keys.key_blocks] == [b.name for b in shape_keys.baked_key_blocks(ob)]


def test_bake_keys_stores_the_plans_in_betweens_and_ends_the_live_preview(tables):
    ob = recombined()
    basis = helpers.mesh_vertices(ob.data).copy()
    plan = live_preview.plan_of(ob)
    assert bpy.ops.shapeblend.bake_keys(key_count=9) == {'FINISHED'}
    assert live_preview.plan_of(ob) is None and not ob.show_only_shape_key
    blocks = shape_keys.baked_key_blocks(ob)
    assert len(blocks) == 9 == len(ob.data.shape_keys.key_blocks)
    np.testing.assert_array_equal(helpers.key_vertices(blocks[0]), basis)  # key 0: the source, bit for bit
    for k, w in enumerate(np.linspace(0, 1, 9)):
        expected = helpers.to_local(plan.evaluate(w), helpers.matrix(ob))
        np.testing.assert_allclose(helpers.key_vertices(blocks[k]), expected, atol=2e-5, err_msg=str(w))
    helpers.set_morph(ob, 0.375)  # a key's weight: the slider shows that key
    np.testing.assert_allclose(helpers.evaluated_vertices(ob), helpers.key_vertices(blocks[3]), atol=2e-5)
    assert list(ob["shapeblend"]["weights"]) == pytest.approx(np.linspace(0, 1, 9).tolist())


def test_swapping_parts_keeps_the_live_preview_with_the_new_plan(tables):
    ob = recombined()
    old = live_preview.plan_of(ob)
    bpy.ops.object.mode_set(mode='EDIT')
    bpy.ops.mesh.select_all(action='SELECT')
    assert bpy.ops.shapeblend.swap_parts() == {'FINISHED'}
    assert bpy.context.object.mode == 'EDIT'
    bpy.ops.object.mode_set(mode='OBJECT')
    assert live_preview.is_showing(ob) and live_preview.plan_of(ob) is not old
    helpers.set_morph(ob, 0.0)  # every node from the target at every weight
    np.testing.assert_allclose(helpers.evaluated_vertices(ob), planned_local(ob, 1.0), atol=2e-5)


def test_a_smooth_result_shows_the_slice_at_any_weight(box_and_sphere):
    assert bpy.ops.shapeblend.morph(source="Box", target="Sphere", method='SMOOTH', key_count=3) == {'FINISHED'}
    ob = bpy.data.objects["Box_to_Sphere"]
    assert live_preview.is_showing(ob)
    for w in (0.0, 0.2, 0.5, 0.7, 1.0):
        helpers.set_morph(ob, w)
        np.testing.assert_allclose(helpers.evaluated_vertices(ob), planned_local(ob, w), atol=2e-5, err_msg=str(w))
    helpers.set_morph(ob, 0.5)  # a key's weight: the slice is that key
    np.testing.assert_allclose(helpers.evaluated_vertices(ob), helpers.key_vertices(shape_keys.baked_key_blocks(ob)[1]),
                               atol=2e-5)


# ---- files saved while live -------------------------------------------------------------------

REOPEN = textwrap.dedent('''
    """Opens a .blend in a new process without the shapeblend add-on and reports what the result shows."""
    import json, sys
    import bpy
    import numpy as np

    path, out, w = sys.argv[-3], sys.argv[-2], float(sys.argv[-1])
    bpy.ops.wm.open_mainfile(filepath=path)
    ob = bpy.data.objects["Four_to_Six"]
    ob["morph"] = w
    ob.update_tag()
    bpy.context.view_layer.update()
    evaluated = ob.evaluated_get(bpy.context.evaluated_depsgraph_get()).to_mesh()
    co = np.empty(3 * len(evaluated.vertices), np.float32)
    evaluated.vertices.foreach_get("co", co)
    keys = []
    for block in ob.data.shape_keys.key_blocks:
        data = np.empty(3 * len(block.data), np.float32)
        block.data.foreach_get("co", data)
        keys.append(data.tolist())
    addons = [a.module for a in bpy.context.preferences.addons if "shapeblend" in a.module]
    state = [[b.name, b.value, b.mute, b.slider_min, b.slider_max, b.relative_key.name, b.vertex_group,
              b.interpolation] for b in ob.data.shape_keys.key_blocks] + [ob.show_only_shape_key,
                                                                          ob.active_shape_key_index]
    json.dump({"evaluated": co.tolist(), "keys": keys, "names": [b.name for b in ob.data.shape_keys.key_blocks],
               "pinned": ob.show_only_shape_key, "properties": list(ob.keys()), "addons": addons, "state": state,
               "has_operator": hasattr(bpy.ops.shapeblend, "morph") and "morph" in dir(bpy.ops.shapeblend)},
              open(out, "w"))
''')


def reopen_without_the_add_on(tmp_path, path, w):
    """What a Blender without shapeblend shows of the saved file (the same host, a new process)."""
    script, out = tmp_path / "reopen.py", tmp_path / "reopen.json"
    script.write_text(REOPEN)
    env = dict(os.environ)
    if helpers.EXTENSION:  # a fresh profile: no extension installed
        env["BLENDER_USER_RESOURCES"] = str(tmp_path / "empty_profile")
        command = [sys.executable, str(script), str(path), str(out), str(w)]
    else:  # factory settings: no add-on enabled
        command = [bpy.app.binary_path, "-b", "--factory-startup", "--python-exit-code", "1", "--python", str(script),
                   "--", str(path), str(out), str(w)]
    process = subprocess.run(command, env=env, capture_output=True, text=True, timeout=300)
    assert process.returncode == 0, process.stdout[-2000:] + process.stderr[-2000:]
    return json.loads(out.read_text())


def test_a_file_saved_while_live_reopens_with_the_baked_keys_with_and_without_the_add_on(tables, tmp_path):
    ob = recombined()
    helpers.set_morph(ob, 0.3)
    baked_names = [b.name for b in shape_keys.baked_key_blocks(ob)]
    mix = baked_mix(ob, 0.3)
    path = tmp_path / "live.blend"
    bpy.ops.wm.save_as_mainfile(filepath=str(path))
    assert live_preview.is_showing(ob)  # saving does not end the live preview
    np.testing.assert_allclose(helpers.evaluated_vertices(ob), planned_local(ob, 0.3), atol=2e-5)

    seen = reopen_without_the_add_on(tmp_path, path, 0.3)
    assert not seen["addons"] and not seen["has_operator"]
    assert seen["names"] == baked_names and not seen["pinned"]
    assert live_preview.LIVE_PROPERTY not in seen["properties"]
    np.testing.assert_allclose(np.reshape(seen["evaluated"], (-1, 3)), mix, atol=2e-5)

    bpy.ops.wm.open_mainfile(filepath=str(path))  # with the add-on
    ob = bpy.data.objects["Four_to_Six"]
    assert [b.name for b in ob.data.shape_keys.key_blocks] == baked_names and not ob.show_only_shape_key
    assert live_preview.plan_of(ob) is None and live_preview.LIVE_PROPERTY not in ob
    helpers.set_morph(ob, 0.3)
    np.testing.assert_allclose(helpers.evaluated_vertices(ob), mix, atol=2e-5)


# ---- what the operators show ------------------------------------------------------------------

def redo_panel(method: str, **values) -> set:
    """The settings SHAPEBLEND_OT_morph.draw shows (the redo panel, F9) for `method`."""
    log = []
    rna = bpy.ops.shapeblend.morph.get_rna_type()
    operator = types.SimpleNamespace(bl_rna=rna, layout=helpers.FakeLayout(log))
    for prop in rna.properties:
        if prop.identifier != "rna_type":
            setattr(operator, prop.identifier, prop.default)
    operator.method = method
    for name, value in values.items():
        setattr(operator, name, value)
    SHAPEBLEND_OT_morph.draw(operator, bpy.context)
    return {entry[1] for entry in log if entry[0] == "prop"}


@pytest.mark.parametrize("method", sorted(METHOD_SETTINGS))
def test_the_redo_panel_shows_only_the_chosen_methods_settings(method):
    shown = redo_panel(method)
    others = set().union(*METHOD_SETTINGS.values()) - set(METHOD_SETTINGS[method])
    assert set(METHOD_SETTINGS[method]) <= shown and not shown & others, (method, shown & others)
    assert ("targets" in shown) == (method in {'RECOMBINE', 'SMOOTH', 'CONTOUR'})
    assert {"sweep_axis", "sweep_strength"} <= redo_panel('SMOOTH', transition='SWEEP')
    assert {"frame_start", "frame_end"} <= redo_panel(method, keyframe=True)


def test_the_object_menu_holds_create_morph_and_analyze_for_f3():
    log = helpers.draw_panel(SHAPEBLEND_MT_object)
    operators = [entry[1] for entry in log if entry[0] == "operator"]
    assert operators[:2] == ["shapeblend.morph", "shapeblend.analyze"]
    assert {"shapeblend.bake_keys", "shapeblend.live_preview", "shapeblend.swap_parts"} <= set(operators)
    from shapeblend.ui import draw_object_menu
    assert draw_object_menu in bpy.types.VIEW3D_MT_object._dyn_ui_initialize()


def test_operators_say_why_they_cannot_run(tables):
    with pytest.raises(RuntimeError, match="Select a morph result"):
        bpy.ops.shapeblend.bake_keys()
    ob = recombined(live_preview=False)
    helpers.select(ob)
    with pytest.raises(RuntimeError, match="no live preview in memory"):
        bpy.ops.shapeblend.live_preview(enable=True)

    class Running:  # an engine call still running (or stopping after Esc)
        def is_alive(self):
            return True
    jobs._ALIVE.append(Running())
    try:
        with pytest.raises(RuntimeError, match="still working on the previous job"):
            bpy.ops.shapeblend.morph(source="Four", target="Six")
        with pytest.raises(RuntimeError, match="still working on the previous job"):
            bpy.ops.shapeblend.analyze(target="Four")
    finally:
        jobs._ALIVE.clear()


def test_invoking_in_the_background_runs_to_the_end(tables):
    assert bpy.app.background
    assert bpy.ops.shapeblend.morph('INVOKE_DEFAULT', source="Four", target="Six", method='RECOMBINE') == {'FINISHED'}
    assert "Four_to_Six" in bpy.data.objects and not jobs.busy()
    assert bpy.ops.shapeblend.analyze('INVOKE_DEFAULT', target="Four") == {'FINISHED'}
