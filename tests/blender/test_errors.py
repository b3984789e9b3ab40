"""Bad input fails through self.report({'ERROR'}, ...): from Python the operator raises RuntimeError
with the reason, and leaves nothing behind (no object, no orphan mesh, the models untouched)."""
import bpy
import numpy as np
import pytest

import helpers
from shapeblend import samples


def empty_mesh():
    return helpers.add_object("Bad", bpy.data.meshes.new("Bad"))


def wire_mesh():
    return helpers.add_mesh("Bad", [(0, 0, 0), (1, 0, 0), (1, 1, 0), (3, 3, 3)], [], edges=[(0, 1), (1, 2)])


def nan_mesh():
    ob = helpers.add_sample(samples.box(), "Bad")
    ob.data.vertices[3].co = (0.0, float("nan"), 0.0)
    return ob


def infinite_mesh():
    """foreach_set writes the raw float: a true infinity reaches the engine."""
    ob = helpers.add_sample(samples.box(), "Bad")
    co = helpers.mesh_vertices(ob.data)
    co[0, 0] = np.inf
    ob.data.vertices.foreach_set("co", co.ravel())
    ob.data.update()  # foreach_set does not tag the mesh: without this 3.4 evaluates the old positions
    return ob


def huge_mesh():
    """Assigning `co = inf` clamps to FLT_MAX (3.4e38): finite, but keys could not hold the morph."""
    ob = helpers.add_sample(samples.box(), "Bad")
    ob.data.vertices[0].co = (float("inf"), 0.0, 0.0)
    assert ob.data.vertices[0].co.x == pytest.approx(3.4028234663852886e+38)
    return ob


def camera():
    return helpers.add_object("Bad", bpy.data.cameras.new("Bad"))


def light():
    return helpers.add_object("Bad", bpy.data.lights.new("Bad", 'POINT'))


def empty_collection():
    collection = bpy.data.collections.new("Bad")
    bpy.context.scene.collection.children.link(collection)
    helpers.add_object("Lamp", bpy.data.lights.new("Lamp", 'SUN'), collection=collection)
    return collection


BAD_MODELS = {  # builder, a word the message must contain
    "empty mesh": (empty_mesh, "empty mesh"),
    "vertices and edges, no faces": (wire_mesh, "no faces"),
    "NaN coordinate": (nan_mesh, "NaN"),
    "infinite coordinate": (infinite_mesh, "infinity"),
    "coordinate beyond float32": (huge_mesh, "scale the model down"),
    "camera": (camera, "camera"),
    "light": (light, "light"),
    "collection without meshes": (empty_collection, "no mesh"),
}


def assert_fails_cleanly(word, **options):
    """Runs the operator, expects RuntimeError mentioning `word`, and checks it left nothing behind."""
    objects = sorted(o for o in bpy.data.objects.keys())
    before = helpers.ids()
    states = {ob.name: helpers.snapshot(ob) for ob in bpy.data.objects if ob.type == 'MESH'}
    with pytest.raises(RuntimeError) as error:
        bpy.ops.shapeblend.morph(**options)
    message = str(error.value)
    assert word.lower() in message.lower(), message
    assert sorted(bpy.data.objects.keys()) == objects
    assert helpers.ids() == before  # no new object, mesh (orphan or not), key or action
    for name, state in states.items():
        assert helpers.snapshot(bpy.data.objects[name]) == state, name
    return message


@pytest.mark.parametrize("case", sorted(BAD_MODELS))
@pytest.mark.parametrize("role", ["source", "target"])
def test_bad_model_is_refused_with_a_reason(box_and_sphere, case, role):
    build, word = BAD_MODELS[case]
    bad = build().name
    source, target = (bad, "Sphere") if role == "source" else ("Box", bad)
    message = assert_fails_cleanly(word, source=source, target=target)
    assert "Bad" in message  # names the culprit


def test_bad_part_of_a_collection_names_that_object(box_and_sphere):
    collection = bpy.data.collections.new("Group")
    bpy.context.scene.collection.children.link(collection)
    helpers.add_sample(samples.box(), "Good", collection=collection)
    helpers.add_object("Hollow", bpy.data.meshes.new("Hollow"), collection=collection)
    message = assert_fails_cleanly("empty mesh", source="Group", target="Sphere")
    assert "Hollow" in message


def test_nothing_selected_and_no_names(box_and_sphere):
    helpers.select(None)
    assert_fails_cleanly("nothing is selected")


def test_active_source_without_a_selected_target(box_and_sphere):
    box, _ = box_and_sphere
    helpers.select(box)
    assert_fails_cleanly("exactly one target")


def test_more_than_one_candidate_target(box_and_sphere):
    box, sphere = box_and_sphere
    third = helpers.add_sample(samples.box(), "Third")
    helpers.select(box, sphere, third)
    assert_fails_cleanly("exactly one target")


def test_same_object_as_source_and_target(box_and_sphere):
    assert_fails_cleanly("different", source="Box", target="Box")


def test_target_inside_the_source_hierarchy(box_and_sphere):
    box, sphere = box_and_sphere
    sphere.parent = box
    assert_fails_cleanly("share objects", source="Box", target="Sphere")


@pytest.mark.parametrize("role", ["source", "target"])
def test_unknown_name(box_and_sphere, role):
    names = {"source": "Box", "target": "Sphere", role: "NoSuchThing"}
    message = assert_fails_cleanly("NoSuchThing", **names)
    assert "no object or collection" in message and role in message


def test_blend_parts_naming_a_missing_part(tables):
    message = assert_fails_cleanly("no part named", source="Table4", target="Table3", blend_parts="leg_9")
    assert "leg_9" in message


def test_blend_parts_naming_a_missing_object_of_a_collection(box_and_sphere):
    collection = bpy.data.collections.new("Pair")
    bpy.context.scene.collection.children.link(collection)
    helpers.add_sample(samples.box(), "Left", collection=collection)
    helpers.add_sample(samples.box(), "Right", collection=collection, location=(2, 0, 0))
    message = assert_fails_cleanly("no part named", source="Pair", target="Sphere", blend_parts="Left; Middle")
    assert "Middle" in message and "Left, Right" in message


def test_a_failure_does_not_stop_the_next_morph(box_and_sphere):
    assert_fails_cleanly("different", source="Box", target="Box")
    assert bpy.ops.shapeblend.morph(source="Box", target="Sphere") == {'FINISHED'}
    assert bpy.data.objects["Box_to_Sphere"].data.shape_keys is not None


def test_an_unexpected_failure_while_writing_leaves_nothing_behind(box_and_sphere, monkeypatch):
    from shapeblend import compat

    def broken(ob, name):
        raise MemoryError("simulated failure while adding a shape key")

    monkeypatch.setattr(compat, "add_shape_key", broken)
    before = helpers.ids()
    with pytest.raises(RuntimeError, match="simulated failure"):
        bpy.ops.shapeblend.morph(source="Box", target="Sphere")
    assert helpers.ids() == before


def test_an_unexpected_failure_in_the_engine_leaves_nothing_behind(box_and_sphere, monkeypatch):
    from shapeblend import ops

    def broken(*args, **kwargs):
        raise ZeroDivisionError("simulated engine failure")

    monkeypatch.setattr(ops, "morph", broken)
    before = helpers.ids()
    with pytest.raises(RuntimeError, match="simulated engine failure"):
        bpy.ops.shapeblend.morph(source="Box", target="Sphere")
    assert helpers.ids() == before


def test_a_source_disabled_in_viewports_with_modifiers_is_refused(box_and_sphere):
    """Blender does not evaluate such an object: reading it 'as shown' would silently drop its modifiers."""
    box, _ = box_and_sphere
    box.modifiers.new("Subdivision", 'SUBSURF')
    box.hide_viewport = True
    message = assert_fails_cleanly("disabled in viewports", source="Box", target="Sphere")
    assert "Use Modifiers" in message
    assert bpy.ops.shapeblend.morph(source="Box", target="Sphere", use_modifiers=False) == {'FINISHED'}
    assert len(bpy.data.objects["Box_to_Sphere"].data.vertices) == len(box.data.vertices)
