"""Contact sheet of a contour morph made in Blender (README, issue 15): Text objects "8" → "9" (the
topological key-shape at t = 0.5) → "7", extruded and bevelled, rendered with Cycles on the CPU at
w = 0, 1/8, … 1 (five columns; the live slice of the result; contact_sheet.render_contact_sheet).

    blender -b --factory-startup --python bench/contour_blender_sheet.py -- [docs/contour_blender_sheet.png]

(with the add-on installed in BLENDER_USER_SCRIPTS, as ./dev.sh setup does).
"""
import os
import sys

import addon_utils
import bpy


def main(path: str):
    bpy.ops.wm.read_factory_settings(use_empty=True)
    addon_utils.enable("shapeblend", default_set=False)
    from shapeblend import compat, contact_sheet
    material = bpy.data.materials.new("Ink")
    compat.node_tree(material).nodes["Principled BSDF"].inputs["Base Color"].default_value = (0.85, 0.3, 0.1, 1.0)
    for i, (name, body) in enumerate((("Eight", "8"), ("Nine", "9"), ("Seven", "7"))):
        text = bpy.data.curves.new(name, 'FONT')
        text.body, text.extrude, text.bevel_depth, text.bevel_resolution = body, 0.06, 0.012, 2
        text.materials.append(material)
        ob = bpy.data.objects.new(name, text)
        ob.location = (1.5 * i, 0.0, 0.0)
        bpy.context.collection.objects.link(ob)
    assert bpy.ops.shapeblend.morph(source="Eight", targets="Nine;Seven", method='CONTOUR', key_count=9) == {'FINISHED'}
    result = bpy.context.view_layer.objects.active
    for name in ("Eight", "Nine", "Seven"):
        bpy.data.objects[name].hide_render = True
    contact_sheet.render_contact_sheet(bpy.context, result, path, [k / 8 for k in range(9)], tile=(300, 300),
                                       columns=5, samples=16, direction=(0.2, -1.0, 0.45))
    print(f"wrote {path}")


if __name__ == "__main__":
    args = sys.argv[sys.argv.index("--") + 1:] if "--" in sys.argv else []
    main(os.path.abspath(args[0] if args else "docs/contour_blender_sheet.png"))
