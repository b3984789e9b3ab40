"""Correspondence across granularity (issue 12 item 1): a part against a group of parts of the other model,
chosen by the coverage cost (the Hausdorff distance of the unions' samples), overridable by explicit pairs, and
reported one way by every method: report["matching"]["pairs"] = [([source labels], [target labels], cost)]."""
from __future__ import annotations

import functools

import numpy as np
import pytest

import shapeblend
from shapeblend import InvalidInputError, UnsupportedError, quality, quality_pairs


@functools.lru_cache(maxsize=None)
def single_body_pair():
    body, airliner = quality_pairs.single_body_plane_pair()
    return body.to_shape("one_body_plane"), airliner.to_shape("airliner")


def named(shape, labels):
    return sorted(shape.part_names[label] for label in labels)


def group_of(pairs, label, side=0):
    (pair,) = [p for p in pairs if label in p[side]]
    return pair


def test_a_one_piece_body_matches_the_split_parts_as_one_group():
    body, airliner = single_body_pair()
    seq = shapeblend.morph(body, airliner)
    pairs = seq.report["matching"]["pairs"]
    assert body.part_names[0] == "body"
    source, target, cost = group_of(pairs, 0)
    assert "body" in named(body, source)
    assert {"fuselage", "wing_left", "wing_right", "fin"} <= set(named(airliner, target))
    assert 0.0 < cost < 0.25  # the coverage cost, below θ
    # The one-to-one rule (seed 000 §4) leaves the body out: it is far from every single part.
    paper = shapeblend.morph(body, airliner, matching="one_to_one").report["matching"]
    assert all(len(s) == 1 and len(t) == 1 for s, t, _ in paper["pairs"])
    assert 0 in paper["unmatched_source"]
    assert cost < min([d for s, t, d in paper["pairs"] if 0 in s] or [0.25])


def test_the_split_parts_match_the_one_piece_body_many_to_one():
    body, airliner = single_body_pair()
    pairs = shapeblend.morph(airliner, body).report["matching"]["pairs"]
    source, target, cost = group_of(pairs, 0, side=1)
    assert {"fuselage", "wing_left", "wing_right", "fin"} <= set(named(airliner, source))
    assert 0 in target and 0.0 < cost < 0.25  # (the propeller, at the nose, joins the body's side)


def test_one_to_one_reproduces_the_greedy_pairs_of_the_paper(plane_pair):
    light, airliner = plane_pair
    m = shapeblend.morph(light, airliner, matching="one_to_one").report["matching"]
    assert all(len(s) == 1 and len(t) == 1 for s, t, _ in m["pairs"])
    names = {(light.part_names[s[0]], airliner.part_names[t[0]]) for s, t, _ in m["pairs"]}
    assert ("fuselage", "fuselage") in names and ("fin", "fin") in names
    assert {airliner.part_names[t] for t in m["unmatched_target"]} >= {"engine_left_inner", "engine_right_inner"}
    distances = [d for _, _, d in m["pairs"]]
    assert distances == sorted(distances) and all(0 <= d < 0.25 for d in distances)  # the greedy order, below θ


def test_explicit_pairs_are_honoured_with_their_costs(plane_pair):
    light, airliner = plane_pair
    fuselage = {v: k for k, v in light.part_names.items()}["fuselage"]
    t_labels = {v: k for k, v in airliner.part_names.items()}
    wanted = [([fuselage], [t_labels["fuselage"], t_labels["belly_fairing"]])]
    seq = shapeblend.morph(light, airliner, pairs=wanted)
    ((s, t, cost),) = seq.report["matching"]["pairs"]
    assert (s, t) == (wanted[0][0], sorted(wanted[0][1])) and cost > 0
    assert seq.report["blended_parts"] == [fuselage]
    assert sorted(seq.report["matching"]["unmatched_target"]) == sorted(set(t_labels.values()) - set(t))
    alone = shapeblend.morph(light, airliner, pairs=[([fuselage], [t_labels["fuselage"]])]).report["matching"]["pairs"]
    assert alone[0][2] > 0 and alone[0][1] == [t_labels["fuselage"]]


def test_bad_pair_labels_are_named(plane_pair):
    light, airliner = plane_pair
    with pytest.raises(InvalidInputError, match="source 9999.*target 7777|target 7777.*source 9999"):
        shapeblend.morph(light, airliner, pairs=[([9999], [7777])])
    with pytest.raises(InvalidInputError, match="pairs\\[0\\]"):
        shapeblend.morph(light, airliner, pairs=[([0], [0], [1])])
    with pytest.raises(InvalidInputError, match="matching must be one of"):
        shapeblend.morph(light, airliner, matching="best")


def test_the_single_body_vertex_blend_moves_towards_the_target():
    """The body now blends (against the union of the airliner's parts) where the paper's rule left it as it
    was: its last key is nearer the target. (It is not yet within the aims: eq. 6's nearest facets fold the
    thin wings, see test_quality_aims's single_body_plane-vertex_blend.)"""
    body, airliner = single_body_pair()
    seq = shapeblend.morph(body, airliner, key_count=6)
    q = quality.measure_sequence(seq, body, airliner)
    paper = quality.measure_sequence(shapeblend.morph(body, airliner, key_count=6, matching="one_to_one"), body, airliner)
    assert q.target_hausdorff < 0.85 * paper.target_hausdorff, (q.target_hausdorff, paper.target_hausdorff)
    (deviation,) = [d for d in seq.report["deviations"] if d["source_part"] == 0]
    assert len(deviation["target_parts"]) >= 4 and deviation["mean_distance"] < 0.01 * airliner_diagonal(airliner)


def airliner_diagonal(shape) -> float:
    return float(np.linalg.norm(shape.vertices.max(0) - shape.vertices.min(0)))


def test_spherical_keeps_one_part_per_side_and_names_an_explicit_group(plane_pair):
    light, airliner = plane_pair
    t_labels = {v: k for k, v in airliner.part_names.items()}
    with pytest.raises(UnsupportedError, match="group of several parts"):
        shapeblend.morph(light, airliner, method="spherical", key_count=2,
                         pairs=[([0], [t_labels["fuselage"], t_labels["belly_fairing"]])])


def test_every_method_reports_pairs_in_one_form(plane_pair):
    light, airliner = plane_pair
    for method, options in (("vertex_blend", {}), ("recombine", {})):
        pairs = shapeblend.morph(light, airliner, method=method, key_count=2, **options).report["matching"]["pairs"]
        assert pairs and all(isinstance(s, list) and isinstance(t, list) and s and t and np.isfinite(c) and c >= 0
                             for s, t, c in pairs), method
