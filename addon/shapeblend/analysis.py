"""shapeblend.analyze: the offline shape analysis of Jain et al. 2012 §3.1, computed once and cached.

    analysis = shapeblend.analyze(shape)                 # parts, samples, frames, contacts, symmetry, hierarchy
    data = analysis.to_bytes()                           # store next to the .blend or inside it
    analysis = shapeblend.load_analysis(data, shape)     # InvalidInputError if the mesh changed since

Parts are indices 0..P-1 in every array and list; ``part_labels[p]`` is the label of part p (the
shape's own labels for segmentation "given", new labels 0..P-1 for "loose" and "automatic").

Documented behaviour on unusual input:
- one part: no contacts, symmetry kind "none" (the detectors need two parts), a one-level hierarchy;
- parts of no area: area 0, their distinct corners as samples (spacing 0), a frame with the floored
  singular values of eigen_transform.h;
- coincident duplicate parts: kept as separate parts, each in contact with the other;
- a mesh whose faces have no extent (all face vertices in one point): InvalidInputError;
- coordinates up to the Shape limit (1e30) are handled in float64; every tolerance is relative to
  the bounding-box diagonal, so results do not depend on the scale.
"""
from __future__ import annotations

import numbers
from typing import Callable, Optional

import numpy as np

from . import _core
from ._core import InvalidInputError
from .shape import Shape

__all__ = ["analyze", "ShapeAnalysis", "load_analysis", "SEGMENTATIONS"]

#: The part sources of analyze(segmentation=...).
SEGMENTATIONS = ("given", "loose", "automatic")

# The ranges the engine accepts (cpp/analysis/shape_analysis.cpp, validate_options).
_MAX_SDF_PARTS = 64
_MAX_SAMPLES = 1 << 20
_MAX_TRIALS = 1_000_000


class ShapeAnalysis:
    """The analysis of one shape. Every property returns a fresh copy (numpy arrays, plain lists
    and dicts); parts are indices 0..P-1.

    face_parts (F,) int32; part_labels (P,) int64; part_names {label: name} of the shape's names for
    these labels (empty for "loose"/"automatic" segmentations, whose labels are new); diagonal
    (bounding-box diagonal of the faces' vertices); areas (P,) float64; samples: P arrays (S_p, 3)
    float64; sample_triangles: P arrays (S_p,) int32 into the shape's fan triangulation;
    frames: P dicts {centre (3,), rotation (3, 3) whose rows are the principal directions,
    singular_values (3,)} of T = S R (p - c); contacts: list of (a, b, samples) with samples (n,)
    int32 indices into samples[a] lying within the contact distance of part b, both (a, b) and
    (b, a) listed; adjacency: P lists of touching parts; symmetry: dict {kind: "none" |
    "reflection" | "translation" | "rotation", normal, point (plane n.(x - point) = 0), offset,
    axis, centre (rotation about centre + t axis), angle (radians), support in [0, 1], partner
    (per part, -1 for none)}; hierarchy: list of levels (coarse to fine), each a list of node
    dicts {parts, parent, children, frame, symmetry, area}; mesh_hash (shape_hash of the analysed
    shape); timings_ms {segmentation, sampling, contacts, symmetry, hierarchy, total}; options
    (the keywords it was made with).
    """

    def __init__(self, core: "_core.ShapeAnalysis", part_names: dict):
        self._core = core
        self._part_names = dict(part_names)

    face_parts = property(lambda self: self._core.face_parts)
    part_labels = property(lambda self: self._core.part_labels)
    part_count = property(lambda self: self._core.part_count)
    part_names = property(lambda self: dict(self._part_names))
    triangle_count = property(lambda self: self._core.triangle_count)
    diagonal = property(lambda self: self._core.diagonal)
    areas = property(lambda self: self._core.areas)
    samples = property(lambda self: self._core.samples)
    sample_triangles = property(lambda self: self._core.sample_triangles)
    sample_spacing = property(lambda self: self._core.sample_spacing)
    frames = property(lambda self: self._core.frames)
    contacts = property(lambda self: self._core.contacts)
    adjacency = property(lambda self: self._core.adjacency)
    symmetry = property(lambda self: self._core.symmetry)
    hierarchy = property(lambda self: self._core.hierarchy)
    mesh_hash = property(lambda self: self._core.mesh_hash)
    timings_ms = property(lambda self: self._core.timings_ms)
    options = property(lambda self: self._core.options)

    def to_bytes(self) -> bytes:
        """The versioned binary form (magic b"SBAN", format version 3, little-endian; the layout is
        documented in cpp/analysis/serialization.cpp); load it with shapeblend.load_analysis."""
        return self._core.to_bytes()

    def __repr__(self):
        return (f"ShapeAnalysis({self.part_count} parts, {len(self._core.contacts) // 2} contacts, "
                f"symmetry {self.symmetry['kind']}, {len(self._core.hierarchy)} hierarchy levels)")


def analyze(shape: Shape, *, segmentation: str = "given", part_count: int = 6, smoothing: float = 0.26,
            spacing: float = 0.01, min_samples: int = 32, max_samples: int = 4096, contact_distance: float = 0.001,
            symmetry_support: float = 0.8, symmetry_trials: int = 400, seed: int = 0,
            progress: Optional[Callable[[float, str], Optional[bool]]] = None) -> ShapeAnalysis:
    """Analyses `shape` as Jain et al. 2012 §3.1.

    Two defaults are the paper's: the contact distance (0.1 % of the diagonal) and the symmetry
    support (80 %). The others are this implementation's: 6 automatic parts with CGAL's SDF smoothing
    0.26, a sample spacing of 1 % of the diagonal with 32 to 4096 samples a part, 400 RANSAC trials.

    segmentation: "given" (the shape's parts), "loose" (connected components: the paper's region
        growing) or "automatic" (CGAL's SDF segmentation, for single-piece meshes such as
        characters; UnsupportedError for meshes it cannot build, e.g. non-manifold ones).
    part_count, smoothing: the automatic segmentation's cluster count and smoothing lambda in [0, 1].
    spacing: sample spacing as a fraction of the bounding-box diagonal; a part of area A gets about
        A / (spacing * diagonal)^2 samples, clamped to [min_samples, max_samples].
    contact_distance: samples closer than this fraction of the diagonal to another part are its
        contact (paper: 0.1 %).
    symmetry_support: a symmetry kind is accepted at this support (paper: 80 %);
        symmetry_trials: RANSAC candidates per kind.
    seed: every random choice (sampling, RANSAC); the same seed gives the same analysis, bit for bit
        with every C++ standard library (the engine derives its uniform reals itself).
    progress: called as progress(fraction, stage); returning False cancels (CancelledError).
    """
    if not isinstance(shape, Shape):
        raise InvalidInputError(f"shape must be a shapeblend.Shape, got {type(shape).__name__}")
    if not isinstance(segmentation, str) or segmentation not in SEGMENTATIONS:
        raise InvalidInputError(f"segmentation must be one of {', '.join(map(repr, SEGMENTATIONS))}, "
                                f"got {segmentation!r}")
    min_samples = _integer(min_samples, "min_samples", 1, _MAX_SAMPLES)
    options = dict(
        segmentation=segmentation,
        part_count=_integer(part_count, "part_count", 1, _MAX_SDF_PARTS),
        smoothing=_real(smoothing, "smoothing", 0.0, 1.0),
        spacing=_real(spacing, "spacing", 0.0, 1.0, open_low=True,
                      hint="a fraction of the bounding-box diagonal, e.g. 0.01"),
        min_samples=min_samples,
        max_samples=_integer(max_samples, "max_samples", min_samples, _MAX_SAMPLES),
        contact_distance=_real(contact_distance, "contact_distance", 0.0, 1.0, open_low=True,
                               hint="a fraction of the bounding-box diagonal; the paper uses 0.001"),
        symmetry_support=_real(symmetry_support, "symmetry_support", 0.0, 1.0),
        symmetry_trials=_integer(symmetry_trials, "symmetry_trials", 1, _MAX_TRIALS),
        seed=_integer(seed, "seed", 0, 2**64 - 1),
    )
    if progress is not None and not callable(progress):
        raise InvalidInputError(f"progress must be a callable progress(fraction, stage) or None, "
                                f"got {type(progress).__name__}")
    core = _core.analyze(shape._core, progress=None if progress is None else _answer_as_bool(progress), **options)
    return ShapeAnalysis(core, _names(shape, core))


def load_analysis(data, shape: Shape) -> ShapeAnalysis:
    """The analysis stored by ShapeAnalysis.to_bytes(), for `shape`.

    Raises InvalidInputError when the data is not an analysis, is damaged or truncated, has another
    format version, or was made for another mesh (any change of vertices, polygons or parts):
    analyse the shape again then.
    """
    if not isinstance(shape, Shape):
        raise InvalidInputError(f"shape must be a shapeblend.Shape, got {type(shape).__name__}")
    if isinstance(data, (bytearray, memoryview)):
        data = bytes(data)
    if not isinstance(data, bytes):
        raise InvalidInputError(f"data must be the bytes of ShapeAnalysis.to_bytes(), got {type(data).__name__}")
    core = _core.analysis_from_bytes(data, shape._core)
    return ShapeAnalysis(core, _names(shape, core))


def _names(shape: Shape, core) -> dict:
    """The shape's part names for the analysis' labels (only given parts keep the shape's labels)."""
    if core.options["segmentation"] != "given":
        return {}
    return {int(label): shape.part_names[int(label)] for label in core.part_labels if int(label) in shape.part_names}


def _is_integer(value) -> bool:  # (also morph.py's argument checks)
    return isinstance(value, numbers.Integral) and not isinstance(value, (bool, np.bool_))


def _integer(value, what: str, lowest: int, highest: int) -> int:
    if not _is_integer(value) or not lowest <= int(value) <= highest:
        raise InvalidInputError(f"{what} must be an integer in [{lowest}, {highest}], got {value!r}")
    return int(value)


def _real(value, what: str, lowest: float, highest: float, open_low: bool = False, hint: str = "") -> float:
    interval = f"{'(' if open_low else '['}{lowest:g}, {highest:g}]"
    if isinstance(value, (bool, np.bool_)) or not isinstance(value, numbers.Real):
        raise InvalidInputError(f"{what} must be a number in {interval}, got {value!r}")
    number = float(value)
    if not (number > lowest if open_low else number >= lowest) or not number <= highest:
        raise InvalidInputError(f"{what} must lie in {interval}, got {value!r}" + (f" ({hint})" if hint else ""))
    return number


def _answer_as_bool(progress):
    """progress(fraction, stage) -> True to go on: None (no answer) continues, a false value cancels."""
    def call(fraction, stage):
        answer = progress(fraction, stage)
        return True if answer is None else bool(answer)
    return call
