"""The main job on the built-in samples: morph a light plane (7 parts) into an airliner (11 parts)
with the vertex blend and with the spherical blend, a four-legged table into a taller six-legged
one with the part recombination, and a box through a bumpy blob into a cylinder with the smooth
interpolator (the box's and the cylinder's edges marked sharp).

Run inside Blender (./dev.sh demo does it):
    blender -b --factory-startup --python-exit-code 1 --python scripts/demo.py -- OUT_FOLDER
Writes OUT_FOLDER/demo.blend (the models and the four morph objects with their `morph` sliders,
animated over frames 1-96), OUT_FOLDER/contact_sheet.png, spherical_sheet.png, recombine_sheet.png
and smooth_sheet.png (the keys of each, rendered by Cycles).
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
        objects[name] = _painted(mesh_io, mesh, name, colour, (x, 0.0, 0.0))  # the samples are Y-up

    morph = _morph(source="LightPlane", target="Airliner", key_count=6)
    morph.location.x = -45.0  # the morph, the source and the target side by side
    spherical = _morph(method='SPHERICAL', source="LightPlane", target="Airliner", key_count=6)
    spherical.name = "LightPlane_to_Airliner_spherical"
    spherical.location = (-45.0, -30.0, 0.0)
    bpy.context.scene.frame_start, bpy.context.scene.frame_end = 1, 96

    for mesh, name, colour, x in ((samples.table(legs=4), "Table4", (0.85, 0.55, 0.25, 1), 0.0),
                                  (samples.table(legs=6, top_size=(1.8, 0.05, 0.8), height=0.9), "Table6",
                                   (0.3, 0.55, 0.85, 1), 3.0)):
        objects[name] = _painted(mesh_io, mesh, name, colour, (x, 30.0, 0.0))
    tables = _morph(method='RECOMBINE', source="Table4", target="Table6", key_count=6)
    tables.location.x = -3.0

    keys = ((samples.box(size=(1.4, 1.4, 1.4), subdivisions=6), "Box", (0.85, 0.55, 0.25, 1), 0.0),
            (samples.blob(segments=48, rings=24), "Blob", (0.45, 0.7, 0.35, 1), 3.0),
            (samples.cylinder(radius=0.6, height=1.8, segments=32, rings=8), "Cylinder", (0.3, 0.55, 0.85, 1), 6.0))
    for mesh, name, colour, x in keys:
        objects[name] = _painted(mesh_io, mesh, name, colour, (x, 60.0, 0.0))
        _mark_sharp(objects[name])
    smooth = _morph(method='SMOOTH', source="Box", targets="Blob;Cylinder", key_count=9)
    smooth.location.x = -3.0

    sheets = []
    for ob in objects.values():
        ob.hide_render = True
    results = ((morph, "contact_sheet.png"), (spherical, "spherical_sheet.png"), (tables, "recombine_sheet.png"),
               (smooth, "smooth_sheet.png"))
    for result_ob, file in results:
        others = [o for o, _ in results if o is not result_ob]
        for other in others:
            other.hide_render = True
        sheets.append(contact_sheet.render_contact_sheet(bpy.context, result_ob, os.path.join(out, file),
                                                         result_ob["shapeblend"]["weights"]))
        for other in others:
            other.hide_render = False
    for ob in objects.values():
        ob.hide_render = False
    blend = os.path.join(out, "demo.blend")
    bpy.ops.wm.save_as_mainfile(filepath=blend)
    print(f"shapeblend {shapeblend.__version__}: wrote {blend} and {' and '.join(sheets)}")


def _painted(mesh_io, mesh, name, colour, location, rotation_x=math.pi / 2):
    """An object `name` of the sample `mesh` with a paint material, Y-up turned Z-up."""
    data = mesh_io.new_mesh(name, mesh.vertices, mesh.face_indices, mesh.face_offsets)
    material = bpy.data.materials.new(f"{name} paint")
    material.diffuse_color = colour
    material.use_nodes = True
    material.node_tree.nodes["Principled BSDF"].inputs["Base Color"].default_value = colour
    data.materials.append(material)
    ob = bpy.data.objects.new(name, data)
    ob.location = location
    ob.rotation_euler.x = rotation_x
    bpy.context.collection.objects.link(ob)
    return ob


def _morph(**options):
    """The operator's result object (animated over frames 1-96); the demo fails if it does not finish."""
    result = bpy.ops.shapeblend.morph(keyframe=True, frame_start=1, frame_end=96, **options)
    if result != {'FINISHED'}:
        _fail(RuntimeError(f"the {options.get('method', 'VERTEX_BLEND')} operator returned {result}"))
    return bpy.context.view_layer.objects.active


def _mark_sharp(ob, angle=math.radians(60)):
    """Marks the edges whose faces meet at more than `angle` sharp (Edge > Mark Sharp)."""
    import numpy as np
    mesh = ob.data
    normals = np.array([p.normal[:] for p in mesh.polygons])
    faces_of = {}
    for p in mesh.polygons:
        for key in p.edge_keys:
            faces_of.setdefault(key, []).append(p.index)
    for edge in mesh.edges:
        faces = faces_of.get(edge.key, [])
        if len(faces) == 2 and normals[faces[0]] @ normals[faces[1]] < math.cos(angle):
            edge.use_edge_sharp = True


def _fail(error):
    print(f"shapeblend demo failed: {error}", file=sys.stderr)
    sys.exit(1)


if __name__ == "__main__":
    argv = sys.argv[sys.argv.index("--") + 1:] if "--" in sys.argv else []
    main(os.path.abspath(argv[0] if argv else "out"))
