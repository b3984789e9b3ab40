"""Surface correspondence of two closed genus-0 shapes (numpy only, no bpy).

A feature-aligned, fold-free cross-parameterization (issue 13): each shape's extremities (tips of limbs, head, tail)
are found and matched, both surfaces are laid out on the (2,2,2,2) Euclidean orbifold with four matched pairs as
cones (Aigerman & Lipman 2015, "Orbifold Tutte embeddings"), the other pairs are aligned by a group-equivariant flow,
and every vertex of one shape is located on the other by walks with exact predicates::

    import shapeblend
    from shapeblend.correspondence import cross_parameterize
    cow, camel = shapeblend.read_mesh("cow.off"), shapeblend.read_mesh("camel.off")   # upright, in one frame
    c = cross_parameterize(cow, camel)
    c.a_to_b_positions()      # (VA, 3): where each cow vertex lies on the camel
    c.pairs                   # the matched features: a, b, cost, pass, cone, residuals
    c.map_points(triangles, barycentric, to="b")   # any points of the cow's triangles onto the camel
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Callable, Sequence

import numpy as np

from . import _core
from ._core import InvalidInputError
from .shape import Shape

WEIGHTS = ("mean_value", "symmetric_mean_value", "uniform")


@dataclass
class Correspondence:
    """The result of cross_parameterize. Triangles are the shapes' polygons fan-triangulated (triangles_a/_b, with
    the polygon of each triangle in triangle_face_a/_b)."""

    a: Shape
    b: Shape
    _result: object

    @property
    def report(self) -> dict:
        """features_a/_b, pairs, cones, diagnostics (inverted triangles, smallest layout area, flow progress, ...) and
        timings_ms per stage."""
        return self._result.report

    @property
    def pairs(self) -> list[dict]:
        return self.report["pairs"]

    triangles_a = property(lambda self: self._result.triangles_a, doc="(TA, 3) int32")
    triangles_b = property(lambda self: self._result.triangles_b, doc="(TB, 3) int32")
    triangle_face_a = property(lambda self: self._result.triangle_face_a, doc="(TA,) polygon of each triangle")
    triangle_face_b = property(lambda self: self._result.triangle_face_b, doc="(TB,) polygon of each triangle")
    a_to_b = property(lambda self: self._result.a_to_b, doc="(triangles (VA,), barycentric (VA, 3)) on B")
    b_to_a = property(lambda self: self._result.b_to_a, doc="(triangles (VB,), barycentric (VB, 3)) on A")
    layout_a = property(lambda self: self._result.layout_a, doc="(TA, 3, 2) per-corner orbifold layout")
    layout_b = property(lambda self: self._result.layout_b, doc="(TB, 3, 2) per-corner orbifold layout")

    def a_to_b_positions(self) -> np.ndarray:
        """(VA, 3): the point of B where each vertex of A lands."""
        return _positions(self.b.vertices, self.triangles_b, *self.a_to_b)

    def b_to_a_positions(self) -> np.ndarray:
        """(VB, 3): the point of A where each vertex of B lands."""
        return _positions(self.a.vertices, self.triangles_a, *self.b_to_a)

    def map_points(self, triangles, barycentric, *, to: str = "b") -> tuple[np.ndarray, np.ndarray]:
        """Maps surface points given as triangle ids (P,) of the source's triangles and barycentric weights (P, 3)
        (non-negative, summing to 1) onto the other shape (to="b": from A to B; to="a": from B to A).
        Returns (triangles (P,) int32, barycentric (P, 3))."""
        if to not in ("a", "b"):
            raise InvalidInputError(f"to must be 'a' or 'b', got {to!r}")
        source_triangles = self.triangles_a if to == "b" else self.triangles_b
        tri = np.asarray(triangles)
        if tri.ndim != 1 or not np.issubdtype(tri.dtype, np.integer):
            raise InvalidInputError(f"triangles must be a 1-D integer array, got shape {tri.shape} and dtype {tri.dtype}")
        if tri.size and (tri.min() < 0 or tri.max() >= len(source_triangles)):
            raise InvalidInputError(f"triangle ids must lie in [0, {len(source_triangles)}), got {tri.min()}..{tri.max()}")
        w = np.asarray(barycentric, dtype=np.float64)
        if w.shape != (len(tri), 3):
            raise InvalidInputError(f"barycentric must have shape ({len(tri)}, 3), got {w.shape}")
        return self._result.map_points(to == "b", tri.astype(np.int32).tolist(), np.ascontiguousarray(w))


def _positions(V, T, triangles, weights) -> np.ndarray:
    V, T = np.asarray(V), np.asarray(T)
    return np.einsum("pk,pkd->pd", weights, V[T[triangles]])


def _shape(value, name: str) -> Shape:
    if isinstance(value, Shape):
        return value
    if isinstance(value, (tuple, list)) and len(value) == 2:
        return Shape(value[0], value[1], name=name)
    raise InvalidInputError(f"{name} must be a shapeblend.Shape or a (vertices (V, 3), faces (F, k)) pair, got "
                            f"{type(value).__name__}")


def _landmarks(landmarks, a: Shape, b: Shape) -> list[tuple[int, int]]:
    if landmarks is None:
        return []
    array = np.asarray(landmarks)
    if array.size == 0:
        return []
    if array.ndim != 2 or array.shape[1] != 2 or not np.issubdtype(array.dtype, np.integer):
        raise InvalidInputError(f"landmarks must be (L, 2) integer vertex pairs (vertex of a, vertex of b), got an "
                                f"array of shape {array.shape} and dtype {array.dtype}")
    if (array[:, 0] < 0).any() or (array[:, 0] >= a.vertex_count).any() or (array[:, 1] < 0).any() or \
            (array[:, 1] >= b.vertex_count).any():
        raise InvalidInputError(f"landmarks name vertices outside the shapes ({a.vertex_count} and {b.vertex_count} "
                                "vertices)")
    return [(int(i), int(j)) for i, j in array]


def cross_parameterize(a, b, landmarks: Sequence[Sequence[int]] | None = None, *, feature_sources: int = 16,
                       feature_radius: float = 0.12, minimum_features: int = 4, match_threshold: float = 0.2,
                       second_pass: bool = True, second_pass_threshold: float = 0.08,
                       weights: str = "symmetric_mean_value", sigma: float = 0.1, cone_candidates: int = 1, threads: int = 2,
                       progress: Callable[[float, str], bool | None] | None = None) -> Correspondence:
    """Feature-aligned, fold-free correspondence between two closed genus-0 shapes in one frame (upright; the
    automatic features are matched by position, then by geodesic distances to the pairs so far).

    Args:
        a, b: Shape (one closed genus-0 surface each; polygons are fan-triangulated) or (vertices, faces) pairs.
        landmarks: (L, 2) pairs (vertex of a, vertex of b) that must correspond; kept first, always aligned.
        feature_sources, feature_radius, minimum_features: the extremity detection (AGD sources, the geodesic radius
            of a local maximum as a fraction of 2·max AGD, the farthest-point top-up).
        match_threshold: automatic pairs kept below this distance (× diagonal), but at least four pairs.
        second_pass, second_pass_threshold: match the features left over by their geodesic distances to the pairs.
        weights: "symmetric_mean_value" (Floater's mean-value weights symmetrized, solved by Cholesky: the default),
            "mean_value" (as they are, a sparse LU: 2–2.5× slower) or "uniform".
        sigma: width of the flow's Gaussian kernel in orbifold units (the square's side is 1).
        cone_candidates: cone sets tried (the one with the thickest smallest layout triangle wins).
        threads: 2 runs the two shapes' stages side by side.
        progress: progress(fraction, stage) -> False cancels (CancelledError).
    Raises:
        UnsupportedError for shapes that are not closed genus-0 surfaces, or with fewer than four matched features.
    """
    a, b = _shape(a, "a"), _shape(b, "b")
    if weights not in WEIGHTS:
        raise InvalidInputError(f"weights must be one of {WEIGHTS}, got {weights!r}")
    for name, value in (("feature_sources", feature_sources), ("minimum_features", minimum_features),
                        ("cone_candidates", cone_candidates), ("threads", threads)):
        if int(value) != value or value < (0 if name == "minimum_features" else 1):
            raise InvalidInputError(f"{name} must be a positive integer, got {value!r}")
    for name, value in (("feature_radius", feature_radius), ("sigma", sigma)):
        if not (value > 0):
            raise InvalidInputError(f"{name} must be positive, got {value!r}")
    result = _core.cross_parameterize(a._core, b._core, landmarks=_landmarks(landmarks, a, b),
                                    feature_sources=int(feature_sources), feature_radius=float(feature_radius),
                                    minimum_features=int(minimum_features), match_threshold=float(match_threshold),
                                    second_pass=bool(second_pass), second_pass_threshold=float(second_pass_threshold),
                                    weights=weights, sigma=float(sigma), cone_candidates=int(cone_candidates),
                                    threads=int(threads), progress=progress)
    return Correspondence(a, b, result)
