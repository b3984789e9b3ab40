"""What the operator reads: collections, hierarchies, part sources, modifiers, shape keys and the
imperfect meshes real models contain."""
import bpy
import numpy as np
import pytest

import helpers
from shapeblend import samples
from shapeblend.shape_keys import MORPH_PROPERTY


def assert_moving_keys(ob, key_count, vertex_count):
    """key_count finite keys of vertex_count vertices that morph: the last key lies away from the first
    (some vertex moves by more than 1 % of the result's size) and every in-between differs from both ends,
    so that a result which never moves (or jumps to the end at once) fails."""
    blocks = ob.data.shape_keys.key_blocks
    assert len(blocks) == key_count
    keys = []
    for block in blocks:
        co = helpers.key_vertices(block)
        assert co.shape == (vertex_count, 3)
        assert np.isfinite(co).all(), block.name
        keys.append(co)
    size = np.linalg.norm(keys[0].max(0) - keys[0].min(0))
    assert np.linalg.norm(keys[-1] - keys[0], axis=1).max() > 0.01 * size, "the last key is the first"
    for k in range(1, key_count - 1):
        for end in (keys[0], keys[-1]):
            assert np.linalg.norm(keys[k] - end, axis=1).max() > 1e-4 * size, f"key {k} does not move"


def part_names_from_error(source, target, **options):
    """The part names the operator lists when blend_parts names a missing part."""
    with pytest.raises(RuntimeError, match="no part named") as error:
        bpy.ops.shapeblend.morph(source=source, target=target, blend_parts="no such part", **options)
    return sorted(error.value.args[0].split("its parts: ")[1].strip().split(", "))


def sphere_target():
    return helpers.add_sample(samples.uv_sphere(radius=0.6, segments=10, rings=5), "Sphere", location=(0, 0, 4))


# ---- collections and hierarchies ------------------------------------------------------

def make_collection(name, pieces, offset=(0, 0, 0)):
    collection = bpy.data.collections.new(name)
    bpy.context.scene.collection.children.link(collection)
    objects = []
    for i, (piece_name, sample) in enumerate(pieces):
        location = (offset[0] + 1.5 * i, offset[1], offset[2])
        objects.append(helpers.add_sample(sample, piece_name, collection=collection, location=location,
                                          rotation=(0, 0, 0.3 * i)))
    return collection, objects


def test_collections_are_models_with_one_part_per_object():
    _, source_objects = make_collection("Crates", [("CrateA", samples.box()), ("CrateB", samples.box(subdivisions=2)),
                                                   ("Barrel", samples.cylinder())])
    make_collection("Balls", [("Ball", samples.uv_sphere(radius=0.5, segments=8, rings=4)),
                              ("Egg", samples.ellipsoid(radii=(0.3, 0.5, 0.3), segments=8, rings=4))], offset=(0, 5, 0))
    read = helpers.read("Crates")
    assert read.shape.part_count == 3
    assert sorted(read.part_names.values()) == ["Barrel", "CrateA", "CrateB"]
    assert part_names_from_error("Crates", "Balls") == ["Barrel", "CrateA", "CrateB"]

    ob = helpers.run_morph("Crates", "Balls", key_count=4)
    assert np.allclose(helpers.matrix(ob), np.eye(4))  # a collection has no transform of its own
    expected = np.concatenate([helpers.to_world(helpers.mesh_vertices(o.data), helpers.matrix(o))
                               for o in bpy.data.collections["Crates"].all_objects])
    basis = helpers.key_vertices(ob.data.shape_keys.key_blocks[0])
    np.testing.assert_allclose(basis, expected, atol=1e-5)  # key 0: every object where it stands
    assert_moving_keys(ob, 4, sum(len(o.data.vertices) for o in source_objects))
    assert len(ob.data.polygons) == sum(len(o.data.polygons) for o in source_objects)
    # blending only some of the named parts
    assert bpy.ops.shapeblend.morph(source="Crates", target="Balls", blend_parts="CrateA; Barrel") == {'FINISHED'}


def test_a_parent_with_mesh_children_is_one_model_of_its_objects():
    root = helpers.add_sample(samples.box(center=(0, 0, 0.7), size=(1.2, 0.8, 0.05)), "Top", location=(0.5, 0, 0))
    legs = [helpers.add_sample(samples.box(center=(0, 0, 0.35), size=(0.06, 0.06, 0.7)), f"Leg{i}", parent=root,
                               location=(0.5 * (-1) ** i, 0.3, 0), scale=((-1) ** i, 1, 1)) for i in range(2)]
    grandchild = helpers.add_sample(samples.box(size=(0.1, 0.1, 0.1)), "Foot", parent=legs[0], location=(0, 0, -0.05))
    helpers.add_sample(samples.table(legs=3), "Table3", location=(4, 0, 0), rotation=(1.5708, 0, 0))
    read = helpers.read("Top")
    assert read.shape.part_count == 4
    assert sorted(read.part_names.values()) == ["Foot", "Leg0", "Leg1", "Top"]
    ob = helpers.run_morph("Top", "Table3")
    assert np.allclose(helpers.matrix(ob), np.eye(4))
    objects = [root, *root.children_recursive]
    expected = np.concatenate([helpers.to_world(helpers.mesh_vertices(o.data), helpers.matrix(o)) for o in objects])
    np.testing.assert_allclose(helpers.key_vertices(ob.data.shape_keys.key_blocks[0]), expected, atol=1e-5)
    assert_moving_keys(ob, 6, len(expected))
    assert {grandchild.name, "Leg1"} <= set(part_names_from_error("Top", "Table3"))


def test_an_empty_parent_of_meshes_is_a_model():
    empty = bpy.data.objects.new("Rig", None)
    bpy.context.scene.collection.objects.link(empty)
    empty.location = (0, 0, 1)
    for i in range(3):
        helpers.add_sample(samples.box(size=(0.5, 0.5, 0.5)), f"Block{i}", parent=empty, location=(i, 0, 0))
    sphere_target()
    assert helpers.read("Rig").shape.part_count == 3
    ob = helpers.run_morph("Rig", "Sphere", key_count=3)
    assert_moving_keys(ob, 3, 24)


def test_objects_part_source_on_a_single_object_means_its_loose_parts(tables):
    assert helpers.read("Table4", 'OBJECTS').shape.part_count == 5
    assert helpers.read("Table4", 'AUTO').shape.part_count == 5
    assert helpers.read("Table4", 'LOOSE').shape.part_count == 5


def signed_volume(shape):
    """Volume enclosed by the shape's polygons (fan triangles): > 0 when they face outwards."""
    v, idx, off = shape.vertices, shape.face_indices, shape.face_offsets
    total = 0.0
    for f in range(len(off) - 1):
        poly = idx[off[f]:off[f + 1]]
        for k in range(1, len(poly) - 1):
            total += np.dot(v[poly[0]], np.cross(v[poly[k]], v[poly[k + 1]])) / 6.0
    return total


@pytest.mark.parametrize("scale", [(1, 1, 1), (-1, 1, 1), (2, -1, -0.5), (-1, -1, -1)])
def test_shapes_face_outwards_in_world_space_even_when_mirrored(scale):
    box = helpers.add_sample(samples.box(size=(1, 2, 3)), "Box", location=(1, 0, 0), scale=scale)
    expected = 6.0 * abs(np.prod(scale))
    read = helpers.read("Box")
    np.testing.assert_allclose(read.shape.vertices,
                               helpers.to_world(helpers.mesh_vertices(box.data), helpers.matrix(box)), atol=1e-6)
    assert signed_volume(read.shape) == pytest.approx(expected)
    # the same object as a mirrored child of a hierarchy (meshes joined in world space)
    root = helpers.add_sample(samples.box(), "Root", location=(0, 5, 0))
    box.parent = root
    bpy.context.view_layer.update()
    assert signed_volume(helpers.read("Root").shape) == pytest.approx(expected + 1.0)


# ---- part sources ---------------------------------------------------------------------

def paint_table(ob):
    """Material 'Wood' on the top (faces of loose part 0, the first 6 faces), 'Steel' on the legs."""
    for name in ("Wood", "Steel"):
        ob.data.materials.append(bpy.data.materials.new(name))
    index = np.ones(len(ob.data.polygons), dtype=np.int32)
    index[:6] = 0
    ob.data.polygons.foreach_set("material_index", index)


def test_materials_part_source_makes_one_part_per_material(tables):
    source, target = tables
    paint_table(source)
    paint_table(target)  # so that the source's Steel has a Steel to blend into
    read = helpers.read("Table4", 'MATERIALS')
    assert read.shape.part_count == 2
    assert sorted(read.part_names.values()) == ["Steel", "Wood"]
    assert np.bincount(read.shape.parts).tolist() == [6, 24]
    assert part_names_from_error("Table4", "Table3", part_source='MATERIALS') == ["Steel", "Wood"]
    ob = helpers.run_morph("Table4", "Table3", part_source='MATERIALS', blend_parts="Steel")
    assert_moving_keys(ob, 6, 40)
    assert [m.name for m in ob.data.materials] == ["Wood", "Steel"]  # the result keeps the source's materials


def test_vertex_groups_part_source_makes_one_part_per_group(tables):
    source, target = tables
    top, legs = source.vertex_groups.new(name="top"), source.vertex_groups.new(name="legs")
    top.add(list(range(8)), 1.0, 'REPLACE')  # loose part 0 (the top) has vertices 0..7
    legs.add(list(range(8, 32)), 1.0, 'REPLACE')  # three legs; the fourth (32..39) has no group
    for name, vertices in (("top", range(8)), ("legs", range(8, 32))):  # the target's top and three legs
        target.vertex_groups.new(name=name).add(list(vertices), 1.0, 'REPLACE')
    read = helpers.read("Table4", 'VERTEX_GROUPS')
    assert read.shape.part_count == 3
    assert sorted(read.part_names[label] for label in read.shape.part_labels) == ["(no group)", "legs", "top"]
    assert sorted(np.bincount(read.shape.parts).tolist()) == [6, 6, 18]
    ob = helpers.run_morph("Table4", "Table3", part_source='VERTEX_GROUPS', blend_parts="top")  # the pair that matches
    assert_moving_keys(ob, 6, 40)


def test_vertex_group_of_strongest_weight_wins(tables):
    source, _ = tables
    a, b = source.vertex_groups.new(name="a"), source.vertex_groups.new(name="b")
    a.add(list(range(40)), 0.3, 'REPLACE')
    b.add(list(range(8)), 0.9, 'REPLACE')  # the top: b is stronger
    read = helpers.read("Table4", 'VERTEX_GROUPS')
    names = [read.part_names[read.shape.part_labels[p]] for p in read.shape.parts]
    assert names[:6] == ["b"] * 6 and names[6:] == ["a"] * 24


# ---- modifiers and shape keys ---------------------------------------------------------

@pytest.mark.parametrize("modifier, vertices_on", [('SUBSURF', 26), ('ARRAY', 24)])
def test_use_modifiers_reads_the_evaluated_mesh_only_when_on(modifier, vertices_on):
    box = helpers.add_sample(samples.box(), "Box")
    settings = box.modifiers.new("Change", modifier)
    if modifier == 'SUBSURF':
        settings.levels = 1
    else:
        settings.count = 3
    sphere_target()
    on = helpers.run_morph("Box", "Sphere", use_modifiers=True)
    assert len(on.data.vertices) == vertices_on
    assert_moving_keys(on, 6, vertices_on)
    np.testing.assert_array_equal(helpers.key_vertices(on.data.shape_keys.key_blocks[0]),
                                  helpers.evaluated_vertices(box))  # key 0: the source as shown
    assert len(on.modifiers) == 0  # the modifiers are baked into the result, not applied twice
    off = bpy.data.objects["Box_to_Sphere"]
    bpy.data.objects.remove(off)
    off = helpers.run_morph("Box", "Sphere", use_modifiers=False)
    assert len(off.data.vertices) == 8
    assert_moving_keys(off, 6, 8)
    np.testing.assert_array_equal(helpers.key_vertices(off.data.shape_keys.key_blocks[0]),
                                  helpers.mesh_vertices(box.data))


def add_raise_key(ob, value):
    ob.shape_key_add(name="Basis", from_mix=False)
    block = ob.shape_key_add(name="Raise", from_mix=False)
    co = helpers.key_vertices(block)
    co[:, 2] += np.where(co[:, 2] > 0, 0.4, 0.0)
    block.data.foreach_set("co", co.ravel())
    block.value = value
    ob.data.update()
    return block


def test_source_shape_keys_are_read_as_the_user_sees_them(box_and_sphere):
    box, _ = box_and_sphere
    add_raise_key(box, 0.5)
    bpy.context.view_layer.update()
    shown = helpers.evaluated_vertices(box)
    assert np.abs(shown - helpers.mesh_vertices(box.data)).max() == pytest.approx(0.2, abs=1e-6)
    ob = helpers.run_morph("Box", "Sphere")
    blocks = ob.data.shape_keys.key_blocks
    assert len(blocks) == 6 and [b.name for b in blocks][0] == "Basis"  # the source's keys are not copied
    np.testing.assert_allclose(helpers.key_vertices(blocks[0]), shown, atol=1e-6)
    helpers.set_morph(ob, 0.0)
    np.testing.assert_allclose(helpers.evaluated_vertices(ob), shown, atol=1e-6)
    base = helpers.run_morph("Box", "Sphere", use_modifiers=False)
    np.testing.assert_allclose(helpers.key_vertices(base.data.shape_keys.key_blocks[0]),
                               helpers.mesh_vertices(box.data), atol=1e-6)
    assert len(base.data.shape_keys.key_blocks) == 6


def test_target_shape_keys_and_modifiers_shape_the_target(box_and_sphere):
    _, sphere = box_and_sphere
    plain = helpers.reference_sequence("Box", "Sphere", alignment='world')
    sphere.modifiers.new("Grow", 'DISPLACE').strength = 0.5  # no texture: pushes every vertex 0.5 out
    bpy.context.view_layer.update()
    displaced = helpers.reference_sequence("Box", "Sphere", alignment='world')
    ob = helpers.run_morph("Box", "Sphere", alignment='WORLD')
    helpers.set_morph(ob, 1.0)
    world = helpers.to_world(helpers.evaluated_vertices(ob), helpers.matrix(ob))
    np.testing.assert_allclose(world, displaced.keys[-1], atol=2e-5)
    assert np.linalg.norm(displaced.keys[-1] - (3, 0, 0), axis=1).max() > \
        np.linalg.norm(plain.keys[-1] - (3, 0, 0), axis=1).max() + 0.2


@pytest.mark.parametrize("use_modifiers", [True, False])
def test_a_source_in_edit_mode_is_read_with_its_unsaved_edits(box_and_sphere, use_modifiers):
    import bmesh
    box, _ = box_and_sphere
    x = float(box.data.vertices[0].co.x)
    helpers.select(box)
    bpy.ops.object.mode_set(mode='EDIT')
    edit = bmesh.from_edit_mesh(box.data)
    edit.verts.ensure_lookup_table()
    edit.verts[0].co.x -= 1.0
    bmesh.update_edit_mesh(box.data)
    assert bpy.ops.shapeblend.morph(source="Box", target="Sphere", use_modifiers=use_modifiers) == {'FINISHED'}
    ob = bpy.data.objects["Box_to_Sphere"]
    basis = helpers.key_vertices(ob.data.shape_keys.key_blocks[0])
    assert basis[0, 0] == pytest.approx(x - 1.0)
    assert (box.mode, bpy.context.view_layer.objects.active) == ('EDIT', box)  # still editing the box


# ---- imperfect meshes -----------------------------------------------------------------

BOX_V = [(-.5, -.5, -.5), (.5, -.5, -.5), (.5, .5, -.5), (-.5, .5, -.5),
         (-.5, -.5, .5), (.5, -.5, .5), (.5, .5, .5), (-.5, .5, .5)]
BOX_F = [(0, 3, 2, 1), (4, 5, 6, 7), (0, 1, 5, 4), (1, 2, 6, 5), (2, 3, 7, 6), (3, 0, 4, 7)]


def degenerate_faces():
    """A box plus a zero-area triangle (collinear) and a sliver whose corners coincide."""
    v = BOX_V + [(0, 0, 1), (0.5, 0, 1), (1, 0, 1), (2, 0, 0), (2, 0, 0), (2, 1e-9, 0)]
    return helpers.add_mesh("Imperfect", v, BOX_F + [(8, 9, 10), (11, 12, 13)])


def non_manifold_edges():
    """Three faces on one edge: a fin on an edge of the box, and a second fin on the same edge."""
    v = BOX_V + [(0.5, -1.5, 1.0), (0.5, -1.5, -1.0)]
    return helpers.add_mesh("Imperfect", v, BOX_F + [(5, 1, 8), (1, 5, 9)])


def open_part():
    """A box without its top, plus a single open quad."""
    v = BOX_V + [(2, 0, 0), (3, 0, 0), (3, 1, 0), (2, 1, 0)]
    return helpers.add_mesh("Imperfect", v, BOX_F[:1] + BOX_F[2:] + [(8, 9, 10, 11)])


def interpenetrating_parts():
    """Two boxes of one mesh passing through each other."""
    v = BOX_V + [(x * 0.6 + 0.3, y * 2.0, z * 0.6 + 0.2) for x, y, z in BOX_V]
    return helpers.add_mesh("Imperfect", v, BOX_F + [tuple(i + 8 for i in f) for f in BOX_F])


def loose_vertices_and_edges():
    """A box plus a loose vertex and a loose edge (not part of any face)."""
    v = BOX_V + [(3, 3, 3), (4, 0, 0), (4, 1, 0)]
    return helpers.add_mesh("Imperfect", v, BOX_F, edges=[(9, 10)])


def ngons():
    """A prism with hexagonal caps."""
    ring = [(np.cos(a), np.sin(a)) for a in np.linspace(0, 2 * np.pi, 7)[:-1]]
    v = [(x, y, -0.5) for x, y in ring] + [(x, y, 0.5) for x, y in ring]
    sides = [(i, (i + 1) % 6, (i + 1) % 6 + 6, i + 6) for i in range(6)]
    faces = [tuple(range(5, -1, -1)), tuple(range(6, 12))] + sides
    return helpers.add_mesh("Imperfect", v, faces)


@pytest.mark.parametrize("build", [degenerate_faces, non_manifold_edges, open_part, interpenetrating_parts,
                                   loose_vertices_and_edges, ngons])
@pytest.mark.parametrize("role", ["source", "target"])
def test_imperfect_meshes_still_morph(build, role):
    imperfect = build()
    other = helpers.add_sample(samples.table(legs=3), "Table3", location=(0, 4, 0))
    source, target = (imperfect, other) if role == "source" else (other, imperfect)
    # every part may match (θ = 1): what is tested is that the flaws do not stop the morph, not §4's
    # threshold (at the default 0.25 a plain box matches no part of the table and rightly stays put)
    ob = helpers.run_morph(source.name, target.name, key_count=4, similarity_threshold=1.0)
    assert_moving_keys(ob, 4, len(source.data.vertices))
    np.testing.assert_array_equal(helpers.key_vertices(ob.data.shape_keys.key_blocks[0]),
                                  helpers.mesh_vertices(source.data))
    helpers.set_morph(ob, 0.5)
    assert np.isfinite(helpers.evaluated_vertices(ob)).all()


@pytest.mark.parametrize("source_name, target_name", [("Box", "Table4"), ("Table4", "Box")])
def test_one_part_to_many_and_many_to_one(source_name, target_name):
    helpers.add_sample(samples.box(size=(1.2, 0.75, 0.8), subdivisions=2), "Box")
    helpers.add_sample(samples.table(legs=4), "Table4", location=(3, 0, 0))
    ob = helpers.run_morph(source_name, target_name)
    vertices = len(bpy.data.objects[source_name].data.vertices)
    assert_moving_keys(ob, 6, vertices)
    assert ob[MORPH_PROPERTY] == 0.0


def test_aircraft_sample_pair_morphs():
    light, airliner = samples.plane_pair()
    helpers.add_sample(light, "LightPlane", rotation=(1.5708, 0, 0))
    helpers.add_sample(airliner, "Airliner", location=(45, 0, 0), rotation=(1.5708, 0, 0))
    ob = helpers.run_morph("LightPlane", "Airliner", key_count=3)
    assert_moving_keys(ob, 3, len(light.vertices))
    helpers.set_morph(ob, 1.0)
    world = helpers.to_world(helpers.evaluated_vertices(ob), helpers.matrix(ob))
    source = helpers.to_world(helpers.mesh_vertices(bpy.data.objects["LightPlane"].data),
                              helpers.matrix(bpy.data.objects["LightPlane"]))
    # the airliner is much bigger than the light plane; aligned on the light plane, its own size kept
    assert np.ptp(world, axis=0).max() > 2.0 * np.ptp(source, axis=0).max()
