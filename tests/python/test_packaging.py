"""The package the tests import is the installed one, versioned consistently, and works without bpy."""
from __future__ import annotations

import os
import subprocess
import sys
import tomllib
from pathlib import Path

import shapeblend
from shapeblend import _core

REPO = Path(__file__).resolve().parents[2]


def test_version_matches_pyproject():
    with open(REPO / "pyproject.toml", "rb") as f:
        project = tomllib.load(f)["project"]
    assert shapeblend.__version__ == project["version"]
    assert shapeblend.bl_info["version"] == tuple(int(x) for x in project["version"].split("."))


def test_the_native_module_lies_inside_the_imported_package():
    package = Path(shapeblend.__file__).resolve().parent
    assert Path(_core.__file__).resolve().parent == package
    assert Path(_core.__file__).name.startswith("_core.") and Path(_core.__file__).suffix in (".so", ".pyd")


def test_the_installed_package_is_imported_not_the_source_tree():
    package = Path(shapeblend.__file__).resolve().parent
    assert package != (REPO / "addon" / "shapeblend").resolve(), (
        "tests import addon/shapeblend from the source tree; install the package (pip install .) or put a "
        "built copy on PYTHONPATH")


def test_the_public_api_is_exported():
    for name in shapeblend.__all__:
        assert hasattr(shapeblend, name), name
    assert issubclass(shapeblend.InvalidInputError, ValueError) and issubclass(shapeblend.InvalidInputError,
                                                                               shapeblend.Error)
    assert issubclass(shapeblend.UnsupportedError, RuntimeError) and issubclass(shapeblend.UnsupportedError,
                                                                                shapeblend.Error)
    assert issubclass(shapeblend.CancelledError, shapeblend.Error)
    assert shapeblend.METHODS == ("vertex_blend", "recombine", "spherical", "smooth")


NO_BPY = """
import sys
import shapeblend
import shapeblend.morph, shapeblend.quality, shapeblend.quality_pairs, shapeblend.samples, shapeblend.shape
assert "bpy" not in sys.modules, sorted(m for m in sys.modules if m.startswith(("bpy", "mathutils")))
assert "mathutils" not in sys.modules
seq = shapeblend.morph(shapeblend.samples.box(size=(1, 2, 3)).to_shape(), shapeblend.samples.table().to_shape())
assert "bpy" not in sys.modules
print(shapeblend.__file__)
"""


def test_import_and_morph_without_bpy():
    # a fresh interpreter: other tests (or plugins) cannot have imported bpy into it
    result = subprocess.run([sys.executable, "-c", NO_BPY], capture_output=True, text=True, env=dict(os.environ),
                            timeout=120)
    assert result.returncode == 0, result.stderr
    assert Path(result.stdout.strip()).resolve() == Path(shapeblend.__file__).resolve()

