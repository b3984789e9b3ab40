"""Markdown summary of the benchmark results against the papers (run by bench/run.sh).

    python3 bench/summary.py ENGINE_JSON [BLENDER_JSON] [--analysis ANALYSIS_JSON] [--recombine RECOMBINE_JSON]
                             [--blender-recombine BLENDER_RECOMBINE_JSON] [--spherical SPHERICAL_JSON]
                             [--smooth SMOOTH_JSON] [--source TEXT]

ENGINE_JSON: Google Benchmark's --benchmark_out (JSON) of bench_vertex_blend; medians of the
repetitions are used when there are several. BLENDER_JSON: the --json output of bench_blender.py
(optional: left out or missing, the Blender table says so). ANALYSIS_JSON: bench_analysis's
--benchmark_out (against seed 001 §4); RECOMBINE_JSON: bench_recombine's, BLENDER_RECOMBINE_JSON:
bench_blender_recombine.py's --json (against seed 001 §4's synthesis figures); SPHERICAL_JSON:
bench_spherical's (against seed 000 §7's second method); SMOOTH_JSON: bench_smooth's (against seed 002 §3's
5 minutes for a 25 k-triangle blend). Standard library only.
"""
from __future__ import annotations

import json
import os
import sys

PAPER = {"total": 970.0, "match": 90.0, "blend": 630.0, "relink": 70.0}  # ms, seed 000 §7
PAPER_VERTICES = (7 * 710, 11 * 560)  # "7 and 11 parts ... about 710 and 560 vertices per part"
PAPER_ANALYSIS_S = 10.0  # seed 001 §4: a robot of about 2.5 M polygons analysed in about 10 s
SYMMETRY_KINDS = {0: "none", 1: "reflection", 2: "translation", 3: "rotation"}


def engine_rows(path: str):
    """{run_name: entry} with the median aggregate where present, else the single run; skipped
    cases as {run_name: {"error": message}}; and the benchmark context."""
    with open(path) as fh:
        data = json.load(fh)
    rows, order = {}, []
    for entry in data.get("benchmarks", []):
        name = entry.get("run_name", entry["name"])
        for suffix in ("/real_time", "/process_time"):  # the time options Google Benchmark appends
            if name.endswith(suffix):
                name = name[: -len(suffix)]
        if name not in order:
            order.append(name)
        if entry.get("error_occurred"):
            rows[name] = {"error": entry.get("error_message", "skipped")}
        elif entry.get("run_type") == "aggregate":
            if entry.get("aggregate_name") == "median":
                rows[name] = dict(entry, aggregate="median")
        elif name not in rows or "aggregate" not in rows[name]:
            rows.setdefault(name, entry)
    return [(name, rows[name]) for name in order if name in rows], data.get("context", {})


def fmt(value, digits=1):
    if value is None:
        return "—"
    if abs(value) >= 100:
        return f"{value:.0f}"
    return f"{value:.{digits}f}"


def label(name: str) -> str:
    group, _, rest = name.partition("/")
    rest = rest.replace("/paper:970ms", "").replace("_to_", " → ")
    if group == "Scaling":
        base, _, level = rest.rpartition("/subdiv:")
        return f"sample pair ×4^{level} (subdivided {level}×)"
    if group == "PaperPair":
        return f"sample {rest}"
    return f"{group.lower()} {rest}"


def engine_table(rows) -> list[str]:
    out = ["| case | vertices src → tgt | parts src → tgt | matched pairs | preprocess | matching | correspondence "
           "| re-linking | keys | **total** | process CPU | µs / vertex | vs paper (970 ms) |",
           "|---|---|---|---|---|---|---|---|---|---|---|---|---|",
           f"| seed 000 §7, the paper's plane pair | ≈{PAPER_VERTICES[0]} → ≈{PAPER_VERTICES[1]} | 7 → 11 | — | — "
           f"| {PAPER['match']:.0f} | {PAPER['blend']:.0f} (\"blending\") | {PAPER['relink']:.0f} | (in blending) "
           f"| **{PAPER['total']:.0f}** | — | {1000 * PAPER['total'] / sum(PAPER_VERTICES):.0f} | 1× |"]
    for name, r in rows:
        if "error" in r:
            out.append(f"| {label(name)} | skipped: {r['error']} ||||||||||||")
            continue
        vs, vt = int(r["V_src"]), int(r["V_tgt"])
        total = r["total_ms"]
        cpu = r.get("cpu_time") if r.get("time_unit", "ms") == "ms" else None
        versus = f"{PAPER['total'] / total:.0f}× faster" if total > 0 and not name.startswith("Scaling/") else "—"
        out.append(
            f"| {label(name)} | {vs} → {vt} | {int(r['P_src'])} → {int(r['P_tgt'])} | {int(r['pairs'])} "
            f"| {fmt(r['prep_ms'])} | {fmt(r['match_ms'])} | {fmt(r['corr_ms'])} | {fmt(r['relink_ms'])} "
            f"| {fmt(r['keys_ms'])} | **{fmt(total)}** | {fmt(cpu)} | {1000 * total / (vs + vt):.2f} | {versus} |")
    return out


def blender_table(path: str | None) -> list[str]:
    if not path or not os.path.isfile(path):
        return ["(the Blender benchmark did not run or wrote no results)"]
    with open(path) as fh:
        data = json.load(fh)
    out = [f"Blender {data.get('blender', '?')}, `bpy.ops.shapeblend.morph(key_count=6)` (the vertex blend unless "
           f"the case says SPHERICAL or SMOOTH); median (min) of "
           f"{data['results'][0]['runs'] if data.get('results') else '?'} runs after one warm-up run, ms.", "",
           "| case | vertices src → tgt | parts src → tgt | read models | engine | `morph()` call "
           "| write keys | other | **whole operator** | first run |",
           "|---|---|---|---|---|---|---|---|---|---|"]
    for r in data.get("results", []):
        t = r["times_ms"]
        cell = lambda s: f"{fmt(t[s]['median'])} ({fmt(t[s]['min'])})"  # noqa: E731
        out.append(f"| {r['case']} | {r['source_vertices']} → {r['target_vertices']} "
                   f"| {r['source_parts']} → {r['target_parts']} | {cell('read')} | {cell('engine')} "
                   f"| {cell('morph')} | {cell('write')} | {cell('other') if 'other' in t else '—'} "
                   f"| **{cell('operator')}** | {fmt(t['operator']['first'])} |")
    out.append(f"| seed 000 §7 (engine only, no host application) | ≈{PAPER_VERTICES[0]} → ≈{PAPER_VERTICES[1]} "
               f"| 7 → 11 | — | {PAPER['total']:.0f} | — | — | — | — | — |")
    out += ["", "read = `mesh_io.read_model` of both models; engine = the engine's own total; `morph()` call = "
            "the Python call around it (binding, numpy copies); write = `shape_keys.write_morph_object` "
            "(SPHERICAL, SMOOTH: `write_recombined_object`, the combined or shared mesh with the models' UVs); "
            "other = the rest of the operator, mostly `bpy.ops`' view-layer (depsgraph) update before and "
            "after the call."]
    return out


def analysis_table(path: str | None) -> list[str]:
    if not path or not os.path.isfile(path):
        return ["(the analysis benchmark did not run or wrote no results)"]
    rows, _context = engine_rows(path)
    fleet = [(n, r) for n, r in rows if n.startswith("Fleet/") and "error" not in r]
    out = ["| case | triangles | parts | samples | contacts | symmetry | levels | sampling | contacts "
           "| symmetry | hierarchy | **total** | µs / triangle | peak memory | vs paper (≈10 s for 2.5 M) |",
           "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|",
           f"| seed 001 §4, the paper's robot | ≈2.5 M polygons | — | — | — | — | — | — | — | — | — "
           f"| **{1000 * PAPER_ANALYSIS_S:.0f}** | {1e6 * PAPER_ANALYSIS_S / 2.5e6:.1f} | — | 1× |"]
    for name, r in fleet:
        copies, _, level = name[len("Fleet/airliners:"):].partition("/subdiv:")
        total, triangles = r["total_ms"], r["triangles"]
        out.append(
            f"| {copies} airliner{'s' if copies != '1' else ''}, subdivided {level}× | {triangles / 1e3:.0f} k "
            f"| {int(r['parts'])} | {int(r['samples'])} | {int(r['contacts'])} "
            f"| {SYMMETRY_KINDS.get(int(r['symmetry']), '?')} | {int(r['levels'])} | {fmt(r['sampling_ms'])} "
            f"| {fmt(r['contacts_ms'])} | {fmt(r['symmetry_ms'])} | {fmt(r['hierarchy_ms'])} | **{fmt(total)}** "
            f"| {1000 * total / triangles:.2f} | {r['peak_rss_MB']:.0f} MB "
            f"| {f'{1000 * PAPER_ANALYSIS_S / total:.0f}× faster' if triangles >= 2e6 else '—'} |")
    segmentation = [(n, r) for n, r in rows if n.startswith("Segmentation/") and "error" not in r]
    if segmentation:
        out += ["", "Automatic segmentation of one-piece meshes (CGAL's SDF, 6 parts; not in the totals above), "
                "one run each:", "", "| model | faces | parts | time |", "|---|---|---|---|"]
        for name, r in segmentation:
            model = name.partition("/")[2].partition("/")[0]  # without "/iterations:1/repeats:1"
            out.append(f"| {model} | {int(r['faces'])} | {int(r['segments'])} | {fmt(r['real_time'])} ms |")
    return out


def recombine_table(path: str | None, blender_path: str | None) -> list[str]:
    if not path or not os.path.isfile(path):
        return ["(the recombination benchmark did not run or wrote no results)"]
    rows = dict(engine_rows(path)[0])
    find = lambda prefix: next((r for n, r in rows.items() if n.startswith(prefix) and "error" not in r), None)  # noqa: E731
    plan, aligned, solve, half, keys = (find(p) for p in ("Plan/", "PlanWithAlignment/", "Solve/", "Evaluate/w:0.5",
                                                          "Sequence/"))
    out = ["| stage | ours | paper (seed 001 §4) | aim |", "|---|---|---|---|"]
    if plan:
        out.append(f"| shape matching (Algorithm 1, {int(plan['levels'])} levels, {int(plan['slots'])} matched nodes) "
                   f"| **{fmt(plan['match_ms'])} ms** | 720 ms | ≤ 50 ms |")
        out.append(f"| re-planning with other settings (matching + node contacts + output layout) "
                   f"| {fmt(plan['real_time'])} ms | — | — |")
    if aligned:
        out.append(f"| planning from scratch (PCA alignment included) | {fmt(aligned['real_time'])} ms | — | — |")
    if solve:
        out.append(f"| node selection + mass-spring solve at w = 0.5 ({int(solve['springs'])} springs) "
                   f"| **{fmt(solve['real_time'], 2)} ms** | — | ≤ 1 ms |")
    if half:
        out.append(f"| one in-between at w = 0.5, every vertex written | **{fmt(half['real_time'])} ms** "
                   f"| 200 ms (5 fps) | ≤ 20 ms |")
    if keys:
        out.append(f"| six keys with the polygons (the MorphSequence) | {fmt(keys['real_time'])} ms | — | — |")
    if blender_path and os.path.isfile(blender_path):
        with open(blender_path) as fh:
            b = json.load(fh)
        t = b["times_ms"]
        out.append(f"| Blender {b['blender']}: the operator with the analyses cached (read + cache "
                   f"{fmt(t['read']['median'])}, engine {fmt(t['engine']['median'])}, writing the object and six keys "
                   f"{fmt(t['write']['median'])}) | {fmt(t['operator']['median'])} ms | — | — |")
        out.append(f"| Blender: Analyze on each model (the engine's analysis inside it) | "
                   f"{' + '.join(fmt(v['operator']) + ' (' + fmt(v['engine']) + ')' for v in b['analysis_ms'].values())}"
                   f" ms | ≈ 10 000 ms each | — |")
        if "live_preview" in b:
            live = b["live_preview"]
            out.append(f"| Blender: live preview, ob['morph'] to the evaluated in-between ({live['vertices']} vertices) | "
                       f"{live['median_ms']:.1f} ms | 200 ms (5 fps) | — |")
    return out


def spherical_table(path: str | None) -> list[str]:
    """bench_spherical's cases: the paper's plane pair (170 s), organic pairs, the 1 k - 100 k growth."""
    if not path or not os.path.isfile(path):
        return ["(the spherical blend benchmark did not run or wrote no results)"]
    out = ["| case | vertices (source + target) | M_c vertices (crossings) | parameterize | overlay | keys | "
           "total | paper | inverted |", "|---|---|---|---|---|---|---|---|---|"]
    for name, r in engine_rows(path)[0]:
        group, _, rest = name.partition("/")
        title = rest.replace("/paper:170s", "").replace("_to_", " → ").replace("blob_to_box/V:", "blob → box, ~")
        title = f"{'sample' if group == 'PaperPair' else group.lower()} {title}"
        if "error" in r:
            out.append(f"| {title} | skipped: {r['error']} | | | | | | | |")
            continue
        paper = (f"{fmt(r['paper_ms'] / 1000)} s (**{fmt(r['x_paper'])}×** faster here)" if "paper_ms" in r else "—")
        out.append(f"| {title} | {int(r['V_src'])} + {int(r['V_tgt'])} | {int(r['V_c'])} ({int(r['crossings'])}) "
                   f"| {fmt(r['param_ms'])} ms | {fmt(r['overlay_ms'])} ms | {fmt(r['keys_ms'])} ms "
                   f"| **{fmt(r['total_ms'])} ms** | {paper} | {int(r['inverted'])} |")
    return out


def smooth_table(path: str | None) -> list[str]:
    """bench_smooth's cases: organic pairs and a chain of three, the blob → box growth (against 5 min)."""
    if not path or not os.path.isfile(path):
        return ["(the smooth interpolator benchmark did not run or wrote no results)"]
    out = ["| case | key vertices | shared vertices / triangles | parameterize | overlay | detail | I-mesh | keys | "
           "total | paper (25 k triangles: 5 min) | inverted |", "|---|---|---|---|---|---|---|---|---|---|---|"]
    for name, r in engine_rows(path)[0]:
        group, _, rest = name.partition("/")
        title = f"{group.lower()} {rest.replace('_to_', ' → ').replace('blob_to_box/V:', 'blob → box, ~')}"
        if "error" in r:
            out.append(f"| {title} | skipped: {r['error']} | | | | | | | | | |")
            continue
        out.append(f"| {title} | {int(r['V_keys'])} | {int(r['V_out'])} / {int(r['T_out'])} | {fmt(r['param_ms'])} ms "
                   f"| {fmt(r['overlay_ms'])} ms | {fmt(r['detail_ms'])} ms | {fmt(r['solve_ms'])} ms "
                   f"| {fmt(r['keys_ms'])} ms | **{fmt(r['total_ms'])} ms** | {fmt(r['x_paper'])}× faster "
                   f"| {int(r['inverted'])} |")
    return out


def main(argv):
    named = {}
    for flag in ("--source", "--analysis", "--recombine", "--blender-recombine", "--spherical", "--smooth"):
        if flag in argv:
            i = argv.index(flag)
            named[flag] = argv[i + 1]
            argv = argv[:i] + argv[i + 2:]
    source, analysis = named.get("--source"), named.get("--analysis")
    recombine, blender_recombine = named.get("--recombine"), named.get("--blender-recombine")
    if not argv:
        sys.exit(__doc__)
    rows, context = engine_rows(argv[0])
    lines = ["### Benchmarks against seed 000 §7", ""]
    load = context.get("load_avg")
    machine = (f"{context.get('num_cpus', '?')} × {context.get('mhz_per_cpu', '?')} MHz, "
               f"{context.get('host_name', '?')}, {context.get('date', '?')}"
               + (f", load average {' / '.join(f'{x:.1f}' for x in load)} at the start" if load else ""))
    lines.append(f"Machine: {machine}." + (f" Sources: {source}." if source else ""))
    lines.append("")
    reps = next((r.get("repetitions") for _, r in rows if "repetitions" in r), None)
    lines.append(f"**Engine** (`bench/bench_vertex_blend`, C++ Release, one call = the whole sequence of K = 6 keys "
                 f"(4 in-betweens); {'median of ' + str(reps) + ' repetitions' if reps and reps > 1 else 'one run'}; "
                 "stage times from the engine's own report, ms; process CPU = all threads, from Google Benchmark). The paper's \"part blending\" is our "
                 "correspondence + keys; it does not list preprocessing.")
    lines.append("")
    lines += engine_table(rows)
    lines += ["", "**Blender end to end** (`bench/bench_blender.py`)", ""]
    lines += blender_table(argv[1] if len(argv) > 1 else None)
    lines += ["", "### Shape analysis against seed 001 §4", "",
              "**Engine** (`bench/bench_analysis`, C++ Release, `analyze` with the defaults: given parts, "
              "spacing 1 % of the diagonal, 32–4096 samples per part, contacts at 0.1 %, 400 RANSAC trials "
              "per symmetry kind; median of 3 repetitions, ms; memory = the process's peak resident set after "
              "the case, cases run smallest first). Inputs: copies of the sample airliner (11 parts) in rows "
              "of eight, every polygon split into four 0 or 1 times.", ""]
    lines += analysis_table(analysis)
    lines += ["", "### Recombination against seed 001 §4", "",
              "**Engine** (`bench/bench_recombine`, C++ Release, medians of 3 repetitions; the analyses cached) and "
              "**Blender** (`bench/bench_blender_recombine.py`): 52 airliners (2.53 M triangles, 572 parts) into 64 "
              "light planes (2.52 M triangles, 448 parts) in the engine; 204 airliners into 250 light planes "
              "(2.5 M triangles each, one object each) in Blender.", ""]
    lines += recombine_table(recombine, blender_recombine)
    lines += ["", "### Spherical blend against seed 000 §7", "",
              "**Engine** (`bench/bench_spherical`, C++ Release, one call = the whole sequence of K = 6 keys; median of "
              "3 repetitions, ms; inverted = inverted triangles of every embedding and every M_c, exact predicates). "
              "The paper: 170 s for its plane pair (7 and 11 parts, about 710 and 560 vertices per part).", ""]
    lines += spherical_table(named.get("--spherical"))
    lines += ["", "### Smooth interpolator against seed 002 §3", "",
              "**Engine** (`bench/bench_smooth`, C++ Release, one call = 6 slices t = 0, 0.2, … 1 with 41 layers and "
              "detail transfer; median of 3 repetitions, ms; inverted = inverted triangles of the shared surface). "
              "The paper: about 5 minutes for a 25 k-triangle blend (Pentium III, 700 MHz).", ""]
    lines += smooth_table(named.get("--smooth"))
    print("\n".join(lines))


if __name__ == "__main__":
    main(sys.argv[1:])
