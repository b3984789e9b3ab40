"""Typing stubs of shapeblend._core, the native engine (bindings/*.cpp). Use the `shapeblend` package,
which validates input first; tests/python/test_stubs.py checks these names and signatures against the
built module."""
from __future__ import annotations

from collections.abc import Callable, Sequence
from typing import Any, Optional

import numpy as np
import numpy.typing as npt

Progress = Optional[Callable[[float, str], Optional[bool]]]
Float64Array = npt.NDArray[np.float64]
Float32Array = npt.NDArray[np.float32]
Int32Array = npt.NDArray[np.int32]
Int64Array = npt.NDArray[np.int64]


class Error(Exception):
    """Base class of shapeblend's errors."""


class InvalidInputError(Error, ValueError):
    """Bad input values: the message says what was received and what to do."""


class UnsupportedError(Error, RuntimeError):
    """Valid input that the chosen method cannot handle."""


class CancelledError(Error):
    """The work was cancelled through the progress callback."""


class Shape:
    """A validated polygon mesh with per-face parts (engine side of shapeblend.Shape)."""

    def __init__(self, name: str, vertices: Float64Array, face_indices: Int64Array, face_offsets: Int64Array,
                 parts: Optional[Int64Array] = None) -> None: ...
    @property
    def name(self) -> str: ...
    @property
    def vertices(self) -> Float64Array: ...
    @property
    def face_indices(self) -> Int32Array: ...
    @property
    def face_offsets(self) -> Int32Array: ...
    @property
    def face_parts(self) -> Int32Array: ...
    @property
    def part_labels(self) -> Int64Array: ...
    @property
    def vertex_count(self) -> int: ...
    @property
    def face_count(self) -> int: ...
    @property
    def part_count(self) -> int: ...


class ShapeAnalysis:
    """The offline analysis of one shape (Jain et al. 2012 §3.1); every property returns a copy."""

    def to_bytes(self) -> bytes: ...
    @property
    def face_parts(self) -> Int32Array: ...
    @property
    def part_labels(self) -> Int64Array: ...
    @property
    def part_count(self) -> int: ...
    @property
    def triangle_count(self) -> int: ...
    @property
    def diagonal(self) -> float: ...
    @property
    def areas(self) -> Float64Array: ...
    @property
    def samples(self) -> list[Float64Array]: ...
    @property
    def sample_triangles(self) -> list[Int32Array]: ...
    @property
    def sample_spacing(self) -> Float64Array: ...
    @property
    def frames(self) -> list[dict[str, Any]]: ...
    @property
    def contacts(self) -> list[tuple[int, int, Int32Array]]: ...
    @property
    def adjacency(self) -> list[list[int]]: ...
    @property
    def symmetry(self) -> dict[str, Any]: ...
    @property
    def hierarchy(self) -> list[list[dict[str, Any]]]: ...
    @property
    def mesh_hash(self) -> int: ...
    @property
    def timings_ms(self) -> dict[str, float]: ...
    @property
    def options(self) -> dict[str, Any]: ...


class RecombinePlan:
    """A planned recombination (Jain et al. 2012 §3.2): the in-between at any weight in milliseconds."""

    def evaluate(self, w: float, out: Optional[Float32Array] = None,
                 matrix: Optional[npt.ArrayLike] = None) -> Float32Array:
        """(N, 3) float32 positions at weight w in [0, 1]; out: an (N, 3) float32 array to write into;
        matrix: a 4x4 transform applied to them."""
    @property
    def vertex_count(self) -> int: ...
    @property
    def blend_count(self) -> int: ...


class SmoothPlan:
    """A planned smooth blend (seed 002): the I-mesh's slice at any blend value in one pass."""

    def evaluate(self, w: float, out: Optional[Float32Array] = None,
                 matrix: Optional[npt.ArrayLike] = None) -> Float32Array:
        """(N, 3) float32: the slice at blend value w in [0, 1]; out: an (N, 3) float32 array to write into;
        matrix: a 4x4 transform applied to them."""
    @property
    def vertex_count(self) -> int: ...
    @property
    def key_times(self) -> list[float]: ...


class ContourBlend:
    """The I-mesh of a 2D contour blend (seed 002 §2.1, Fig. 1c): triangles in (x, y, t) whose slice at t = w is
    the blended contour set. Made by blend_contours."""

    @property
    def vertices(self) -> Float64Array:
        """(N, 3) float64: x, y and the blending axis t"""
    @property
    def triangles(self) -> Int32Array:
        """(F, 3) int32"""
    @property
    def diagonals(self) -> npt.NDArray[np.int8]:
        """(F,) int8: per triangle its edge (e, e + 1) that is a strip quad's diagonal, or -1"""
    @property
    def key_of(self) -> Int32Array:
        """(N,) int32: the key whose contour a vertex lies on, -1 for the free vertices"""
    @property
    def key_times(self) -> list[float]: ...
    @property
    def loop_pairs(self) -> list[list[tuple[int, int]]]:
        """per span, the related loops (loop of the lower key, loop of the upper key)"""
    @property
    def report(self) -> dict[str, Any]: ...
    def slice(self, w: float) -> list[Float64Array]:
        """The blended contours at w in [0, 1]: closed (n, 2) float64 loops, outer boundaries counter-clockwise,
        holes clockwise. Releases the GIL."""


def blend_contours(keys: Sequence[Sequence[npt.ArrayLike]], key_times: Sequence[float], *, subdivision: int = 2,
                   optimize: bool = True, loop_pairs: Optional[Sequence[Sequence[tuple[int, int]]]] = None,
                   sharp: Optional[Sequence[Sequence[npt.ArrayLike]]] = None, sweep_axis: int = -1,
                   sweep_strength: float = 0.0, pulls: Sequence[tuple[float, float, float, float, float, float]] = []
                   ) -> ContourBlend:
    """The I-mesh of a 2D contour blend (seed 002 §2.1); use shapeblend.blend_contours, which validates first."""


def check_contours(loops: Sequence[npt.ArrayLike]) -> None:
    """Raises InvalidInputError unless the closed (n, 2) loops form a valid key shape (simple loops of non-zero
    area, no two crossing or touching)."""


def sliceable_contour_imesh(vertices: npt.ArrayLike, triangles: npt.ArrayLike, key_times: Sequence[float], *,
                            sweep_axis: int = -1, sweep_strength: float = 0.0,
                            diagonals: Sequence[int] = []) -> ContourBlend:
    """A stored I-mesh ((N, 3) x, y, t; (F, 3) triangles) made sliceable again; use contours.sliceable_imesh."""


def read_mesh_file(path: str) -> dict[str, Any]: ...


def shape_hash(shape: Shape) -> int: ...


def analyze(shape: Shape, *, segmentation: str = 'given', part_count: int = 6, smoothing: float = 0.26,
            spacing: float = 0.01, min_samples: int = 32, max_samples: int = 4096, contact_distance: float = 0.001,
            symmetry_support: float = 0.8, symmetry_trials: int = 400, seed: int = 0,
            progress: Progress = None) -> ShapeAnalysis: ...


def analysis_from_bytes(data: bytes, shape: Shape) -> ShapeAnalysis: ...


def hausdorff_distance(X: Float64Array, Y: Float64Array) -> float: ...


def match_parts(source: Sequence[npt.ArrayLike], target: Sequence[npt.ArrayLike],
                similarity_threshold: float) -> list[tuple[int, int, float]]: ...


def morph_vertex_blend(source: Shape, target: Shape, weights: Sequence[float], *, alignment: str = 'pca',
                       max_rotation: float = 45.0, placement: str = 'upright', up: npt.ArrayLike = (0.0, 0.0, 1.0),
                       size: str = 'shape', similarity_threshold: float = 0.25, samples_per_part: int = 400,
                       blend_parts: Optional[Sequence[int]] = None, relink: bool = True, basic_part: str = 'largest',
                       set_tolerance: float = 0.01, seed: int = 0, matching: str = 'groups',
                       pairs: Optional[list[tuple[list[int], list[int]]]] = None, progress: Progress = None) -> dict[str, Any]: ...


def morph_recombine(shapes: Sequence[Shape], analyses: Sequence[ShapeAnalysis], weights: Sequence[float], *,
                    alignment: str = 'pca', max_rotation: float = 45.0, placement: str = 'upright',
                    up: npt.ArrayLike = (0.0, 0.0, 1.0), size: str = 'shape', order: str = 'centred_by_size',
                    symmetric_switch: bool = True, brush: Sequence[int] = [], enforce_contacts: bool = True,
                    seed: int = 0, progress: Progress = None) -> dict[str, Any]:
    """Jain et al. 2012 §3.2 recombination; for two shapes report["contact_gaps"] is, per key, the largest gap of
    the enforced contacts (all but the conflicting ones) measured on the surfaces, in the key's world units, and
    report["contact_gaps_relative"] the same as a fraction of the source's bounding-box diagonal at the key's
    scale (compare with the analysis's contact_distance, 0.001 by default)."""


def morph_spherical(source: Shape, target: Shape, weights: Sequence[float], *, alignment: str = 'pca',
                    max_rotation: float = 45.0, placement: str = 'upright', up: npt.ArrayLike = (0.0, 0.0, 1.0),
                    size: str = 'shape', similarity_threshold: float = 0.25, samples_per_part: int = 400,
                    blend_parts: Optional[Sequence[int]] = None, relink: bool = True, basic_part: str = 'largest',
                    set_tolerance: float = 0.01, normalize_parts: bool = True, fill_holes: bool = True,
                    vertex_blend_fallback: bool = False, relaxation_sweeps: int = 50, topology: str = 'combined',
                    landmarks: Sequence[tuple[int, int]] = [], refinement_tolerance: float = 0.005,
                    refinement_rounds: int = 10, seed: int = 0, matching: str = 'groups',
                    pairs: Optional[list[tuple[list[int], list[int]]]] = None, progress: Progress = None) -> dict[str, Any]: ...


def spherical_parameterization(vertices: npt.ArrayLike, triangles: npt.ArrayLike,
                               relaxation_sweeps: int = 50) -> dict[str, Any]: ...


def morph_smooth(keys: Sequence[Shape], weights: Sequence[float], *, key_times: Sequence[float] = [],
                 alignment: str = 'pca', max_rotation: float = 45.0, placement: str = 'upright',
                 up: npt.ArrayLike = (0.0, 0.0, 1.0), size: str = 'shape', similarity_threshold: float = 0.25,
                 layers: int = 41, surface_smoothness: float = 200.0, detail_transfer: bool = True,
                 detail_smoothing: float = -1.0, landmarks: Sequence[Sequence[int]] = [],
                 landmark_bulges: Sequence[Sequence[npt.ArrayLike]] = [], landmark_level: int = -1,
                 align_landmarks: bool = True, pulls: Sequence[tuple[int, int, float, npt.ArrayLike, int]] = [],
                 sharp_edges: Optional[Sequence[Any]] = None, warp: Sequence[float] = [], sweep_axis: int = -1,
                 sweep_strength: float = 0.5, fill_holes: bool = True, relaxation_sweeps: int = 50,
                 topology: str = 'combined', refinement_tolerance: float = 0.005, seed: int = 0,
                 matching: str = 'groups', pairs: Optional[list[tuple[list[int], list[int]]]] = None,
                 progress: Progress = None) -> dict[str, Any]: ...


# ---- quality (bind_quality.cpp): the quality benchmark's measurements and test surfaces ----

def measure_state(vertices: npt.ArrayLike, triangles: npt.ArrayLike, labels: Optional[npt.ArrayLike] = None, *,
                  cluster_distance: float = 0.01) -> dict[str, Any]:
    """One mesh state: self-intersection share, visible area, diagonal, pieces, clusters, centre, size."""
def surface_hausdorff_distance(vertices_a: npt.ArrayLike, triangles_a: npt.ArrayLike, vertices_b: npt.ArrayLike,
                               triangles_b: npt.ArrayLike, *, samples: int = 5000, max_corners: int = 200000,
                               seed: int = 0) -> float:
    """Symmetric Hausdorff distance of two triangle meshes' visible surfaces."""
def mesh_capsule_union(capsules: npt.ArrayLike, *, edge_length: float = 0.05, blend: float = 0.05,
                       facet_angle: float = 25.0, seed: int = 0) -> tuple[Float64Array, Int32Array]:
    """Closed surface of a smooth union of capsules (C, 8) (CGAL Mesh_3): (vertices, triangles)."""
def remesh_isotropic(vertices: npt.ArrayLike, triangles: npt.ArrayLike, edge_length: float, *,
                     iterations: int = 3) -> tuple[Float64Array, Int32Array]:
    """CGAL isotropic remeshing of a manifold triangle mesh."""
def locate_on_surface(vertices: npt.ArrayLike, triangles: npt.ArrayLike,
                      points: npt.ArrayLike) -> tuple[Int32Array, Float64Array, Float64Array]:
    """Closest triangle (P,), barycentric coordinates (P, 3) and distance (P,) of each point."""


# ---- correspondence (bind_correspondence.cpp) ----

class CrossParameterization:
    """A feature-aligned, fold-free cross-parameterization of two closed genus-0 shapes."""

    @property
    def report(self) -> dict[str, Any]: ...
    @property
    def triangles_a(self) -> Int32Array: ...
    @property
    def triangles_b(self) -> Int32Array: ...
    @property
    def triangle_face_a(self) -> Int32Array: ...
    @property
    def triangle_face_b(self) -> Int32Array: ...
    @property
    def a_to_b(self) -> tuple[Int32Array, Float64Array]: ...
    @property
    def b_to_a(self) -> tuple[Int32Array, Float64Array]: ...
    @property
    def positions_a(self) -> Float64Array: ...
    @property
    def positions_b(self) -> Float64Array: ...
    @property
    def layout_a(self) -> Float64Array: ...
    @property
    def layout_b(self) -> Float64Array: ...
    @property
    def cut_a(self) -> Int32Array: ...
    @property
    def cut_b(self) -> Int32Array: ...
    def map_points(self, a_to_b: bool, triangles: Sequence[int],
                   barycentric: npt.ArrayLike) -> tuple[Int32Array, Float64Array]:
        """Surface points (triangle (P,), barycentric (P, 3)) of one side mapped to the other."""


def cross_parameterize(a: Shape, b: Shape, *, landmarks: Sequence[tuple[int, int]] = [], feature_sources: int = 16,
                       feature_radius: float = 0.12, minimum_features: int = 4, match_threshold: float = 0.2,
                       second_pass: bool = True, second_pass_threshold: float = 0.08,
                       weights: str = 'symmetric_mean_value', sigma: float = 0.1, cone_candidates: int = 1,
                       threads: int = 2, progress: Progress = None) -> CrossParameterization:
    """Feature-aligned, fold-free cross-parameterization (Aigerman & Lipman 2015's orbifold Tutte embedding)."""
