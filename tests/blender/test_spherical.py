"""bpy.ops.shapeblend.morph(method='SPHERICAL'): the combined mesh with both models' materials and
UV maps (the target's as "<name>.target") interpolated through the corner maps, key 0 the source
where it stands, the last key the target, a mirrored source, the genus error without leftovers and
the vertex-blend fallback, the panel's settings."""
import bpy
import numpy as np
import pytest

import helpers
from shapeblend import samples, shape_keys
from shapeblend.ui import SHAPEBLEND_PT_morph


def _painted(sample, name, colour, axes, **placement):
    """The sample with a material and a UV map "UVMap" that is a linear function of the local
    position, (u, v) = position[axes], so an interpolated UV says where a point lies."""
    ob = helpers.add_sample(sample, name, **placement)
    material = bpy.data.materials.new(f"{name} paint")
    material.diffuse_color = colour
    ob.data.materials.append(material)
    ob.data.uv_layers.new(name="UVMap")
    co = helpers.mesh_vertices(ob.data)
    loops = np.array([loop.vertex_index for loop in ob.data.loops])
    ob.data.uv_layers["UVMap"].data.foreach_set("uv", co[loops][:, axes].astype(np.float32).ravel())
    return ob


def _spherical(**options):
    assert bpy.ops.shapeblend.morph(method='SPHERICAL', **options) == {'FINISHED'}
    return bpy.context.view_layer.objects.active


def _uv(ob, name):
    uv = np.empty(2 * len(ob.data.loops), dtype=np.float32)
    ob.data.uv_layers[name].data.foreach_get("uv", uv)
    return uv.reshape(-1, 2)


@pytest.fixture(params=["plain", "mirrored"])
def box_and_ball(request):
    placement = dict(location=(1.0, 2.0, 0.0), rotation=(0.3, 0.0, 0.5))
    if request.param == "mirrored":
        placement["scale"] = (-1.0, 1.0, 1.0)
    box = _painted(samples.box(size=(1.0, 1.4, 0.8), subdivisions=3), "Box", (1, 0, 0, 1), [0, 1], **placement)
    ball = _painted(samples.uv_sphere(radius=0.7, segments=16, rings=8), "Ball", (0, 0, 1, 1), [0, 2],
                    location=(4.0, 0.0, 1.0), rotation=(0.0, 0.4, 0.0))
    helpers.select(box, ball)
    return box, ball


def test_combined_mesh_carries_both_models_materials_and_uvs(box_and_ball):
    box, ball = box_and_ball
    before = [helpers.snapshot(ob) for ob in box_and_ball]
    ob = _spherical(key_count=5, alignment='WORLD')
    assert [helpers.snapshot(o) for o in box_and_ball] == before  # the models are untouched
    assert ob.name == "Box_to_Ball" and ob["shapeblend"]["method"] == 'SPHERICAL'
    assert np.allclose(helpers.matrix(ob), helpers.matrix(box), atol=1e-6)
    assert [m.name for m in ob.data.materials] == ["Box paint", "Ball paint"]
    material = np.empty(len(ob.data.polygons), dtype=np.int32)
    ob.data.polygons.foreach_get("material_index", material)
    assert (material == 0).all()  # every face lies in a source face
    target_material = np.empty(len(ob.data.polygons), dtype=np.int32)
    ob.data.attributes[shape_keys.TARGET_MATERIAL_ATTRIBUTE].data.foreach_get("value", target_material)
    assert (target_material == 1).all()  # and in a target face, whose material is the result's slot 1
    keys = [helpers.key_vertices(block) for block in ob.data.shape_keys.key_blocks]
    assert len(keys) == 5
    loops = np.array([loop.vertex_index for loop in ob.data.loops])
    # the source's UVs: its local (x, y) at key 0, which is the source's local frame
    np.testing.assert_allclose(_uv(ob, "UVMap"), keys[0][loops][:, :2], atol=2e-5)
    # the target's UVs: its local (x, z) at the last key, which is the target where it stands
    last_world = helpers.to_world(keys[-1], helpers.matrix(ob))
    in_ball = helpers.to_local(last_world, helpers.matrix(ball))
    np.testing.assert_allclose(_uv(ob, "UVMap.target"), in_ball[loops][:, [0, 2]], atol=2e-4)
    # key 0 holds every source vertex where it stands, the last key every target vertex
    for model, key in ((box, keys[0]), (ball, keys[-1])):
        world = helpers.to_world(helpers.mesh_vertices(model.data), helpers.matrix(model))
        shown = helpers.to_world(key, helpers.matrix(ob))
        nearest = np.sqrt(((world[:, None] - shown[None]) ** 2).sum(-1)).min(1)
        assert nearest.max() < 1e-4
    # outward normals in the world, as the source's (Blender's normal matrix: the inverse transpose)
    m = helpers.matrix(ob)
    normals = np.array([np.asarray(p.normal) for p in ob.data.polygons]) @ np.linalg.inv(m[:3, :3])
    centres = helpers.to_world(np.array([np.asarray(p.center) for p in ob.data.polygons]), m)
    assert (np.einsum("ij,ij->i", normals, centres - centres.mean(0)) > 0).mean() > 0.95
    helpers.set_morph(ob, 1.0)
    np.testing.assert_allclose(helpers.evaluated_vertices(ob), keys[-1], atol=1e-5)


def test_genus_one_source_is_reported_without_leftovers_or_blended_by_the_fallback():
    bpy.ops.mesh.primitive_torus_add(location=(0, 0, 0))
    torus = bpy.context.active_object
    torus.name = "Ring"
    ball = helpers.add_sample(samples.uv_sphere(radius=0.7), "Ball", location=(3, 0, 0))
    before = helpers.ids()
    with pytest.raises(RuntimeError, match="genus 1"):  # bpy turns the operator's ERROR report into this
        bpy.ops.shapeblend.morph(method='SPHERICAL', source="Ring", target="Ball")
    assert helpers.ids() == before
    ob = _spherical(source="Ring", target="Ball", vertex_blend_fallback=True)
    assert len(ob.data.vertices) == len(torus.data.vertices)


def test_panel_shows_the_spherical_settings():
    settings = bpy.context.scene.shapeblend
    settings.method = 'SPHERICAL'
    log = helpers.draw_panel(SHAPEBLEND_PT_morph)
    assert ("prop", "fill_holes") in log and ("prop", "vertex_blend_fallback") in log
    assert ("prop", "order") not in log
    settings.method = 'VERTEX_BLEND'
    assert ("prop", "fill_holes") not in helpers.draw_panel(SHAPEBLEND_PT_morph)


def test_source_topology_keeps_the_source_mesh_its_uvs_and_vertex_groups():
    """topology SOURCE: the result is the box's own mesh (its vertices first, in order, key 0 where they stand), its
    material and UVs (a linear function of the local position, so an interpolated UV says where a point lies) and its
    vertex groups; the coarse box is refined to follow the ball (new vertices inside its faces, their UVs and
    weights interpolated)."""
    box = _painted(samples.box(size=(1.0, 1.4, 0.8), subdivisions=1), "Box", (1, 0, 0, 1), [0, 1])
    ball = _painted(samples.uv_sphere(radius=0.7, segments=16, rings=8), "Ball", (0, 0, 1, 1), [0, 2],
                    location=(3.0, 0.0, 0.0))
    group = box.vertex_groups.new(name="top")
    top = [v.index for v in box.data.vertices if v.co.z > 0.3]
    group.add(top, 1.0, 'REPLACE')
    helpers.select(box, ball)
    before = [helpers.snapshot(ob) for ob in (box, ball)]
    ob = _spherical(key_count=3, topology='SOURCE', alignment='WORLD')
    assert [helpers.snapshot(o) for o in (box, ball)] == before
    V = len(box.data.vertices)
    keys = [helpers.key_vertices(block) for block in ob.data.shape_keys.key_blocks]
    np.testing.assert_array_equal(keys[0][:V], helpers.mesh_vertices(box.data))
    assert len(ob.data.vertices) > V
    assert [m.name for m in ob.data.materials][:1] == ["Box paint"]
    loops = np.array([loop.vertex_index for loop in ob.data.loops])
    np.testing.assert_allclose(_uv(ob, "UVMap"), keys[0][loops][:, :2], atol=2e-5)
    assert [g.name for g in ob.vertex_groups] == ["top"]
    weights = np.array([max((g.weight for g in v.groups), default=0.0) for v in ob.data.vertices])
    np.testing.assert_array_equal(weights[:V] > 0, np.isin(np.arange(V), top))
    # a new vertex's weight is interpolated in its source face: on the box's sides it is linear in the height
    np.testing.assert_allclose(weights[V:], (keys[0][V:, 2] + 0.4) / 0.8, atol=1e-5)
    # the last key lies on the ball where it stands
    world = helpers.to_world(keys[-1], helpers.matrix(ob))
    assert np.abs(np.linalg.norm(world - np.array([3.0, 0.0, 0.0]), axis=1) - 0.7).max() < 0.03


def test_panel_shows_the_source_topology_without_fill_holes():
    settings = bpy.context.scene.shapeblend
    settings.method = 'SPHERICAL'
    settings.topology = 'SOURCE'
    log = helpers.draw_panel(SHAPEBLEND_PT_morph)
    assert ("prop", "topology") in log and ("prop", "vertex_blend_fallback") in log
    assert ("prop", "fill_holes") not in log
    settings.topology = 'COMBINED'
    assert ("prop", "fill_holes") in helpers.draw_panel(SHAPEBLEND_PT_morph)
    settings.method = 'VERTEX_BLEND'
    assert ("prop", "topology") not in helpers.draw_panel(SHAPEBLEND_PT_morph)


def test_source_topology_takes_landmark_vertex_groups_of_both_models():
    """A vertex group 'landmark.tip' on both models pins the two vertices together: the box's vertex lands on the
    ball's at the last key (an unlikely pair, so only the landmark puts it there)."""
    box = helpers.add_sample(samples.box(size=(1.0, 1.4, 0.8), subdivisions=2), "Box")
    ball = helpers.add_sample(samples.uv_sphere(radius=0.7, segments=16, rings=8), "Ball", location=(3.0, 0.0, 0.0))
    s = int(np.argmax(helpers.mesh_vertices(box.data)[:, 0]))
    t = int(np.argmin(helpers.mesh_vertices(ball.data)[:, 2]))
    box.vertex_groups.new(name="landmark.tip").add([s], 1.0, 'REPLACE')
    ball.vertex_groups.new(name="landmark.tip").add([t], 1.0, 'REPLACE')
    helpers.select(box, ball)
    ob = _spherical(key_count=2, topology='SOURCE', alignment='WORLD')
    last = helpers.to_world(helpers.key_vertices(ob.data.shape_keys.key_blocks[-1]), helpers.matrix(ob))
    tip = helpers.to_world(helpers.mesh_vertices(ball.data), helpers.matrix(ball))[t]
    assert np.linalg.norm(last[s] - tip) < 1e-3
