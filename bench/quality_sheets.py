"""Contact sheets of the quality benchmark's sequences (bench/quality.py saves them as .npz).

    blender -b --factory-startup --python-exit-code 1 --python bench/quality_sheets.py -- SEQUENCES SHEETS

Each sequence becomes an object with its keys (the add-on's shape_keys.write_morph_object) and a small
sheet of every key (contact_sheet.render_contact_sheet: Cycles on the CPU, 240 × 160 tiles, 8 samples),
written as SHEETS/<name>.png; the object is removed afterwards.
"""
import sys
from pathlib import Path

import addon_utils
import bpy
import numpy as np


def main(sequences: Path, sheets: Path) -> None:
    _, loaded = addon_utils.check("shapeblend")
    if not loaded:
        addon_utils.enable("shapeblend", default_set=False, handle_error=_fail)
    from shapeblend import contact_sheet, mesh_io, shape_keys
    from shapeblend.morph import MorphSequence

    sheets.mkdir(parents=True, exist_ok=True)
    for ob in list(bpy.data.objects):
        bpy.data.objects.remove(ob)
    for path in sorted(sequences.glob("*.npz")):
        data = np.load(path)
        keys, weights = data["keys"], data["weights"]
        n = keys.shape[1]
        nothing = np.full(n, -1, np.int32)
        faces = len(data["face_offsets"]) - 1
        sequence = MorphSequence(keys=keys, weights=weights, face_indices=data["face_indices"],
                                 face_offsets=data["face_offsets"], vertex_shape=nothing, vertex_index=nothing,
                                 face_shape=np.full(faces, -1, np.int32), face_index=np.full(faces, -1, np.int32))
        mesh = mesh_io.new_mesh(path.stem, keys[0], data["face_indices"], data["face_offsets"], validate=False)
        read = mesh_io.ReadModel(model=None, shape=None, mesh=mesh, matrix_world=np.eye(4))
        ob = shape_keys.write_morph_object(bpy.context, sequence, read, path.stem)
        try:
            contact_sheet.render_contact_sheet(bpy.context, ob, str(sheets / f"{path.stem}.png"), weights,
                                               tile=(240, 160), columns=len(weights), samples=8)
        finally:
            bpy.data.objects.remove(ob)
            bpy.data.meshes.remove(mesh)
        print(f"sheet: {sheets / (path.stem + '.png')}", flush=True)


def _fail(error):
    print(f"quality sheets failed: {error}", file=sys.stderr)
    sys.exit(1)


if __name__ == "__main__":
    argv = sys.argv[sys.argv.index("--") + 1:] if "--" in sys.argv else []
    if len(argv) != 2:
        _fail("usage: blender -b --python bench/quality_sheets.py -- SEQUENCES SHEETS")
    main(Path(argv[0]), Path(argv[1]))
