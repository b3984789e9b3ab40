"""shapeblend.morph: two shapes in, one shape-key sequence out (DESIGN.md output model).

Which option belongs to which method is one table, OPTIONS (name -> Option(methods, default,
description)); morph() refuses an option passed for a method that does not use it. To add an option:
add its row here, a keyword parameter of morph() with the default None (a test checks that both name
the same options), and read it from `o[name]` in the method's branch below."""
from __future__ import annotations

import numbers
from dataclasses import dataclass, field
from typing import Any, Callable, Iterable, Optional, Union

import numpy as np

from . import _core
from ._core import InvalidInputError
from .analysis import ShapeAnalysis, _integer, _is_integer, analyze
from .shape import Shape

#: Methods this version implements (DESIGN.md "Methods").
METHODS = ("vertex_blend", "recombine", "spherical", "smooth")
#: The axes a sweep transition (smooth, seed 002 §2.4.4) can run along.
SWEEP_AXES = ("x", "y", "z")
#: The output meshes of the spherical blend (seed 000's combined mesh M_c) and the smooth one (the overlay of the keys'
#: spheres), or the source's own mesh (issue 13 item 2).
TOPOLOGIES = ("combined", "source")
#: The options that only the combined topology uses, per method.
_COMBINED_ONLY = {"spherical": ("normalize_parts", "fill_holes", "relaxation_sweeps"), "smooth": ("fill_holes",)}
#: The part matching rules (issue 12 item 1); the second is seed 000 §4's.
MATCHING_RULES = ("groups", "one_to_one")
#: The recombination's switching orders (§3.2.2); the first is the paper's.
ORDERS = ("centred_by_size", "largest_first", "smallest_first", "matching", "bottom_up")


@dataclass(frozen=True)
class Option:
    """A row of OPTIONS: the methods that use the option, the value None stands for, what it does."""
    methods: frozenset
    default: Any
    description: str


_ALL = frozenset(METHODS)
_PAIRS = frozenset({"vertex_blend", "spherical"})  # seed 000's part-pair pipeline (§3, §4, §6, §7)


def _row(methods, default, description: str) -> Option:
    return Option(frozenset(methods), default, description)


#: morph()'s options: which methods use each one, its default, what it does. One row per option; the
#: README's table "Options of morph()" shows the same.
OPTIONS: dict[str, Option] = {
    "key_count": _row(_ALL, 6, "number of keys when `weights` is not given, evenly spaced from 0 to 1"),
    "alignment": _row(_ALL, "pca", "how the target is placed against the source: 'pca' (centres, sizes and "
                      "principal axes, seed 000 §3), 'centres' (centres and sizes) or 'world' (where it stands)"),
    "max_rotation": _row(_ALL, 45.0, "degrees the PCA alignment may turn the target (45: straightens tilts, keeps "
                         "upright models upright; 180: any orientation)"),
    "placement": _row(_ALL, "upright", "how the target is turned where the morph shows it: 'upright' (only about "
                      "the up axis, so it keeps its up direction) or 'pca' (the whole turn the alignment found, which may "
                      "tilt it); parts are matched with the whole turn either way"),
    "up": _row(_ALL, (0.0, 0.0, 1.0), "the up direction of both models (3 numbers): +Z as in Blender; (0, 1, 0) "
               "for models made Y-up"),
    "size": _row(_ALL, "shape", "how the size changes: 'shape' (the shape changes evenly and the size "
                 "geometrically, s0^(1-w) s1^w, so a small and a large model morph evenly) or 'world' (positions "
                 "blended in world units: the larger model's shape dominates)"),
    "seed": _row(_ALL, 0, "seed of every random choice (samples, RANSAC); the same seed gives the same result"),
    "similarity_threshold": _row(_PAIRS | {"smooth"}, 0.25, "θ of seed 000 §4, a fraction of the normalized shape "
                                 "size: parts farther apart in Hausdorff distance stay unmatched"),
    "matching": _row(_PAIRS | {"smooth"}, "groups", "how parts correspond: 'groups' (a part may correspond to a group "
                     "of parts of the other model where the group covers it better, by the Hausdorff distance of the "
                     "unions, than the one-to-one pairs do; spherical and smooth keep one part per side) or 'one_to_one' "
                     "(seed 000 §4's greedy pairs)"),
    "pairs": _row(_PAIRS | {"smooth"}, None, "explicit correspondence replacing the automatic one: a list of "
                  "([source part labels], [target part labels]) pairs; parts it leaves out stay unmatched"),
    "samples_per_part": _row(_PAIRS, 400, "surface samples per part for the Hausdorff distances (§4)"),
    "blend_parts": _row(_PAIRS, None, "source part labels that blend (§7 partial blends); None: every matched part"),
    "relink": _row(_PAIRS, True, "move parts to keep their connections (§6)"),
    "basic_part": _row(_PAIRS, "largest", "the part others are re-linked to: 'largest' or 'central' (§6)"),
    "set_tolerance": _row(_PAIRS, 0.01, "slack of §6's nearest vertex sets, a fraction of the shape size"),
    "normalize_parts": _row({"spherical"}, True, "the §5.2.1 PCA rotation and bounding-box scaling of each pair "
                            "before parameterizing (the keys use the parts' real geometry either way; topology "
                            "'combined' only)"),
    "fill_holes": _row({"spherical", "smooth"}, True, "close open parts with CGAL hole filling first (topology "
                       "'combined' only)"),
    "vertex_blend_fallback": _row({"spherical"}, False, "a pair whose parts are not closed genus 0 blends by the "
                                  "vertex blend (report['pairs'][i]['reason'] says why); off: UnsupportedError"),
    "relaxation_sweeps": _row({"spherical", "smooth"}, 50, "sweeps of the paper's Laplacian relaxation (eq. 8-9; "
                              "spherical: topology 'combined' only)"),
    "topology": _row({"spherical", "smooth"}, "combined", "the output mesh: 'combined' (spherical: seed 000's M_c of "
                     "both parts, §5.2.2; smooth: the overlay of the keys' spheres) or 'source' (the source's own mesh, "
                     "vertices in order, the target sampled onto it through the feature-aligned orbifold "
                     "cross-parameterization, refined where the source is too coarse to carry the target within 0.5 % of "
                     "its diagonal; smooth: two one-piece keys; report['correspondence'], report['hausdorff'])"),
    "analyses": _row({"recombine"}, None, "one ShapeAnalysis per shape (source first), e.g. from a cache; a missing "
                     "one (None, or no list) is computed with analyze()'s defaults"),
    "order": _row({"recombine"}, "centred_by_size", f"when matched nodes switch (§3.2.2), one of {', '.join(ORDERS)}; "
                  "the paper's puts the largest in the middle of the blend"),
    "symmetric_switch": _row({"recombine"}, True, "symmetric nodes switch together (§3.2.2)"),
    "brush": _row({"recombine"}, None, "source part labels (of the source's analysis) whose nodes come from the "
                  "target at every weight (§4 object brush)"),
    "enforce_contacts": _row({"recombine"}, True, "the §3.2.3 contact enforcement (off: parts stay where they are "
                             "in their own shape)"),
    "key_times": _row({"smooth"}, None, "the blend value of each key shape, ascending from 0 to 1 (None: evenly "
                      "spaced)"),
    "layers": _row({"smooth"}, 41, "t-layers of the I-mesh (at least 3 and the number of keys)"),
    "surface_smoothness": _row({"smooth"}, 200.0, "λ: how much the in-betweens are smoothed over the surface "
                               "against how straight the vertex paths stay (0: C2 splines through the keys)"),
    "detail_transfer": _row({"smooth"}, True, "add each key's detail (its offset from a smoothed version, in local "
                            "frames) back on the smooth blend"),
    "detail_smoothing": _row({"smooth"}, None, "μ of the smoothed version (I + μ UᵀU); None: 2λ/π⁴"),
    "landmarks": _row({"smooth", "spherical"}, None, "features to correspond, each one vertex index per key shape (-1 "
                      "where a key lacks it): between consecutive keys the feature follows the straight line (eq. 6-7); "
                      "spherical (topology 'source'): (source vertex, target vertex) pairs the cross-parameterization "
                      "keeps together"),
    "landmark_bulges": _row({"smooth"}, None, "(L, n-1, 3) offsets of each landmark segment's middle (world units): "
                            "the line bent into a curve"),
    "landmark_level": _row({"smooth"}, None, "the §2.3.2 level of the landmark constraints (None: the finest, "
                           "local; 0: global)"),
    "pulls": _row({"smooth"}, None, "exaggerations (§2.4.3): dicts with key (index, 0), vertex, t, offset (3 "
                  "numbers) and level (0 global ... 6 local, 2): the surface around that vertex is pulled by offset "
                  "at blend value t"),
    "sharp_edges": _row({"smooth"}, None, "per key shape an (E, 2) array of vertex index pairs, or None: edges that "
                        "stay sharp through the blend (§2.4.2)"),
    "warp": _row({"smooth"}, None, f"spatially non-uniform transitions (eq. 9): None or 'uniform'; ('sweep', axis, "
                 f"strength) with axis one of {', '.join(SWEEP_AXES)} and strength in (-1, 1) (the low end leads by "
                 "up to strength/3 of the blend; negative: the high end); or the (4, 4, 4, 4) control values "
                 "P[a, b, c, m] at t = 0, 1/3, 2/3, 1 (m = 0 must be 0, m = 3 must be 1)"),
}


def options_of(method: str) -> list[str]:
    """The names of OPTIONS that `method` uses, in the table's order."""
    return [name for name, option in OPTIONS.items() if method in option.methods]


@dataclass(frozen=True)
class MorphSequence:
    """K keys over one fixed topology.

    keys: (K, N, 3) float32 positions (world units), key k for weights[k].
    weights: (K,) float64, ascending; 0 is the source, 1 the target.
    face_indices / face_offsets: the output polygons (flat int32 indices, (F+1,) offsets).
    vertex_shape, vertex_index: (N,) where each output vertex comes from (shape 0 = source,
    1 = target, 2… the further targets of a chain or key shapes; index in that shape; -1 for new
    vertices); face_shape, face_index
    likewise per face (F,).
    report: what the method did (matching, alignment, distances, timings); see README.
    corner_maps: empty when every output face copies the input face face_shape/face_index name
    (vertex_blend, recombine); for "spherical" and "smooth" one (face (C,), corners (C, 3), weights
    (C, 3)) per input shape (source, target, further keys): for each output corner (face_indices order) the input polygon
    it lies in (-1: none), three corners of it (positions within the polygon) and barycentric
    weights, so that UVs or any corner attribute of either shape carry over.
    """

    keys: np.ndarray
    weights: np.ndarray
    face_indices: np.ndarray
    face_offsets: np.ndarray
    vertex_shape: np.ndarray
    vertex_index: np.ndarray
    face_shape: np.ndarray
    face_index: np.ndarray
    report: dict = field(default_factory=dict)
    corner_maps: tuple = ()
    #: "smooth": (K, N) float32, the blend value t each vertex's slice took (seed 002 §2.4.4; the
    #: weight itself without a warp), and (N, 3) the warp's argument of every vertex.
    progress: Optional[np.ndarray] = None
    warp_coordinates: Optional[np.ndarray] = None
    #: "recombine" and "smooth": the planned morph (_core.RecombinePlan / _core.SmoothPlan), which computes
    #: the method's own in-between at any weight in milliseconds (evaluate); None for the other methods.
    plan: Optional[Union["_core.RecombinePlan", "_core.SmoothPlan"]] = None

    @property
    def vertex_count(self) -> int:
        return self.keys.shape[1]

    def at(self, w: float) -> np.ndarray:
        """(N, 3) positions at weight w, linear between neighbouring keys (as Blender's
        absolute shape keys interpolate); clamped to the first and last key."""
        w = _weight(w)
        if len(self.weights) == 1:
            return self.keys[0].copy()
        w = min(max(w, self.weights[0]), self.weights[-1])
        k = min(int(np.searchsorted(self.weights, w, side="right")) - 1, len(self.weights) - 2)
        t = (w - self.weights[k]) / (self.weights[k + 1] - self.weights[k])
        return ((1.0 - t) * self.keys[k] + t * self.keys[k + 1]).astype(np.float32)

    def evaluate(self, w: float, out: Optional[np.ndarray] = None) -> np.ndarray:
        """(N, 3) float32 positions at weight w as the method itself computes them: recombination's
        node swaps and contact enforcement at w, the smooth interpolator's slice of the I-mesh at w
        (equal to the keys at their weights); the linear mix of the keys (at) for the methods without a
        plan. out: an (N, 3) C-contiguous float32 array to write into (no allocation; plan.evaluate
        also takes a 4x4 `matrix` to transform the positions in the same pass)."""
        w = _weight(w)
        if self.plan is None:
            positions = self.at(w)
            if out is None:
                return positions
            out[...] = positions
            return out
        return self.plan.evaluate(w, out)


def morph(source: Shape, target: Union[Shape, list[Shape]], method: str = "vertex_blend",
          weights: Optional[Iterable[float]] = None, *, key_count: Optional[int] = None,
          alignment: Optional[str] = None, max_rotation: Optional[float] = None, placement: Optional[str] = None,
          up: Optional[Iterable[float]] = None, size: Optional[str] = None, seed: Optional[int] = None,
          similarity_threshold: Optional[float] = None, matching: Optional[str] = None, pairs: Any = None,
          samples_per_part: Optional[int] = None,
          blend_parts: Optional[Iterable[int]] = None, relink: Optional[bool] = None, basic_part: Optional[str] = None,
          set_tolerance: Optional[float] = None, normalize_parts: Optional[bool] = None,
          fill_holes: Optional[bool] = None, vertex_blend_fallback: Optional[bool] = None,
          relaxation_sweeps: Optional[int] = None, topology: Optional[str] = None,
          analyses: Optional[Iterable[Optional[ShapeAnalysis]]] = None,
          order: Optional[str] = None, symmetric_switch: Optional[bool] = None, brush: Optional[Iterable[int]] = None,
          enforce_contacts: Optional[bool] = None, key_times: Optional[Iterable[float]] = None,
          layers: Optional[int] = None, surface_smoothness: Optional[float] = None,
          detail_transfer: Optional[bool] = None, detail_smoothing: Optional[float] = None,
          landmarks: Optional[Iterable[Iterable[int]]] = None, landmark_bulges: Any = None,
          landmark_level: Optional[int] = None, pulls: Optional[Iterable[dict]] = None,
          sharp_edges: Optional[Iterable[Any]] = None, warp: Any = None,
          progress: Optional[Callable[[float, str], Optional[bool]]] = None) -> MorphSequence:
    """Morphs `source` (w = 0) into `target` (w = 1); for "recombine" and "smooth", `target` may be a
    list of shapes, the chain source → target[0] → target[1] … with w spanning the whole chain.

    method: "vertex_blend" — seed 000's vertex-correspondence blend (§5.1) with Hausdorff part
        matching (§4), re-linking (§6) and partial blends (§7). The output keeps the source's
        polygons; target-only parts are not part of it.
        "recombine" — Jain et al. 2012 §3.2: the hierarchies of the analyses matched (Algorithm 1),
        matched nodes swapped one by one as w grows (§3.2.2), contacts enforced by a mass-spring
        system (§3.2.3). The output holds every part of every shape; a part that is absent at a
        weight is collapsed to its attachment point.
        "spherical" — seed 000 §5.2: every matched pair of closed genus-0 parts normalized (§5.2.1),
        mapped onto the sphere without foldovers and overlaid into the combined mesh M_c (§5.2.2),
        blended by eq. 10 on M_c (§5.2.3), re-linked (§6); unmatched parts are kept as §7 shows
        (the source's for w <= 0.5, the target's for w > 0.5, collapsed otherwise). Key 0 is the
        source's surface, the last key the target's; corner_maps carry both shapes' UVs. topology="source":
        the source's own mesh instead, the target carried onto it by a feature-aligned orbifold
        cross-parameterization (issue 13), refined where it is too coarse (README).
        "smooth" — Ohbuchi et al. 2001 (seed 002): two or more closed genus-0 key shapes (the
        source, then the targets) on one shared surface (the overlay of all their spherical
        parameterizations), interpolated by the I-mesh, the surface × `layers` along the blend,
        solved for smoothness with the keys as hard constraints (eq. 5); the keys' details added
        back (detail_transfer, beyond the paper). Every key is reproduced exactly at its time. Two
        shapes of several parts blend their matched part pairs (§4, similarity_threshold) one by
        one, unmatched parts kept as "spherical" keeps them (§7).
    weights: ascending values in [0, 1]; default `key_count` evenly spaced from 0 to 1.
    progress: called as progress(fraction, stage); returning False cancels (CancelledError).

    Every other option defaults to None, which means the value in the table below (morph.OPTIONS);
    passing an option the chosen method does not use is an InvalidInputError.
    """
    given = {name: value for name, value in locals().items() if name in OPTIONS and value is not None}
    if method not in METHODS:
        raise InvalidInputError(f"unknown method {method!r}; available: {', '.join(METHODS)}")
    foreign = [name for name in given if method not in OPTIONS[name].methods]
    if foreign:
        raise InvalidInputError("; ".join(
            f"option {name} belongs to method{'s' if len(OPTIONS[name].methods) > 1 else ''} "
            f"{', '.join(m for m in METHODS if m in OPTIONS[name].methods)}, not to {method!r}" for name in foreign)
            + ": leave it out (or pick a method that uses it)")
    if weights is not None and "key_count" in given:
        raise InvalidInputError(f"give either weights or key_count (got {key_count!r}), not both")
    o = {name: given.get(name, OPTIONS[name].default) for name in options_of(method)}
    chains = method in ("recombine", "smooth")
    targets = list(target) if chains and isinstance(target, (list, tuple)) else [target]
    shapes = [source, *targets]
    if not all(isinstance(shape, Shape) for shape in shapes):
        raise InvalidInputError(f"source and target must be shapeblend.Shape (for recombine and smooth, target may be "
                                f"a list of them), got {type(source).__name__} and "
                                f"{', '.join(type(t).__name__ for t in targets) or 'an empty list'}")
    if not targets:
        raise InvalidInputError("target is an empty list; give at least one target shape")
    if len({id(shape) for shape in shapes}) < len(shapes) and (method != "smooth" or len(shapes) == 2):
        raise InvalidInputError("source and target are the same shape; pick two different models")
    weights = _weights(weights, o["key_count"])
    if progress is not None and not callable(progress):
        raise InvalidInputError(f"progress must be a callable progress(fraction, stage) or None, "
                                f"got {type(progress).__name__}")
    answer = None if progress is None else _answer_as_bool(progress)
    if method == "recombine":
        return _recombine(shapes, weights, o, answer)
    if method == "smooth":
        return _smooth(shapes, weights, o, given, answer)
    pair_options = dict(
        **_placing(o), **_matching(o),
        similarity_threshold=_real(o["similarity_threshold"], "similarity_threshold"),
        samples_per_part=_integer(o["samples_per_part"], "samples_per_part", 1, 2**31 - 1),
        blend_parts=None if o["blend_parts"] is None else _labels(o["blend_parts"]), relink=bool(o["relink"]),
        basic_part=str(o["basic_part"]),
        set_tolerance=_real(o["set_tolerance"], "set_tolerance", finite_non_negative=True),
        seed=_integer(o["seed"], "seed", 0, 2**64 - 1), progress=answer)
    if method == "spherical":
        result = _core.morph_spherical(
            source._core, target._core, weights.tolist(), normalize_parts=bool(o["normalize_parts"]),
            fill_holes=bool(o["fill_holes"]), vertex_blend_fallback=bool(o["vertex_blend_fallback"]),
            relaxation_sweeps=_integer(o["relaxation_sweeps"], "relaxation_sweeps", 0, 2**31 - 1),
            topology=_topology(o["topology"], given, "spherical"), landmarks=_landmark_pairs(o["landmarks"], source, target),
            **pair_options)
    else:
        result = _core.morph_vertex_blend(source._core, target._core, weights.tolist(), **pair_options)
    report = result.pop("report")
    report["part_names"] = {"source": dict(source.part_names), "target": dict(target.part_names)}
    return MorphSequence(report=report, **result)


def _topology(topology, given: dict, method: str) -> str:
    """The topology option of the spherical or smooth blend, checked against the options only the other topology
    uses."""
    if topology not in TOPOLOGIES:
        raise InvalidInputError(f"topology must be one of {', '.join(TOPOLOGIES)}, got {topology!r}")
    if topology == "source":
        unused = [name for name in _COMBINED_ONLY[method] if name in given]
        if unused:
            several = len(unused) > 1
            raise InvalidInputError(f"option{'s' if several else ''} {', '.join(unused)} belong{'' if several else 's'} "
                                    "to the combined topology; topology 'source' needs closed parts as they are and "
                                    "corresponds them in the common frame without relaxation: leave them out")
    elif method == "spherical" and "landmarks" in given:
        raise InvalidInputError("landmarks of the spherical blend need topology='source' (the combined mesh does not "
                                "use them): pass topology='source' or leave them out")
    return topology


def _landmark_pairs(landmarks, source: Shape, target: Shape) -> list:
    """The spherical blend's landmarks as (source vertex, target vertex) pairs; rows with -1 (a shape without that
    feature) are left out."""
    pairs = []
    for i, row in enumerate(_sequence(landmarks or [], "landmarks")):
        row = _sequence(row, f"landmarks[{i}]")
        if len(row) != 2:
            raise InvalidInputError(f"landmarks[{i}] has {len(row)} entries; the spherical blend takes one vertex of the "
                                    "source and one of the target per landmark")
        s = _integer(row[0], f"landmarks[{i}]", -1, source.vertex_count - 1)
        t = _integer(row[1], f"landmarks[{i}]", -1, target.vertex_count - 1)
        if s >= 0 and t >= 0:
            pairs.append((s, t))
    return pairs


def _options_section() -> str:
    """morph()'s docstring section listing OPTIONS (generated, so the table is the only copy)."""
    lines = ["", "    Options (morph.OPTIONS; methods that use them; the default None stands for):"]
    for name, option in OPTIONS.items():
        methods = "all methods" if option.methods == _ALL else ", ".join(m for m in METHODS if m in option.methods)
        lines.append(f"    {name} ({methods}; {option.default!r}): {option.description}.")
    return "\n".join(lines) + "\n"


morph.__doc__ = (morph.__doc__ or "") + _options_section()


def _recombine(shapes: list, weights: np.ndarray, o: dict, progress) -> MorphSequence:
    """morph(method="recombine"): the analyses (given or computed), then the engine's blend or chain."""
    analyses, order, seed = o["analyses"], o["order"], o["seed"]
    if analyses is None:
        analyses = [None] * len(shapes)
    elif isinstance(analyses, ShapeAnalysis) or not isinstance(analyses, Iterable):
        raise InvalidInputError(f"analyses must be a list of ShapeAnalysis (or None entries), one per shape, got "
                                f"{type(analyses).__name__}")
    analyses = list(analyses)
    if len(analyses) != len(shapes):
        raise InvalidInputError(f"analyses has {len(analyses)} entries for {len(shapes)} shapes (the source and "
                                f"{len(shapes) - 1} target{'s' if len(shapes) > 2 else ''}); give one per shape or None")
    computed = []
    for i, (shape, analysis) in enumerate(zip(shapes, analyses)):
        if analysis is None:
            analyses[i] = analyze(shape, seed=_integer(seed, "seed", 0, 2**64 - 1))
            computed.append(i)
        elif not isinstance(analysis, ShapeAnalysis):
            raise InvalidInputError(f"analyses[{i}] must be a ShapeAnalysis or None, got {type(analysis).__name__}")
        elif analysis.mesh_hash != _core.shape_hash(shape._core):
            raise InvalidInputError(f"analyses[{i}] was made for another mesh than '{shape.name}' (edited since?); "
                                    f"analyse it again")
    if not isinstance(order, str) or order not in ORDERS:
        raise InvalidInputError(f"order must be one of {', '.join(map(repr, ORDERS))}, got {order!r}")
    brush_ids = []
    if o["brush"] is not None:
        part_labels = [int(label) for label in analyses[0].part_labels]
        for label in _labels(o["brush"], "brush"):
            if label not in part_labels:
                raise InvalidInputError(f"brush names part {label}, which the source's analysis does not have "
                                        f"(its parts: {part_labels[:20]}{' ...' if len(part_labels) > 20 else ''})")
            brush_ids.append(part_labels.index(label))
    result = _core.morph_recombine(
        [shape._core for shape in shapes], [analysis._core for analysis in analyses], weights.tolist(),
        **_placing(o), order=order,
        symmetric_switch=bool(o["symmetric_switch"]), brush=brush_ids, enforce_contacts=bool(o["enforce_contacts"]),
        seed=_integer(seed, "seed", 0, 2**64 - 1), progress=progress)
    report = result.pop("report")
    report["analysed_here"] = computed
    report["part_names"] = [analysis.part_names for analysis in analyses]
    return MorphSequence(report=report, **result)


def _smooth(shapes: list, weights: np.ndarray, o: dict, given: dict, progress) -> MorphSequence:
    """morph(method="smooth"): the controls checked and converted, then the engine."""
    key_times, landmarks, landmark_bulges, pulls = o["key_times"], o["landmarks"], o["landmark_bulges"], o["pulls"]
    sharp_edges, warp, detail_smoothing, landmark_level = o["sharp_edges"], o["warp"], o["detail_smoothing"], \
        o["landmark_level"]
    n = len(shapes)
    times = [] if key_times is None else [_real(t, "key_times") for t in _sequence(key_times, "key_times")]
    landmark_rows = []
    for i, row in enumerate(_sequence(landmarks or [], "landmarks")):
        row = _sequence(row, f"landmarks[{i}]")
        landmark_rows.append([_integer(v, f"landmarks[{i}]", -1, 2**31 - 1) for v in row])
    bulges = []
    if landmark_bulges is not None:
        bulges = np.asarray(landmark_bulges, dtype=np.float64)
        if bulges.shape != (len(landmark_rows), n - 1, 3):
            raise InvalidInputError(f"landmark_bulges must have shape ({len(landmark_rows)}, {n - 1}, 3) (per landmark, "
                                    f"per pair of consecutive keys, an offset), got {bulges.shape}")
        bulges = bulges.tolist()
    pull_rows = []
    for i, pull in enumerate(_sequence(pulls or [], "pulls")):
        if not isinstance(pull, dict) or not {"vertex", "t", "offset"} <= set(pull) or \
                set(pull) - {"key", "vertex", "t", "offset", "level"}:
            raise InvalidInputError(f"pulls[{i}] must be a dict with vertex, t, offset and optionally key (0) and "
                                    f"level (2), got {pull!r}")
        offset = np.asarray(pull["offset"], dtype=np.float64)
        if offset.shape != (3,):
            raise InvalidInputError(f"pulls[{i}]['offset'] must be 3 numbers, got {pull['offset']!r}")
        pull_rows.append((_integer(pull.get("key", 0), f"pulls[{i}]['key']", 0, n - 1),
                          _integer(pull["vertex"], f"pulls[{i}]['vertex']", 0, 2**31 - 1),
                          _real(pull["t"], f"pulls[{i}]['t']"), offset, _integer(pull.get("level", 2), f"pulls[{i}]['level']", -1, 16)))
    edges = None
    if sharp_edges is not None:
        edges = list(_sequence(sharp_edges, "sharp_edges"))
        if len(edges) != n:
            raise InvalidInputError(f"sharp_edges has {len(edges)} entries for {n} key shapes; give one (E, 2) array per "
                                    f"key (None or [] for none) or leave it None")
        edges = [np.zeros((0, 2), np.int64) if e is None or len(e) == 0 else np.asarray(e) for e in edges]
        for k, e in enumerate(edges):
            if not np.issubdtype(e.dtype, np.integer) or e.ndim != 2 or e.shape[1] != 2:
                raise InvalidInputError(f"sharp_edges[{k}] must be an (E, 2) integer array of vertex pairs, got "
                                        f"{e.dtype} {e.shape}")
    control, sweep_axis, sweep_strength = [], -1, 0.5
    if isinstance(warp, str) and warp == "uniform" or warp is None:
        pass
    elif isinstance(warp, (tuple, list)) and len(warp) == 3 and warp[0] == "sweep":
        if warp[1] not in SWEEP_AXES:
            raise InvalidInputError(f"the sweep axis must be one of {', '.join(SWEEP_AXES)}, got {warp[1]!r}")
        sweep_axis, sweep_strength = SWEEP_AXES.index(warp[1]), _real(warp[2], "the sweep strength")
    else:
        try:
            array = np.asarray(warp, dtype=np.float64)
        except (TypeError, ValueError):
            array = None
        if array is None or array.shape != (4, 4, 4, 4):
            raise InvalidInputError(f"warp must be None, 'uniform', ('sweep', axis, strength) or a (4, 4, 4, 4) array of "
                                    f"control values, got {warp!r}")
        control = array.ravel().tolist()
    result = _core.morph_smooth(
        [shape._core for shape in shapes], weights.tolist(), key_times=times, **_placing(o), **_matching(o),
        similarity_threshold=_real(o["similarity_threshold"], "similarity_threshold"),
        layers=_integer(o["layers"], "layers", 3, 100000),
        surface_smoothness=_real(o["surface_smoothness"], "surface_smoothness"),
        detail_transfer=bool(o["detail_transfer"]),
        detail_smoothing=-1.0 if detail_smoothing is None else _real(detail_smoothing, "detail_smoothing"),
        landmarks=landmark_rows, landmark_bulges=bulges,
        landmark_level=-1 if landmark_level is None else _integer(landmark_level, "landmark_level", 0, 16),
        pulls=pull_rows, sharp_edges=edges, warp=control, sweep_axis=sweep_axis, sweep_strength=sweep_strength,
        fill_holes=bool(o["fill_holes"]),
        relaxation_sweeps=_integer(o["relaxation_sweeps"], "relaxation_sweeps", 0, 2**31 - 1),
        topology=_topology(o["topology"], given, "smooth"), seed=_integer(o["seed"], "seed", 0, 2**64 - 1),
        progress=progress)
    report = result.pop("report")
    return MorphSequence(report=report, **result)


def _placing(o: dict) -> dict:
    """The engine's placement keywords (every method): alignment, max_rotation, placement, up, size (the engine
    names a bad alignment, placement or size)."""
    try:
        up = np.asarray(o["up"], dtype=np.float64)
    except (TypeError, ValueError):
        up = None
    if up is None or up.shape != (3,) or not np.isfinite(up).all() or not np.linalg.norm(up) > 0:
        raise InvalidInputError(f"up must be a direction of 3 finite numbers, not all 0 (e.g. (0, 0, 1)), "
                                f"got {o['up']!r}")
    return dict(alignment=str(o["alignment"]), max_rotation=_real(o["max_rotation"], "max_rotation"),
                placement=str(o["placement"]), up=up, size=str(o["size"]))


def _matching(o: dict) -> dict:
    """The engine's matching keywords: the rule and the explicit pairs as ([labels], [labels]) tuples (the engine
    names labels the shapes do not have)."""
    if o["matching"] not in MATCHING_RULES:
        raise InvalidInputError(f"matching must be one of {', '.join(map(repr, MATCHING_RULES))}, got {o['matching']!r}")
    pairs = None
    if o["pairs"] is not None:
        pairs = []
        for i, pair in enumerate(_sequence(o["pairs"], "pairs")):
            pair = _sequence(pair, f"pairs[{i}]")
            if len(pair) != 2:
                raise InvalidInputError(f"pairs[{i}] must be ([source part labels], [target part labels]), got {pair!r}")
            pairs.append(tuple(_labels(side, f"pairs[{i}]") for side in pair))
    return dict(matching=o["matching"], pairs=pairs)


def _sequence(value, what: str) -> list:
    if isinstance(value, (str, bytes, dict)) or not isinstance(value, Iterable):
        raise InvalidInputError(f"{what} must be a list, got {value!r}")
    return list(value)


def _real(value, what: str, finite_non_negative: bool = False) -> float:
    if isinstance(value, (bool, np.bool_)) or not isinstance(value, numbers.Real):
        raise InvalidInputError(f"{what} must be a number, got {value!r}")
    value = float(value)
    if finite_non_negative and not (np.isfinite(value) and value >= 0.0):
        raise InvalidInputError(f"{what} must be a finite number >= 0 (a fraction of the shape size, e.g. 0.01), "
                                f"got {value}")
    return value  # the engine checks the ranges of the others and says so


def _labels(blend_parts, what: str = "blend_parts") -> list:
    if isinstance(blend_parts, (str, bytes)) or not isinstance(blend_parts, Iterable):
        raise InvalidInputError(f"{what} must be a list of source part labels (integers) or None, "
                                f"got {blend_parts!r}")
    labels = list(blend_parts)
    for label in labels:
        if not _is_integer(label) or not -2**63 <= int(label) < 2**63:
            raise InvalidInputError(f"{what} must hold part labels (64-bit integers), got {label!r} in "
                                    f"{labels!r}")
    return [int(label) for label in labels]


def _answer_as_bool(progress):
    """progress(fraction, stage) -> True to go on: None (no answer) continues, a false value cancels."""
    def call(fraction, stage):
        answer = progress(fraction, stage)
        return True if answer is None else bool(answer)
    return call


def _weight(w) -> float:
    try:
        w = float(w)
    except (TypeError, ValueError):
        raise InvalidInputError(f"weight must be a number in [0, 1], got {w!r}") from None
    if not np.isfinite(w):
        raise InvalidInputError(f"weight must be finite, got {w}")
    return w


def _weights(weights, key_count) -> np.ndarray:
    if weights is None:
        if isinstance(key_count, bool) or not isinstance(key_count, (int, np.integer)) or key_count < 2:
            raise InvalidInputError(f"key_count must be an integer >= 2, got {key_count!r}")
        return np.linspace(0.0, 1.0, int(key_count))
    if isinstance(weights, (str, bytes)):
        raise InvalidInputError(f"weights must be numbers in [0, 1], got the string {weights!r}")
    try:
        raw = np.asarray(list(weights) if not isinstance(weights, np.ndarray) else weights)
    except (TypeError, ValueError) as error:
        raise InvalidInputError(f"weights must be numbers in [0, 1], got {weights!r} ({error})") from None
    if raw.size and not (np.issubdtype(raw.dtype, np.integer) or np.issubdtype(raw.dtype, np.floating)) \
            or raw.dtype == bool:
        raise InvalidInputError(f"weights must be real numbers in [0, 1], got {weights!r} (dtype {raw.dtype})")
    array = raw.astype(np.float64)
    if array.ndim != 1:
        raise InvalidInputError(f"weights must be a 1-D sequence, got shape {array.shape}")
    return array
