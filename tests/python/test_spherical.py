"""The spherical parameterization (seed 000 §5.2.2, made foldover-free) through the binding, on
the organic models of ../shared/data/organic (skipped when absent) in the optimized build: zero
inverted triangles (exact predicate), every det[a,b,c] >= 1e-5 in double (the bound
spherical_parameterization.h promises on these models; thin triangles break the overlay's constructions
in double), unit vectors, area 4π; genus 1 and open meshes refused."""
from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

import shapeblend
from shapeblend import _core

ORGANIC = Path(__file__).resolve().parents[2].parent / "shared" / "data" / "organic"


def _triangles(name: str):
    path = ORGANIC / f"{name}.off"
    if not path.is_file():
        pytest.skip(f"{path} is absent")
    shape = shapeblend.read_mesh(path)
    offsets = np.asarray(shape.face_offsets)
    assert (np.diff(offsets) == 3).all(), "the organic models are triangle meshes"
    return np.asarray(shape.vertices, dtype=np.float64), np.asarray(shape.face_indices, dtype=np.int32).reshape(-1, 3)


def _signed_area(s, t):
    """Van Oosterom–Strackee solid angle of every spherical triangle, summed."""
    a, b, c = s[t[:, 0]], s[t[:, 1]], s[t[:, 2]]
    numerator = np.einsum("ij,ij->i", a, np.cross(b, c))
    denominator = 1 + np.einsum("ij,ij->i", a, b) + np.einsum("ij,ij->i", b, c) + np.einsum("ij,ij->i", c, a)
    return float(np.sum(2 * np.arctan2(numerator, denominator)))


@pytest.mark.parametrize("name", ["spool", "hand", "cow", "camel", "man"])
def test_closed_genus0_models_embed_without_a_foldover(name):
    vertices, triangles = _triangles(name)
    e = _core.spherical_parameterization(vertices, triangles)
    s = e["positions"]
    assert e["inverted_triangles"] == 0
    a, b, c = s[triangles[:, 0]], s[triangles[:, 1]], s[triangles[:, 2]]
    det = np.einsum("ij,ij->i", a, np.cross(b, c))
    assert det.min() >= 1e-5, f"thinnest triangle det {det.min():.3g}"  # man: 1.2e-5; the paper's sweeps: ~1e-17
    assert e["min_orientation"] == pytest.approx(det.min(), rel=1e-6)
    assert np.allclose(np.linalg.norm(s, axis=1), 1.0, atol=1e-12)
    assert _signed_area(s, triangles) == pytest.approx(4 * np.pi, abs=1e-9)  # one cover, independently
    assert e["total_area"] == pytest.approx(4 * np.pi, abs=1e-9)


@pytest.mark.parametrize("name, message", [("elk", "genus"), ("head", "not closed")])
def test_genus1_and_open_models_are_refused(name, message):
    vertices, triangles = _triangles(name)
    with pytest.raises(shapeblend.UnsupportedError, match=message):
        _core.spherical_parameterization(vertices, triangles)
