"""Set-up shared by the add-on tests in both hosts.

* Debian's Blender 3.4 binary:
  ``blender -b --factory-startup --python-exit-code 1 --python tests/blender/run_in_blender.py -- ARGS``
  (the add-on lives in the user add-on folder);
* the PyPI ``bpy`` module (Blender 4.5): ``python -m pytest tests/blender`` (shapeblend on sys.path).

The add-on is enabled once at import (a broken installation stops the run with its reason) and
again after every per-test reset to an empty factory scene.
"""
import bpy
import pytest

import helpers  # enables the add-on, or stops the run with the reason
from helpers import enable_addon
from shapeblend import samples


def pytest_report_header(config):
    import shapeblend
    host = f"binary {bpy.app.binary_path}" if bpy.app.binary_path else "bpy module"
    return f"blender {bpy.app.version_string} ({host}), shapeblend {shapeblend.__version__} from {shapeblend.__file__}"


@pytest.fixture(autouse=True)
def empty_scene():
    """Every test starts from Blender's factory settings with an empty scene and the add-on enabled
    (read_factory_settings disables add-ons that are not in the factory preferences)."""
    bpy.ops.wm.read_factory_settings(use_empty=True)
    enable_addon()
    yield bpy.context.scene


@pytest.fixture
def box_and_sphere():
    """A 26-vertex box 'Box' (the source) and a sphere 'Sphere' (the target) two units away."""
    source = helpers.add_sample(samples.box(subdivisions=2), "Box")
    target = helpers.add_sample(samples.uv_sphere(radius=0.8, segments=12, rings=6), "Sphere", location=(3, 0, 0))
    return source, target


@pytest.fixture
def tables():
    """A four-legged table 'Table4' (5 loose parts, the source) and a three-legged one 'Table3'."""
    source = helpers.add_sample(samples.table(legs=4), "Table4")
    target = helpers.add_sample(samples.table(legs=3, top_size=(1.0, 0.06, 1.0)), "Table3", location=(2, 0, 0))
    return source, target
