"""The quality benchmark (issue 12 item 5, issue 13 item 3): how the in-betweens of every method look on
the sample pairs, ../shared/data, generated failure-mode pairs and real assets users bring.

    .venv/bin/python bench/quality.py                      # everything (a few minutes), sheets included
    .venv/bin/python bench/quality.py --case 'failure/' --method spherical,smooth --no-sheets
    .venv/bin/python bench/quality.py --list               # the cases
    .venv/bin/python bench/quality.py --quick              # without the two heavy cases (minutes each today)

`./dev.sh bench` runs it through bench/run.sh. Per case, method and key it prints the self-intersection
in percentage points above the worse input, the area ratio A/d² against the ends' blend, clusters (the
inputs' larger count), evenness, size error and the largest contact gap; per case and method the ends'
Hausdorff distances, the output vertices over the inputs' and the engine's time; every missed aim is
flagged (✗). Results: build/quality/quality.json, quality.md (the summary table), quality_readme.md (the
README's "Quality" table) and a contact sheet per case and method in build/quality/sheets (Blender, Cycles
on the CPU; needs `blender` and the add-on installed, as ./dev.sh setup does).
"""
from __future__ import annotations

import argparse
import json
import math
import re
import subprocess
import sys
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Callable, Optional

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
import quality_assets as assets  # noqa: E402

import shapeblend  # noqa: E402
from shapeblend import quality, quality_pairs, samples  # noqa: E402

ROOT = Path(__file__).resolve().parents[1]
#: The methods, and "spherical/source", "smooth/source": those blends with topology="source" (issue 13 item 2).
METHODS = ("vertex_blend", "recombine", "spherical", "spherical/source", "smooth", "smooth/source")
VARIANTS = {"spherical/source": ("spherical", {"topology": "source"}), "smooth/source": ("smooth", {"topology": "source"})}
#: The methods whose output can grow past the inputs (item 2's bound).
_BOUNDED = ("spherical", "spherical/source", "smooth", "smooth/source")


@dataclass(frozen=True)
class Case:
    """A pair of models: `load` gives (source, target) Shapes, or None when its files are missing."""
    name: str
    load: Callable[[], Optional[tuple]]
    note: str = ""
    methods: tuple = METHODS
    heavy: bool = False  # minutes today (a spherical / smooth output of about a million vertices): --quick skips it


def _sample(mesh: samples.SampleMesh, name: str) -> shapeblend.Shape:
    return mesh.to_shape(name)


def _file(path: Optional[Path], name: str, size: Optional[float] = None) -> Optional[shapeblend.Shape]:
    """A mesh file as a Shape (OBJ groups as parts), scaled to bounding-box diagonal `size` if given."""
    if path is None:
        return None
    shape = shapeblend.read_mesh(str(path))
    return _resized(shape, size, name) if size else _renamed(shape, name)


def _renamed(shape: shapeblend.Shape, name: str) -> shapeblend.Shape:
    return shapeblend.Shape.from_polygons(shape.vertices, shape.face_indices, shape.face_offsets,
                                          shape.part_labels[shape.parts], name=name, part_names=shape.part_names)


def _resized(shape: shapeblend.Shape, diagonal: float, name: str) -> shapeblend.Shape:
    V = shape.vertices
    V = (V - (V.min(0) + V.max(0)) / 2) * (diagonal / np.linalg.norm(V.max(0) - V.min(0)))
    return shapeblend.Shape.from_polygons(V, shape.face_indices, shape.face_offsets, shape.part_labels[shape.parts],
                                          name=name, part_names=shape.part_names)


def _pair(a, b):
    return None if a is None or b is None else (a, b)


def _shared(kind: str, source: str, target: str) -> Callable:
    def load():
        data = assets.shared_data()
        if data is None:
            return None
        ext = "obj" if kind == "planes" else "off"
        return _pair(_file(data / kind / f"{source}.{ext}", source), _file(data / kind / f"{target}.{ext}", target))
    return load


def _cgal(source: str, target: str, sizes=(None, None)) -> Callable:
    return lambda: _pair(_file(assets.cgal_mesh(source), source, sizes[0]), _file(assets.cgal_mesh(target), target, sizes[1]))


def _flightgear(source: str, target: str) -> Callable:
    return lambda: _pair(_file(assets.flightgear_model(source), Path(source).stem),
                         _file(assets.flightgear_model(target), Path(target).stem))


def _generated(make: Callable, names: tuple) -> Callable:
    def load():
        a, b = make()
        return _sample(a, names[0]), _sample(b, names[1])
    return load


def _reposed():
    copy = quality_pairs.reposed_copy("quadruped")
    return _sample(copy.rest, "quadruped"), _sample(copy.copy, "quadruped_reposed")


CASES = (
    Case("samples/light_plane→airliner", _generated(samples.plane_pair, ("light_plane", "airliner")),
         "the demo's pair, seed 000 §7's sizes"),
    Case("samples/table4→table6", _generated(lambda: (samples.table(legs=4), samples.table(
        legs=6, top_size=(1.8, 0.05, 0.8), height=0.9)), ("table4", "table6")), "the demo's recombination"),
    Case("samples/box→blob", _generated(lambda: (samples.box(size=(1.4, 1.4, 1.4), subdivisions=6),
                                                 samples.blob(segments=48, rings=24)), ("box", "blob")),
         "the demo's smooth keys"),
    Case("data/c182→fokker50", _shared("planes", "c182", "fokker50"), "40 → 78 objects"),
    Case("data/bravo→a6m2", _shared("planes", "bravo", "a6m2"), "72 → 41 objects"),
    Case("data/T38→ercoupe", _shared("planes", "T38", "ercoupe"), "53 → 48 objects"),
    Case("data/cow→camel", _shared("organic", "cow", "camel"), "limbs in different directions (issue 13)"),
    Case("data/camel→man", _shared("organic", "camel", "man"), "limbs in different directions (issue 13)", heavy=True),
    Case("data/hand→cow", _shared("organic", "hand", "cow"), "limbs in different directions (issue 13)"),
    Case("data/spool→hand", _shared("organic", "spool", "hand"), ""),
    Case("data/elk→cow", _shared("organic", "elk", "cow"), "genus 1 source"),
    Case("data/head→man", _shared("organic", "head", "man"), "open source (boundary loops)"),
    Case("failure/single_body_plane", _generated(quality_pairs.single_body_plane_pair, ("one_body_plane", "airliner")),
         "(a) one body part → fuselage / wing / tail / engine parts (issue 12 item 1)"),
    Case("failure/two_scales", _generated(quality_pairs.two_scales_pair, ("blob_1.2", "box_20")),
         "(b) 1.2 → 20 units (issue 12 item 3)"),
    Case("failure/many_parts", _generated(quality_pairs.many_part_pair, ("twin_a", "twin_b")),
         "(c) 55 → 72 small touching parts (issue 12 item 2)"),
    Case("failure/upright→quadruped", _generated(quality_pairs.upright_quadruped_pair, ("biped", "quadruped")),
         "(d) upright character → quadruped raising its neck, Z up (issue 12 item 4)"),
    Case("failure/quadruped→biped", _generated(lambda: (quality_pairs.quadruped(), quality_pairs.biped()),
                                               ("quadruped", "biped")), "(e) limbs in different directions"),
    Case("failure/hand→quadruped", _generated(lambda: (quality_pairs.hand(), quality_pairs.quadruped()),
                                              ("hand", "quadruped")), "(e) limbs in different directions"),
    Case("failure/quadruped→reposed", _reposed, "(e) a re-posed, remeshed copy (issue 13 item 1)"),
    Case("cgal/bull→triceratops", _cgal("bull", "triceratops"),
         "libcgal-demo, 6.2 k → 2.8 k vertices, two scales as the files come (1.4 and 19 units across)"),
    Case("cgal/bull→triceratops@same size", _cgal("bull", "triceratops", (2.0, 2.0)), "the same, both 2 units across"),
    Case("cgal/bear→dino", _cgal("bear", "dino"), "libcgal-demo, 13.8 k → 3.9 k vertices"),
    Case("cgal/armadillo→diplodocus", _cgal("armadillo", "diplodocus"),
         "libcgal-demo, 26 k + 24 k vertices (issue 13 item 4's scaling case)", heavy=True),
    Case("fg/A320→767", _flightgear("A320/Models/A320.ac", "767/Models/767.ac"),
         "flightgear-data-ai: one body object → split airliner"),
    Case("fg/c310u3a→c421", _flightgear("c310u3a/Models/c310u3a.ac", "Cessna-421-Golden-Eagle/Models/c421.ac"),
         "flightgear-data-ai: two light twins of many objects"),
)


@dataclass
class Run:
    """One case × method: the measurements, or why there are none."""
    case: str
    method: str
    status: str = "ok"            # ok | skipped | failed
    reason: str = ""
    quality: Optional[quality.SequenceQuality] = None
    measure_s: float = 0.0
    sheet: str = ""
    extra: dict = field(default_factory=dict)


def run_case(case: Case, methods, keys: int, sequences: Optional[Path], matching: Optional[str] = None) -> list:
    loaded = case.load()
    if loaded is None:
        return [Run(case.name, m, "skipped", "its models could not be fetched (see the notes)") for m in methods]
    source, target = loaded
    runs, analyses = [], None
    for method in methods:
        run = Run(case.name, method)
        engine_method, options = VARIANTS.get(method, (method, {}))
        options = dict(options)
        if matching is not None and engine_method != "recombine":  # morph's `matching` (issue 12 item 1)
            options["matching"] = matching
        try:
            if method == "recombine":
                analyses = analyses or [shapeblend.analyze(source), shapeblend.analyze(target)]
                options["analyses"] = analyses  # cached: the analysis is not the morph's time
            seq = shapeblend.morph(source, target, method=engine_method, key_count=keys, **options)
        except shapeblend.UnsupportedError as error:
            run.status, run.reason = "skipped", str(error)
        except shapeblend.Error as error:
            run.status, run.reason = "failed", f"{type(error).__name__}: {error}"
        else:
            start = time.perf_counter()
            run.quality = quality.measure_sequence(seq, source, target)
            run.measure_s = time.perf_counter() - start
            if sequences is not None:
                run.sheet = str(_save_sequence(sequences, case.name, method, seq))
        runs.append(run)
    return runs


def _slug(case: str, method: str) -> str:
    return re.sub(r"[^A-Za-z0-9.@_-]+", "_", case.replace("→", "-to-") + "__" + method)


def _save_sequence(folder: Path, case: str, method: str, seq) -> Path:
    folder.mkdir(parents=True, exist_ok=True)
    path = folder / f"{_slug(case, method)}.npz"
    np.savez(path, keys=seq.keys, weights=seq.weights, face_indices=seq.face_indices, face_offsets=seq.face_offsets)
    return path


# ---- printing -------------------------------------------------------------------------------------

def _mark(met: bool) -> str:
    return "" if met else " ✗"


def _number(value, fmt: str) -> str:
    return "—" if value is None or (isinstance(value, float) and not math.isfinite(value)) else format(value, fmt)


def _worst(values) -> float:
    """The value of largest magnitude (NaN and None left out; NaN if none is left)."""
    return max((v for v in values if v is not None and math.isfinite(v)), key=abs, default=math.nan)


def key_table(runs: list) -> str:
    """Per method and key: the Markdown rows of one case."""
    lines = ["| method | w | self-int. (pts) | area ratio | clusters (inputs) | evenness | size error | contact gap |",
             "|---|---|---|---|---|---|---|---|"]
    aims = quality.AIMS
    for run in runs:
        if run.quality is None:
            lines.append(f"| {run.method} | {run.status}: {run.reason[:140]} | | | | | | |")
            continue
        q = run.quality
        limit = aims.vertex_blend_self_intersection_points if run.method == "vertex_blend" else aims.self_intersection_points
        inputs = max(q.source.clusters, q.target.clusters)
        for k in q.keys:
            lines.append(
                f"| {run.method} | {k.weight:.2f} | {k.self_intersection_points:+.1f}{_mark(k.self_intersection_points <= limit)} "
                f"| {_number(k.area_ratio, '.2f')}{_mark(not abs(k.area_error) > aims.area)} "
                f"| {k.clusters} ({inputs}){_mark(k.extra_clusters <= aims.extra_clusters)} "
                f"| {_number(k.evenness, '+.2f')}{_mark(not abs(k.evenness) > aims.evenness)} "
                f"| {_number(100 * k.size_error, '+.1f')} %{_mark(not abs(k.size_error) > aims.size)} "
                f"| {_number(k.contact_gap, '.2g')} |")
    return "\n".join(lines)


def method_table(runs: list) -> str:
    lines = ["| method | key 0 ↔ source | last key ↔ target | output / input vertices | engine | measured in | aims missed |",
             "|---|---|---|---|---|---|---|"]
    for run in runs:
        if run.quality is None:
            continue
        q = run.quality
        ratio_mark = _mark(q.vertex_ratio <= quality.AIMS.output_vertices) if run.method in _BOUNDED else ""
        lines.append(f"| {run.method} | {_number(100 * q.source_hausdorff, '.2g')} % | {_number(100 * q.target_hausdorff, '.2g')} % "
                     f"| {q.output_vertices} / {q.input_vertices} = {q.vertex_ratio:.1f}×{ratio_mark} "
                     f"| {_number(q.engine_ms, '.0f')} ms | {run.measure_s:.1f} s | {', '.join(q.misses()) or 'none'} |")
    return "\n".join(lines)


def summary_table(runs: list) -> str:
    """One row per case and method: the worst key of each figure (the README's table)."""
    lines = ["| case | method | self-int. (pts, worst key) | area ratio (worst) | extra clusters | evenness (worst) "
             "| size error (worst) | ends' Hausdorff (% d) | out / in vertices | engine | aims missed |",
             "|---|---|---|---|---|---|---|---|---|---|---|"]
    for run in runs:
        if run.quality is None:
            lines.append(f"| {run.case} | {run.method} | {run.status}: {run.reason[:90]} | | | | | | | | |")
            continue
        q = run.quality
        worst_area = 1.0 + _worst([k.area_error for k in q.keys])
        worst_even, worst_size = _worst([k.evenness for k in q.keys]), _worst([k.size_error for k in q.keys])
        lines.append(f"| {run.case} | {run.method} | {max(k.self_intersection_points for k in q.keys):+.1f} "
                     f"| {_number(worst_area, '.2f')} | {max(k.extra_clusters for k in q.keys):+d} | {_number(worst_even, '+.2f')} "
                     f"| {_number(100 * worst_size, '+.1f')} % | {_number(100 * q.source_hausdorff, '.1g')} / "
                     f"{_number(100 * q.target_hausdorff, '.2g')} | {q.vertex_ratio:.1f}× | {_number(q.engine_ms, '.0f')} ms "
                     f"| {', '.join(q.misses()) or 'none'} |")
    return "\n".join(lines)


def readme_table(records: list) -> str:
    """One row per case, one column per method: the worst key's self-intersection (points), area ratio,
    extra clusters, evenness and size error (and output / input vertices for spherical and smooth), ✗ after
    each missed aim: the README's "Quality" table, from to_json records (quality.json)."""
    aims = quality.AIMS
    by_case: dict = {}
    for record in records:
        by_case.setdefault(record["case"], {})[record["method"]] = record
    methods = [m for m in METHODS if any(m in row for row in by_case.values())]
    lines = ["| case | " + " | ".join(methods) + " |", "|---" * (len(methods) + 1) + "|"]
    for case, row in by_case.items():
        cells = []
        for method in methods:
            record = row.get(method)
            if record is None or "keys" not in record:
                cells.append("—" if record is None else record["status"])
                continue
            keys = record["keys"]
            limit = aims.vertex_blend_self_intersection_points if method == "vertex_blend" else aims.self_intersection_points
            si = max(k["self_intersection_points"] for k in keys)
            area = 1.0 + _worst([k["area_ratio"] - 1.0 for k in keys])
            extra = max(k["extra_clusters"] for k in keys)
            even, size = _worst([k["evenness"] for k in keys]), _worst([k["size_error"] for k in keys])
            ratio = record["output_vertices"] / record["input_vertices"]
            cells.append(f"{si:+.1f}{_mark(si <= limit)} · {_number(area, '.2f')}{_mark(not abs(area - 1) > aims.area)} · "
                         f"{extra:+d}{_mark(extra <= aims.extra_clusters)} · {_number(even, '+.2f')}"
                         f"{_mark(not abs(even) > aims.evenness)} · {_number(100 * size, '+.0f')} %"
                         f"{_mark(not abs(size) > aims.size)}"
                         + (f" · {ratio:.0f}×{_mark(ratio <= aims.output_vertices)}" if method in _BOUNDED else ""))
        lines.append(f"| {case} | " + " | ".join(cells) + " |")
    return "\n".join(lines)


def to_json(run: Run) -> dict:
    d = dict(case=run.case, method=run.method, status=run.status, reason=run.reason, sheet=run.sheet)
    if run.quality is not None:
        q = run.quality
        d.update(source_hausdorff=q.source_hausdorff, target_hausdorff=q.target_hausdorff, output_vertices=q.output_vertices,
                 input_vertices=q.input_vertices, engine_ms=q.engine_ms, measure_s=run.measure_s, misses=q.misses(),
                 inputs=dict(self_intersection=[q.source.self_intersection, q.target.self_intersection],
                             clusters=[q.source.clusters, q.target.clusters]),
                 keys=[dict(weight=k.weight, self_intersection_points=k.self_intersection_points, area_ratio=k.area_ratio,
                            clusters=k.clusters, extra_clusters=k.extra_clusters, evenness=k.evenness,
                            size_error=k.size_error, contact_gap=k.contact_gap,
                            visible_triangles=k.state.visible_triangles) for k in q.keys])
    return d


# ---- contact sheets ------------------------------------------------------------------------------

def render_sheets(sequences: Path, sheets: Path, blender: str) -> str:
    """Renders every saved sequence's contact sheet in one Blender process; returns a note."""
    import shutil
    if shutil.which(blender) is None:
        return f"'{blender}' is not installed: no contact sheets"
    command = [blender, "-b", "--factory-startup", "--python-exit-code", "1", "--python",
               str(ROOT / "bench" / "quality_sheets.py"), "--", str(sequences), str(sheets)]
    done = subprocess.run(command, capture_output=True, text=True)
    if done.returncode != 0:
        return "the contact sheets failed: " + (done.stderr or done.stdout).strip()[-600:]
    return f"contact sheets in {sheets}"


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0], formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--case", default="", help="regular expression on the case names (default: all)")
    parser.add_argument("--method", default=",".join(METHODS), help="comma-separated methods (default: all)")
    parser.add_argument("--keys", type=int, default=6, help="keys per sequence (default 6: w = 0, 0.2, ... 1)")
    parser.add_argument("--out", default=str(ROOT / "build" / "quality"), help="results folder")
    parser.add_argument("--no-sheets", action="store_true", help="skip the contact sheets (no Blender needed)")
    parser.add_argument("--blender", default="blender")
    parser.add_argument("--quick", action="store_true", help="skip the heavy cases (camel→man, armadillo→diplodocus: "
                        "minutes today, most of it the smooth interpolator and measuring a million-vertex output)")
    parser.add_argument("--matching", choices=("groups", "one_to_one"),
                        help="the part matching rule of the pair methods (default: morph's, 'groups')")
    parser.add_argument("--list", action="store_true", help="list the cases and exit")
    parser.add_argument("--table", metavar="JSON", help="print the README table of a quality.json and exit")
    args = parser.parse_args(argv)
    methods = [m.strip() for m in args.method.split(",") if m.strip()]
    unknown = set(methods) - set(METHODS)
    if unknown:
        parser.error(f"unknown methods {sorted(unknown)}; choose from {', '.join(METHODS)}")
    if args.table:
        print(readme_table(json.loads(Path(args.table).read_text())))
        return 0
    cases = [c for c in CASES if re.search(args.case, c.name) and not (args.quick and c.heavy)]
    if args.list:
        for c in CASES:
            print(f"{c.name:36s} {c.note}{' (heavy)' if c.heavy else ''}")
        return 0
    if not cases:
        parser.error(f"no case matches {args.case!r} (see --list)")
    out = Path(args.out)
    sequences = None if args.no_sheets else out / "sequences"
    if sequences is not None and sequences.exists():
        for old in sequences.glob("*.npz"):
            old.unlink()
    runs = []
    for case in cases:
        started = time.perf_counter()
        case_runs = run_case(case, [m for m in methods if m in case.methods], args.keys, sequences, args.matching)
        runs += case_runs
        print(f"\n### {case.name} — {case.note} ({time.perf_counter() - started:.1f} s)\n")
        first = next((r.quality for r in case_runs if r.quality is not None), None)
        if first is not None:
            print(f"inputs: self-intersection {100 * first.source.self_intersection:.1f} % / "
                  f"{100 * first.target.self_intersection:.1f} %, clusters {first.source.clusters} / "
                  f"{first.target.clusters}, vertices {first.input_vertices}\n")
        print(key_table(case_runs) + "\n")
        print(method_table(case_runs), flush=True)
    out.mkdir(parents=True, exist_ok=True)
    summary = summary_table(runs)
    print("\n## Summary (worst key per case and method)\n\n" + summary)
    if assets.notes:
        print("\nnotes:\n" + "\n".join(f"- {n}" for n in assets.notes))
    if sequences is not None:
        note = render_sheets(sequences, out / "sheets", args.blender)
        print("\n" + note)
        for run in runs:
            if run.sheet:
                png = out / "sheets" / (Path(run.sheet).stem + ".png")
                run.sheet = str(png) if png.exists() else ""
    (out / "quality.md").write_text(summary + "\n")
    (out / "quality_readme.md").write_text(readme_table([to_json(r) for r in runs]) + "\n")
    (out / "quality.json").write_text(json.dumps([to_json(r) for r in runs], indent=1, default=float) + "\n")
    print(f"\nresults: {out / 'quality.json'}, {out / 'quality.md'}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
