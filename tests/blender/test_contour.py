"""bpy.ops.shapeblend.morph(method='CONTOUR') on Curve and Text objects (seed 002 §2.1, issue 15): the
result curve, its baked key curves switched by drivers, its I-mesh object, the live slice, the carried
curve settings, errors that leave nothing behind, undo, and a saved file reopened without the add-on."""
import os
import types

import addon_utils
import bpy
import numpy as np
import pytest

import helpers
from shapeblend import contour_ops, curve_io, live_preview
from shapeblend.contours import blend_contours
from shapeblend.shape_keys import MORPH_PROPERTY


def add_text(name: str, body: str, location=(0, 0, 0)):
    curve = bpy.data.curves.new(name, 'FONT')
    curve.body = body
    return helpers.add_object(name, curve, location=location)


def add_bezier(name: str, loops, handle='VECTOR', location=(0, 0, 0)):
    """A 2D Bézier curve, one closed spline per loop of (x, y) points (handles of type `handle`)."""
    curve = bpy.data.curves.new(name, 'CURVE')
    curve.dimensions = '2D'
    for loop in loops:
        spline = curve.splines.new('BEZIER')
        spline.bezier_points.add(len(loop) - 1)
        for point, (x, y) in zip(spline.bezier_points, loop):
            point.co = (x, y, 0.0)
            point.handle_left_type = point.handle_right_type = handle
        spline.use_cyclic_u = True
    return helpers.add_object(name, curve, location=location)


def add_poly(name: str, loops, cyclic=True, location=(0, 0, 0)):
    curve = bpy.data.curves.new(name, 'CURVE')
    curve.dimensions = '2D'
    for loop in loops:
        spline = curve.splines.new('POLY')
        spline.points.add(len(loop) - 1)
        for point, (x, y) in zip(spline.points, loop):
            point.co = (x, y, 0.0, 1.0)
        spline.use_cyclic_u = cyclic
    return helpers.add_object(name, curve, location=location)


def circle(n, r, cx=0.0, cy=0.0):
    a = 2 * np.pi * np.arange(n) / n
    return np.c_[cx + r * np.cos(a), cy + r * np.sin(a)]


def reference(names, **options):
    """The ContourSequence the operator should make, from the curves read independently."""
    keys = [curve_io.object_loops(bpy.context, bpy.data.objects[name]) for name in names]
    return blend_contours(keys, **options)


def nearest_key_shown(ob, w: float) -> int:
    """Sets morph = w and returns the index of the one key child visible (viewport and render agree)."""
    helpers.set_morph(ob, w)
    keys = contour_ops.children(ob, "key")
    shown = [k for k, key in enumerate(keys) if not key.hide_viewport]
    assert shown == [k for k, key in enumerate(keys) if not key.hide_render]
    assert len(shown) == 1, (w, shown)
    return shown[0]


def assert_same_loops(a, b, atol):
    assert len(a) == len(b)
    for x, y in zip(a, b):
        np.testing.assert_allclose(x, y, atol=atol, rtol=0)


def data_names() -> dict:
    return {kind: sorted(getattr(bpy.data, kind).keys()) for kind in ("objects", "meshes", "curves", "actions")}


@pytest.fixture
def eight_nine_seven():
    """Text objects "8" (three loops), "9" (two, the topological key-shape) and "7" (one)."""
    return [add_text(name, body, location=(1.5 * i, 0, 0)) for i, (name, body) in
            enumerate((("Eight", "8"), ("Nine", "9"), ("Seven", "7")))]


def test_eight_through_nine_into_seven(eight_nine_seven):
    before = {ob.name: (ob.data.body, len(ob.data.splines), tuple(ob.matrix_world.translation))
              for ob in eight_nine_seven}
    seq = reference(["Eight", "Nine", "Seven"], key_count=7)
    assert bpy.ops.shapeblend.morph(source="Eight", targets="Nine;Seven", method='CONTOUR', key_count=7) == {'FINISHED'}
    ob = bpy.context.view_layer.objects.active
    assert ob.name == "Eight_to_Nine_to_Seven" and ob.type == 'CURVE' and ob.data.dimensions == '2D'
    assert ob["shapeblend"]["key_times"] == pytest.approx([0, 0.5, 1])
    np.testing.assert_allclose(np.array(ob.matrix_world), np.array(eight_nine_seven[0].matrix_world))
    # the baked keys: one curve per weight, loops 3 (the 8) ... 2 (the 9 at 0.5) ... 1 (the 7)
    keys = contour_ops.children(ob, "key")
    assert [k[contour_ops.CHILD_PROPERTY]["weight"] for k in keys] == pytest.approx(list(np.linspace(0, 1, 7)))
    counts = [len(k.data.splines) for k in keys]
    assert counts == [len(s) for s in seq.baked]
    assert counts[0] == 3 and counts[3] == 2 and counts[-1] == 1
    for key, loops in zip(keys, seq.baked):
        assert_same_loops(curve_io.written_loops(key.data), loops, 1e-6)  # (float32 points)
    # the live slice re-sliced from the stored I-mesh is the engine's, here between the keys and at the middle key
    for w in (0.5, 0.3, 0.62):
        helpers.set_morph(ob, w)
        assert_same_loops(curve_io.written_loops(ob.data), seq.slice(w), 1e-6)
    helpers.set_morph(ob, 0.5)
    assert len(ob.data.splines) == 2
    assert all(k.hide_viewport and k.hide_render for k in keys)  # the live slice shows alone
    # the I-mesh (Fig. 1c): hidden, z = t times the contours' size
    imesh = contour_ops.children(ob, "imesh")[0]
    assert imesh.hide_viewport and imesh.hide_render and imesh.parent == ob
    assert len(imesh.data.vertices) == len(seq.vertices) and len(imesh.data.polygons) == len(seq.triangles)
    z = helpers.mesh_vertices(imesh.data)[:, 2]
    scale = imesh[contour_ops.CHILD_PROPERTY]["t_scale"]
    np.testing.assert_allclose(z, seq.vertices[:, 2] * scale, rtol=1e-6, atol=1e-6)
    # the sources are untouched
    for source in eight_nine_seven:
        assert (source.data.body, len(source.data.splines), tuple(source.matrix_world.translation)) == before[source.name]


def square_and_two_circles(extrude=0.1, bevel=0.02):
    square = add_bezier("Square", [[(-1, -1), (1, -1), (1, 1), (-1, 1)]])
    material = bpy.data.materials.new("Ink")
    square.data.materials.append(material)
    square.data.extrude, square.data.bevel_depth, square.data.resolution_u = extrude, bevel, 7
    square.data.fill_mode = 'FRONT'
    circles = add_bezier("Circles", [circle(4, 0.45, -0.55), circle(4, 0.45, 0.55)], handle='AUTO', location=(3, 0, 0))
    return square, circles


def dense_bezier(ob, per_segment=200):
    """(m, 2) points of the exact Bézier curve of every spline of `ob`, per spline."""
    out = []
    for spline in ob.data.splines:
        controls = curve_io._bezier_controls(spline)
        out.append(np.array([curve_io.bezier_point(controls, i, s) for i in range(len(controls))
                             for s in np.linspace(0, 1, per_segment, endpoint=False)]))
    return out


def distance_to_polyline(points, loop):
    a, b = loop, np.roll(loop, -1, axis=0)
    d = b - a
    s = np.clip(((points[:, None] - a[None]) * d[None]).sum(-1) / (d * d).sum(-1)[None], 0, 1)
    return np.linalg.norm(a[None] + s[..., None] * d[None] - points[:, None], axis=-1).min(1)


def test_bezier_square_into_two_circles_reproduces_the_inputs_and_carries_the_settings():
    square, circles = square_and_two_circles()
    ob = helpers.run_morph("Square", "Circles", method='CONTOUR', key_count=5)
    for w, source in ((0.0, square), (1.0, circles)):
        helpers.set_morph(ob, w)
        loops = curve_io.written_loops(ob.data)
        exact = dense_bezier(source)
        assert len(loops) == len(exact)
        size = np.linalg.norm(np.ptp(np.concatenate(exact), axis=0))
        for curve_points in exact:  # every point of the input curve is near the slice, and the slice on the curve
            nearest = min(loops, key=lambda loop: distance_to_polyline(curve_points, loop).max())
            assert distance_to_polyline(curve_points, nearest).max() <= curve_io.TOLERANCE * size * 1.001
            assert distance_to_polyline(nearest, curve_points).max() <= 1e-3 * size
    helpers.set_morph(ob, 0.75)
    assert len(ob.data.splines) == 2
    for curve in [ob.data] + [k.data for k in contour_ops.children(ob, "key")]:
        assert curve.extrude == pytest.approx(0.1) and curve.bevel_depth == pytest.approx(0.02)
        assert curve.resolution_u == 7 and curve.fill_mode == 'FRONT'
        assert [m.name for m in curve.materials] == ["Ink"]
    # filled as Blender fills curves: the evaluated result has faces
    evaluated = ob.evaluated_get(bpy.context.evaluated_depsgraph_get())
    mesh = evaluated.to_mesh()
    try:
        assert len(mesh.polygons) > 0
    finally:
        evaluated.to_mesh_clear()


def test_drivers_show_only_the_nearest_key_when_the_live_slice_is_off():
    square_and_two_circles()
    ob = helpers.run_morph("Square", "Circles", method='CONTOUR', key_count=5, live_preview=False)
    assert live_preview.plan_of(ob) is None and len(ob.data.splines) == 0
    for w, expected in ((0.0, 0), (0.1, 0), (0.13, 1), (0.49, 2), (0.62, 2), (0.63, 3), (0.9, 4), (1.0, 4)):
        assert nearest_key_shown(ob, w) == expected, w
    driver = contour_ops.children(ob, "key")[2].animation_data.drivers.find("hide_viewport").driver
    assert driver.is_simple_expression  # evaluated without Python: works with scripts disabled
    # with the live slice on, every key hides and the result shows the exact slice
    live_preview.attach(ob, contour_ops.stored_plan(ob))
    helpers.set_morph(ob, 0.3)
    assert all(k.hide_viewport for k in contour_ops.children(ob, "key")) and len(ob.data.splines) >= 1


def test_saved_file_shows_the_baked_keys_without_the_addon_and_slices_again_with_it(tmp_path):
    square_and_two_circles()
    ob = helpers.run_morph("Square", "Circles", method='CONTOUR', key_count=5)
    helpers.set_morph(ob, 0.6)
    exact = curve_io.written_loops(ob.data)
    path = str(tmp_path / "contour.blend")
    bpy.ops.wm.save_as_mainfile(filepath=path)
    assert len(ob.data.splines) == len(exact)  # the live slice is back after saving
    addon_utils.disable(helpers.ADDON, default_set=False)
    try:
        bpy.ops.wm.open_mainfile(filepath=path)
        ob = bpy.data.objects["Square_to_Circles"]
        assert len(ob.data.splines) == 0  # saved without the live slice ...
        assert nearest_key_shown(ob, 0.6) == 2 and nearest_key_shown(ob, 0.95) == 4  # ... the drivers switch keys
    finally:
        helpers.enable_addon()
    bpy.ops.wm.open_mainfile(filepath=path)  # with the add-on: live again from the stored I-mesh
    ob = bpy.data.objects["Square_to_Circles"]
    helpers.set_morph(ob, 0.6)
    assert_same_loops(curve_io.written_loops(ob.data), exact, 1e-7)
    assert all(k.hide_viewport for k in contour_ops.children(ob, "key"))
    os.remove(path)


def assert_fails_cleanly(word, **options):
    before = data_names()
    with pytest.raises(RuntimeError) as error:
        bpy.ops.shapeblend.morph(method='CONTOUR', **options)
    assert word.lower() in str(error.value).lower(), str(error.value)
    assert data_names() == before
    return str(error.value)


def test_open_spline_is_refused():
    add_poly("Open", [[(0, 0), (1, 0), (1, 1)]], cyclic=False)
    square_and_two_circles()
    assert "Open" in assert_fails_cleanly("open", source="Open", target="Circles")


def test_self_crossing_contour_is_refused():
    add_poly("Bowtie", [[(0, 0), (1, 1), (1, 0), (0, 1)]])
    square_and_two_circles()
    assert_fails_cleanly("cross", source="Square", target="Bowtie")


def test_curves_and_meshes_do_not_mix():
    square_and_two_circles()
    helpers.add_mesh("Plate", [(0, 0, 0), (1, 0, 0), (1, 1, 0)], [(0, 1, 2)])
    assert "Plate" in assert_fails_cleanly("Curve and Text", source="Square", target="Plate")
    # and a curve given to a mesh method says which method reads it
    with pytest.raises(RuntimeError, match="Contour"):
        bpy.ops.shapeblend.morph(source="Square", target="Plate", method='VERTEX_BLEND')


def test_redo_panel_shows_the_contour_options_only():
    from shapeblend.props import shown_options
    class Settings:
        method, transition, topology = 'CONTOUR', 'SWEEP', 'COMBINED'
    names = shown_options(Settings())
    assert {"contour_subdivision", "sharp_angle", "sweep_axis", "live_preview"} <= set(names)
    assert not {"layers", "part_source", "alignment"} & set(names)


def test_sweep_along_z_is_refused_and_along_y_leads_the_low_end():
    square_and_two_circles()
    assert_fails_cleanly("X or Y", source="Square", target="Circles", transition='SWEEP', sweep_axis='+Z')
    ob = helpers.run_morph("Square", "Circles", method='CONTOUR', transition='SWEEP', sweep_axis='+Y',
                           sweep_strength=0.6)
    seq = reference(["Square", "Circles"], sweep=("y", 0.6))
    helpers.set_morph(ob, 0.4)
    assert_same_loops(curve_io.written_loops(ob.data), seq.slice(0.4), 1e-6)


def test_undo_removes_the_result():
    square_and_two_circles()
    before = data_names()
    bpy.ops.ed.undo_push(message="before")
    helpers.run_morph("Square", "Circles", method='CONTOUR')
    bpy.ops.ed.undo_push(message="morphed")
    assert len(bpy.data.objects) == len(before["objects"]) + 8  # the result, 6 keys, the I-mesh
    bpy.ops.ed.undo()
    assert sorted(bpy.data.objects.keys()) == before["objects"]


def test_panel_offers_the_contour_method_for_a_text_source(eight_nine_seven):
    from shapeblend.ui import SHAPEBLEND_PT_morph
    helpers.select(eight_nine_seven[0], eight_nine_seven[2])
    log = []
    SHAPEBLEND_PT_morph.draw(types.SimpleNamespace(layout=helpers.FakeLayout(log)), bpy.context)
    assert ("label", "Method: Contour (Curve and Text objects)") in log
    shown = {entry[1] for entry in log if entry[0] == "prop"}
    assert {"contour_subdivision", "sharp_angle", "key_count"} <= shown and "part_source" not in shown
    assert ("set", "method", 'CONTOUR') == [e for e in log if e[:2] == ("set", "method")][-1]
    assert ("list", "SHAPEBLEND_UL_chain", "chain") in log  # middle keys: the ordered target list
