"""The input of every morph: a polygon mesh whose faces are grouped into parts."""
from __future__ import annotations

from typing import Mapping, Sequence

import numpy as np

from . import _core
from ._core import InvalidInputError


class Shape:
    """A polygon mesh (n-gons allowed) with per-face part labels.

    Args:
        vertices: (V, 3) array of real numbers (converted to float64).
        faces: (F, k) integer array of k-gons (k >= 3), or a sequence of index sequences.
        parts: (F,) integer labels, one per face (any integers), or None for loose parts
            (connected components, as Blender's "Separate by Loose Parts").
        name: used in error messages.
        part_names: optional {label: name} for reports.
    """

    def __init__(self, vertices, faces, parts=None, *, name: str = "shape",
                 part_names: Mapping[int, str] | None = None):
        indices, offsets = _polygons(faces, name)
        self._init(vertices, indices, offsets, parts, name, part_names)

    @classmethod
    def from_polygons(cls, vertices, face_indices, face_offsets, parts=None, *, name: str = "shape",
                      part_names: Mapping[int, str] | None = None) -> "Shape":
        """Fast path: polygons as flat indices + (F+1,) offsets (as Blender's loops store them)."""
        shape = cls.__new__(cls)
        shape._init(vertices, _integers(face_indices, "face indices", name, ndim=1),
                    _integers(face_offsets, "face offsets", name, ndim=1), parts, name, part_names)
        return shape

    def _init(self, vertices, indices, offsets, parts, name, part_names):
        vertices = _real_matrix(vertices, name)
        _check_offsets(indices, offsets, name)
        labels = None if parts is None else _integers(parts, "parts", name, ndim=1)
        if labels is not None and len(offsets) >= 2 and len(labels) != len(offsets) - 1:
            # the engine reads an empty label array as "no labels": say so here instead
            raise InvalidInputError(f"{name}: got {len(labels)} part labels for {len(offsets) - 1} faces; give one "
                                    "label per face (or None for loose parts)")
        self._core = _core.Shape(str(name), vertices, indices, offsets, labels)
        self.part_names = dict(part_names or {})

    name = property(lambda self: self._core.name)
    vertices = property(lambda self: self._core.vertices, doc="(V, 3) float64")
    face_indices = property(lambda self: self._core.face_indices, doc="flat int32 polygon indices")
    face_offsets = property(lambda self: self._core.face_offsets, doc="(F+1,) int32")
    parts = property(lambda self: self._core.face_parts, doc="(F,) int32 part index 0..P-1 of each face")
    part_labels = property(lambda self: self._core.part_labels, doc="(P,) int64 label of each part")
    vertex_count = property(lambda self: self._core.vertex_count)
    face_count = property(lambda self: self._core.face_count)
    part_count = property(lambda self: self._core.part_count)

    def __repr__(self):
        return (f"Shape({self.name!r}: {self.vertex_count} vertices, {self.face_count} faces, "
                f"{self.part_count} parts)")


def read_mesh(path: str, *, parts: str = "groups") -> Shape:
    """Reads an OBJ (its `o`/`g` groups become parts) or an OFF/PLY/STL file.

    parts: "groups" (OBJ groups, the default) or "loose" (connected components).
    """
    if parts not in ("groups", "loose"):
        raise InvalidInputError(f"parts must be 'groups' or 'loose', got {parts!r}")
    data = _core.read_mesh_file(str(path))
    names = dict(enumerate(data["part_names"])) if parts == "groups" else None
    return Shape.from_polygons(data["vertices"], data["face_indices"], data["face_offsets"],
                               data["parts"] if parts == "groups" else None, name=str(path), part_names=names)


# ---- validation: say what was received, before the engine sees it -------------------------

#: Largest accepted |coordinate|: keys are float32 (max 3.4e38) and a key may reach a few times
#: the shapes' extent (sizes interpolate, centres are added), so stay well inside that range.
MAX_COORDINATE = 1e30


def _describe(value) -> str:
    array = np.asarray(value) if not isinstance(value, np.ndarray) else value
    return f"an array of shape {array.shape} and dtype {array.dtype}"


def _real_matrix(values, name: str) -> np.ndarray:
    try:
        array = np.asarray(values)
    except Exception as error:  # ragged lists and the like
        raise InvalidInputError(f"{name}: vertices must be a (V, 3) array of numbers ({error})") from None
    if array.dtype == bool or not (np.issubdtype(array.dtype, np.integer) or np.issubdtype(array.dtype, np.floating)):
        raise InvalidInputError(f"{name}: vertices must be real numbers, got {_describe(array)}")
    if array.size == 0 and (array.ndim == 1 or (array.ndim == 2 and array.shape[0] == 0)):
        raise InvalidInputError(f"{name}: the mesh has no vertices (got {_describe(array)}); give a (V, 3) array "
                                "of vertex positions and the faces that use them")
    if array.ndim != 2 or array.shape[1] != 3:
        raise InvalidInputError(f"{name}: vertices must have shape (V, 3), got {_describe(array)}")
    with np.errstate(over="ignore", invalid="ignore"):
        result = np.ascontiguousarray(array, dtype=np.float64)
        largest = max(float(result.max(initial=0.0)), -float(result.min(initial=0.0)))  # NaN/inf: look closer
        if not np.isfinite(largest):
            finite = np.isfinite(result)
            largest = float(np.abs(result[finite]).max()) if finite.any() else 0.0
    if largest > MAX_COORDINATE:
        raise InvalidInputError(f"{name}: a vertex coordinate is {largest:.3g}; shape keys store float32, so "
                                f"coordinates must lie within +-{MAX_COORDINATE:.0e}: scale the model down")
    return result  # NaN and infinity are reported by the engine, with the first bad vertex


def _integers(values, what: str, name: str, ndim: int) -> np.ndarray:
    try:
        array = np.asarray(values)
    except Exception as error:
        raise InvalidInputError(f"{name}: {what} must be an array of integers ({error})") from None
    if array.size == 0 and array.dtype != object:
        array = array.astype(np.int64)
    if array.dtype == bool or not np.issubdtype(array.dtype, np.integer):
        raise InvalidInputError(f"{name}: {what} must be integers, got {_describe(array)}")
    if array.ndim != ndim:
        raise InvalidInputError(f"{name}: {what} must be {ndim}-D, got {_describe(array)}")
    if array.dtype == np.uint64 and array.size and array.max() > np.iinfo(np.int64).max:
        raise InvalidInputError(f"{name}: {what} contain values beyond the int64 range")
    return np.ascontiguousarray(array, dtype=np.int64)


def _check_offsets(indices: np.ndarray, offsets: np.ndarray, name: str) -> None:
    """Offsets outside [0, #indices] can never be valid; refusing them here also keeps their
    differences (which the engine checks next) from overflowing int64."""
    if offsets.size and (offsets.min() < 0 or offsets.max() > len(indices)):
        raise InvalidInputError(f"{name}: face offsets must lie in [0, {len(indices)}] (the number of face indices), "
                                f"got values from {offsets.min()} to {offsets.max()}")


def _polygons(faces, name: str) -> tuple[np.ndarray, np.ndarray]:
    """(F, k) integer array or a sequence of index sequences -> (flat indices, offsets)."""
    if isinstance(faces, np.ndarray) and faces.dtype != object:
        array = _integers(faces, "faces", name, ndim=2)
        if array.shape[0] and array.shape[1] < 3:
            raise InvalidInputError(f"{name}: faces need at least 3 vertices each, got {_describe(faces)}")
        count, size = array.shape
        return array.reshape(-1), np.arange(count + 1, dtype=np.int64) * size
    if (not isinstance(faces, Sequence) and not isinstance(faces, np.ndarray)) or \
            (isinstance(faces, np.ndarray) and faces.ndim == 0):
        received = f"a 0-d array {faces!r}" if isinstance(faces, np.ndarray) else type(faces).__name__
        raise InvalidInputError(f"{name}: faces must be an (F, k) integer array or a list of index lists, "
                                f"got {received}")
    polygons = [_integers(face, f"face {i}", name, ndim=1) for i, face in enumerate(faces)]
    offsets = np.zeros(len(polygons) + 1, dtype=np.int64)
    np.cumsum([len(p) for p in polygons], out=offsets[1:])
    indices = np.concatenate(polygons) if polygons else np.zeros(0, dtype=np.int64)
    return indices, offsets
