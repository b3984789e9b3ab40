"""Blender end-to-end benchmark of the recombination morph at the paper's size (seed 001 §4: two
≈ 2.5 M-polygon robots): bpy.ops.shapeblend.morph(method='RECOMBINE') on two fleets of the sample
planes, the analyses cached in the .blend.

    blender -b --factory-startup --python-exit-code 1 --python bench/bench_blender_recombine.py -- [--runs N] [--json PATH]

Models: 204 copies of samples.airliner() (11 parts, 12 388 triangles each: 2.53 M triangles) and
250 copies of samples.light_plane() (7 parts, 9 980 triangles each: 2.50 M triangles), each one mesh
object whose loose parts are the parts. First each model is analysed once (bpy.ops.shapeblend.analyze,
timed and shown apart); then the operator runs N times (default 3) with key_count=6, the analyses
coming from the cache. Per run, ms:
    read     mesh_io.read_model of both models (evaluated meshes -> Shape) and the cache look-up
             (hash, load) — analysis_cache.get_or_analyze
    engine   the engine's call (Algorithm 1, schedule, contact enforcement, six keys)
    write    shape_keys.write_recombined_object: the new mesh of both models' parts, materials,
             UVs, six shape keys of N vertices, the driver
    operator the whole bpy.ops call
"""
from __future__ import annotations

import json
import math
import os
import statistics
import sys
import time

import addon_utils
import bpy
import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from bench_blender import Probe  # noqa: E402  (bench/ is not a package)

PAPER = {"match": 720.0, "frame": 200.0, "analysis": 10000.0}  # ms: §5, two ≈ 2.5 M-polygon robots


def fleet(sample, copies: int, name: str):
    """`copies` of `sample` in rows of 16, one mesh object `name`."""
    from shapeblend import mesh_io
    n = len(sample.vertices)
    grid = np.array([(60.0 * (c % 16), 0.0, 60.0 * (c // 16)) for c in range(copies)])
    vertices = (sample.vertices[None, :, :] + grid[:, None, :]).reshape(-1, 3)
    indices = (sample.face_indices[None, :] + n * np.arange(copies)[:, None]).ravel()
    sizes = np.tile(np.diff(sample.face_offsets), copies)
    offsets = np.concatenate([[0], np.cumsum(sizes)])
    ob = bpy.data.objects.new(name, mesh_io.new_mesh(name, vertices, indices, offsets))
    ob.rotation_euler.x = math.pi / 2  # the samples are modelled Y-up
    bpy.context.scene.collection.objects.link(ob)
    return ob


def main():
    argv = sys.argv[sys.argv.index("--") + 1:] if "--" in sys.argv else []
    runs = int(argv[argv.index("--runs") + 1]) if "--runs" in argv else 3
    out = argv[argv.index("--json") + 1] if "--json" in argv else None
    addon_utils.enable("shapeblend", default_set=False)
    from shapeblend import analysis_cache, recombine_ops, samples, shape_keys
    for ob in list(bpy.data.objects):
        bpy.data.objects.remove(ob)
    light_plane, airliner = samples.plane_pair()
    source, target = fleet(airliner, 204, "Airliners"), fleet(light_plane, 250, "LightPlanes")
    triangles = [int((np.diff(s.face_offsets) - 2).sum()) * c for s, c in ((airliner, 204), (light_plane, 250))]
    analysis_ms = {}
    for ob in (source, target):
        bpy.ops.object.select_all(action='DESELECT')
        ob.select_set(True)
        bpy.context.view_layer.objects.active = ob
        start = time.perf_counter()
        if bpy.ops.shapeblend.analyze() != {'FINISHED'}:
            sys.exit(f"analysing {ob.name} failed")
        analysis_ms[ob.name] = 1000.0 * (time.perf_counter() - start)
    records = []
    for _run in range(runs):
        before = set(bpy.data.objects)
        with Probe([(analysis_cache, "get_or_analyze", "read"), (recombine_ops, "recombine_sequence", "engine"),
                    (shape_keys, "write_recombined_object", "write")]) as probe:
            start = time.perf_counter()
            result = bpy.ops.shapeblend.morph(method='RECOMBINE', source=source.name, target=target.name, key_count=6)
            operator = 1000.0 * (time.perf_counter() - start)
        if result != {'FINISHED'}:
            sys.exit(f"the operator returned {result}")
        created = [ob for ob in bpy.data.objects if ob not in before]
        vertices = len(created[0].data.vertices)
        records.append(dict(probe.record, operator=operator))
        mesh = created[0].data
        bpy.data.objects.remove(created[0])
        bpy.data.meshes.remove(mesh)
    stages = ("read", "engine", "write", "operator")
    summary = {s: {"median": statistics.median(r[s] for r in records), "min": min(r[s] for r in records)} for s in stages}
    print(f"\nRecombine in Blender {bpy.app.version_string}: {triangles[0]} → {triangles[1]} triangles, "
          f"{vertices} result vertices, 6 keys; analyses (once, then cached): "
          + ", ".join(f"{k} {v:.0f} ms" for k, v in analysis_ms.items()))
    for s in stages:
        print(f"  {s:<9} median {summary[s]['median']:8.0f} ms   min {summary[s]['min']:8.0f} ms")
    if out:
        with open(out, "w") as fh:
            json.dump({"blender": bpy.app.version_string, "triangles": triangles, "result_vertices": vertices,
                       "runs": runs, "analysis_ms": analysis_ms, "times_ms": summary, "paper_ms": PAPER}, fh, indent=1)


if __name__ == "__main__":
    main()
