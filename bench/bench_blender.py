"""End-to-end benchmark of the add-on's operator, bpy.ops.shapeblend.morph, inside Blender.

    blender -b --factory-startup --python-exit-code 1 --python bench/bench_blender.py -- [options]

options:
    --runs N        measured runs per case (default 10), after one warm-up run that is shown as "first"
    --pair A:B      the real pair from $SHAPEBLEND_DATA/planes (default bravo:a6m2)
    --json PATH     also write the results as JSON (bench/run.sh reads them)

Cases: the built-in sample pair (samples.plane_pair(): a 7-part light plane -> an 11-part
airliner, the sizes of seed 000 §7), built as one mesh object each (parts = loose parts); and one
real pair from ../shared/data/planes (or $SHAPEBLEND_DATA/planes) imported with
bpy.ops.wm.obj_import into one collection each (parts = objects), skipped with a note when the
folder is absent. Every run calls the operator with key_count=6 (4 in-betweens) and removes the
result afterwards; the sample pair also with method='SPHERICAL' (seed 000 §5.2), and a bumpy blob into a
box (samples.blob, samples.box: closed genus-0 shapes of about 1 500 vertices each, a shared surface of
about 25 k triangles, the size of seed 002 §3's blend) with method='SMOOTH'. Per run it records:
    read     mesh_io.read_model for source + target (evaluated meshes -> Shape, joining objects)
    engine   sequence.report["timings_ms"]["total"] (the C++ engine's own clock)
    morph    the Python call shapeblend.morph(...) around the engine (adds binding and numpy copies)
    write    shape_keys.write_morph_object, or write_recombined_object for SPHERICAL and SMOOTH (new object,
             shape keys, driver; SPHERICAL, SMOOTH: also the combined mesh, its materials and the models' UVs)
    other    operator - read - morph - write: the rest of execute() and bpy.ops' own overhead (it
             updates the view layer, i.e. evaluates the depsgraph, before and after every call)
    operator the whole bpy.ops.shapeblend.morph call
(read, morph and write are measured by wrapping those functions for the duration of the run.)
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

HERE = os.path.dirname(os.path.abspath(__file__))
REPO = os.path.dirname(HERE)
PAPER = {"total": 970.0, "match": 90.0, "blend": 630.0, "relink": 70.0}  # seed 000 §7, ms
STAGES = ("read", "engine", "morph", "write", "other", "operator")


def fail(message: str):
    print(f"bench_blender: {message}", file=sys.stderr)
    sys.exit(1)


def parse_args(argv):
    options = {"runs": 10, "pair": "bravo:a6m2", "json": None}
    i = 0
    while i < len(argv):
        key = argv[i].lstrip("-")
        if key not in options or i + 1 >= len(argv):
            fail(f"unknown or incomplete option {argv[i]!r}; see the docstring of {__file__}")
        options[key] = int(argv[i + 1]) if key == "runs" else argv[i + 1]
        i += 2
    if options["runs"] < 1:
        fail("--runs must be at least 1")
    if options["pair"].count(":") != 1:
        fail(f"--pair must look like SOURCE:TARGET (file names without .obj), got {options['pair']!r}")
    return options


def enable_addon():
    _, loaded = addon_utils.check("shapeblend")
    if not loaded:
        addon_utils.enable("shapeblend", default_set=False, handle_error=lambda error: fail(
            f"the shapeblend add-on could not be enabled ({error}); install it into "
            "~/.config/blender/3.4/scripts/addons first"))
    if not hasattr(bpy.ops.shapeblend, "morph"):
        fail("the shapeblend add-on is enabled but bpy.ops.shapeblend.morph is missing")
    import shapeblend
    return shapeblend


class Probe:
    """Wraps functions that the operator looks up by module attribute with timers while active:
    `targets` are (module, name, stage); per run, `record` holds each stage's total ms and
    `results` each stage's return values."""

    def __init__(self, targets):
        self.targets, self.saved, self.record, self.results = targets, [], {}, {}

    def __enter__(self):
        self.record = {stage: 0.0 for _, _, stage in self.targets}
        self.results = {stage: [] for _, _, stage in self.targets}
        for module, name, stage in self.targets:
            original = getattr(module, name)
            self.saved.append((module, name, original))
            setattr(module, name, self._timed(original, stage))
        return self

    def __exit__(self, *exc):
        for module, name, original in reversed(self.saved):
            setattr(module, name, original)
        self.saved.clear()
        return False

    def _timed(self, function, stage):
        def wrapper(*args, **kwargs):
            start = time.perf_counter()
            try:
                result = function(*args, **kwargs)
            finally:
                self.record[stage] += 1000.0 * (time.perf_counter() - start)
            self.results[stage].append(result)
            return result
        return wrapper


def remove_object_and_data(ob):
    mesh = ob.data
    bpy.data.objects.remove(ob)
    if mesh is not None and mesh.users == 0:
        bpy.data.meshes.remove(mesh)  # its shape keys go with it


def run_case(label: str, source: str, target: str, runs: int, method: str = 'VERTEX_BLEND') -> dict:
    from shapeblend import mesh_io, ops, shape_keys, smooth_ops
    probe = Probe([(mesh_io, "read_model", "read"), (shape_keys, "write_morph_object", "write"),
                   (shape_keys, "write_recombined_object", "write"), (ops, "morph", "morph"),
                   (smooth_ops, "morph", "morph")])
    records, info = [], {}
    for run in range(runs + 1):  # run 0 is the warm-up ("first")
        before = set(bpy.data.objects)
        with probe:
            start = time.perf_counter()
            result = bpy.ops.shapeblend.morph(source=source, target=target, key_count=6, method=method)
            operator_ms = 1000.0 * (time.perf_counter() - start)
        if result != {'FINISHED'}:
            fail(f"{label}: the operator returned {result}")
        created = [ob for ob in bpy.data.objects if ob not in before]
        if len(created) != 1:
            fail(f"{label}: expected one new object, found {[ob.name for ob in created]}")
        ob = created[0]
        seq = probe.results["morph"][-1]
        record = dict(probe.record, operator=operator_ms, engine=float(seq.report["timings_ms"]["total"]),
                      stages={k: float(v) for k, v in seq.report["timings_ms"].items()})
        record["other"] = operator_ms - record["read"] - record["morph"] - record["write"]
        records.append(record)
        if run == 0:
            src, tgt = probe.results["read"]
            info = {"source_vertices": src.shape.vertex_count, "target_vertices": tgt.shape.vertex_count,
                    "source_parts": src.shape.part_count, "target_parts": tgt.shape.part_count,
                    "pairs": len(seq.report["matching"]["pairs"]) if "matching" in seq.report else 1,
                    "keys": len(ob.data.shape_keys.key_blocks),
                    "result_vertices": len(ob.data.vertices)}
            if info["keys"] != 6:
                fail(f"{label}: the result has {info['keys']} shape keys, expected 6")
        remove_object_and_data(ob)
    measured = records[1:]
    summary = {stage: {"median": statistics.median(r[stage] for r in measured),
                       "min": min(r[stage] for r in measured), "first": records[0][stage]} for stage in STAGES}
    engine_stages = {name: statistics.median(r["stages"][name] for r in measured) for name in records[0]["stages"]}
    return {"case": label, "source": source, "target": target, "runs": runs, **info, "times_ms": summary,
            "engine_stages_ms": engine_stages}


def build_sample_pair():
    from shapeblend import mesh_io, samples
    names = ("LightPlane", "Airliner")
    for mesh, name, x in zip(samples.plane_pair(), names, (0.0, 45.0)):
        data = mesh_io.new_mesh(name, mesh.vertices, mesh.face_indices, mesh.face_offsets)
        ob = bpy.data.objects.new(name, data)
        ob.location.x = x
        ob.rotation_euler.x = math.pi / 2  # the samples are modelled Y-up, Blender is Z-up
        bpy.context.scene.collection.objects.link(ob)
    return names


def build_smooth_pair():
    from shapeblend import mesh_io, samples
    names = ("Blob", "Box")
    meshes = (samples.blob(segments=48, rings=32), samples.box(size=(1.6, 1.2, 1.4), subdivisions=16))
    for mesh, name, x in zip(meshes, names, (0.0, 4.0)):
        ob = bpy.data.objects.new(name, mesh_io.new_mesh(name, mesh.vertices, mesh.face_indices, mesh.face_offsets))
        ob.location.x = x
        bpy.context.scene.collection.objects.link(ob)
    return names


def import_plane(folder: str, name: str) -> str:
    """Imports planes/NAME.obj into a new collection NAME (one object per `o` group)."""
    collection = bpy.data.collections.new(f"plane_{name}")
    bpy.context.scene.collection.children.link(collection)
    bpy.context.view_layer.active_layer_collection = bpy.context.view_layer.layer_collection.children[collection.name]
    start = time.perf_counter()
    result = bpy.ops.wm.obj_import(filepath=os.path.join(folder, name + ".obj"))
    if result != {'FINISHED'}:
        fail(f"importing {name}.obj returned {result}")
    print(f"  imported {name}.obj: {len(collection.objects)} objects in "
          f"{1000 * (time.perf_counter() - start):.0f} ms (not part of the figures)")
    bpy.context.view_layer.active_layer_collection = bpy.context.view_layer.layer_collection
    return collection.name


def print_table(results):
    head = f"{'case':<34} {'V src→tgt':>13} {'P':>7} │ " + " │ ".join(f"{s:>17}" for s in STAGES)
    print("\nBlender end-to-end, ms (median / min of the measured runs; first = warm-up run)")
    print(head)
    print(f"{'':<34} {'':>13} {'':>7} │ " + " │ ".join(f"{'median   min':>17}" for _ in STAGES))
    print("─" * len(head))
    for r in results:
        t = r["times_ms"]
        cells = " │ ".join(f"{t[s]['median']:8.1f} {t[s]['min']:8.1f}" for s in STAGES)
        print(f"{r['case']:<34} {r['source_vertices']:>6}→{r['target_vertices']:<6} "
              f"{r['source_parts']:>3}→{r['target_parts']:<3} │ {cells}")
        print(f"{'  first run':<34} {'':>13} {'':>7} │ " + " │ ".join(f"{t[s]['first']:8.1f} {'':>8}" for s in STAGES))
    print(f"{'seed 000 §7 (paper, engine only)':<34} {'~4970→~6160':>13} {'7→11':>7} │ "
          f"{'':>17} │ {PAPER['total']:8.0f} {'':>8} │")
    print()
    for r in results:
        s = r["engine_stages_ms"]
        print(f"engine stages of {r['case']} (median ms): " + ", ".join(f"{k} {v:.1f}" for k, v in s.items()))


def main():
    argv = sys.argv[sys.argv.index("--") + 1:] if "--" in sys.argv else []
    options = parse_args(argv)
    shapeblend = enable_addon()
    print(f"shapeblend {shapeblend.__version__} in Blender {bpy.app.version_string}, {options['runs']} runs per case")
    for ob in list(bpy.data.objects):
        bpy.data.objects.remove(ob)

    results = []
    source, target = build_sample_pair()
    results.append(run_case("sample light_plane→airliner", source, target, options["runs"]))
    results.append(run_case("sample light_plane→airliner, SPHERICAL", source, target, options["runs"], 'SPHERICAL'))
    blob, box = build_smooth_pair()
    results.append(run_case("sample blob→box, SMOOTH", blob, box, options["runs"], 'SMOOTH'))

    data = os.environ.get("SHAPEBLEND_DATA") or os.path.join(REPO, os.pardir, "shared", "data")
    planes = os.path.normpath(os.path.join(data, "planes"))
    a, b = options["pair"].split(":")
    if not os.path.isdir(planes):
        print(f"note: {planes} is absent: the real-plane case is skipped (set SHAPEBLEND_DATA)")
    elif not all(os.path.isfile(os.path.join(planes, n + ".obj")) for n in (a, b)):
        fail(f"{planes} has no {a}.obj or {b}.obj (--pair {options['pair']})")
    else:
        results.append(run_case(f"planes {a}→{b}", import_plane(planes, a), import_plane(planes, b), options["runs"]))

    print_table(results)
    if options["json"]:
        with open(options["json"], "w") as fh:
            json.dump({"blender": bpy.app.version_string, "paper_ms": PAPER, "results": results}, fh, indent=1)
        print(f"\nwrote {options['json']}")


if __name__ == "__main__":
    main()
