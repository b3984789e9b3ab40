"""shapeblend.morph(method="recombine") (Jain et al. 2012 §3.2 through Python): keys over the union
of both shapes' parts, w = 0 / w = 1 in place, parts switching once, symmetric parts together, the
object brush, chains of shapes, cached analyses, option checks."""
from __future__ import annotations

import numpy as np
import pytest

import shapeblend
from shapeblend import samples


@pytest.fixture(scope="module")
def tables():
    four = samples.table(legs=4).to_shape("four legs")
    six = samples.table(legs=6, top_size=(1.8, 0.05, 0.8), height=0.9).to_shape("six legs")
    return four, six


@pytest.fixture(scope="module")
def analyses(tables):
    return [shapeblend.analyze(shape) for shape in tables]


@pytest.fixture(scope="module")
def blend(tables, analyses):
    return shapeblend.morph(*tables, method="recombine", analyses=analyses, weights=np.linspace(0, 1, 21))


def _parts_present(sequence, shape_index, key):
    """Per face of shape `shape_index`: whether it has area at key `key` (absent parts are points)."""
    faces = np.flatnonzero(sequence.face_shape == shape_index)
    corners = [sequence.face_indices[sequence.face_offsets[f]:sequence.face_offsets[f + 1]] for f in faces]
    positions = sequence.keys[key]
    return np.array([np.ptp(positions[c], axis=0).max() > 0 for c in corners]), sequence.face_index[faces]


def test_topology_is_the_union_of_both_shapes(tables, blend):
    four, six = tables
    assert blend.face_shape.tolist().count(0) == four.face_count
    assert blend.face_shape.tolist().count(1) == six.face_count
    assert sorted(blend.face_index[blend.face_shape == 1].tolist()) == list(range(six.face_count))
    assert blend.keys.shape == (21, blend.vertex_count, 3) and blend.report["method"] == "recombine"


def test_w0_is_the_source_and_w1_the_placed_target(tables, blend):
    four, six = tables
    source = blend.vertex_shape == 0
    assert np.abs(blend.keys[0][source] - four.vertices[blend.vertex_index[source]]).max() < 1e-6
    target = ~source
    placed = blend.keys[-1][target]
    original = six.vertices[blend.vertex_index[target]]
    rotation = blend.report["alignment"]["placement_rotation"]
    assert np.allclose(rotation, np.eye(3))  # upright tables stay upright
    shift = placed - original  # centres matched, the target's own size: one translation
    assert np.abs(shift - shift.mean(axis=0)).max() < 1e-5
    present, _ = _parts_present(blend, 0, -1)
    assert not present.any()  # every source part is collapsed at w = 1
    present, _ = _parts_present(blend, 1, 0)
    assert not present.any()  # and every target part at w = 0


def test_every_node_switches_once_at_its_weight_and_symmetric_nodes_together(analyses, blend):
    slots = blend.report["slots"]
    switch = np.asarray([s["switch_weight"] for s in slots])
    assert ((switch > 0) & (switch < 1)).all()
    for shape, role in ((0, "source_parts"), (1, "target_parts")):
        slot_of_label = {label: j for j, s in enumerate(slots) for label in s[role]}
        labels = np.asarray(analyses[shape].part_labels)[np.asarray(analyses[shape].face_parts)]
        for key, w in enumerate(blend.weights):
            present, face = _parts_present(blend, shape, key)
            expected = np.array([(w >= switch[slot_of_label[int(label)]]) == (shape == 1) for label in labels[face]])
            assert np.array_equal(present, expected), (shape, w)
    groups = blend.report["symmetric_groups"]
    assert groups, "the legs of a table are mirror images"
    for group in groups:
        assert len({slots[j]["switch_weight"] for j in group}) == 1


def test_the_brush_takes_a_node_from_the_target_from_the_start(tables, analyses, blend):
    top = next(s for s in blend.report["slots"] if 0 in s["source_parts"])  # part 0 is the top
    brushed = shapeblend.morph(*tables, method="recombine", analyses=analyses, key_count=3, brush=[0])
    slot = next(s for s in brushed.report["slots"] if s["source_parts"] == top["source_parts"])
    assert slot["brushed"]
    present_source, face = _parts_present(brushed, 0, 0)
    source_parts = np.asarray(analyses[0].face_parts)[face]
    assert not present_source[np.isin(source_parts, top["source_parts"])].any()
    assert present_source[~np.isin(source_parts, top["source_parts"])].all()


def test_a_chain_of_three_reproduces_each_shape_at_its_weight(tables):
    three = samples.table(legs=3, top_size=(1.0, 0.05, 1.0)).to_shape("three legs")
    chain = shapeblend.morph(tables[0], [tables[1], three], method="recombine", key_count=5)
    assert sorted(set(chain.vertex_shape.tolist())) == [0, 1, 2]
    for key, shown in ((0, 0), (2, 1), (4, 2)):  # w = 0, 0.5, 1
        for s in range(3):
            present, _ = _parts_present(chain, s, key)
            assert present.all() == (s == shown) and (present.any() == (s == shown)), (key, s)
    assert chain.report["analysed_here"] == [0, 1, 2]


def test_analyses_are_checked_against_their_shapes(tables, analyses):
    with pytest.raises(shapeblend.InvalidInputError, match="another mesh"):
        shapeblend.morph(*tables, method="recombine", analyses=analyses[::-1])
    with pytest.raises(shapeblend.InvalidInputError, match="2 shapes"):
        shapeblend.morph(*tables, method="recombine", analyses=analyses[:1])
    with pytest.raises(shapeblend.InvalidInputError, match="ShapeAnalysis"):
        shapeblend.morph(*tables, method="recombine", analyses=["x", None])


@pytest.mark.parametrize("options, message", [
    ({"order": "sideways"}, "order must be one of"),
    ({"brush": [99]}, "brush names part 99"),
    ({"brush": "0"}, "brush must be a list"),
    ({"alignment": "diagonal"}, "alignment 'diagonal'"),
])
def test_bad_options_are_invalid_input(tables, analyses, options, message):
    with pytest.raises(shapeblend.InvalidInputError, match=message):
        shapeblend.morph(*tables, method="recombine", analyses=analyses, **options)


def test_only_recombine_takes_a_list_of_targets(tables):
    with pytest.raises(shapeblend.InvalidInputError, match="must be shapeblend.Shape"):
        shapeblend.morph(tables[0], [tables[1]], method="vertex_blend")
    with pytest.raises(shapeblend.InvalidInputError, match="empty list"):
        shapeblend.morph(tables[0], [], method="recombine")


@pytest.mark.parametrize("order", shapeblend.morph.__globals__["ORDERS"])
def test_every_order_gives_a_valid_schedule(tables, analyses, order):
    sequence = shapeblend.morph(*tables, method="recombine", analyses=analyses, key_count=3, order=order)
    weights = sorted(s["switch_weight"] for s in sequence.report["slots"])
    assert 0 < weights[0] and weights[-1] < 1


# ---- the plan: the in-between at any weight (live preview) ------------------------------

def test_the_plan_evaluates_the_keys_exactly_and_reuses_out(tables, blend):
    plan = blend.plan
    assert isinstance(plan, shapeblend._core.RecombinePlan) and plan.vertex_count == blend.vertex_count
    out = np.zeros((plan.vertex_count, 3), np.float32)
    for key, w in enumerate(blend.weights):
        assert plan.evaluate(w, out) is out
        np.testing.assert_array_equal(out, blend.keys[key])
        np.testing.assert_array_equal(blend.evaluate(w), blend.keys[key])


def test_between_keys_the_plan_swaps_nodes_where_the_key_mix_only_shrinks_them():
    four = samples.table(legs=4).to_shape("four legs")
    six = samples.table(legs=6, top_size=(1.8, 0.05, 0.8), height=0.9).to_shape("six legs")
    coarse = shapeblend.morph(four, six, method="recombine", key_count=3)  # keys at 0, 0.5, 1 only
    fine = shapeblend.morph(four, six, method="recombine", weights=np.linspace(0, 1, 41))
    switch = sorted({s["switch_weight"] for s in coarse.report["slots"]})
    w = 0.5 * (switch[0] + switch[1])  # between the first two switches (and between coarse keys 0 and 1)
    assert 0 < w < 0.5
    key = int(np.argmin(np.abs(fine.weights - w)))
    assert abs(fine.weights[key] - w) < 1e-12 or switch[0] < fine.weights[key] < switch[1]
    np.testing.assert_array_equal(coarse.evaluate(w), fine.keys[key])  # one plan, any weight: the same in-between
    assert np.abs(coarse.at(w) - coarse.evaluate(w)).max() > 0.05  # the linear mix of the keys is another shape


def test_a_chain_plan_spans_the_chain(tables):
    three = samples.table(legs=3, top_size=(1.0, 0.05, 1.0)).to_shape("three legs")
    chain = shapeblend.morph(tables[0], [tables[1], three], method="recombine", key_count=5)
    assert chain.plan.blend_count == 2
    for key, w in enumerate(chain.weights):
        np.testing.assert_array_equal(chain.plan.evaluate(w), chain.keys[key])


def test_the_plan_refuses_bad_weights_and_buffers(blend):
    with pytest.raises(shapeblend.InvalidInputError, match="outside"):
        blend.plan.evaluate(1.5)
    with pytest.raises(shapeblend.InvalidInputError, match="shape"):
        blend.plan.evaluate(0.5, np.zeros((3, 3), np.float32))
    with pytest.raises(TypeError):
        blend.plan.evaluate(0.5, np.zeros((blend.vertex_count, 3), np.float64))  # never a silent copy


def test_the_plan_transforms_its_positions_by_a_matrix(blend):
    matrix = np.array([[0.0, 1.0, 0.0, 2.0], [-1.0, 0.0, 0.0, 3.0], [0.0, 0.0, 2.0, 1.0], [0.0, 0.0, 0.0, 1.0]])
    world = blend.plan.evaluate(0.3)
    np.testing.assert_allclose(blend.plan.evaluate(0.3, matrix=matrix), world @ matrix[:3, :3].T + matrix[:3, 3],
                               atol=1e-5)
