"""shapeblend: morphs between 3D models with different meshes and parts.

As a Python package (no Blender needed)::

    import shapeblend
    seq = shapeblend.morph(shapeblend.Shape(V1, F1), shapeblend.Shape(V2, F2), weights=[0, 0.5, 1])
    seq.keys            # (K, N, 3) float32, one row of positions per key

As a Blender add-on it adds ``bpy.ops.shapeblend.morph`` and a "Shapeblend" tab in the 3D
view's sidebar that writes the morph as shape keys driven by one ``morph`` slider.
"""

bl_info = {
    "name": "Shapeblend",
    "author": "shapeblend developers",
    "version": (0, 1, 0),
    "blender": (3, 4, 0),
    "location": "View3D > Sidebar > Shapeblend",
    "description": "Morph between models with different meshes and parts, written as shape keys",
    "category": "Animation",
}

try:
    from . import _core  # the Python package and the legacy add-on: the engine lies beside this file
except ImportError as error:  # the Blender extension (bl_ext.<repo>.shapeblend): its bundled wheel's engine
    try:
        from shapeblend_engine import _core
    except ImportError:
        raise ImportError(
            f"shapeblend's native engine could not be loaded: {error}. It is built for CPython 3.11 and 3.13 on "
            "64-bit Linux (glibc 2.36 or later); rebuild it with `./dev.sh demo` from the project's folder."
        ) from error
    import sys
    sys.modules[f"{__name__}._core"] = _core  # so that every `from ._core import ...` finds it

from ._core import CancelledError, Error, InvalidInputError, UnsupportedError
from .analysis import ShapeAnalysis, analyze, load_analysis
from .contours import ContourSequence, blend_contours
from .morph import METHODS, MorphSequence, morph
from .shape import Shape, read_mesh

__all__ = [
    "Shape", "read_mesh", "morph", "MorphSequence", "METHODS", "analyze", "ShapeAnalysis", "load_analysis",
    "blend_contours", "ContourSequence",
    "Error", "InvalidInputError", "UnsupportedError", "CancelledError",
]
__version__ = ".".join(map(str, bl_info["version"]))


def register():
    """Blender entry point (imports bpy only here, so the package works without Blender)."""
    from . import blender
    blender.register()


def unregister():
    from . import blender
    blender.unregister()
