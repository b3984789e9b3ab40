"""bpy.ops.shapeblend.morph(method='SMOOTH'): a chain of key shapes on one shared mesh (every key's
UVs, key 0 the source where it stands, the middle and last keys the other models), landmarks from
paired 'landmark.<name>' vertex groups, Blender's sharp-edge marks, the sweep preset, the genus
error without leftovers, the panel's settings."""
import bpy
import numpy as np
import pytest

import helpers
from shapeblend import samples, shape_keys, smooth_ops
from shapeblend.ui import SHAPEBLEND_PT_morph


def _uv_mapped(ob, axes):
    ob.data.uv_layers.new(name="UVMap")
    co = helpers.mesh_vertices(ob.data)
    loops = np.array([loop.vertex_index for loop in ob.data.loops])
    ob.data.uv_layers["UVMap"].data.foreach_set("uv", co[loops][:, axes].astype(np.float32).ravel())
    return ob


def _smooth(**options):
    assert bpy.ops.shapeblend.morph(method='SMOOTH', **options) == {'FINISHED'}
    return bpy.context.view_layer.objects.active


def _keys(ob):
    return [helpers.to_world(helpers.key_vertices(block), helpers.matrix(ob)) for block in shape_keys.baked_key_blocks(ob)]


def _nearest(points, others):
    return np.sqrt(((points[:, None] - others[None]) ** 2).sum(-1)).min(1)


@pytest.fixture
def chain():
    box = _uv_mapped(helpers.add_sample(samples.box(size=(1.0, 1.4, 0.8), subdivisions=3), "Box",
                                        location=(1.0, 2.0, 0.0), rotation=(0.3, 0.0, 0.5)), [0, 1])
    ball = _uv_mapped(helpers.add_sample(samples.uv_sphere(radius=0.7, segments=16, rings=8), "Ball",
                                         location=(4.0, 0.0, 1.0)), [0, 2])
    blob = _uv_mapped(helpers.add_sample(samples.blob(segments=16, rings=8), "Blob", location=(-3.0, 0.0, 0.0)), [1, 2])
    helpers.select(box, ball)
    return box, ball, blob


def test_a_chain_of_keys_on_one_mesh_with_every_keys_uvs(chain):
    box, ball, blob = chain
    before = [helpers.snapshot(ob) for ob in chain]
    ob = _smooth(source="Box", targets="Ball;Blob", key_count=5, alignment='WORLD')
    assert [helpers.snapshot(o) for o in chain] == before
    assert ob.name == "Box_to_Ball_to_Blob" and ob["shapeblend"]["method"] == 'SMOOTH'
    assert list(ob["shapeblend"]["chain"]) == ["Box", "Ball", "Blob"]
    assert [layer.name for layer in ob.data.uv_layers] == ["UVMap", "UVMap.target", "UVMap.key2"]
    keys = _keys(ob)
    assert len(keys) == 5
    for model, key in ((box, keys[0]), (ball, keys[2]), (blob, keys[4])):  # each model where it stands, at its time
        world = helpers.to_world(helpers.mesh_vertices(model.data), helpers.matrix(model))
        assert _nearest(world, key).max() < 1e-4
    helpers.set_morph(ob, 1.0)
    np.testing.assert_allclose(helpers.evaluated_vertices(ob), helpers.key_vertices(shape_keys.baked_key_blocks(ob)[-1]),
                               atol=1e-5)


def test_paired_landmark_groups_make_the_features_correspond():
    box = helpers.add_sample(samples.box(size=(1.0, 1.0, 1.0), subdivisions=3), "Box")
    ball = helpers.add_sample(samples.uv_sphere(radius=0.7, segments=16, rings=8), "Ball", location=(3.0, 0.0, 0.0))
    top = int(np.argmax(helpers.mesh_vertices(box.data) @ [0.0, 0.2, 1.0]))
    side = int(np.argmax(helpers.mesh_vertices(ball.data)[:, 0]))
    box.vertex_groups.new(name="landmark.tip").add([top], 1.0, 'REPLACE')
    ball.vertex_groups.new(name="landmark.tip").add([side], 1.0, 'REPLACE')
    box.vertex_groups.new(name="landmark.unpaired").add([0], 1.0, 'REPLACE')
    helpers.select(box, ball)
    ob = _smooth(key_count=5, alignment='WORLD', size='WORLD')  # the midpoint of the line in world units
    assert list(ob["shapeblend"]["landmarks"]) == ["tip"]
    keys = _keys(ob)
    a = helpers.mesh_vertices(box.data)[top]
    b = helpers.mesh_vertices(ball.data)[side] + [3.0, 0.0, 0.0]
    i = int(np.argmin(np.linalg.norm(keys[0] - a, axis=1)))
    assert np.linalg.norm(keys[2][i] - 0.5 * (a + b)) < 0.05


def test_sharp_edge_marks_keep_creases_sharp():
    box = helpers.add_sample(samples.box(size=(1.0, 1.0, 1.0), subdivisions=3), "Box")
    slab = helpers.add_sample(samples.box(size=(1.6, 0.7, 1.0), subdivisions=4), "Slab", location=(3.0, 0.0, 0.0))
    for ob in (box, slab):  # mark the box edges sharp (the faces at them meet at 90°)
        bpy.context.view_layer.objects.active = ob
        bpy.ops.object.mode_set(mode='EDIT')
        bpy.ops.mesh.select_all(action='DESELECT')
        bpy.ops.mesh.edges_select_sharp(sharpness=np.radians(60))
        bpy.ops.mesh.mark_sharp()
        bpy.ops.object.mode_set(mode='OBJECT')
    assert len(smooth_ops.sharp_edges(box.data)) == 12 * 3
    helpers.select(box, slab)

    def crease(ob):
        keys = _keys(ob)
        indices = np.array([p.vertices[:] for p in ob.data.polygons])
        def normals(X):
            n = np.cross(X[indices[:, 1]] - X[indices[:, 0]], X[indices[:, 2]] - X[indices[:, 0]])
            return n / np.linalg.norm(n, axis=1)[:, None]
        n0, n1 = normals(keys[0]), normals(keys[1])
        edges = {}
        angles = []
        for f, tri in enumerate(indices):
            for a, b in zip(tri, np.roll(tri, -1)):
                e = (min(a, b), max(a, b))
                if e in edges and n0[edges[e]] @ n0[f] < 0.5:
                    angles.append(np.degrees(np.arccos(np.clip(n1[edges[e]] @ n1[f], -1, 1))))
                edges.setdefault(e, f)
        return np.mean(angles)
    sharp = crease(_smooth(source="Box", target="Slab", key_count=3, alignment='WORLD', surface_smoothness=1e5,
                           detail_transfer=False))
    soft = crease(_smooth(source="Box", target="Slab", key_count=3, alignment='WORLD', surface_smoothness=1e5,
                          detail_transfer=False, use_sharp_edges=False))
    assert sharp > soft + 10


def test_the_sweep_preset_runs_ahead_at_the_low_end():
    ball = helpers.add_sample(samples.uv_sphere(radius=0.7, segments=16, rings=8), "Ball")
    box = helpers.add_sample(samples.box(size=(2.0, 2.0, 2.0), subdivisions=3), "Box")
    helpers.select(ball, box)

    def progress(ob):  # how far each vertex has come at the middle key, by the height of the ball's vertex
        k0, mid, k1 = _keys(ob)
        moved = np.linalg.norm(k1 - k0, axis=1)
        keep = moved > 0.2
        return (np.linalg.norm(mid - k0, axis=1) / np.maximum(moved, 1e-9))[keep], k0[keep, 2]
    f, z = progress(_smooth(source="Ball", target="Box", key_count=3, alignment='WORLD', transition='SWEEP', sweep_axis='+Z',
                           sweep_strength=0.8))
    low, high = f[z < np.quantile(z, 0.3)].mean(), f[z > np.quantile(z, 0.7)].mean()
    assert low > high + 0.15
    f, z = progress(_smooth(source="Ball", target="Box", key_count=3, alignment='WORLD', transition='SWEEP', sweep_axis='-Z',
                           sweep_strength=0.8))
    assert f[z > np.quantile(z, 0.7)].mean() > f[z < np.quantile(z, 0.3)].mean() + 0.15


def test_models_of_several_parts_blend_part_by_part():
    pair = samples.combine(samples.uv_sphere(center=(-2, 0, 0), radius=0.8, segments=16, rings=8),
                           samples.box(center=(2, 0, 0), size=(1.4, 1.4, 1.4), subdivisions=3))
    trio = samples.combine(samples.ellipsoid(center=(-2, 0, 0), radii=(1.1, 0.7, 0.7), segments=12, rings=6),
                           samples.box(center=(2, 0, 0), size=(1.2, 1.2, 2.0), subdivisions=4),
                           samples.uv_sphere(center=(0, 0, 2.0), radius=0.3))
    source = helpers.add_sample(pair, "Pair")
    target = helpers.add_sample(trio, "Trio", location=(0, 6, 0))
    ob = _smooth(source="Pair", target="Trio", key_count=5, alignment='WORLD',
                 size='WORLD')  # parts: the loose pieces (world size: the kept ball moves rigidly)
    keys = _keys(ob)
    for model, key in ((source, keys[0]), (target, keys[-1])):
        world = helpers.to_world(helpers.mesh_vertices(model.data), helpers.matrix(model))
        assert _nearest(world, key).max() < 1e-4
    count = len(samples.uv_sphere().vertices)  # the target's extra ball: the result's last vertices
    ball = helpers.to_world(helpers.mesh_vertices(target.data), helpers.matrix(target))[-count:]
    assert np.ptp(keys[1][-count:], axis=0).max() < 1e-5  # collapsed at w = 0.25
    late = keys[3][-count:]                               # at w = 0.75 the ball, moved rigidly with its neighbour
    np.testing.assert_allclose(late - late.mean(0), ball - ball.mean(0), atol=1e-4)


def test_a_torus_key_is_reported_without_leftovers():
    bpy.ops.mesh.primitive_torus_add(location=(0, 0, 0))
    bpy.context.active_object.name = "Ring"
    helpers.add_sample(samples.uv_sphere(radius=0.7), "Ball", location=(3, 0, 0))
    before = helpers.ids()
    with pytest.raises(RuntimeError, match="closed genus-0 surfaces .* but key shape 'Ring'"):
        bpy.ops.shapeblend.morph(method='SMOOTH', source="Ball", target="Ring")
    assert helpers.ids() == before


def test_panel_shows_the_smooth_settings():
    settings = bpy.context.scene.shapeblend
    settings.method = 'SMOOTH'
    settings.transition = 'UNIFORM'
    log = helpers.draw_panel(SHAPEBLEND_PT_morph)
    for name in ("layers", "surface_smoothness", "detail_transfer", "use_sharp_edges", "transition"):
        assert ("prop", name) in log
    assert ("prop", "sweep_axis") not in log and ("prop", "relink") not in log
    settings.transition = 'SWEEP'
    assert ("prop", "sweep_axis") in helpers.draw_panel(SHAPEBLEND_PT_morph)
    settings.method = 'VERTEX_BLEND'
    assert ("prop", "layers") not in helpers.draw_panel(SHAPEBLEND_PT_morph)




def test_source_topology_keeps_the_source_mesh_and_its_vertex_groups():
    """topology SOURCE: the result is the box's own mesh (its vertices first, in order, key 0 where they stand) with
    its UVs and vertex groups, refined to follow the ball; the last key lies on the ball where it stands."""
    box = _uv_mapped(helpers.add_sample(samples.box(size=(1.0, 1.4, 0.8), subdivisions=1), "Box"), [0, 1])
    ball = helpers.add_sample(samples.uv_sphere(radius=0.7, segments=16, rings=8), "Ball", location=(3.0, 0.0, 0.0))
    group = box.vertex_groups.new(name="top")
    top = [v.index for v in box.data.vertices if v.co.z > 0.3]
    group.add(top, 1.0, 'REPLACE')
    helpers.select(box, ball)
    before = [helpers.snapshot(ob) for ob in (box, ball)]
    ob = _smooth(source="Box", target="Ball", key_count=3, topology='SOURCE', alignment='WORLD')
    assert [helpers.snapshot(o) for o in (box, ball)] == before
    V = len(box.data.vertices)
    keys = [helpers.key_vertices(block) for block in shape_keys.baked_key_blocks(ob)]
    np.testing.assert_array_equal(keys[0][:V], helpers.mesh_vertices(box.data))
    assert len(ob.data.vertices) > V
    loops = np.array([loop.vertex_index for loop in ob.data.loops])
    uv = np.empty(2 * len(ob.data.loops), np.float32)
    ob.data.uv_layers["UVMap"].data.foreach_get("uv", uv)
    np.testing.assert_allclose(uv.reshape(-1, 2), keys[0][loops][:, :2], atol=2e-5)
    assert [g.name for g in ob.vertex_groups] == ["top"]
    weights = np.array([max((g.weight for g in v.groups), default=0.0) for v in ob.data.vertices])
    np.testing.assert_array_equal(weights[:V] > 0, np.isin(np.arange(V), top))
    world = helpers.to_world(keys[-1], helpers.matrix(ob))
    assert np.abs(np.linalg.norm(world - np.array([3.0, 0.0, 0.0]), axis=1) - 0.7).max() < 0.03


def test_panel_shows_the_result_mesh_for_smooth():
    settings = bpy.context.scene.shapeblend
    settings.method = 'SMOOTH'
    settings.topology = 'SOURCE'
    log = helpers.draw_panel(SHAPEBLEND_PT_morph)
    assert ("prop", "topology") in log and ("prop", "fill_holes") not in log
    settings.topology = 'COMBINED'
    assert ("prop", "fill_holes") in helpers.draw_panel(SHAPEBLEND_PT_morph)
