"""bpy.ops.shapeblend.analyze: the preview an animator checks (parts coloured, contacts, symmetry), the
cache inside the .blend (hits, save and reload, invalidation, undo), bad input, the panel's hierarchy."""
import os

import bmesh
import bpy
import numpy as np
import pytest

import helpers
import shapeblend
from shapeblend import analysis_cache, analysis_preview, samples
from shapeblend.props import analysis_options, analyze_keywords
from shapeblend.ui import SHAPEBLEND_PT_analysis, SHAPEBLEND_UL_hierarchy

TABLE = samples.table()  # y is up: the top spans y in [0.70, 0.75], four 0.06-wide legs stand on y = 0
TOP_UNDERSIDE = 0.70
LEG_CENTRES = np.array([(x, z) for x in (-0.52, 0.52) for z in (-0.32, 0.32)])
LEG_HALF_WIDTH = 0.03
DEFAULTS = {name: prop.keywords["default"] for name, prop in analysis_options().items()}


@pytest.fixture
def table():
    ob = helpers.add_sample(TABLE, "Table")
    helpers.select(ob)
    return ob


def reference_analysis(name="Table", **options):
    """What the operator should show, computed independently through mesh_io and shapeblend.analyze."""
    settings = {**DEFAULTS, **options}
    return shapeblend.analyze(helpers.read(name).shape, **analyze_keywords(settings))


def cache_names():
    return sorted(text.name for text in analysis_cache.entries())


# ---- what the animator sees -------------------------------------------------------------

def test_preview_is_a_new_object_coloured_by_part_and_the_model_is_unchanged(table):
    before = helpers.snapshot(table)
    item = helpers.run_analysis()
    assert item.name == "Table" and not item.from_cache
    preview = bpy.data.objects["Table_analysis"]
    assert item.preview == preview and preview != table and preview.data != table.data
    assert preview.data.name == "Table_analysis" and table.data.name == "Table"
    assert helpers.snapshot(table) == before  # mesh, transform, selection, materials: untouched
    # the preview is the table where it stands, in world space
    np.testing.assert_allclose(helpers.mesh_vertices(preview.data), TABLE.vertices, atol=1e-6)
    np.testing.assert_allclose(helpers.matrix(preview), np.eye(4))
    # one colour per face, five in all, grouping the faces exactly as the table's parts do
    colours = helpers.face_colours(preview.data, analysis_preview.COLOUR_ATTRIBUTE)
    distinct, colour_of_face = np.unique(np.round(colours, 3), axis=0, return_inverse=True)
    assert len(distinct) == 5
    colour_of_face = colour_of_face.reshape(-1)
    for part in range(5):
        assert len(set(colour_of_face[TABLE.parts == part])) == 1
    assert len({colour_of_face[TABLE.parts == part][0] for part in range(5)}) == 5
    # the face attribute holds the analysis' parts, the material shows the colour attribute
    np.testing.assert_array_equal(analysis_preview.face_parts_of(preview.data), reference_analysis().face_parts)
    material = preview.data.materials[0]
    node = material.node_tree.nodes["Part Colour"]
    assert node.attribute_name == analysis_preview.COLOUR_ATTRIBUTE
    assert preview.data.color_attributes.active_color.name == analysis_preview.COLOUR_ATTRIBUTE
    # one collection holds the preview objects (one click hides them)
    collection = bpy.data.collections["Table_analysis"]
    assert item.collection == collection
    assert sorted(ob.name for ob in collection.objects) == \
        ["Table_analysis", "Table_contact_marker", "Table_contacts", "Table_symmetry"]
    assert [c.name for c in table.users_collection] == [bpy.context.scene.collection.name]


def test_contact_points_lie_where_the_legs_meet_the_top(table):
    helpers.run_analysis()
    contacts = bpy.data.objects["Table_contacts"]
    mesh = contacts.data
    assert len(mesh.polygons) == 0 and len(mesh.edges) == 0 and len(mesh.vertices) > 0
    points = helpers.to_world(helpers.mesh_vertices(mesh), helpers.matrix(contacts))
    tolerance = 2e-3 * np.linalg.norm(TABLE.vertices.max(0) - TABLE.vertices.min(0))
    assert np.abs(points[:, 1] - TOP_UNDERSIDE).max() < tolerance  # at the leg tops
    leg = np.argmin(np.linalg.norm(points[:, [0, 2]][:, None] - LEG_CENTRES[None], axis=2), axis=1)
    inside = np.abs(points[:, [0, 2]] - LEG_CENTRES[leg]).max(axis=1) < LEG_HALF_WIDTH + tolerance
    assert inside.all()  # within a leg's footprint
    assert set(leg) == {0, 1, 2, 3}  # every leg touches the top
    # the legs touch the top, never each other: every contact pairs the top (part 0) with a leg
    part_a = np.empty(len(mesh.vertices), dtype=np.int32)
    part_b = np.empty(len(mesh.vertices), dtype=np.int32)
    mesh.attributes["part_a"].data.foreach_get("value", part_a)
    mesh.attributes["part_b"].data.foreach_get("value", part_b)
    assert ((part_a == 0) != (part_b == 0)).all()
    reference = reference_analysis()
    assert len(mesh.vertices) == sum(len(samples_) for _a, _b, samples_ in reference.contacts)
    # drawn: a marker instanced on every contact point
    marker = bpy.data.objects["Table_contact_marker"]
    assert contacts.instance_type == 'VERTS' and marker.parent == contacts


def test_symmetry_plane_is_the_tables_mirror_plane(table):
    item = helpers.run_analysis()
    plane = bpy.data.objects["Table_symmetry"]
    assert plane[analysis_preview.MARKER]["kind"] == "reflection"
    m = helpers.matrix(plane)
    normal = m[:3, 2] / np.linalg.norm(m[:3, 2])  # the plane's local +Z
    # the polygon's world normal is that same axis
    polygon_normal = np.array(plane.data.polygons[0].normal)
    polygon_normal = m[:3, :3] @ polygon_normal
    np.testing.assert_allclose(polygon_normal / np.linalg.norm(polygon_normal), normal, atol=1e-6)
    # a table mirrors across x = 0 and z = 0 (y is up): the normal is the x or the z axis
    assert max(abs(normal[0]), abs(normal[2])) > 0.999 and abs(normal[1]) < 0.01
    reference = reference_analysis().symmetry
    assert reference["kind"] == "reflection"
    assert abs(abs(np.dot(normal, reference["normal"])) - 1) < 1e-6
    # the plane passes through the table's middle
    assert abs(np.dot(m[:3, 3], normal)) < 0.01
    assert item.symmetry.startswith("reflection")
    assert plane["support"] == pytest.approx(reference["support"])


class AnalysisWithSymmetry:
    """A real analysis whose symmetry is replaced (to draw the kinds a table does not have)."""

    def __init__(self, analysis, symmetry):
        self._analysis, self.symmetry = analysis, {**analysis.symmetry, **symmetry}

    def __getattr__(self, name):
        return getattr(self._analysis, name)


def build_preview_with(symmetry):
    read = helpers.mesh_io.read_model(bpy.context, helpers.mesh_io.find_model("Table", "model"))
    analysis = AnalysisWithSymmetry(shapeblend.analyze(read.shape), symmetry)
    return analysis, analysis_preview.build(bpy.context, analysis, read, "Table")


def world_vertices(ob):
    return helpers.to_world(helpers.mesh_vertices(ob.data), helpers.matrix(ob))


def test_translation_is_drawn_as_an_arrow_along_the_offset(table):
    offset = np.array([0.0, 0.0, 0.64])
    analysis, preview = build_preview_with({"kind": "translation", "offset": offset, "partner": [-1, 2, -1, 4, -1]})
    arrow = preview.symmetry
    assert arrow.name == "Table_symmetry" and arrow[analysis_preview.MARKER]["kind"] == "translation"
    points = world_vertices(arrow)
    start = np.asarray(analysis.frames[1]["centre"])  # from the first part that has a partner
    np.testing.assert_allclose(helpers.matrix(arrow)[:3, 3], start, atol=1e-6)
    along = (points - start) @ (offset / np.linalg.norm(offset))
    assert along.min() == pytest.approx(0.0, abs=1e-6) and along.max() == pytest.approx(0.64, abs=1e-5)
    across = np.linalg.norm((points - start) - np.outer(along, offset / np.linalg.norm(offset)), axis=1)
    assert across.max() < 0.1  # a thin arrow


def test_rotation_is_drawn_as_a_rod_along_the_axis(table):
    axis, centre = np.array([0.0, 1.0, 0.0]), np.array([0.0, 0.2, 0.0])
    _analysis, preview = build_preview_with({"kind": "rotation", "axis": axis, "centre": centre, "angle": np.pi})
    rod = preview.symmetry
    assert rod[analysis_preview.MARKER]["kind"] == "rotation" and rod["angle"] == pytest.approx(np.pi)
    points = world_vertices(rod)
    assert np.abs(points[:, [0, 2]]).max() < 0.05  # on the y axis through the centre
    assert np.ptp(points[:, 1]) > 1.0  # longer than the table is tall


def test_no_symmetry_draws_nothing(table):
    _analysis, preview = build_preview_with({"kind": "none"})
    assert preview.symmetry is None and "Table_symmetry" not in bpy.data.objects


def test_a_mirrored_model_gives_an_outward_facing_preview_in_world_space():
    ob = helpers.add_sample(TABLE, "Table", location=(1.0, 2.0, 0.0), rotation=(0.3, 0.0, 0.5), scale=(-1, 1, 1))
    item = helpers.run_analysis("Table")
    preview = item.preview
    np.testing.assert_allclose(helpers.mesh_vertices(preview.data),
                               helpers.to_world(TABLE.vertices, helpers.matrix(ob)), atol=1e-5)
    bm = bmesh.new()
    bm.from_mesh(preview.data)
    assert bm.calc_volume(signed=True) > 0  # faces point outwards
    bm.free()


@pytest.mark.parametrize("use_modifiers", [True, False])
def test_shape_keys_and_modifiers_are_read_as_use_modifiers_says(table, use_modifiers):
    table.location = (0.0, 0.0, 1.0)
    bpy.context.view_layer.update()
    from shapeblend import compat
    compat.add_shape_key(table, "Basis")
    raised = compat.add_shape_key(table, "Raise")
    co = helpers.key_vertices(raised)
    co[:, 1] += 0.5
    raised.data.foreach_set("co", co.ravel())
    raised.value = 1.0
    table.modifiers.new("Bevel", 'BEVEL')
    table.data.update()
    item = helpers.run_analysis(use_modifiers=use_modifiers)
    mesh = item.preview.data
    assert mesh.shape_keys is None
    vertices = helpers.mesh_vertices(mesh)
    if use_modifiers:
        assert len(vertices) > len(TABLE.vertices)  # bevelled
        assert vertices[:, 1].min() == pytest.approx(0.5, abs=1e-5)  # raised
    else:
        np.testing.assert_allclose(vertices, TABLE.vertices + [0.0, 0.0, 1.0], atol=1e-6)
    assert vertices[:, 2].min() == pytest.approx(1.0 - 0.4, abs=1e-5)  # world space


def test_a_model_in_edit_mode_is_analysed_with_its_unsaved_edits(table):
    bpy.ops.object.mode_set(mode='EDIT')
    edit = bmesh.from_edit_mesh(table.data)
    edit.verts.ensure_lookup_table()
    edit.verts[0].co.x -= 0.5
    bmesh.update_edit_mesh(table.data)
    item = helpers.run_analysis()
    assert table.mode == 'EDIT'
    assert helpers.mesh_vertices(item.preview.data)[0, 0] == pytest.approx(TABLE.vertices[0, 0] - 0.5, abs=1e-6)
    bpy.ops.object.mode_set(mode='OBJECT')


# ---- the cache ----------------------------------------------------------------------

def test_a_second_analysis_is_served_from_the_cache(table):
    first = helpers.run_analysis()
    assert not first.from_cache
    names = cache_names()
    assert len(names) == 1 and names[0].startswith(analysis_cache.PREFIX)
    analysing_ms = first.analysis_ms
    assert analysing_ms >= 0.9 * first.engine_ms
    second = helpers.run_analysis()
    assert second.from_cache and "from cache" in second.summary
    assert second.analysis_ms < analysing_ms  # loading the bytes, not analysing
    assert cache_names() == names
    # the previews were rebuilt, not piled up
    assert sorted(n for n in bpy.data.objects.keys() if n.startswith("Table")) == \
        ["Table", "Table_analysis", "Table_contact_marker", "Table_contacts", "Table_symmetry"]
    assert bool(bpy.data.objects["Table_analysis"][analysis_preview.MARKER]["from_cache"])


def test_cache_entry_holds_the_analysis_bytes_for_that_mesh(table):
    helpers.run_analysis()
    text = analysis_cache.entries()[0]
    reference = reference_analysis()
    assert text.name.startswith(f"{analysis_cache.PREFIX}{reference.mesh_hash:016x}.")
    meta = text[analysis_cache.META_PROPERTY]
    assert list(meta["owners"]) == ["Table"] and meta["format"] == analysis_cache.FORMAT
    loaded = shapeblend.load_analysis(bytes(text[analysis_cache.DATA_PROPERTY]), helpers.read("Table").shape)
    assert loaded.part_count == 5 and loaded.symmetry["kind"] == "reflection"
    assert "Table" in text.as_string()  # a readable note for whoever opens it in the Text Editor
    assert text.use_fake_user


def test_the_cache_survives_saving_and_reloading_the_blend(table, tmp_path):
    first = helpers.run_analysis()
    nodes = len(first.nodes)
    names = cache_names()
    path = str(tmp_path / "analysed.blend")
    bpy.ops.wm.save_as_mainfile(filepath=path)
    bpy.ops.wm.open_mainfile(filepath=path)
    helpers.enable_addon()
    assert cache_names() == names
    item = bpy.context.scene.shapeblend.analysis.models["Table"]
    assert len(item.nodes) == nodes and item.preview.name == "Table_analysis"  # the browsing state too
    again = helpers.run_analysis("Table")
    assert again.from_cache
    assert cache_names() == names


def test_editing_a_vertex_invalidates_the_cache_and_replaces_the_entry(table):
    helpers.run_analysis()
    old = cache_names()
    table.data.vertices[0].co.x += 0.01
    table.data.update()
    item = helpers.run_analysis()
    assert not item.from_cache
    new = cache_names()
    assert len(new) == 1 and new != old  # the stale entry was replaced
    assert helpers.run_analysis().from_cache


def test_moving_the_model_invalidates_the_cache(table):
    """The analysis is in world space (frames, contacts, the symmetry plane)."""
    helpers.run_analysis()
    table.location.x += 1.0
    bpy.context.view_layer.update()
    item = helpers.run_analysis()
    assert not item.from_cache
    points = helpers.mesh_vertices(bpy.data.objects["Table_contacts"].data)
    assert points[:, 0].min() > 0.4  # the contacts moved with the table


def test_other_options_are_another_entry(table):
    helpers.run_analysis()
    item = helpers.run_analysis(seed=7)
    assert not item.from_cache
    assert len(cache_names()) == 1  # one entry per model: the model's previous entry was replaced
    assert not helpers.run_analysis(seed=0).from_cache
    assert helpers.run_analysis(seed=0).from_cache
    # the part count only matters to the automatic segmentation
    assert helpers.run_analysis(seed=0, part_count=3).from_cache


def test_a_damaged_entry_is_analysed_again(table):
    helpers.run_analysis()
    text = analysis_cache.entries()[0]
    data = bytearray(text[analysis_cache.DATA_PROPERTY])
    data[len(data) // 2] ^= 0xFF
    text[analysis_cache.DATA_PROPERTY] = bytes(data[: len(data) - 7])
    item = helpers.run_analysis()
    assert not item.from_cache
    assert helpers.run_analysis().from_cache


def test_a_duplicate_of_an_unchanged_model_shares_its_entry(table):
    helpers.run_analysis()
    twin = helpers.add_sample(TABLE, "Twin")
    item = helpers.run_analysis("Twin")
    assert item.from_cache
    assert len(cache_names()) == 1
    assert sorted(analysis_cache.entries()[0][analysis_cache.META_PROPERTY]["owners"]) == ["Table", "Twin"]
    assert twin.data.name == "Twin"


def test_a_renamed_model_keeps_its_entry_and_the_old_name_is_forgotten(table):
    helpers.run_analysis()
    names = cache_names()
    table.name = "Desk"
    item = helpers.run_analysis("Desk")
    assert item.from_cache and cache_names() == names  # same mesh, same entry
    assert list(analysis_cache.entries()[0][analysis_cache.META_PROPERTY]["owners"]) == ["Desk"]
    assert list(bpy.context.scene.shapeblend.analysis.models.keys()) == ["Desk"]
    assert "Desk_analysis" in bpy.data.collections and "Table_analysis" not in bpy.data.collections
    assert not [name for name in bpy.data.objects.keys() if name.startswith("Table")]


def test_undo_keeps_the_cache_with_the_previews(table):
    bpy.ops.ed.undo_push(message="before")
    helpers.run_analysis()
    names = cache_names()
    bpy.ops.ed.undo_push(message="analysed")
    helpers.add_sample(samples.box(), "Crate")
    bpy.ops.ed.undo_push(message="crate")
    bpy.ops.ed.undo()
    assert "Crate" not in bpy.data.objects
    assert cache_names() == names and "Table_analysis" in bpy.data.objects
    assert helpers.run_analysis("Table").from_cache


def test_cache_next_to_the_blend_file(table, tmp_path):
    bpy.context.scene.shapeblend.analysis.cache_next_to_blend = True
    path = tmp_path / "scene.blend"
    bpy.ops.wm.save_as_mainfile(filepath=str(path))
    helpers.run_analysis()
    folder = tmp_path / "scene.blend.shapeblend_cache"
    files = sorted(os.listdir(folder))
    assert files == [cache_names()[0][len(analysis_cache.PREFIX):] + analysis_cache.FILE_SUFFIX]
    bpy.data.texts.remove(analysis_cache.entries()[0])  # only the file is left
    item = helpers.run_analysis()
    assert item.from_cache and "file next to the .blend" in item.summary
    assert len(cache_names()) == 1  # copied back into the .blend


def test_clear_cache_operator(table):
    helpers.run_analysis()
    assert bpy.ops.shapeblend.clear_analysis_cache() == {'FINISHED'}
    assert cache_names() == []
    assert not helpers.run_analysis().from_cache


# ---- which models -----------------------------------------------------------------------

def test_every_selected_model_is_analysed(table):
    box = helpers.add_sample(samples.box(), "Crate", location=(3, 0, 0))
    helpers.select(table, box)
    assert bpy.ops.shapeblend.analyze() == {'FINISHED'}
    models = bpy.context.scene.shapeblend.analysis.models
    assert sorted(models.keys()) == ["Crate", "Table"]
    assert models["Crate"].part_count == 1 and models["Crate"].symmetry == "none"
    assert "Crate_symmetry" not in bpy.data.objects  # a one-part model has no symmetry to draw
    assert len(bpy.data.objects["Crate_contacts"].data.vertices) == 0


def test_a_collection_is_one_model_whose_parts_are_its_objects():
    collection = bpy.data.collections.new("Shelf")
    bpy.context.scene.collection.children.link(collection)
    for i, x in enumerate((-1.0, 0.0, 1.0)):
        helpers.add_sample(samples.box(size=(0.9, 0.5, 0.5)), f"Box{i}", collection=collection, location=(x, 0, 0))
    item = helpers.run_analysis("Shelf")
    assert item.part_count == 3
    leaves = [node.part_names for node in item.nodes if not node.children]
    assert sorted(leaves) == ["Box0", "Box1", "Box2"]
    assert item.nodes[0].part_names == "Box0, Box1, Box2"
    assert "Shelf_analysis" in bpy.data.objects and "Shelf_analysis" in bpy.data.collections


def test_a_parent_with_mesh_children_is_one_model_of_its_objects():
    base = helpers.add_sample(samples.box(size=(2, 0.2, 2)), "Base")
    for i, x in enumerate((-0.6, 0.6)):
        helpers.add_sample(samples.box(size=(0.2, 1, 0.2)), f"Post{i}", location=(x, 0.6, 0), parent=base)
    helpers.select(base)
    item = helpers.run_analysis()
    assert item.name == "Base" and item.part_count == 3
    assert sorted(n.part_names for n in item.nodes if not n.children) == ["Base", "Post0", "Post1"]
    assert list(bpy.context.scene.shapeblend.analysis.models.keys()) == ["Base"]  # the children are in it


def test_a_selected_preview_stands_for_its_model(table):
    helpers.run_analysis()
    helpers.select(bpy.data.objects["Table_analysis"])
    assert bpy.ops.shapeblend.analyze() == {'FINISHED'}
    models = bpy.context.scene.shapeblend.analysis.models
    assert list(models.keys()) == ["Table"] and models["Table"].from_cache
    assert "Table_analysis_analysis" not in bpy.data.objects


def test_a_non_mesh_in_the_selection_is_left_out(table):
    camera = helpers.add_object("Camera", bpy.data.cameras.new("Camera"))
    helpers.select(table, camera)
    assert bpy.ops.shapeblend.analyze() == {'FINISHED'}
    assert list(bpy.context.scene.shapeblend.analysis.models.keys()) == ["Table"]


def test_automatic_segmentation_cuts_one_piece_meshes():
    helpers.add_sample(samples.dumbbell(), "Dumbbell")  # one closed piece: the balls and the bar
    item = helpers.run_analysis("Dumbbell", part_source='AUTOMATIC', part_count=3)
    assert item.part_count == 3 and not item.from_cache
    assert analysis_cache.entries()[0][analysis_cache.META_PROPERTY]["options"].count('"automatic"') == 1
    assert helpers.run_analysis("Dumbbell", part_source='AUTOMATIC', part_count=3).from_cache


# ---- bad input ------------------------------------------------------------------------

def assert_fails_cleanly(word, **options):
    """Runs the operator, expects RuntimeError mentioning `word`, and checks nothing was left behind."""
    before = helpers.all_ids()
    states = {ob.name: helpers.snapshot(ob) for ob in bpy.data.objects if ob.type == 'MESH'}
    with pytest.raises(RuntimeError) as error:
        bpy.ops.shapeblend.analyze(**options)
    message = str(error.value)
    assert word.lower() in message.lower(), message
    assert helpers.all_ids() == before
    for name, state in states.items():
        assert helpers.snapshot(bpy.data.objects[name]) == state, name
    assert len(bpy.context.scene.shapeblend.analysis.models) == 0
    return message


def test_nothing_selected(table):
    helpers.select(None)
    assert_fails_cleanly("nothing is selected")


@pytest.mark.parametrize("kind", ["camera", "light"])
def test_a_non_mesh_alone_is_refused(kind):
    data = bpy.data.cameras.new("Bad") if kind == "camera" else bpy.data.lights.new("Bad", 'POINT')
    ob = helpers.add_object("Bad", data)
    helpers.select(ob)
    message = assert_fails_cleanly(kind)
    assert "Bad" in message and "not a mesh" in message
    assert_fails_cleanly(kind, target="Bad")


def test_an_empty_mesh_is_refused():
    helpers.add_object("Bad", bpy.data.meshes.new("Bad"))
    message = assert_fails_cleanly("empty mesh", target="Bad")
    assert "Bad" in message


def test_a_mesh_without_faces_is_refused():
    helpers.add_mesh("Bad", [(0, 0, 0), (1, 0, 0), (1, 1, 0)], [], edges=[(0, 1), (1, 2)])
    assert_fails_cleanly("no faces", target="Bad")


def test_an_unknown_name_is_refused(table):
    message = assert_fails_cleanly("NoSuchThing", target="NoSuchThing")
    assert "no object or collection" in message


def test_an_unexpected_engine_failure_leaves_nothing_behind(table, monkeypatch):
    def broken(*args, **kwargs):
        raise ZeroDivisionError("simulated engine failure")

    monkeypatch.setattr(analysis_cache, "analyze", broken)
    before = helpers.all_ids()
    with pytest.raises(RuntimeError, match="simulated engine failure"):
        bpy.ops.shapeblend.analyze()
    assert helpers.all_ids() == before


def test_an_unexpected_failure_while_building_the_preview_leaves_only_the_cache(table, monkeypatch):
    def broken(*args, **kwargs):
        raise MemoryError("simulated failure while drawing the symmetry")

    monkeypatch.setattr(analysis_preview, "_symmetry_object", broken)
    before = helpers.all_ids()
    with pytest.raises(RuntimeError, match="simulated failure"):
        bpy.ops.shapeblend.analyze()
    after = helpers.all_ids()
    assert len(after.pop("texts")) == 1  # the analysis itself is kept: the next try is fast
    after.pop("materials")
    before.pop("texts"), before.pop("materials")
    assert after == before


# ---- the hierarchy in the panel ---------------------------------------------------------

def level_rows(item, level):
    flags, _order = SHAPEBLEND_UL_hierarchy.filter_items(
        type("ListStandIn", (), {"bitflag_filter_item": 1 << 30})(), bpy.context,
        type("LevelStandIn", (), {"level": level, "nodes": item.nodes})(), "nodes")
    return [node for node, flag in zip(item.nodes, flags) if flag]


def test_list_rows_show_the_parts_and_the_symmetry(table):
    item = helpers.run_analysis()
    log = []
    SHAPEBLEND_UL_hierarchy.draw_item(None, bpy.context, helpers.FakeLayout(log), item, item.nodes[0], 0, item,
                                      "active_node", 0)
    labels = [entry[1] for entry in log if entry[0] == "label"]
    assert labels == ["part 0, part 1, part 2, part 3, part 4", item.nodes[0].symmetry]


def test_hierarchy_list_has_the_analysis_levels_and_nodes(table):
    item = helpers.run_analysis()
    reference = reference_analysis().hierarchy
    assert item.level_count == len(reference) >= 2
    assert len(item.nodes) == sum(len(level) for level in reference)
    for level, nodes in enumerate(reference):
        rows = level_rows(item, level)
        assert len(rows) == len(nodes)
        for row, node in zip(rows, nodes):
            assert row.part_indices() == list(node["parts"])
            assert row.parent == node["parent"]
            assert row.symmetry.split()[0] == node["symmetry"]["kind"]
    root = level_rows(item, 0)[0]
    assert root.part_indices() == [0, 1, 2, 3, 4] and root.symmetry.startswith("reflection")
    assert sorted(row.part_names for row in level_rows(item, len(reference) - 1)) == \
        [f"part {p}" for p in range(5)]


def test_selecting_a_node_highlights_its_parts_in_the_preview(table):
    item = helpers.run_analysis()
    mesh = item.preview.data
    all_colours = helpers.face_colours(mesh, analysis_preview.COLOUR_ATTRIBUTE).copy()
    item.level = item.level_count - 1  # the leaves; the first of them becomes active
    node = item.nodes[item.active_node]
    assert node.level == item.level_count - 1
    leg = next(i for i, n in enumerate(item.nodes) if n.level == node.level and n.part_indices() == [2])
    item.active_node = leg
    colours = helpers.face_colours(mesh, analysis_preview.COLOUR_ATTRIBUTE)
    faces = analysis_preview.face_parts_of(mesh) == 2
    np.testing.assert_allclose(colours[faces], all_colours[faces], atol=1e-6)
    np.testing.assert_allclose(colours[~faces], np.tile(analysis_preview.DIMMED, (int((~faces).sum()), 1)),
                               atol=0.01)
    selected = np.array([p.select for p in mesh.polygons])
    np.testing.assert_array_equal(selected, faces)
    item.level = 0  # the root holds everything: every part in its colour again
    np.testing.assert_allclose(helpers.face_colours(mesh, analysis_preview.COLOUR_ATTRIBUTE), all_colours, atol=1e-6)
    item.level = 99
    assert item.level == item.level_count - 1  # clamped


def draw_analysis_panel():
    return helpers.draw_panel(SHAPEBLEND_PT_analysis)


def test_panel_shows_the_settings_the_button_and_the_active_models_hierarchy(table):
    settings = bpy.context.scene.shapeblend.analysis
    settings.seed = 3
    log = draw_analysis_panel()
    assert ("operator", "shapeblend.analyze") in log
    passed = {entry[1]: entry[2] for entry in log if entry[0] == "set"}
    assert set(passed) == set(analysis_options()) and passed["seed"] == 3
    assert not any(entry[0] == "list" for entry in log)  # nothing analysed yet
    assert ("prop", "part_count") not in log  # only for the automatic segmentation
    settings.part_source = 'AUTOMATIC'
    assert ("prop", "part_count") in draw_analysis_panel()
    settings.part_source = 'AUTO'
    bpy.ops.shapeblend.analyze(**{name: getattr(settings, name) for name in analysis_options()})
    log = draw_analysis_panel()
    assert ("list", "SHAPEBLEND_UL_hierarchy", "nodes") in log
    assert ("prop", "level") in log
    assert any(entry[0] == "label" and entry[1] == "Table" for entry in log)


def test_panel_settings_have_the_operator_defaults():
    settings = bpy.context.scene.shapeblend.analysis
    properties = {p.identifier: p for p in bpy.ops.shapeblend.analyze.get_rna_type().properties}
    for name in analysis_options():
        assert getattr(settings, name) == pytest.approx(properties[name].default), name
    assert analyze_keywords(settings) == {"segmentation": "given", "part_count": 6, "spacing": pytest.approx(0.01),
                                          "contact_distance": pytest.approx(0.001),
                                          "symmetry_support": pytest.approx(0.8), "seed": 0}
