"""Blender end-to-end benchmark at the paper's size (seed 001 §4: two ≈ 2.5 M-polygon robots): Analyze and
bpy.ops.shapeblend.morph(method='RECOMBINE') on two fleets of the sample planes, each operator beside its
engine time, and the live preview's latency on a 1 M-vertex result.

    blender -b --factory-startup --python-exit-code 1 --python bench/bench_blender_recombine.py -- [options]
    python bench/bench_blender_recombine.py --extension build/dist/shapeblend-<v>.zip [options]   (PyPI bpy)

options: --runs N (default 3), --json PATH, --extension ZIP (the bpy module: the extension installed into a
fresh profile first, as users install it), --live-only (only the live preview's latency: about a minute).

Models: 204 copies of samples.airliner() (11 parts, 12 388 triangles each: 2.53 M triangles) and 250 copies
of samples.light_plane() (7 parts, 9 980 triangles each: 2.50 M triangles), one mesh object each whose
loose parts are the parts. Printed, ms:
  Analyze   the operator on each model (first run: the engine analyses; the analysis' own total beside it;
            second run: from the cache)
  read      reading both models and the cache look-up (hash, load): analysis_cache.look_up
  engine    the C++ engine's own total (sequence.report["timings_ms"]["total"])
  morph     the Python call shapeblend.morph around it
  write     the result object: its mesh of both models' parts, materials, UVs, six keys, the driver
  live      making the result live (its plan's in-between in one more shape key)
  operator  the whole bpy.ops call, and operator / engine
  live preview   the median time from setting ob["morph"] (then update_tag, view_layer.update) to the
            evaluated positions, on a result of about 1 M vertices (82 airliners into 100 light planes), and
            the check that they are the plan's; its breakdown: the plan's evaluation (the engine), the key
            write, Blender's evaluation of the object (the rest), and how many times the key was written.
"""
from __future__ import annotations

import json
import math
import os
import statistics
import sys
import tempfile
import time

HERE = os.path.dirname(os.path.abspath(__file__))


def options(argv):
    argv = argv[argv.index("--") + 1:] if "--" in argv else argv[1:]
    runs = int(argv[argv.index("--runs") + 1]) if "--runs" in argv else 3
    out = argv[argv.index("--json") + 1] if "--json" in argv else None
    extension = argv[argv.index("--extension") + 1] if "--extension" in argv else None
    return runs, out, extension, "--live-only" in argv


def start_blender(extension):
    """Imports bpy (with the extension installed into a fresh profile when given) and enables the add-on;
    returns its module name."""
    if extension:
        os.environ["BLENDER_USER_RESOURCES"] = tempfile.mkdtemp(prefix="shapeblend-bench-")
        for part in ("SCRIPTS", "CONFIG", "DATAFILES", "EXTENSIONS"):  # (they would override parts of it)
            os.environ.pop(f"BLENDER_USER_{part}", None)
    import bpy
    import addon_utils
    if extension:
        if bpy.ops.extensions.package_install_files(filepath=os.path.abspath(extension), repo="user_default",
                                                    enable_on_install=True) != {'FINISHED'}:
            sys.exit(f"installing {extension} failed")
        return "bl_ext.user_default.shapeblend"
    addon_utils.enable("shapeblend", default_set=False)
    return "shapeblend"


def fleet(sample, copies: int, name: str):
    """`copies` of `sample` in rows of 16, one mesh object `name`."""
    import bpy
    import numpy as np
    mesh_io = addon("mesh_io")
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


ADDON = "shapeblend"


def addon(name: str):
    import importlib
    return importlib.import_module(f"{ADDON}.{name}")


def select(ob):
    import bpy
    for other in bpy.context.scene.objects:
        other.select_set(False)
    ob.select_set(True)
    bpy.context.view_layer.objects.active = ob


def analyze_models(models) -> dict:
    """Analyze on each model twice (analysed, then from the cache), with the engine's own total."""
    import bpy
    from bench_blender import Probe
    analysis_cache = addon("analysis_cache")
    out = {}
    for ob in models:
        select(ob)
        times = []
        for _ in range(2):
            with Probe([(analysis_cache, "analyze_missing", "engine")]) as probe:
                start = time.perf_counter()
                if bpy.ops.shapeblend.analyze() != {'FINISHED'}:
                    sys.exit(f"analysing {ob.name} failed")
                times.append(1000.0 * (time.perf_counter() - start))
            if len(times) == 1:
                engine = probe.results["engine"][0].analysis.timings_ms["total"]
        out[ob.name] = {"operator": times[0], "engine": engine, "cached": times[1]}
    return out


def operator_runs(source, target, runs: int, method: str = 'RECOMBINE') -> tuple[dict, int]:
    """The morph operator `runs` times on source → target (six keys; the result removed after each run):
    median and min per stage, and the result's vertex count."""
    import bpy
    from bench_blender import Probe
    analysis_cache, recombine_ops, shape_keys, live_preview, mesh_io, ops = (
        addon(n) for n in ("analysis_cache", "recombine_ops", "shape_keys", "live_preview", "mesh_io", "ops"))
    if method == 'RECOMBINE':
        probes = [(analysis_cache, "look_up", "read"), (recombine_ops, "recombine_sequence", "morph"),
                  (shape_keys, "write_recombined_object", "write"), (live_preview, "attach", "live")]
    else:
        probes = [(mesh_io, "read_model", "read"), (ops, "morph", "morph"), (shape_keys, "write_morph_object", "write")]
    records = []
    for _run in range(runs):
        before = set(bpy.data.objects)
        with Probe(probes) as probe:
            start = time.perf_counter()
            result = bpy.ops.shapeblend.morph(method=method, source=source.name, target=target.name, key_count=6)
            operator = 1000.0 * (time.perf_counter() - start)
        if result != {'FINISHED'}:
            sys.exit(f"the operator returned {result}")
        created = [ob for ob in bpy.data.objects if ob not in before]
        vertices = len(created[0].data.vertices)
        engine = float(probe.results["morph"][0].report["timings_ms"]["total"])
        records.append(dict(probe.record, operator=operator, engine=engine))
        mesh = created[0].data
        bpy.data.objects.remove(created[0])
        bpy.data.meshes.remove(mesh)
    stages = [s for s in ("read", "engine", "morph", "write", "live", "operator") if s in records[0]]
    return {s: {"median": statistics.median(r[s] for r in records), "min": min(r[s] for r in records)}
            for s in stages}, vertices


def live_latency(repeats: int = 20) -> dict:
    """ms from ob["morph"] = w to the evaluated positions (view_layer.update), on a ~1 M-vertex result, with
    the plan's evaluation and the key write inside it (medians over the updates)."""
    import bpy
    import numpy as np
    from bench_blender import Probe
    samples, live_preview, compat = addon("samples"), addon("live_preview"), addon("compat")
    light, airliner = samples.plane_pair()
    a, b = fleet(airliner, 82, "LiveAirliners"), fleet(light, 100, "LiveLightPlanes")
    for ob in (a, b):
        select(ob)
        bpy.ops.shapeblend.analyze()
    bpy.ops.shapeblend.morph(method='RECOMBINE', source=a.name, target=b.name, key_count=6)
    ob = bpy.data.objects[f"{a.name}_to_{b.name}"]
    if not live_preview.is_showing(ob):
        sys.exit("the result is not live")
    view_layer = bpy.context.view_layer
    times, stages, writes = [], {"evaluate": [], "write": []}, set()
    rng = np.random.default_rng(0)
    for w in rng.uniform(0.0, 1.0, repeats):
        with Probe([(live_preview, "local_positions", "evaluate"), (compat, "write_key_positions", "write")]) as probe:
            start = time.perf_counter()
            ob["morph"] = float(w)
            ob.update_tag()
            view_layer.update()
            times.append(1000.0 * (time.perf_counter() - start))
        for stage in stages:
            stages[stage].append(probe.record[stage])
        writes.add(len(probe.results["write"]))
    blender = [t - e - k for t, e, k in zip(times, stages["evaluate"], stages["write"])]
    evaluated = ob.evaluated_get(bpy.context.evaluated_depsgraph_get())
    co = np.empty(3 * len(evaluated.data.vertices), np.float32)
    evaluated.data.vertices.foreach_get("co", co)
    matrix = np.array(ob.matrix_world)
    expected = live_preview.plan_of(ob).evaluate(float(w)) @ np.linalg.inv(matrix)[:3, :3].T.astype(np.float32) \
        + np.linalg.inv(matrix)[:3, 3].astype(np.float32)
    error = float(np.abs(co.reshape(-1, 3) - expected).max())
    return {"vertices": len(ob.data.vertices), "median_ms": statistics.median(times), "min_ms": min(times),
            "max_ms": max(times), "max_error": error, "evaluate_ms": statistics.median(stages["evaluate"]),
            "write_ms": statistics.median(stages["write"]), "blender_ms": statistics.median(blender),
            "writes_per_update": sorted(writes)}


def print_live(live: dict):
    print(f"  Live preview on {live['vertices']} vertices: ob['morph'] → evaluated positions median "
          f"{live['median_ms']:.1f} ms (min {live['min_ms']:.1f}, max {live['max_ms']:.1f}); the plan's positions "
          f"within {live['max_error']:.1e}")
    print(f"    medians: the plan's evaluation {live['evaluate_ms']:.1f} ms, the key write {live['write_ms']:.1f} ms, "
          f"Blender's evaluation and the rest {live['blender_ms']:.1f} ms; key writes per update "
          f"{live['writes_per_update']}; load average {os.getloadavg()[0]:.1f}")


def main():
    global ADDON
    runs, out, extension, live_only = options(sys.argv)
    ADDON = start_blender(extension)
    import bpy
    sys.path.insert(0, HERE)
    samples = addon("samples")
    for ob in list(bpy.data.objects):
        bpy.data.objects.remove(ob)
    if live_only:
        live = live_latency()
        print(f"\nBlender {bpy.app.version_string}:")
        print_live(live)
        if out:
            with open(out, "w") as fh:
                json.dump({"blender": bpy.app.version_string, "live_preview": live}, fh, indent=1)
        return
    light_plane, airliner = samples.plane_pair()
    source, target = fleet(airliner, 204, "Airliners"), fleet(light_plane, 250, "LightPlanes")
    triangles = [int((samples_triangles(s)) * c) for s, c in ((airliner, 204), (light_plane, 250))]
    analysis = analyze_models((source, target))
    summary, vertices = operator_runs(source, target, runs)
    live = live_latency()
    blend_source, blend_target = (bpy.data.objects[n] for n in ("LiveAirliners", "LiveLightPlanes"))
    blend, blend_vertices = operator_runs(blend_source, blend_target, runs, 'VERTEX_BLEND')
    print(f"\nBlender {bpy.app.version_string}: {triangles[0]} → {triangles[1]} triangles, {vertices} result vertices")
    for name, a in analysis.items():
        print(f"  Analyze {name:<12} operator {a['operator']:7.0f} ms   engine {a['engine']:7.0f} ms   "
              f"ratio {a['operator'] / a['engine']:.2f}   (again, from the cache: {a['cached']:.0f} ms)")
    print("  Recombine (6 keys), median / min of", runs, "runs:")
    for s in ("read", "engine", "morph", "write", "live", "operator"):
        print(f"    {s:<9} {summary[s]['median']:8.0f} {summary[s]['min']:8.0f} ms")
    print(f"    operator / engine: {summary['operator']['median'] / summary['engine']['median']:.2f}")
    print(f"  Vertex blend (6 keys) of the live preview's models ({blend_vertices} result vertices), median / min of",
          runs, "runs:")
    for s, times in blend.items():
        print(f"    {s:<9} {times['median']:8.0f} {times['min']:8.0f} ms")
    print(f"    operator / engine: {blend['operator']['median'] / blend['engine']['median']:.2f}")
    print_live(live)
    if out:
        with open(out, "w") as fh:
            json.dump({"blender": bpy.app.version_string, "triangles": triangles, "result_vertices": vertices,
                       "runs": runs, "analysis_ms": analysis, "times_ms": summary, "live_preview": live,
                       "vertex_blend_ms": blend, "vertex_blend_vertices": blend_vertices,
                       "paper_ms": {"match": 720.0, "frame": 200.0, "analysis": 10000.0}}, fh, indent=1)


def samples_triangles(sample) -> int:
    import numpy as np
    return int((np.diff(sample.face_offsets) - 2).sum())


if __name__ == "__main__":
    main()
