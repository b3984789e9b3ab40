"""Fixtures of the binding tests: small shapes built from shapeblend.samples (no bpy).

Boxes have three different sides (1, 2, 3) so that their principal axes, and therefore the
size of DESIGN.md "Placement", are well defined (see test_morph.py for the cube).
"""
from __future__ import annotations

import numpy as np
import pytest

import shapeblend
from shapeblend import samples

BOX_SIZE = (1.0, 2.0, 3.0)


def _shape(mesh: samples.SampleMesh, name: str, parts=True) -> shapeblend.Shape:
    return shapeblend.Shape.from_polygons(mesh.vertices, mesh.face_indices, mesh.face_offsets,
                                          mesh.parts if parts else None, name=name,
                                          part_names=dict(enumerate(mesh.part_names)))


@pytest.fixture(scope="session")
def box_mesh() -> samples.SampleMesh:
    """One closed box of 6 quads, sides 1 x 2 x 3, centred at the origin."""
    return samples.box(size=BOX_SIZE)


@pytest.fixture(scope="session")
def box(box_mesh) -> shapeblend.Shape:
    return _shape(box_mesh, "box")


@pytest.fixture(scope="session")
def boxes():
    """boxes(n, gap=1): n disjoint 1 x 2 x 3 boxes in a row along x, as one SampleMesh
    (n parts, labels 0..n-1)."""
    def make(n: int, gap: float = 1.0) -> samples.SampleMesh:
        return samples.combine(*[samples.box(center=(i * (BOX_SIZE[0] + gap), 0.0, 0.0), size=BOX_SIZE, name=f"box_{i}")
                                 for i in range(n)])
    return make


@pytest.fixture(scope="session")
def moved():
    """moved(mesh, scale=1, offset=0, rotation=I, name): the same polygons and parts with
    vertices rotation @ v * scale + offset: a target with the source's topology."""
    def make(mesh: samples.SampleMesh, scale: float = 1.0, offset=(0.0, 0.0, 0.0), rotation=None,
             name: str = "moved") -> shapeblend.Shape:
        R = np.eye(3) if rotation is None else np.asarray(rotation, float)
        V = mesh.vertices @ R.T * scale + np.asarray(offset, float)
        return shapeblend.Shape.from_polygons(V, mesh.face_indices, mesh.face_offsets, mesh.parts, name=name)
    return make


@pytest.fixture(scope="session")
def table_mesh() -> samples.SampleMesh:
    return samples.table()


@pytest.fixture(scope="session")
def table(table_mesh) -> shapeblend.Shape:
    """Four-legged table: part 0 "top", parts 1-4 "leg_0".."leg_3"."""
    return _shape(table_mesh, "table")


@pytest.fixture(scope="session")
def table3() -> shapeblend.Shape:
    """A taller three-legged table (parts "top", "leg_0".."leg_2")."""
    return _shape(samples.table(legs=3, height=0.9), "table3")


@pytest.fixture(scope="session")
def plane_meshes() -> tuple[samples.SampleMesh, samples.SampleMesh]:
    return samples.plane_pair()


@pytest.fixture(scope="session")
def plane_pair(plane_meshes) -> tuple[shapeblend.Shape, shapeblend.Shape]:
    """(light plane: 7 parts, airliner: 11 parts) as Shapes with their part names."""
    light, airliner = plane_meshes
    return _shape(light, "light_plane"), _shape(airliner, "airliner")


def rotation_z(degrees: float) -> np.ndarray:
    t = np.radians(degrees)
    return np.array([[np.cos(t), -np.sin(t), 0.0], [np.sin(t), np.cos(t), 0.0], [0.0, 0.0, 1.0]])


@pytest.fixture(scope="session")
def rotate_z():
    """rotate_z(degrees): the 3 x 3 rotation about +z."""
    return rotation_z
