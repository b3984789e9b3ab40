"""bpy.ops.shapeblend.morph(method='RECOMBINE') and the object brush (shapeblend.swap_parts): the
result holds both models' parts with their materials and UVs, key 0 is the source where it stands,
the last key the target, analyses come from the cache, chains through `targets`, bad input."""
import json

import bmesh
import bpy
import numpy as np
import pytest

import helpers
from shapeblend import analysis_cache, samples, shape_keys
from shapeblend.recombine_ops import RECIPE_PROPERTY
from shapeblend.ui import SHAPEBLEND_PT_morph

FOUR = samples.table(legs=4)
SIX = samples.table(legs=6, top_size=(1.8, 0.05, 0.8), height=0.9)
THREE = samples.table(legs=3, top_size=(1.0, 0.05, 1.0))


def _painted(sample, name, colour, **placement):
    ob = helpers.add_sample(sample, name, **placement)
    material = bpy.data.materials.new(f"{name} paint")
    material.diffuse_color = colour
    ob.data.materials.append(material)
    ob.data.uv_layers.new(name="UVMap")  # u: which model; v: the loop's vertex index, so loops differ
    vertex = np.array([loop.vertex_index for loop in ob.data.loops], dtype=np.float32)
    uv = np.stack([np.full(len(vertex), 0.25 if name == "Four" else 0.5, dtype=np.float32), vertex], axis=1)
    ob.data.uv_layers["UVMap"].data.foreach_set("uv", uv.ravel())
    return ob


@pytest.fixture
def tables():
    four = _painted(FOUR, "Four", (1, 0, 0, 1), location=(1.0, 2.0, 0.0), rotation=(np.pi / 2, 0, 0.3))
    six = _painted(SIX, "Six", (0, 0, 1, 1), location=(5.0, 0.0, 0.0), rotation=(np.pi / 2, 0, 0))
    helpers.select(four, six)
    return four, six


def recombine(**options):
    result = bpy.ops.shapeblend.morph(method='RECOMBINE', **options)
    assert result == {'FINISHED'}
    return bpy.context.view_layer.objects.active


def world_keys(ob) -> list[np.ndarray]:
    m = helpers.matrix(ob)
    return [helpers.to_world(helpers.key_vertices(block), m) for block in shape_keys.baked_key_blocks(ob)]


def face_origin(ob):
    count = len(ob.data.polygons)
    shape, face = np.empty(count, dtype=np.int32), np.empty(count, dtype=np.int32)
    ob.data.attributes[shape_keys.SHAPE_ATTRIBUTE].data.foreach_get("value", shape)
    ob.data.attributes[shape_keys.FACE_ATTRIBUTE].data.foreach_get("value", face)
    return shape, face


def test_result_holds_both_models_with_materials_uvs_and_the_slider(tables):
    four, six = tables
    ob = recombine(key_count=5)
    assert ob.name == "Four_to_Six" and np.allclose(helpers.matrix(ob), helpers.matrix(four), atol=1e-6)
    shape, face = face_origin(ob)
    assert (shape == 0).sum() == len(four.data.polygons) and (shape == 1).sum() == len(six.data.polygons)
    assert [m.name for m in ob.data.materials] == ["Four paint", "Six paint"]
    material = np.empty(len(ob.data.polygons), dtype=np.int32)
    ob.data.polygons.foreach_get("material_index", material)
    assert np.array_equal(material, shape)
    uv = np.empty(2 * len(ob.data.loops), dtype=np.float32)
    ob.data.uv_layers["UVMap"].data.foreach_get("uv", uv)
    loop_shape = np.repeat(shape, [p.loop_total for p in ob.data.polygons])
    uv = uv.reshape(-1, 2)
    assert np.allclose(uv[loop_shape == 0, 0], 0.25) and np.allclose(uv[loop_shape == 1, 0], 0.5)
    for f in range(0, len(ob.data.polygons), 7):  # each loop carries the UV of its own corner
        model = (four, six)[shape[f]]
        own = model.data.polygons[int(face[f])]
        result = ob.data.polygons[f]
        assert sorted(uv[result.loop_start:result.loop_start + result.loop_total, 1]) == sorted(own.vertices)
    assert len(shape_keys.baked_key_blocks(ob)) == 5 and ob.get("morph") == 0.0
    assert ob["shapeblend"]["chain"] == ["Four", "Six"]


def test_key0_is_the_source_where_it_stands_and_the_last_key_the_target(tables):
    four, six = tables
    ob = recombine(key_count=4)
    keys = world_keys(ob)
    shape, face = face_origin(ob)
    for index, model in ((0, four), (1, six)):
        faces = np.flatnonzero(shape == index)
        corners = np.concatenate([ob.data.polygons[int(f)].vertices[:] for f in faces])
        original = helpers.to_world(helpers.mesh_vertices(model.data), helpers.matrix(model))
        own_corners = np.concatenate([model.data.polygons[int(f)].vertices[:] for f in face[faces]])
        shown = keys[0] if index == 0 else keys[-1]
        offset = shown[corners] - original[own_corners]
        if index == 0:
            assert np.abs(offset).max() < 1e-5  # the source where it stands
        else:  # the target aligned to the source: one rotation about the vertical and a translation
            centred = shown[corners] - shown[corners].mean(axis=0)
            own = original[own_corners] - original[own_corners].mean(axis=0)
            assert np.allclose(np.linalg.norm(centred, axis=1), np.linalg.norm(own, axis=1), atol=1e-4)
        hidden = keys[-1] if index == 0 else keys[0]
        assert np.ptp(hidden[corners], axis=0).max() > 0  # several collapse points
        for f in faces[:50]:  # each absent face is a point
            assert np.ptp(hidden[list(ob.data.polygons[int(f)].vertices)], axis=0).max() < 1e-6


def test_the_analyses_come_from_the_cache(tables):
    bpy.ops.shapeblend.analyze()  # the active and the selected table
    entries = {text.name for text in analysis_cache.entries()}
    assert len(entries) == 2
    recombine(key_count=3)
    assert {text.name for text in analysis_cache.entries()} == entries
    recombine(key_count=6, order='LARGEST_FIRST', source="Four", target="Six")  # other morph settings: no new analysis
    assert {text.name for text in analysis_cache.entries()} == entries


def test_the_object_brush_swaps_the_selected_parts_and_rewrites_the_keys(tables):
    ob = recombine(key_count=3)
    before = world_keys(ob)
    shape, face = face_origin(ob)
    recipe = json.loads(ob[RECIPE_PROPERTY])
    top_slot = next(j for j, (source_parts, _) in enumerate(recipe["slots"]) if 0 in source_parts)
    bpy.ops.object.mode_set(mode='EDIT')
    bm = bmesh.from_edit_mesh(ob.data)
    bm.faces.ensure_lookup_table()
    for f in bm.faces:
        f.select_set(False)
    top_face = int(np.flatnonzero(shape == 0)[0])  # the top is the first part of the table
    bm.faces[top_face].select_set(True)
    bmesh.update_edit_mesh(ob.data)
    assert bpy.ops.shapeblend.swap_parts() == {'FINISHED'}
    assert ob.mode == 'EDIT'
    bpy.ops.object.mode_set(mode='OBJECT')
    recipe = json.loads(ob[RECIPE_PROPERTY])
    assert set(recipe["slots"][top_slot][0]) <= set(recipe["brush"])
    corners = list(ob.data.polygons[top_face].vertices)
    assert np.ptp(before[0][corners], axis=0).max() > 0.1  # the source's top, before
    for key in world_keys(ob):  # now the target's top at every weight, w = 0 included (§4)
        assert np.ptp(key[corners], axis=0).max() < 1e-6
    # selecting it again puts it back into the blend
    bpy.ops.object.mode_set(mode='EDIT')
    assert bpy.ops.shapeblend.swap_parts() == {'FINISHED'}
    bpy.ops.object.mode_set(mode='OBJECT')
    assert json.loads(ob[RECIPE_PROPERTY])["brush"] == []
    assert all(np.allclose(a, b, atol=1e-6) for a, b in zip(world_keys(ob), before))


def test_a_chain_through_targets(tables):
    three = _painted(THREE, "Three", (0, 1, 0, 1), location=(9.0, 0.0, 0.0), rotation=(np.pi / 2, 0, 0))
    ob = recombine(source="Four", targets="Six;Three", key_count=5)
    assert ob.name == "Four_to_Six_to_Three" and ob["shapeblend"]["chain"] == ["Four", "Six", "Three"]
    shape, _ = face_origin(ob)
    assert sorted(set(shape.tolist())) == [0, 1, 2]
    keys = world_keys(ob)
    for key, shown in ((0, 0), (2, 1), (4, 2)):
        for s in range(3):
            faces = np.flatnonzero(shape == s)[:30]
            extents = [np.ptp(keys[key][list(ob.data.polygons[int(f)].vertices)], axis=0).max() for f in faces]
            assert (min(extents) > 0) == (s == shown), (key, s)
    assert len(three.data.polygons) == (shape == 2).sum()


def test_bad_input_is_reported(tables):
    with pytest.raises(RuntimeError, match="not both"):
        bpy.ops.shapeblend.morph(method='RECOMBINE', source="Four", target="Six", targets="Three")
    with pytest.raises(RuntimeError, match="no object or collection named 'Nowhere'"):
        bpy.ops.shapeblend.morph(method='RECOMBINE', source="Four", targets="Six;Nowhere")
    with pytest.raises(RuntimeError, match="share objects"):
        bpy.ops.shapeblend.morph(method='RECOMBINE', source="Four", targets="Six;Four")
    with pytest.raises(RuntimeError, match="Swapped Parts must be part labels"):
        bpy.ops.shapeblend.morph(method='RECOMBINE', brush="top")
    assert [ob.name for ob in bpy.data.objects] == ["Four", "Six"]
    assert len(bpy.data.meshes) == 2  # nothing left behind


def test_the_brush_needs_selected_faces(tables):
    ob = recombine(key_count=3)
    for polygon in ob.data.polygons:
        polygon.select = False
    with pytest.raises(RuntimeError, match="no faces of 'Four_to_Six' are selected"):
        bpy.ops.shapeblend.swap_parts()


def test_the_user_models_are_unchanged_by_the_recombination(tables):
    # (not undo: undoing a result is the operator's UNDO step, undone for real in test_operator.py, which
    # skips, saying so, where the host has no undo stack)
    before = [(helpers.mesh_vertices(ob.data).copy(), len(ob.data.polygons), ob.data.name) for ob in tables]
    result = recombine(key_count=3)
    assert all(result.data != ob.data for ob in tables)  # a mesh of its own
    for ob, (co, polygons, mesh) in zip(tables, before):
        assert ob.data.name == mesh and len(ob.data.polygons) == polygons
        assert np.array_equal(helpers.mesh_vertices(ob.data), co) and ob.data.shape_keys is None


def test_the_panels_target_list_is_the_chain(tables):
    four, six = tables
    three = _painted(THREE, "Three", (0, 1, 0, 1), location=(9.0, 0.0, 0.0))
    settings = bpy.context.scene.shapeblend
    settings.method, settings.source_object, settings.target_object = 'RECOMBINE', four, six
    log = helpers.draw_panel(SHAPEBLEND_PT_morph)
    assert ("list", "SHAPEBLEND_UL_chain", "chain") in log
    assert ("prop", "order") in log and ("prop", "similarity_threshold") not in log
    passed = {entry[1]: entry[2] for entry in log if entry[0] == "set"}
    assert passed["target"] == "Six" and passed["targets"] == ""
    helpers.select(four, three)  # Add takes the selected objects besides the active one
    assert bpy.ops.shapeblend.chain_edit(action='ADD') == {'FINISHED'}
    assert bpy.ops.shapeblend.chain_edit(action='ADD') == {'FINISHED'}  # nothing new selected: an empty row
    assert bpy.ops.shapeblend.chain_edit(action='REMOVE') == {'FINISHED'}
    assert [item.model_name() for item in settings.chain] == ["Three"]
    passed = {entry[1]: entry[2] for entry in helpers.draw_panel(SHAPEBLEND_PT_morph) if entry[0] == "set"}
    assert passed["target"] == "" and passed["targets"] == "Six;Three"
    ob = recombine(source=passed["source"], target=passed["target"], targets=passed["targets"], key_count=3)
    assert ob["shapeblend"]["chain"] == ["Four", "Six", "Three"]
    settings.chain.add().object = four
    settings.active_chain_target = 1
    assert bpy.ops.shapeblend.chain_edit(action='UP') == {'FINISHED'}
    assert [item.model_name() for item in settings.chain] == ["Four", "Three"]


def test_a_mirrored_source_gives_outward_faces_and_its_uvs():
    four = _painted(FOUR, "Four", (1, 0, 0, 1), scale=(-1.0, 1.0, 1.0), rotation=(np.pi / 2, 0, 0))
    six = _painted(SIX, "Six", (0, 0, 1, 1), location=(5.0, 0.0, 0.0), rotation=(np.pi / 2, 0, 0))
    helpers.select(four, six)
    ob = recombine(key_count=3)
    shape, face = face_origin(ob)
    keys = world_keys(ob)
    original = helpers.to_world(helpers.mesh_vertices(four.data), helpers.matrix(four))
    m, n = helpers.matrix(ob), helpers.matrix(four)
    for f in np.flatnonzero(shape == 0)[:40]:  # the same polygon, facing the same way in the world
        result, own = ob.data.polygons[int(f)], four.data.polygons[int(face[f])]
        normal = (m[:3, :3] @ np.asarray(result.normal)) * np.sign(np.linalg.det(m[:3, :3]))
        own_normal = (n[:3, :3] @ np.asarray(own.normal)) * np.sign(np.linalg.det(n[:3, :3]))
        assert normal @ own_normal > 0.99 * np.linalg.norm(normal) * np.linalg.norm(own_normal)
        assert np.allclose(np.sort(keys[0][list(result.vertices)], axis=0),
                           np.sort(original[list(own.vertices)], axis=0), atol=1e-5)
    uv = np.empty(2 * len(ob.data.loops), dtype=np.float32)
    ob.data.uv_layers["UVMap"].data.foreach_get("uv", uv)
    uv = uv.reshape(-1, 2)
    for f in np.flatnonzero(shape == 0)[:40]:  # each corner keeps its UV though the winding is reversed
        result, own = ob.data.polygons[int(f)], four.data.polygons[int(face[f])]
        corners = keys[0][list(result.vertices)]
        for k, position in enumerate(corners):
            v = int(uv[result.loop_start + k, 1])
            assert np.allclose(original[v], position, atol=1e-5) and v in own.vertices


def test_the_result_is_a_valid_mesh_with_the_edges_of_its_polygons(tables):
    ob = recombine(key_count=3)
    mesh = ob.data
    corners = np.array([loop.vertex_index for loop in mesh.loops])
    starts, sizes = (np.array([getattr(p, a) for p in mesh.polygons]) for a in ("loop_start", "loop_total"))
    following = np.arange(len(corners)) + 1
    ends = starts + sizes
    following[ends - 1] = starts  # each polygon's last corner is followed by its first
    pairs = np.sort(np.stack([corners, corners[following]], axis=1), axis=1)
    edges = np.sort(np.array([e.vertices[:] for e in mesh.edges]), axis=1)
    assert {tuple(p) for p in pairs} == {tuple(e) for e in edges}  # (the edges Blender would find)
    edge_of_corner = np.array([loop.edge_index for loop in mesh.loops])
    assert np.array_equal(edges[edge_of_corner], pairs)
    assert not mesh.validate(verbose=False)  # nothing to repair
