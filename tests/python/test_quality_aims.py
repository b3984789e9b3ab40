"""The aims of issues 12 and 13 on the generated failure-mode pairs (shapeblend.quality_pairs), measured by
shapeblend.quality. Those the engine misses today are marked xfail(strict=True) with the issue item that
owns them: the stream that fixes one removes its marker (strict: a fixed aim that keeps its marker fails).

Each pair × method is morphed and measured once per session (six keys, w = 0, 0.2, … 1); the creatures
are meshed coarser than the benchmark's (edge × 2, under 1 k vertices) to keep this fast.
"""
from __future__ import annotations

import functools

import numpy as np
import pytest

import shapeblend
from shapeblend import quality, quality_pairs as qp

KEYS = 6
COARSE = 2.0  # × the creatures' default edge length

PAIRS = {
    "single_body_plane": qp.single_body_plane_pair,
    "two_scales": qp.two_scales_pair,
    "many_parts": qp.many_part_pair,
    "upright_quadruped": lambda: qp.upright_quadruped_pair(biped=0.028 * COARSE, quadruped=0.037 * COARSE),
    "quadruped_biped": lambda: (qp.quadruped(edge=0.037 * COARSE), qp.biped(edge=0.028 * COARSE)),
    "hand_quadruped": lambda: (qp.hand(edge=0.023 * COARSE), qp.quadruped(edge=0.037 * COARSE)),
}


@functools.lru_cache(maxsize=None)
def shapes(pair: str) -> tuple:
    a, b = PAIRS[pair]()
    return a.to_shape(f"{pair}:source"), b.to_shape(f"{pair}:target")


@functools.lru_cache(maxsize=None)
def morphed(pair: str, method: str):
    """(sequence, its SequenceQuality) of one pair and method."""
    source, target = shapes(pair)
    options = {"analyses": [shapeblend.analyze(source), shapeblend.analyze(target)]} if method == "recombine" else {}
    if method.endswith("/source"):  # the spherical or smooth blend on the source's own mesh (issue 13 item 2)
        method, options = method.split("/")[0], {"topology": "source"}
    seq = shapeblend.morph(source, target, method=method, key_count=KEYS, **options)
    return seq, quality.measure_sequence(seq, source, target)


def xfail(item: str, why: str):
    return pytest.mark.xfail(strict=True, reason=f"{item}: {why}")


def case(pair, method, *marks):
    return pytest.param(pair, method, marks=marks, id=f"{pair}-{method}")


# ---- issue 12 item 1: parts of different granularity --------------------------------------------------

@pytest.mark.parametrize("pair, method", [
    case("single_body_plane", "vertex_blend", xfail("issue 12 item 1", "the body now blends against the union of "
                                                     "the split parts (one group), but eq. 6's nearest facets fold its "
                                                     "thin wings onto the other plane's: +37 points at w = 1, area "
                                                     "0.74, size -14 % (the target 14 % away, 17 % before)")),
    case("single_body_plane", "recombine", xfail("issue 12 item 3", "parts swap at their own sizes: evenness, size")),
])
def test_one_body_against_split_parts_meets_the_aims(pair, method):
    _, q = morphed(pair, method)
    assert q.misses() == []


# ---- issue 12 item 2: recombination keeps the model whole ---------------------------------------------

@pytest.mark.parametrize("pair, method", [
    case("many_parts", "recombine"),
    case("many_parts", "vertex_blend", xfail("issue 12 item 2", "unmatched small parts are left behind")),
])
def test_many_touching_parts_stay_one_cluster(pair, method):
    _, q = morphed(pair, method)
    assert max(k.extra_clusters for k in q.keys) <= quality.AIMS.extra_clusters


@pytest.mark.parametrize("pair, method", [case("many_parts", "recombine")])
def test_no_part_goes_missing(pair, method):
    _, q = morphed(pair, method)
    ends = min(q.source.normalized_area, q.target.normalized_area)
    assert min(k.state.normalized_area for k in q.keys) >= 0.9 * ends


@pytest.mark.parametrize("pair, method", [case("many_parts", "recombine")])
def test_enforced_contacts_stay_within_the_contact_distance_at_every_key(pair, method):
    """report["contact_gaps"]: per key the largest gap of the enforced contacts on the surfaces (world units),
    report["contact_gaps_relative"] the same over the source's diagonal at the key's scale."""
    seq, q = morphed(pair, method)
    gaps, relative = (np.asarray(seq.report[k], dtype=np.float64) for k in ("contact_gaps", "contact_gaps_relative"))
    assert gaps.shape == relative.shape == (KEYS,)
    assert np.all(relative <= 1e-3), relative  # the analysis's default contact distance, 0.1 % of the diagonal
    source_diagonal = shapeblend.analyze(shapes(pair)[0]).diagonal
    for k in (0, KEYS - 1):  # the ends are not rescaled: world = relative × the source's diagonal
        assert gaps[k] == pytest.approx(relative[k] * source_diagonal, rel=1e-9, abs=1e-12)
    assert q.worst("contact_gap") == pytest.approx(gaps.max())  # what the quality benchmark shows


# ---- issue 12 item 3: even change ---------------------------------------------------------------------

@pytest.mark.parametrize("pair, method", [
    case("two_scales", "vertex_blend", xfail("issue 12 item 3", "the last key only approximates the box (eq. 7's "
                                              "v_ave): 12 % smaller, so the size misses the aim there")),
    case("two_scales", "recombine", xfail("issue 12 item 3", "a model of one part swaps all at once at w = 0.5: "
                                           "evenness ±0.4, as the default swap order allows (the size meets the aim)")),
    case("two_scales", "spherical"), case("two_scales", "smooth")])
def test_two_scales_change_evenly_and_size_follows_the_geometric_curve(pair, method):
    _, q = morphed(pair, method)
    assert q.worst("size_error") <= quality.AIMS.size
    assert q.worst("evenness") <= quality.AIMS.evenness


# ---- issue 12 item 4: upright by default --------------------------------------------------------------

@pytest.mark.parametrize("pair, method", [
    case("upright_quadruped", m) for m in ("vertex_blend", "recombine", "spherical", "smooth")])
def test_the_target_keeps_its_up_direction(pair, method):
    seq, _ = morphed(pair, method)
    R, _ = quality.target_placement(seq)
    placed_up = R @ [0.0, 0.0, 1.0]
    assert placed_up[2] >= np.cos(np.radians(1.0))  # turned only about +Z


# ---- issue 13: one-piece creatures whose limbs point in different directions -------------------------

LIMBS = ("quadruped_biped", "hand_quadruped", "upright_quadruped")
SOURCE_TOPOLOGY = ("spherical/source", "smooth/source")


@pytest.mark.parametrize("pair, method", [
    case(p, m, xfail("issue 13 item 3", "limbs pass through the body: up to +20 points of crossing triangles"))
    for p in LIMBS for m in ("spherical", "smooth")] + [case(p, m) for p in LIMBS for m in SOURCE_TOPOLOGY])
def test_creature_in_betweens_do_not_cut_themselves(pair, method):
    _, q = morphed(pair, method)
    assert max(k.self_intersection_points for k in q.keys) <= quality.AIMS.self_intersection_points


@pytest.mark.parametrize("pair, method", [
    case(p, m, xfail("issue 13 item 3", "the in-betweens crumple: area up to 2-3× the ends' blend"))
    for p in LIMBS for m in ("spherical", "smooth")] + [case(p, m) for p in LIMBS for m in SOURCE_TOPOLOGY])
def test_creature_in_betweens_keep_their_area(pair, method):
    _, q = morphed(pair, method)
    assert q.worst("area_error") <= quality.AIMS.area


@pytest.mark.parametrize("pair, method", [
    case(p, m, xfail("issue 13 item 2", "the two embeddings cross many times: 10-22× the inputs' vertices"))
    for p in LIMBS for m in ("spherical", "smooth")] + [case(p, m) for p in LIMBS for m in SOURCE_TOPOLOGY])
def test_creature_output_is_bounded(pair, method):
    _, q = morphed(pair, method)
    assert q.vertex_ratio <= quality.AIMS.output_vertices


@functools.lru_cache(maxsize=None)
def reposed():
    copy = qp.reposed_copy("quadruped", edge=0.037 * COARSE)
    return copy, copy.rest.to_shape("quadruped"), copy.copy.to_shape("quadruped re-posed")


@pytest.mark.parametrize("method", [
    pytest.param(m, marks=xfail("issue 13 item 1", "the sphere maps are only turned rigidly: head, tail and hooves "
                                "land 8-24 % of the diagonal away")) for m in ("spherical", "smooth")] + list(SOURCE_TOPOLOGY))
def test_features_land_where_they_truly_correspond(method):
    """Each extremity of the creature, followed through the morph to the last key, lands within 2 % of the
    diagonal of its ground-truth point on the re-posed, remeshed copy."""
    copy, rest, target = reposed()
    options = {"topology": "source"} if method in SOURCE_TOPOLOGY else {}
    seq = shapeblend.morph(rest, target, method=method.split("/")[0], key_count=2, **options)
    R, t = quality.target_placement(seq)
    diagonal = np.linalg.norm(np.ptp(copy.copy.vertices, axis=0))
    for name, (vertex, truth) in copy.features.items():
        output = np.flatnonzero((seq.vertex_shape == 0) & (seq.vertex_index == vertex))
        assert len(output) >= 1, name
        placed_truth = R @ truth + t
        assert np.linalg.norm(seq.keys[-1][output[0]] - placed_truth) <= 0.02 * diagonal, name
