"""The analysis cache: each model is analysed once, and its analysis is kept inside the .blend.

Format and location
-------------------
One Text data-block per analysis, named ``.shapeblend_analysis.<mesh hash>.<options key>``:

* ``<mesh hash>``: 16 hex digits of the engine's shape hash (``ShapeAnalysis.mesh_hash``) over the
  model's world-space vertices (bit for bit), polygons and part labels, so any edit, move or change
  of part source gives a new name;
* ``<options key>``: 8 hex digits of a SHA-1 over every option of ``shapeblend.analyze`` (the
  panel's and the engine's defaults for the others; part count and smoothing only for the automatic
  segmentation) and the add-on's version (a new release analyses again);
* the analysis itself: the bytes of ``ShapeAnalysis.to_bytes()`` (versioned, validated by
  ``shapeblend.load_analysis`` against the mesh) in the Text's custom property
  ``"shapeblend_analysis"`` (a byte string: no encoding cost, exact);
* ``text["shapeblend_cache"]``: {format, mesh_hash, options (JSON), owners (names of the models that
  use it), size, blender}; the Text's body is a readable note saying the same.

Texts get a fake user, so they are saved with the file, and they are ordinary data-blocks, so undo
and redo keep them in step with the previews they were built with. The leading dot keeps them out
of Blender's data-block menus. Each model owns one entry: analysing a changed model replaces its
previous entry (entries no model owns any more are removed); a duplicated, unchanged model shares
the entry of its original.

Optionally (``cache_next_to_blend``) every entry is also written to
``<folder of the .blend>/<file name>.shapeblend_cache/<mesh hash>.<options key>.sban`` (the raw bytes),
read back when the .blend holds no entry; the file is best effort (an unsaved file or a read-only
folder only skip it).
"""
from __future__ import annotations

import hashlib
import inspect
import json
import os
import time
from dataclasses import dataclass
from typing import Callable, Optional

import bpy

from . import _core, mesh_io
from ._core import InvalidInputError
from .analysis import ShapeAnalysis, analyze, load_analysis
from .props import analyze_keywords, read_settings

#: analyze's own defaults (min_samples, symmetry_trials, ...): part of every key, so a release that
#: changes one does not serve analyses made with the old value.
ENGINE_DEFAULTS = {name: parameter.default for name, parameter in inspect.signature(analyze).parameters.items()
                   if parameter.default is not inspect.Parameter.empty and name != "progress"}

FORMAT = 1
PREFIX = ".shapeblend_analysis."
DATA_PROPERTY = "shapeblend_analysis"
META_PROPERTY = "shapeblend_cache"
FILE_SUFFIX = ".sban"


@dataclass
class CachedAnalysis:
    """What get_or_analyze returns: the analysis and the model as read (the caller owns
    `read.mesh`: use it or remove it)."""
    analysis: ShapeAnalysis
    read: mesh_io.ReadModel
    key: str  # the cache entry's name
    from_cache: bool
    where: str  # "blend", "file" (next to the .blend) or "engine" (analysed now)
    seconds: float  # analysing, or loading from the cache


# ---- keys -------------------------------------------------------------------------------

def full_options(keywords: dict) -> dict:
    """`keywords` completed with analyze's defaults: every option the analysis depends on."""
    return {**ENGINE_DEFAULTS, **keywords}


def options_key(keywords: dict) -> str:
    """8 hex digits of the analyze options that change the result (and of the add-on's version)."""
    from . import __version__
    relevant = full_options(keywords)
    relevant.pop("progress", None)
    relevant["version"] = __version__
    if relevant.get("segmentation") != "automatic":  # only the SDF segmentation uses them
        relevant.pop("part_count", None)
        relevant.pop("smoothing", None)
    text = json.dumps({k: relevant[k] for k in sorted(relevant)}, sort_keys=True)
    return hashlib.sha1(text.encode()).hexdigest()[:8]


def mesh_hash(shape) -> int:
    """The engine's 64-bit hash of the shape (the one ShapeAnalysis.mesh_hash records)."""
    return int(_core.shape_hash(shape._core))


def entry_name(hash_value: int, options: str) -> str:
    return f"{PREFIX}{hash_value:016x}.{options}"


# ---- entries inside the .blend --------------------------------------------------------------

def entries() -> list:
    """The cache's Text data-blocks."""
    return [text for text in bpy.data.texts if text.name.startswith(PREFIX) and META_PROPERTY in text]


def _owners(text) -> list[str]:
    return [str(name) for name in text[META_PROPERTY].get("owners", [])]


def _set_owners(text, owners: list[str]):
    meta = text[META_PROPERTY]
    meta["owners"] = sorted(set(owners))


def load_entry(name: str, shape) -> Optional[ShapeAnalysis]:
    """The analysis stored as `name` for `shape`, or None if there is none or it does not load
    (damaged, another format, another mesh: such an entry is removed)."""
    text = bpy.data.texts.get(name)
    if text is None or DATA_PROPERTY not in text:
        return None
    try:
        return load_analysis(bytes(text[DATA_PROPERTY]), shape)
    except InvalidInputError:
        _remove_text(text)
        return None


def store_entry(name: str, analysis: ShapeAnalysis, owner: str, keywords: dict, data: bytes | None = None):
    """Writes the analysis as the Text `name` (replacing one of that name) owned by `owner`."""
    data = analysis.to_bytes() if data is None else data
    text = bpy.data.texts.get(name) or bpy.data.texts.new(name)
    text.use_fake_user = True  # saved even though nothing uses it
    text.from_string(_note(owner, analysis, keywords, len(data)))
    text[DATA_PROPERTY] = data
    text[META_PROPERTY] = {
        "format": FORMAT, "mesh_hash": f"{analysis.mesh_hash:016x}",
        "options": json.dumps(full_options(keywords), sort_keys=True), "owners": [owner], "size": len(data),
        "blender": bpy.app.version_string,
    }
    return text


def _note(owner: str, analysis: ShapeAnalysis, keywords: dict, size: int) -> str:
    return "\n".join([
        "Shapeblend analysis cache entry: do not edit (delete it to analyse again).",
        f"model: {owner}",
        f"mesh hash: {analysis.mesh_hash:016x}",
        f"options: {json.dumps(full_options(keywords), sort_keys=True)}",
        f"result: {analysis!r}",
        f"data: {size} bytes of ShapeAnalysis.to_bytes() in this text's custom property '{DATA_PROPERTY}'",
        "",
    ])


def claim(name: str, owner: str):
    """Makes `owner` use the entry `name` and drops its other entries (removing entries left
    without owners, and entries of models that no longer exist)."""
    for text in entries():
        owners = _owners(text)
        if text.name == name:
            kept = [o for o in owners if o != owner and _model_exists(o)] + [owner]
            if sorted(kept) != sorted(owners):
                _set_owners(text, kept)
            continue
        kept = [o for o in owners if o != owner and _model_exists(o)]
        if not kept:
            _remove_text(text)
        elif kept != owners:
            _set_owners(text, kept)


def _model_exists(name: str) -> bool:
    return name in bpy.data.objects or name in bpy.data.collections


def _remove_text(text):
    name = text.name
    bpy.data.texts.remove(text)
    path = file_path(name[len(PREFIX):])
    if path and os.path.isfile(path):
        try:
            os.remove(path)
        except OSError:
            pass


def clear(owner: str | None = None) -> int:
    """Removes every entry (or those of `owner`); returns how many were removed."""
    removed = 0
    for text in entries():
        owners = _owners(text)
        if owner is None or owners == [owner]:
            _remove_text(text)
            removed += 1
        elif owner in owners:
            _set_owners(text, [o for o in owners if o != owner])
    return removed


# ---- the optional file next to the .blend ----------------------------------------------------

def cache_folder() -> str | None:
    """<folder of the .blend>/<file name>.shapeblend_cache, or None for an unsaved file."""
    if not bpy.data.filepath:
        return None
    folder, file_name = os.path.split(bpy.data.filepath)
    return os.path.join(folder, f"{file_name}.shapeblend_cache")


def file_path(key: str) -> str | None:
    folder = cache_folder()
    return os.path.join(folder, key + FILE_SUFFIX) if folder else None


def _write_file(key: str, data: bytes):
    path = file_path(key)
    if path is None:
        return
    try:
        os.makedirs(os.path.dirname(path), exist_ok=True)
        temporary = f"{path}.{os.getpid()}.tmp"
        with open(temporary, "wb") as f:
            f.write(data)
        os.replace(temporary, path)
    except OSError:
        pass  # best effort: the entry inside the .blend is the one that counts


def _read_file(key: str) -> bytes | None:
    path = file_path(key)
    if path is None or not os.path.isfile(path):
        return None
    try:
        with open(path, "rb") as f:
            return f.read()
    except OSError:
        return None


# ---- the entry point ---------------------------------------------------------------------

@dataclass
class Lookup:
    """A model read and looked up in the cache (look_up, main thread); `analysis` is None until
    analyze_missing has run the engine (any thread); settle stores it (main thread)."""
    model: mesh_io.Model
    read: mesh_io.ReadModel
    keywords: dict
    short_key: str
    use_file: bool
    analysis: Optional[ShapeAnalysis]
    where: str  # "blend", "file" or "engine"
    seconds: float
    data: Optional[bytes] = None  # the bytes of a file hit, stored inside the .blend by settle

    @property
    def name(self) -> str:
        return PREFIX + self.short_key


def look_up(context, model: mesh_io.Model, options, *, use_file: bool = False) -> Lookup:
    """Reads `model` (mesh_io.read_model, to hash it) and finds its analysis with the settings
    `options` (the analyze operator, the panel's analysis settings, or a dict with the names of
    props.analysis_options()) inside the .blend, or with use_file next to it. The read's mesh is the
    caller's. Raises shapeblend.Error subclasses for bad models or options (nothing is left behind)."""
    part_source, evaluated = read_settings(options)
    keywords = analyze_keywords(options)
    read = mesh_io.read_model(context, model, part_source, evaluated)
    try:
        start = time.perf_counter()
        short_key = f"{mesh_hash(read.shape):016x}.{options_key(keywords)}"
        lookup = Lookup(model, read, keywords, short_key, use_file, load_entry(PREFIX + short_key, read.shape),
                        "blend", 0.0)
        if lookup.analysis is None and use_file:
            data = _read_file(short_key)
            if data is not None:
                try:
                    lookup.analysis, lookup.where, lookup.data = load_analysis(data, read.shape), "file", data
                except InvalidInputError:
                    pass
        lookup.seconds = time.perf_counter() - start
        return lookup
    except BaseException:
        bpy.data.meshes.remove(read.mesh)
        raise


def analyze_missing(lookup: Lookup, progress: Optional[Callable[[float, str], Optional[bool]]] = None) -> Lookup:
    """Analyses the model when the cache had nothing (the engine only: safe on a worker thread)."""
    if lookup.analysis is None:
        start = time.perf_counter()
        lookup.analysis = analyze(lookup.read.shape, progress=progress, **lookup.keywords)
        lookup.where, lookup.seconds = "engine", lookup.seconds + time.perf_counter() - start
    return lookup


def settle(lookup: Lookup) -> CachedAnalysis:
    """Stores what analyze_missing computed (or a file hit) as the model's entry and replaces its
    previous one (main thread)."""
    name, short_key = lookup.name, lookup.short_key
    if lookup.where == "engine":
        data = lookup.analysis.to_bytes()
        store_entry(name, lookup.analysis, lookup.model.name, lookup.keywords, data)
        if lookup.use_file:
            _write_file(short_key, data)
    elif lookup.where == "file":
        store_entry(name, lookup.analysis, lookup.model.name, lookup.keywords, lookup.data)
    elif lookup.use_file and file_path(short_key) and not os.path.isfile(file_path(short_key)):
        _write_file(short_key, bytes(bpy.data.texts[name][DATA_PROPERTY]))
    claim(name, lookup.model.name)
    return CachedAnalysis(lookup.analysis, lookup.read, name, lookup.where != "engine", lookup.where, lookup.seconds)


def get_or_analyze(context, model: mesh_io.Model, options, *, use_file: bool = False,
                   progress: Optional[Callable[[float, str], Optional[bool]]] = None) -> CachedAnalysis:
    """The analysis of `model` with the settings `options`, analysed only when the cache holds none
    for this mesh and these options: look_up, analyze_missing and settle in one go. The returned
    `read.mesh` is the caller's."""
    lookup = look_up(context, model, options, use_file=use_file)
    try:
        return settle(analyze_missing(lookup, progress))
    except BaseException:
        bpy.data.meshes.remove(lookup.read.mesh)
        raise
