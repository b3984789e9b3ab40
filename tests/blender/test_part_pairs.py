"""Part pairs across granularity in Blender (issue 12 item 1): a one-object bar against a collection of the
three cubes it is cut into pairs as one group, the summary names the group, and the panel's pair list is what
the morph honours."""
import bpy
import numpy as np
import pytest

import helpers
from shapeblend import morph, samples
from shapeblend.ops import summary
from shapeblend.ui import SHAPEBLEND_PT_morph


@pytest.fixture
def bar_and_cubes():
    bar = helpers.add_sample(samples.box(size=(3.0, 1.0, 1.0), subdivisions=6), "Bar")
    collection = bpy.data.collections.new("Cut")
    bpy.context.scene.collection.children.link(collection)
    for name, x in (("Left", -1.0), ("Middle", 0.0), ("Right", 1.0)):
        helpers.add_sample(samples.box(center=(x, 0.0, 0.0), subdivisions=4), name, collection=collection,
                           location=(0.0, 5.0, 0.0))
    return bar, collection


def test_the_bar_pairs_with_its_three_cubes_as_one_group_and_the_summary_names_it(bar_and_cubes):
    source, target = helpers.read("Bar"), helpers.read("Cut")
    seq = morph(source.shape, target.shape, key_count=3)
    ((s, t, cost),) = seq.report["matching"]["pairs"]
    assert s == [0] and sorted(target.part_names[label] for label in t) == ["Left", "Middle", "Right"]
    assert 0.0 < cost < 0.25
    line = summary(seq, source, target, 0.1)
    assert "1 of 1 parts matched as groups 0 → Left + Middle + Right" in line, line
    paper = morph(source.shape, target.shape, key_count=3, matching="one_to_one")
    assert paper.report["matching"]["pairs"] == []  # the bar is no single cube: the paper's rule pairs nothing
    ob = helpers.run_morph("Bar", "Cut", key_count=3)  # the operator: the same group, the same keys
    w1 = helpers.key_vertices(ob.data.shape_keys.key_blocks[-1])
    np.testing.assert_allclose(helpers.to_world(w1, helpers.matrix(ob)), seq.keys[-1], atol=1e-4)


def test_the_panels_pair_list_is_passed_to_the_morph_and_honoured(bar_and_cubes):
    bar, collection = bar_and_cubes
    settings = bpy.context.scene.shapeblend
    settings.method, settings.source_object, settings.target_collection = 'VERTEX_BLEND', bar, collection
    log = helpers.draw_panel(SHAPEBLEND_PT_morph)
    assert ("list", "SHAPEBLEND_UL_pairs", "pair_list") in log and ("prop", "matching") in log
    passed = {entry[1]: entry[2] for entry in log if entry[0] == "set"}
    assert passed["part_pairs"] == ""  # an empty list: paired automatically
    helpers.select(bar, bpy.data.objects["Left"], bpy.data.objects["Right"])  # Add fills in the selected parts
    assert bpy.ops.shapeblend.pair_edit(action='ADD') == {'FINISHED'}
    assert (settings.pair_list[0].source, settings.pair_list[0].target) == ("", "Left, Right")
    settings.pair_list[0].source = "0"  # the one-object model's loose part, by label
    passed = {entry[1]: entry[2] for entry in helpers.draw_panel(SHAPEBLEND_PT_morph) if entry[0] == "set"}
    assert passed["part_pairs"] == "0 = Left, Right"
    ob = helpers.run_morph(passed["source"], passed["target"], part_pairs=passed["part_pairs"], key_count=3)
    reference = helpers.reference_sequence("Bar", "Cut", key_count=3, pairs=[([0], [0, 2])])
    target = helpers.read("Cut")
    ((s, t, _),) = reference.report["matching"]["pairs"]
    assert sorted(target.part_names[label] for label in t) == ["Left", "Right"]
    w1 = helpers.key_vertices(ob.data.shape_keys.key_blocks[-1])
    np.testing.assert_allclose(helpers.to_world(w1, helpers.matrix(ob)), reference.keys[-1], atol=1e-4)
    automatic = helpers.reference_sequence("Bar", "Cut", key_count=3)
    assert not np.allclose(automatic.keys[-1], reference.keys[-1], atol=1e-3)  # the list changed the morph
    assert bpy.ops.shapeblend.pair_edit(action='REMOVE') == {'FINISHED'} and len(settings.pair_list) == 0


def test_a_pair_naming_a_missing_part_is_refused_by_name(bar_and_cubes):
    with pytest.raises(RuntimeError, match="'Wing' in 'Cut'"):
        bpy.ops.shapeblend.morph(source="Bar", target="Cut", part_pairs="0 = Left, Wing")
