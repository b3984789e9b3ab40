"""bpy.ops.shapeblend.morph: the result object, its keys, the slider, placement, undo, animation."""
import math

import bpy
import numpy as np
import pytest

import helpers
from shapeblend import mesh_io, morph, samples, shape_keys
from shapeblend.ops import SHAPEBLEND_OT_morph
from shapeblend.shape_keys import MORPH_PROPERTY

TRANSFORMS = {
    "rotated": dict(location=(1.0, -2.0, 0.5), rotation=(0.4, -0.3, 1.1)),
    "scaled": dict(location=(0.0, 0.0, 2.0), scale=(2.0, 0.5, 1.5)),
    "mirrored": dict(location=(-1.0, 1.0, 0.0), rotation=(0.0, 0.2, 0.0), scale=(-1.0, 1.0, 1.0)),
    "rotated_scaled_mirrored": dict(location=(3.0, 1.0, -1.0), rotation=(1.0, 0.5, -0.7), scale=(0.5, -2.0, 1.25)),
}


def frames(ob):
    return [block.frame for block in ob.data.shape_keys.key_blocks]


# ---- the result object ----------------------------------------------------------------

def test_morph_by_names_makes_one_object_with_key_count_absolute_keys(box_and_sphere):
    objects_before = set(bpy.data.objects.keys())
    ob = helpers.run_morph("Box", "Sphere", key_count=6)
    assert set(bpy.data.objects.keys()) - objects_before == {"Box_to_Sphere"}
    key = ob.data.shape_keys
    assert len(key.key_blocks) == 6
    assert key.use_relative is False
    assert np.allclose(frames(ob), [0, 10, 20, 30, 40, 50], atol=1e-4)
    assert ob[MORPH_PROPERTY] == 0.0
    assert len(ob.data.vertices) == len(box_and_sphere[0].data.vertices)
    info = ob["shapeblend"]
    assert (info["source"], info["target"], info["method"]) == ("Box", "Sphere", 'VERTEX_BLEND')
    np.testing.assert_allclose(list(info["weights"]), np.linspace(0, 1, 6))
    # the result becomes the (only) selected, active object
    assert bpy.context.view_layer.objects.active == ob
    assert [o.name for o in bpy.context.selected_objects] == ["Box_to_Sphere"]
    # every key differs from the previous one (a box becoming a sphere moves its corners)
    keys = [helpers.key_vertices(b) for b in key.key_blocks]
    assert all(np.abs(b - a).max() > 1e-3 for a, b in zip(keys, keys[1:]))


@pytest.mark.parametrize("key_count", [2, 3, 11])
def test_key_count_gives_that_many_keys_ten_frames_apart(box_and_sphere, key_count):
    ob = helpers.run_morph("Box", "Sphere", key_count=key_count)
    assert len(ob.data.shape_keys.key_blocks) == key_count
    assert np.allclose(frames(ob), 10.0 * np.arange(key_count), atol=1e-3)


def test_without_names_the_active_object_is_the_source_and_the_other_selected_the_target(box_and_sphere):
    box, sphere = box_and_sphere
    helpers.select(box, sphere)
    assert bpy.ops.shapeblend.morph(key_count=4) == {'FINISHED'}
    assert len(bpy.data.objects["Box_to_Sphere"].data.shape_keys.key_blocks) == 4
    helpers.select(sphere, box)
    assert bpy.ops.shapeblend.morph(key_count=3) == {'FINISHED'}
    result = bpy.data.objects["Sphere_to_Box"]
    assert len(result.data.vertices) == len(sphere.data.vertices)
    assert len(result.data.shape_keys.key_blocks) == 3


def test_invoke_runs_the_whole_job_in_background(box_and_sphere):
    assert bpy.ops.shapeblend.morph('INVOKE_DEFAULT', source="Box", target="Sphere") == {'FINISHED'}
    assert "Box_to_Sphere" in bpy.data.objects


def test_result_goes_to_the_source_objects_collection(box_and_sphere):
    collection = bpy.data.collections.new("Models")
    bpy.context.scene.collection.children.link(collection)
    source = helpers.add_sample(samples.box(), "Crate", collection=collection)
    ob = helpers.run_morph(source.name, "Sphere")
    assert [c.name for c in ob.users_collection] == ["Models"]


# ---- the slider -----------------------------------------------------------------------

def test_morph_slider_sets_eval_time_to_the_frame_of_the_key_of_that_weight(box_and_sphere):
    ob = helpers.run_morph("Box", "Sphere", key_count=6)
    key = ob.data.shape_keys
    for w, frame in zip(np.linspace(0, 1, 6), frames(ob)):
        helpers.set_morph(ob, w)
        assert key.eval_time == pytest.approx(frame, abs=1e-3), w
    for w, frame in ((0.1, 5.0), (0.5, 25.0), (0.93, 46.5)):  # linear in between
        helpers.set_morph(ob, w)
        assert key.eval_time == pytest.approx(frame, abs=1e-3), w


@pytest.mark.parametrize("transform", ["identity", "rotated_scaled_mirrored"])
def test_evaluated_mesh_at_morph_w_is_the_sequence_at_w_in_local_coordinates(box_and_sphere, transform):
    box, _ = box_and_sphere
    for name, value in TRANSFORMS.get(transform, {}).items():
        setattr(box, {"rotation": "rotation_euler"}.get(name, name), value)
    bpy.context.view_layer.update()
    sequence = helpers.reference_sequence("Box", "Sphere", key_count=6)
    ob = helpers.run_morph("Box", "Sphere", key_count=6)
    m = helpers.matrix(ob)
    np.testing.assert_allclose(m, helpers.matrix(box), atol=1e-6)
    for w in (0.0, 0.2, 0.5, 0.73, 1.0):
        helpers.set_morph(ob, w)
        expected = helpers.to_local(sequence.at(w), m)
        np.testing.assert_allclose(helpers.evaluated_vertices(ob), expected, atol=2e-5, err_msg=f"morph={w}")
    # the keys themselves: key k is sequence.keys[k] in local coordinates
    for k, block in enumerate(ob.data.shape_keys.key_blocks):
        np.testing.assert_allclose(helpers.key_vertices(block), helpers.to_local(sequence.keys[k], m), atol=2e-5)


def test_uneven_weights_scrub_piecewise_linearly(box_and_sphere):
    """The operator makes even weights; uneven ones come from write_morph_object + shapeblend.morph."""
    source = mesh_io.read_model(bpy.context, mesh_io.find_model("Box", "source"))
    target = mesh_io.read_model(bpy.context, mesh_io.find_model("Sphere", "target"))
    bpy.data.meshes.remove(target.mesh)
    sequence = morph(source.shape, target.shape, weights=[0.0, 0.1, 1.0])
    ob = shape_keys.write_morph_object(bpy.context, sequence, source, "Uneven")
    key = ob.data.shape_keys
    assert len(key.key_blocks) == 3 and key.use_relative is False
    m = helpers.matrix(ob)
    for w, frame in ((0.0, 0.0), (0.05, 5.0), (0.1, 10.0), (0.55, 15.0), (1.0, 20.0)):
        helpers.set_morph(ob, w)
        assert key.eval_time == pytest.approx(frame, abs=1e-3), w
        np.testing.assert_allclose(helpers.evaluated_vertices(ob), helpers.to_local(sequence.at(w), m), atol=2e-5,
                                   err_msg=f"morph={w}")
    # the slider is clamped to the sequence: beyond 1 stays at the last key
    helpers.set_morph(ob, 1.0)
    last = helpers.evaluated_vertices(ob)
    ob[MORPH_PROPERTY] = 1.5
    ob.update_tag()
    bpy.context.view_layer.update()
    np.testing.assert_allclose(helpers.evaluated_vertices(ob), last, atol=1e-6)


def test_morph_property_has_a_zero_to_one_slider_range(box_and_sphere):
    ob = helpers.run_morph("Box", "Sphere")
    ui = ob.id_properties_ui(MORPH_PROPERTY).as_dict()
    assert (ui["min"], ui["max"], ui["soft_min"], ui["soft_max"]) == (0.0, 1.0, 0.0, 1.0)


# ---- placement ------------------------------------------------------------------------

def test_key_zero_is_the_source_vertex_positions_exactly(box_and_sphere):
    box, _ = box_and_sphere
    box.location = (0.3, 0.1, -2.0)
    bpy.context.view_layer.update()
    ob = helpers.run_morph("Box", "Sphere")
    basis = helpers.key_vertices(ob.data.shape_keys.key_blocks[0])
    assert np.array_equal(basis, helpers.mesh_vertices(box.data))  # bit for bit
    assert np.array_equal(helpers.mesh_vertices(ob.data), basis)  # and the mesh itself rests there


@pytest.mark.parametrize("transform", sorted(TRANSFORMS))
def test_result_takes_the_source_world_matrix_and_coincides_with_it_at_morph_zero(box_and_sphere, transform):
    box, _ = box_and_sphere
    for name, value in TRANSFORMS[transform].items():
        setattr(box, {"rotation": "rotation_euler"}.get(name, name), value)
    bpy.context.view_layer.update()
    source_world = helpers.to_world(helpers.mesh_vertices(box.data), helpers.matrix(box))
    ob = helpers.run_morph("Box", "Sphere")
    np.testing.assert_allclose(helpers.matrix(ob), helpers.matrix(box), atol=1e-6)
    helpers.set_morph(ob, 0.0)
    world = helpers.to_world(helpers.evaluated_vertices(ob), helpers.matrix(ob))
    np.testing.assert_allclose(world, source_world, atol=1e-5)
    # a mirroring transform must not turn the result inside out: same winding as the source
    assert [tuple(p.vertices) for p in ob.data.polygons] == [tuple(p.vertices) for p in box.data.polygons]


def test_default_alignment_puts_the_target_on_the_source_centre(box_and_sphere):
    box, _ = box_and_sphere
    box.location, box.rotation_euler, box.scale = (1, 2, 3), (0.3, 0.2, 0.1), (1, 2, 0.5)
    bpy.context.view_layer.update()
    source_world = helpers.to_world(helpers.mesh_vertices(box.data), helpers.matrix(box))
    ob = helpers.run_morph("Box", "Sphere")
    helpers.set_morph(ob, 1.0)
    world = helpers.to_world(helpers.evaluated_vertices(ob), helpers.matrix(ob))
    # vertex blend approximates the target (each vertex goes to the mean of its corresponding set):
    # the sphere of radius 0.8 is reached to within a few hundredths, centred on the source's centroid
    np.testing.assert_allclose((world.min(0) + world.max(0)) / 2, (source_world.min(0) + source_world.max(0)) / 2,
                               atol=0.05)
    assert np.abs(world - (3, 0, 0)).max() > 1.0  # not where the target stands


def test_world_alignment_keeps_the_target_where_it_stands(box_and_sphere):
    box, _ = box_and_sphere
    box.location, box.rotation_euler, box.scale = (1, 2, 3), (0.3, 0.2, 0.1), (1, 2, 0.5)
    bpy.context.view_layer.update()
    ob = helpers.run_morph("Box", "Sphere", alignment='WORLD')
    helpers.set_morph(ob, 1.0)
    world = helpers.to_world(helpers.evaluated_vertices(ob), helpers.matrix(ob))
    np.testing.assert_allclose((world.min(0) + world.max(0)) / 2, (3, 0, 0), atol=0.05)  # see the test above
    assert np.linalg.norm(world - (3, 0, 0), axis=1).max() <= 0.8 + 1e-4  # within the sphere of radius 0.8


# ---- the sources stay as they were ----------------------------------------------------

def test_sources_are_never_modified(box_and_sphere):
    box, sphere = box_and_sphere
    box.location, box.rotation_euler, box.scale = (1, 0, 0), (0.2, 0, 0.4), (1, 1, -1)
    material = bpy.data.materials.new("Paint")
    box.data.materials.append(material)
    box.modifiers.new("Bevel", 'BEVEL').width = 0.05
    box.vertex_groups.new(name="corner").add([0, 1], 1.0, 'REPLACE')
    box.shape_key_add(name="Basis", from_mix=False)
    raised = box.shape_key_add(name="Raised", from_mix=False)
    co = helpers.key_vertices(raised)
    co[:, 2] += 0.25
    raised.data.foreach_set("co", co.ravel())
    raised.value = 0.5
    for i, v in enumerate(box.data.vertices):
        v.select = i % 3 == 0
    sphere.data.materials.append(material)
    sphere.modifiers.new("Subdivision", 'SUBSURF').levels = 1
    bpy.context.view_layer.update()
    before = {ob.name: helpers.snapshot(ob) for ob in (box, sphere)}
    ids_before = helpers.ids()
    helpers.run_morph("Box", "Sphere")
    helpers.run_morph("Box", "Sphere", use_modifiers=False, part_source='MATERIALS')
    for ob in (box, sphere):
        after = helpers.snapshot(ob)
        for field in before[ob.name]:
            assert after[field] == before[ob.name][field], f"{ob.name}: {field} changed"
    ids_after = helpers.ids()
    assert set(ids_after["objects"]) - set(ids_before["objects"]) == {"Box_to_Sphere", "Box_to_Sphere.001"}
    assert len(ids_after["objects"]) == len(ids_before["objects"]) + 2
    assert len(ids_after["meshes"]) == len(ids_before["meshes"]) + 2  # each result's mesh, no leftovers
    assert all(mesh.users > 0 for mesh in bpy.data.meshes)


# ---- undo -----------------------------------------------------------------------------

def test_operator_is_registered_with_undo():
    assert {'REGISTER', 'UNDO'} <= set(SHAPEBLEND_OT_morph.bl_options)
    assert bpy.ops.shapeblend.morph.get_rna_type().identifier == "SHAPEBLEND_OT_morph"


# Undo and redo of every method's result, and of Analyze, are tested where they really happen: in windowed
# Blender (tests/blender_windowed/run_windowed.py, Ctrl+Z and Ctrl+Shift+Z by event simulation).


# ---- animation ------------------------------------------------------------------------

def test_keyframe_option_animates_morph_over_the_frame_range(box_and_sphere):
    scene = bpy.context.scene
    sequence = helpers.reference_sequence("Box", "Sphere", key_count=6)
    ob = helpers.run_morph("Box", "Sphere", key_count=6, keyframe=True, frame_start=11, frame_end=31)
    key = ob.data.shape_keys
    for frame, expected in ((1, 0.0), (11, 0.0), (16, 0.25), (21, 0.5), (31, 1.0), (40, 1.0)):
        scene.frame_set(frame)
        assert ob[MORPH_PROPERTY] == pytest.approx(expected, abs=1e-6), frame
        assert key.eval_time == pytest.approx(50.0 * expected, abs=1e-3), frame
    scene.frame_set(21)
    np.testing.assert_allclose(helpers.evaluated_vertices(ob), helpers.to_local(sequence.at(0.5), helpers.matrix(ob)),
                               atol=2e-5)


def test_default_frame_range_is_one_to_hundred(box_and_sphere):
    ob = helpers.run_morph("Box", "Sphere", keyframe=True)
    scene = bpy.context.scene
    scene.frame_set(1)
    assert ob[MORPH_PROPERTY] == pytest.approx(0.0)
    scene.frame_set(100)
    assert ob[MORPH_PROPERTY] == pytest.approx(1.0)
    scene.frame_set(50)
    assert ob[MORPH_PROPERTY] == pytest.approx(49 / 99, abs=1e-6)


def test_without_keyframe_option_nothing_is_animated(box_and_sphere):
    actions = len(bpy.data.actions)
    ob = helpers.run_morph("Box", "Sphere")
    assert ob.animation_data is None or ob.animation_data.action is None
    assert len(bpy.data.actions) == actions
    bpy.context.scene.frame_set(50)
    assert ob[MORPH_PROPERTY] == 0.0
    assert math.isclose(ob.data.shape_keys.eval_time, 0.0, abs_tol=1e-6)


def test_a_sheared_source_still_coincides_with_the_result(box_and_sphere):
    """A child rotated under a non-uniformly scaled parent has a sheared world matrix, which no
    location/rotation/scale reproduces: the result must still stand where the source stands."""
    box, _ = box_and_sphere
    parent = helpers.add_object("Stretch", None, scale=(2.0, 1.0, 0.5))
    box.parent = parent
    box.rotation_euler = (0.3, 0.0, math.pi / 4)
    bpy.context.view_layer.update()
    m = helpers.matrix(box)
    assert abs(np.dot(m[:3, 0], m[:3, 1])) > 0.1  # the axes are not orthogonal: sheared
    source_world = helpers.to_world(helpers.mesh_vertices(box.data), m)
    sequence = helpers.reference_sequence("Box", "Sphere")
    ob = helpers.run_morph("Box", "Sphere")
    for w in (0.0, 0.5, 1.0):
        helpers.set_morph(ob, w)
        world = helpers.to_world(helpers.evaluated_vertices(ob), helpers.matrix(ob))
        np.testing.assert_allclose(world, source_world if w == 0 else sequence.at(w), atol=1e-5, err_msg=f"w={w}")


def test_source_in_an_excluded_collection_gives_a_visible_result(box_and_sphere):
    collection = bpy.data.collections.new("Stored")
    bpy.context.scene.collection.children.link(collection)
    helpers.add_sample(samples.box(), "Kept", collection=collection)
    bpy.context.view_layer.layer_collection.children["Stored"].exclude = True
    ob = helpers.run_morph("Kept", "Sphere")
    assert ob.name in bpy.context.view_layer.objects
    assert ob.select_get() and bpy.context.view_layer.objects.active == ob


def test_named_source_with_the_target_taken_from_the_selection(box_and_sphere):
    box, sphere = box_and_sphere
    helpers.select(sphere, box)  # the target is active: naming the source must not exclude it
    assert bpy.ops.shapeblend.morph(source="Box") == {'FINISHED'}
    assert bpy.context.view_layer.objects.active.name == "Box_to_Sphere"


def test_a_selected_target_hierarchy_counts_as_one_target(box_and_sphere):
    box, _ = box_and_sphere
    root = helpers.add_sample(samples.box(size=(1.0, 1.0, 0.1)), "Shelf", location=(0, 3, 0))
    leg = helpers.add_sample(samples.box(size=(0.1, 0.1, 1.0)), "ShelfLeg", parent=root, location=(0, 0, -0.5))
    helpers.select(box, root, leg)
    assert bpy.ops.shapeblend.morph() == {'FINISHED'}
    ob = bpy.context.view_layer.objects.active
    assert ob.name == "Box_to_Shelf" and ob["shapeblend"]["target"] == "Shelf"
