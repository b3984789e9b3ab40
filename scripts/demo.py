"""The main job on the built-in sample: morph a light plane (7 parts) into an airliner (11 parts).

Run inside Blender (./dev.sh demo does it):
    blender -b --factory-startup --python-exit-code 1 --python scripts/demo.py -- OUT_FOLDER
Writes OUT_FOLDER/demo.blend (the two planes and the morph object with its `morph` slider,
animated over frames 1-96) and OUT_FOLDER/contact_sheet.png (the six keys rendered by Cycles).
"""
import math
import os
import sys

import addon_utils
import bpy


def main(out: str):
    os.makedirs(out, exist_ok=True)
    _, loaded = addon_utils.check("shapeblend")
    if not loaded:
        addon_utils.enable("shapeblend", default_set=False, handle_error=_fail)
    import shapeblend
    from shapeblend import contact_sheet, mesh_io, samples

    for ob in list(bpy.data.objects):
        bpy.data.objects.remove(ob)
    source, target = samples.plane_pair()
    objects = {}
    for mesh, name, colour, x in ((source, "LightPlane", (0.85, 0.35, 0.12, 1), 0.0),
                                  (target, "Airliner", (0.75, 0.78, 0.85, 1), 45.0)):
        data = mesh_io.new_mesh(name, mesh.vertices, mesh.face_indices, mesh.face_offsets)
        material = bpy.data.materials.new(f"{name} paint")
        material.diffuse_color = colour
        material.use_nodes = True
        material.node_tree.nodes["Principled BSDF"].inputs["Base Color"].default_value = colour
        data.materials.append(material)
        ob = bpy.data.objects.new(name, data)
        ob.location.x = x
        ob.rotation_euler.x = math.pi / 2  # the samples are modelled Y-up, Blender is Z-up
        bpy.context.collection.objects.link(ob)
        objects[name] = ob

    result = bpy.ops.shapeblend.morph(source="LightPlane", target="Airliner", key_count=6,
                                      keyframe=True, frame_start=1, frame_end=96)
    if result != {'FINISHED'}:
        _fail(RuntimeError(f"the morph operator returned {result}"))
    morph = bpy.data.objects["LightPlane_to_Airliner"]
    morph.location.x = -45.0  # the morph, the source and the target side by side
    bpy.context.scene.frame_start, bpy.context.scene.frame_end = 1, 96

    for ob in objects.values():
        ob.hide_render = True
    sheet = contact_sheet.render_contact_sheet(bpy.context, morph, os.path.join(out, "contact_sheet.png"),
                                               morph["shapeblend"]["weights"])
    for ob in objects.values():
        ob.hide_render = False
    blend = os.path.join(out, "demo.blend")
    bpy.ops.wm.save_as_mainfile(filepath=blend)
    print(f"shapeblend {shapeblend.__version__}: wrote {blend} and {sheet}")


def _fail(error):
    print(f"shapeblend demo failed: {error}", file=sys.stderr)
    sys.exit(1)


if __name__ == "__main__":
    argv = sys.argv[sys.argv.index("--") + 1:] if "--" in sys.argv else []
    main(os.path.abspath(argv[0] if argv else "out"))
