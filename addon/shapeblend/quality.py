"""shapeblend.quality: how a morph's in-betweens look, in numbers (issue 12 item 5, issue 13 item 3).

numpy and the engine only (no bpy). `measure` looks at one mesh state, `measure_sequence` at a whole
MorphSequence against its source and target:

    from shapeblend import quality
    q = quality.measure_sequence(seq, source, target)
    q.keys[2].self_intersection_points    # percentage points above the worse input, at seq.weights[2]
    q.misses()                            # the aims of issues 12 and 13 this morph misses

A state's *visible* surface is its triangles of positive area (a part collapsed to a point, a line or
zero area is left out). Its *pieces* are connected through shared vertices (indices: parts that only touch
stay apart).
"""
from __future__ import annotations

import os
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass, field
from typing import Optional

import numpy as np

from . import _core
from ._core import InvalidInputError
from .morph import MorphSequence
from .shape import Shape, _polygons

#: Pieces closer than this fraction of the visible diagonal are one cluster (issue 12 item 2).
CLUSTER_DISTANCE = 0.01
#: A normalized form that moves less than this (mean, unit size) from key 0 to the last key does not change:
#: evenness is undefined then (float32 keys round at about 1e-7).
STILL = 1e-5


@dataclass(frozen=True)
class Aims:
    """The aims of issues 12 and 13 on every case; a morph meets them at every key."""
    self_intersection_points: float = 1.0              #: above the worse input (issue 12 item 5, issue 13 item 3)
    vertex_blend_self_intersection_points: float = 5.0  #: the vertex blend's last key only approximates the target
    area: float = 0.15           #: |A/d² over the ends' blend − 1| (issue 12 item 5, issue 13 item 3)
    extra_clusters: int = 0      #: clusters above the larger input's (issue 12 item 2)
    evenness: float = 0.1        #: |D(w)/D(1) − w| in the normalized form (issue 12 item 3)
    size: float = 0.01           #: |s / s₀^(1−w) s₁^w − 1| (issue 12 item 3)
    output_vertices: float = 6.0  #: output / input vertices, spherical and smooth (issue 13 item 2)


AIMS = Aims()


@dataclass(frozen=True)
class StateQuality:
    """One mesh state (see measure)."""
    triangles: int                #: after fan triangulation of the polygons
    visible_triangles: int        #: of positive area
    intersecting_triangles: int   #: visible triangles cutting another triangle of their piece
    self_intersection: float      #: intersecting / visible triangles (0..1)
    area: float                   #: A, of the visible triangles
    diagonal: float               #: d, the visible triangles' bounding-box diagonal
    pieces: int                   #: connected pieces of visible triangles (through shared vertex indices)
    clusters: int                 #: pieces with those closer than cluster_distance·d united
    centre: np.ndarray            #: (3,) area-weighted centroid of the visible surface
    size: float                   #: 2 × the farthest visible vertex from centre (the engine's unit size)
    intersecting: np.ndarray = field(repr=False)  #: (T,) bool per triangle
    cluster: np.ndarray = field(repr=False)       #: (T,) cluster of each triangle, -1 if not visible

    @property
    def normalized_area(self) -> float:
        """A / d² (0 when nothing is visible)."""
        return self.area / self.diagonal**2 if self.diagonal > 0 else 0.0


def triangulate(face_indices, face_offsets) -> tuple[np.ndarray, np.ndarray]:
    """Fan triangulation of polygons given as flat indices + (F+1,) offsets: ((T, 3) int32 triangles,
    (T,) int64 polygon of each triangle)."""
    indices = np.asarray(face_indices, dtype=np.int64).reshape(-1)
    offsets = np.asarray(face_offsets, dtype=np.int64).reshape(-1)
    sizes = np.diff(offsets)
    if len(offsets) == 0 or offsets[0] != 0 or offsets[-1] != len(indices) or (sizes < 3).any():
        raise InvalidInputError("face offsets must start at 0, end at the number of face indices and give every "
                                "polygon at least 3 vertices")
    counts = sizes - 2
    face = np.repeat(np.arange(len(sizes)), counts)
    k = np.arange(len(face)) - np.repeat(np.cumsum(counts) - counts, counts)
    start = offsets[:-1][face]
    triangles = np.stack([indices[start], indices[start + k + 1], indices[start + k + 2]], axis=1)
    return np.ascontiguousarray(triangles, dtype=np.int32), face


def measure(vertices, faces, labels=None, *, cluster_distance: float = CLUSTER_DISTANCE) -> StateQuality:
    """Measures one state: vertices (V, 3) reals; faces (T, 3) triangles, (F, k) k-gons or a list of index
    lists (polygons are fan-triangulated; the result's per-triangle arrays then follow triangulate's
    order); labels None or one integer per face (a piece then also needs one label: faces of different
    labels never share a piece).

    Self-intersection: the share of visible triangles that cut another triangle of the same connected
    piece: two triangles sharing no vertex that meet; sharing one vertex, when the edge opposite it in
    either meets the other; sharing an edge, when they fold onto each other (coplanar, same side) —
    exact predicates (CGAL), as CGAL's self_intersections decides on a mesh. Clusters: connected pieces,
    those closer than `cluster_distance` × the diagonal counted as one (exact triangle distances).
    """
    V = np.ascontiguousarray(vertices, dtype=np.float64)
    if V.ndim != 2 or V.shape[1] != 3:
        raise InvalidInputError(f"measure needs vertices (V, 3), got an array of shape {V.shape}")
    if isinstance(faces, np.ndarray) and faces.dtype != object and faces.ndim == 2 and faces.shape[1] == 3:
        T, face = np.ascontiguousarray(faces, dtype=np.int32), None
    else:
        indices, offsets = _polygons(faces, "measure")
        T, face = triangulate(indices, offsets)
    L = None if labels is None else np.ascontiguousarray(labels, dtype=np.int32).reshape(-1)
    if L is not None and face is not None:
        if len(L) != len(offsets) - 1:
            raise InvalidInputError(f"measure: got {len(L)} labels for {len(offsets) - 1} faces; give one per face")
        L = np.ascontiguousarray(L[face])  # per polygon -> per triangle
    d = _core.measure_state(V, T, L, cluster_distance=float(cluster_distance))
    d["intersecting"] = d["intersecting"].astype(bool)
    return StateQuality(**d)


def measure_shape(shape: Shape, vertices=None, *, cluster_distance: float = CLUSTER_DISTANCE) -> StateQuality:
    """measure() of a Shape's polygons, at its own vertices or at `vertices` (V, 3)."""
    triangles, _ = triangulate(shape.face_indices, shape.face_offsets)
    return measure(shape.vertices if vertices is None else vertices, triangles, cluster_distance=cluster_distance)


def hausdorff(vertices_a, triangles_a, vertices_b, triangles_b, *, samples: int = 5000, seed: int = 0) -> float:
    """Symmetric Hausdorff distance of two states' visible surfaces (world units): the largest distance of a
    corner or one of `samples` area-weighted points of either side to the other side (a lower bound, as
    Metro computes it; CGAL AABB tree)."""
    as_v = lambda v: np.ascontiguousarray(v, dtype=np.float64)  # noqa: E731
    as_t = lambda t: np.ascontiguousarray(t, dtype=np.int32)  # noqa: E731
    return _core.surface_hausdorff_distance(as_v(vertices_a), as_t(triangles_a), as_v(vertices_b), as_t(triangles_b),
                                    samples=int(samples), seed=int(seed))


def target_placement(sequence: MorphSequence) -> tuple[np.ndarray, np.ndarray]:
    """(R (3, 3), t (3,)): where the morph placed its target (DESIGN.md "Placement"), x' = R x + t, from the
    report's alignment (the last key's, for "smooth"): R (x − c_target) + c_source with R its placement
    rotation (not the matching rotation), each shape keeping its own size; "world" (or no alignment in the
    report) keeps it where it stands. A method that changes how
    it places or reports the target must change this too: the ends' Hausdorff distances of
    measure_sequence then show it."""
    alignment = _alignment(sequence.report)
    if alignment is None or alignment.get("mode") == "world":
        return np.eye(3), np.zeros(3)
    R = np.asarray(alignment["placement_rotation"], dtype=np.float64)
    return R, np.asarray(alignment["source_centre"], dtype=np.float64) - R @ np.asarray(alignment["target_centre"])


def placed_target(sequence: MorphSequence, target: Shape) -> np.ndarray:
    """(V, 3) the target's vertices where the morph placed it (target_placement)."""
    R, t = target_placement(sequence)
    return np.asarray(target.vertices, dtype=np.float64) @ R.T + t


def _alignment(report: dict) -> Optional[dict]:
    if "alignment" in report:
        return report["alignment"]
    keys = report.get("keys")
    if keys and "alignment" in keys[-1]:
        return keys[-1]["alignment"]
    return None


@dataclass(frozen=True)
class KeyQuality:
    """One key of a sequence against the two inputs."""
    weight: float
    self_intersection_points: float  #: 100 × (share − the worse input's share): percentage points
    area_ratio: float                #: (A/d²) / ((1−w) A₀/d₀² + w A₁/d₁²)
    clusters: int
    extra_clusters: int              #: clusters − max(the inputs' clusters)
    evenness: float                  #: D(w)/D(1) − w (NaN when the normalized form does not change: D(1) ≤ STILL)
    size_error: float                #: s / (s₀^(1−w) s₁^w) − 1
    contact_gap: Optional[float]     #: the largest contact gap, when the report gives it (report["contact_gaps"])
    state: StateQuality = field(repr=False)

    @property
    def area_error(self) -> float:
        """area_ratio − 1."""
        return self.area_ratio - 1.0


@dataclass(frozen=True)
class SequenceQuality:
    """A whole sequence (see measure_sequence)."""
    method: str
    keys: tuple
    source: StateQuality = field(repr=False)
    target: StateQuality = field(repr=False)  #: the target as placed
    source_hausdorff: float   #: key 0 to the source, a fraction of the source's diagonal
    target_hausdorff: float   #: the last key to the placed target, a fraction of the target's diagonal
    output_vertices: int
    input_vertices: int       #: source + target
    engine_ms: Optional[float]

    @property
    def vertex_ratio(self) -> float:
        return self.output_vertices / self.input_vertices

    def worst(self, name: str) -> float:
        """The largest |value| over the keys of a KeyQuality field (NaN and None left out)."""
        values = [abs(getattr(k, name)) for k in self.keys if getattr(k, name) is not None]
        values = [v for v in values if np.isfinite(v)]
        return max(values) if values else float("nan")

    def aims(self, aims: Aims = AIMS) -> dict:
        """{aim: (worst value, limit, met)} of the aims that apply to this method."""
        si_limit = aims.vertex_blend_self_intersection_points if self.method == "vertex_blend" else aims.self_intersection_points
        worst_si = max(k.self_intersection_points for k in self.keys)
        result = {
            "self_intersection": (worst_si, si_limit, worst_si <= si_limit),
            "area": (self.worst("area_error"), aims.area, self.worst("area_error") <= aims.area),
            "clusters": (max(k.extra_clusters for k in self.keys), aims.extra_clusters,
                         max(k.extra_clusters for k in self.keys) <= aims.extra_clusters),
            "evenness": (self.worst("evenness"), aims.evenness, not self.worst("evenness") > aims.evenness),
            "size": (self.worst("size_error"), aims.size, self.worst("size_error") <= aims.size),
        }
        if self.method in ("spherical", "smooth"):
            result["output_vertices"] = (self.vertex_ratio, aims.output_vertices, self.vertex_ratio <= aims.output_vertices)
        return result

    def misses(self, aims: Aims = AIMS) -> list:
        """Names of the aims this sequence misses."""
        return [name for name, (_, _, met) in self.aims(aims).items() if not met]


def measure_sequence(sequence: MorphSequence, source: Shape, target: Shape, *,
                     cluster_distance: float = CLUSTER_DISTANCE, hausdorff_samples: int = 5000,
                     threads: Optional[int] = None) -> SequenceQuality:
    """Every key of a two-shape MorphSequence against its source (w = 0) and target (w = 1):

    - self-intersection in percentage points above the worse of the two inputs;
    - A/d² against (1−w) A₀/d₀² + w A₁/d₁² (ratio), A the visible area and d its bounding-box diagonal;
    - clusters against max(clusters of the two inputs);
    - evenness: D(w)/D(w_last) − w, D the mean vertex distance of the key from key 0 in the normalized
      form (each key centred on its area centroid and scaled to unit size, the engine's size);
    - size against s(w) = s₀^(1−w) s₁^w (relative error; issue 12 item 3);
    - the largest contact gap per key where report["contact_gaps"] gives it (issue 12 item 2);
    and the symmetric Hausdorff distances of key 0 to the source and of the last key to the placed
    target (fractions of their diagonals), the output's vertices against the inputs' and the engine's time.
    """
    if not isinstance(sequence, MorphSequence) or not isinstance(source, Shape) or not isinstance(target, Shape):
        raise InvalidInputError("measure_sequence needs a MorphSequence and the source and target Shapes it was made of")
    triangles, _ = triangulate(sequence.face_indices, sequence.face_offsets)
    source_triangles, _ = triangulate(source.face_indices, source.face_offsets)
    target_triangles, _ = triangulate(target.face_indices, target.face_offsets)
    target_vertices = placed_target(sequence, target)
    keys = np.asarray(sequence.keys, dtype=np.float64)
    states_of = [(source.vertices, source_triangles), (target_vertices, target_triangles)] + [(k, triangles) for k in keys]
    with ThreadPoolExecutor(max_workers=threads or min(4, os.cpu_count() or 1)) as pool:
        ends = [pool.submit(hausdorff, keys[0], triangles, source.vertices, source_triangles, samples=hausdorff_samples),
                pool.submit(hausdorff, keys[-1], triangles, target_vertices, target_triangles, samples=hausdorff_samples)]
        q0, q1, *states = pool.map(lambda state: measure(*state, cluster_distance=cluster_distance), states_of)
        source_distance, target_distance = (end.result() for end in ends)

    weights = np.asarray(sequence.weights, dtype=np.float64)
    span = weights[-1] - weights[0]
    u = (weights - weights[0]) / span if span > 0 else np.zeros_like(weights)
    worse_input = max(q0.self_intersection, q1.self_intersection)
    input_clusters = max(q0.clusters, q1.clusters)
    normalized = [(key - s.centre) / s.size if s.size > 0 else np.full_like(key, np.nan) for key, s in zip(keys, states)]
    moved = np.array([np.linalg.norm(n - normalized[0], axis=1).mean() for n in normalized])
    gaps = sequence.report.get("contact_gaps")
    result = []
    for k, (w, s) in enumerate(zip(weights, states)):
        expected_area = (1.0 - w) * q0.normalized_area + w * q1.normalized_area
        expected_size = q0.size ** (1.0 - w) * q1.size ** w
        with np.errstate(invalid="ignore", divide="ignore"):
            evenness = float(moved[k] / moved[-1] - u[k]) if moved[-1] > STILL else float("nan")
        result.append(KeyQuality(
            weight=float(w), self_intersection_points=100.0 * (s.self_intersection - worse_input),
            area_ratio=float(s.normalized_area / expected_area) if expected_area > 0 else float("nan"),
            clusters=s.clusters, extra_clusters=s.clusters - input_clusters, evenness=evenness,
            size_error=float(s.size / expected_size - 1.0) if expected_size > 0 else float("nan"),
            contact_gap=None if gaps is None or gaps[k] is None else float(gaps[k]), state=s))
    relative = lambda distance, q: distance / q.diagonal if q.diagonal > 0 else float("nan")  # noqa: E731
    timings = sequence.report.get("timings_ms", {})
    return SequenceQuality(
        method=str(sequence.report.get("method", "")), keys=tuple(result), source=q0, target=q1,
        source_hausdorff=relative(source_distance, q0), target_hausdorff=relative(target_distance, q1),
        output_vertices=int(sequence.vertex_count), input_vertices=int(source.vertex_count + target.vertex_count),
        engine_ms=timings.get("total"))


__all__ = ["AIMS", "Aims", "CLUSTER_DISTANCE", "STILL", "KeyQuality", "SequenceQuality", "StateQuality", "hausdorff",
           "measure", "measure_sequence", "measure_shape", "placed_target", "target_placement", "triangulate"]
