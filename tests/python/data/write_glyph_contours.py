"""Writes glyph_contours_897.npz: the loops of Blender's built-in font glyphs "8", "9" and "7" as the
add-on reads them (curve_io.object_loops: the Text object's curve, Bézier splines sampled adaptively),
the keys of bench/contour_blender_sheet.py, for tests that need the real glyphs without Blender.

    blender -b --factory-startup --python tests/python/data/write_glyph_contours.py

Arrays: key{k}_loop{l}, (n, 2) float64; k = 0, 1, 2 for "8", "9", "7".
"""
import importlib.util
import os
import sys
import types

import bpy
import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))
ADDON = os.path.join(HERE, "..", "..", "..", "addon", "shapeblend")


def load_curve_io():
    """curve_io without the engine: its only engine import is the error type."""
    package = types.ModuleType("shapeblend")
    package.__path__ = [ADDON]
    core = types.ModuleType("shapeblend._core")
    core.InvalidInputError = ValueError
    sys.modules["shapeblend"], sys.modules["shapeblend._core"] = package, core
    spec = importlib.util.spec_from_file_location("shapeblend.curve_io", os.path.join(ADDON, "curve_io.py"))
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def main():
    curve_io = load_curve_io()
    bpy.ops.wm.read_factory_settings(use_empty=True)
    arrays = {}
    for k, body in enumerate("897"):
        text = bpy.data.curves.new(body, 'FONT')
        text.body = body
        ob = bpy.data.objects.new(body, text)
        bpy.context.collection.objects.link(ob)
        for l, loop in enumerate(curve_io.object_loops(bpy.context, ob)):
            arrays[f"key{k}_loop{l}"] = loop
    path = os.path.join(HERE, "glyph_contours_897.npz")
    np.savez_compressed(path, **arrays)
    print("wrote", path, {name: a.shape for name, a in arrays.items()})


main()
