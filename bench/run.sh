#!/usr/bin/env bash
# The benchmarks in one command (./dev.sh bench calls it; run it from anywhere):
#   1. builds bench/bench_vertex_blend, bench_analysis, bench_recombine, bench_spherical, bench_smooth and
#      bench_correspondence in Release (build/bench;
#      Ninja when available),
#   2. runs the engine benchmarks (Google Benchmark; JSON in build/bench/results/engine.json,
#      analysis.json, recombine.json, spherical.json, smooth.json and correspondence.json: the vertex blend, the
#      shape analysis, the recombination, the spherical blend, the smooth interpolator, the correspondence engine),
#   3. runs the Blender end-to-end benchmarks (needs `blender` and the add-on installed in
#      Blender's user add-on folder; JSON in build/bench/results/blender.json and
#      blender_recombine.json: the vertex-blend operator, the recombination at 2.5 M triangles),
#   4. prints a Markdown summary against the papers (seed 000 §7: 970 = 90 + 630 + 70 ms; seed 001
#      §4: a 2.5 M-polygon robot analysed in about 10 s; seed 002 §3: 5 min for a 25 k-triangle blend),
#      also written to build/bench/results/summary.md,
#   5. runs the quality benchmark (bench/quality.py with the venv of ./dev.sh setup: self-intersection,
#      area, clusters, evenness, size per case, method and key; contact sheets; build/quality) and
#      appends its summary table.
# Knobs (environment): SHAPEBLEND_BENCH_MIN_TIME (seconds per case and repetition, default 0.2),
# SHAPEBLEND_BENCH_REPETITIONS (default 5; the summary shows medians), SHAPEBLEND_BENCH_FILTER
# (a --benchmark_filter regex, default all), SHAPEBLEND_BENCH_RUNS (Blender runs per case, default 10),
# SHAPEBLEND_BENCH_PAIR (the real Blender pair, default bravo:a6m2), SHAPEBLEND_DATA (folder with
# planes/, default ../shared/data next to the repository), SHAPEBLEND_BENCH_ALL_PAIRS=1 (all 30
# ordered plane pairs in the engine benchmark), SHAPEBLEND_BENCH_MESHES (a folder of OFF models such as CGAL's
# data/meshes: the correspondence benchmark's Models/ cases), BLENDER (the Blender executable, default blender),
# SHAPEBLEND_QUALITY_CASES / SHAPEBLEND_QUALITY_METHODS (the quality benchmark's --case regex and
# --method list, default all), SHAPEBLEND_QUALITY_SHEETS=0 (no contact sheets).
set -euo pipefail
ROOT=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
cd "$ROOT"

BUILD=build/bench
RESULTS=$BUILD/results
MIN_TIME=${SHAPEBLEND_BENCH_MIN_TIME:-0.2}
REPETITIONS=${SHAPEBLEND_BENCH_REPETITIONS:-5}
FILTER=${SHAPEBLEND_BENCH_FILTER:-.}
RUNS=${SHAPEBLEND_BENCH_RUNS:-10}
PAIR=${SHAPEBLEND_BENCH_PAIR:-bravo:a6m2}
BLENDER=${BLENDER:-blender}
PYTHON=$(command -v python3 || echo /usr/bin/python3)

step() { printf '\n==> %s\n' "$*"; }
mkdir -p "$RESULTS"
rm -f "$RESULTS"/*.json "$RESULTS/summary.md"

# What is measured: the commit and whether the engine's sources differ from it (read-only git).
SOURCE="working tree (no git)"
if git -C "$ROOT" rev-parse --git-dir >/dev/null 2>&1; then
  SOURCE="commit $(GIT_OPTIONAL_LOCKS=0 git -C "$ROOT" rev-parse --short HEAD)"
  if ! GIT_OPTIONAL_LOCKS=0 git -C "$ROOT" diff --quiet HEAD -- cpp bindings addon; then
    DIFF=$(GIT_OPTIONAL_LOCKS=0 git -C "$ROOT" diff HEAD -- cpp bindings addon | sha1sum | cut -c1-8)
    SOURCE="$SOURCE + uncommitted changes in cpp/, bindings/ or addon/ (diff sha1 $DIFF)"
  fi
fi

step "building the engine benchmark (Release, $BUILD)"
if [ ! -d /usr/include/benchmark ] && [ ! -d /usr/local/include/benchmark ]; then
  echo "Google Benchmark is missing: install Debian's libbenchmark-dev (apt-get install libbenchmark-dev)" >&2
  exit 1
fi
GENERATOR=()
if [ ! -f "$BUILD/CMakeCache.txt" ] && command -v ninja >/dev/null; then GENERATOR=(-G Ninja); fi
cmake -S . -B "$BUILD" "${GENERATOR[@]}" -DCMAKE_BUILD_TYPE=Release -DSHAPEBLEND_BUILD_BENCHMARKS=ON \
      -DSHAPEBLEND_BUILD_PYTHON=OFF >"$BUILD/configure.log" 2>&1 || { cat "$BUILD/configure.log"; exit 1; }
cmake --build "$BUILD" --target bench_vertex_blend bench_analysis bench_recombine bench_spherical bench_smooth bench_correspondence >"$BUILD/build.log" 2>&1 ||
  { cat "$BUILD/build.log"; exit 1; }

step "engine benchmark: vertex blend (min time ${MIN_TIME}s, $REPETITIONS repetitions; medians in the summary)"
"$BUILD/bench/bench_vertex_blend" --benchmark_filter="$FILTER" --benchmark_min_time="$MIN_TIME" \
  --benchmark_repetitions="$REPETITIONS" --benchmark_display_aggregates_only=true \
  --benchmark_counters_tabular=true --benchmark_out="$RESULTS/engine.json" --benchmark_out_format=json

step "engine benchmark: shape analysis (3 repetitions; the segmentations once)"
"$BUILD/bench/bench_analysis" --benchmark_filter="$FILTER" --benchmark_min_time="$MIN_TIME" \
  --benchmark_repetitions=3 --benchmark_display_aggregates_only=true \
  --benchmark_counters_tabular=true --benchmark_out="$RESULTS/analysis.json" --benchmark_out_format=json

step "engine benchmark: recombination (3 repetitions)"
"$BUILD/bench/bench_recombine" --benchmark_filter="$FILTER" --benchmark_min_time="$MIN_TIME" \
  --benchmark_repetitions=3 --benchmark_display_aggregates_only=true \
  --benchmark_counters_tabular=true --benchmark_out="$RESULTS/recombine.json" --benchmark_out_format=json

step "engine benchmark: spherical blend (3 repetitions)"
"$BUILD/bench/bench_spherical" --benchmark_filter="$FILTER" --benchmark_min_time="$MIN_TIME" \
  --benchmark_repetitions=3 --benchmark_display_aggregates_only=true \
  --benchmark_counters_tabular=true --benchmark_out="$RESULTS/spherical.json" --benchmark_out_format=json

step "engine benchmark: smooth interpolator (3 repetitions)"
"$BUILD/bench/bench_smooth" --benchmark_filter="$FILTER" --benchmark_min_time="$MIN_TIME" \
  --benchmark_repetitions=3 --benchmark_display_aggregates_only=true \
  --benchmark_counters_tabular=true --benchmark_out="$RESULTS/smooth.json" --benchmark_out_format=json

step "engine benchmark: correspondence (3 repetitions)"
"$BUILD/bench/bench_correspondence" --benchmark_filter="$FILTER" --benchmark_min_time="$MIN_TIME" \
  --benchmark_repetitions=3 --benchmark_display_aggregates_only=true \
  --benchmark_counters_tabular=true --benchmark_out="$RESULTS/correspondence.json" --benchmark_out_format=json

step "Blender end-to-end benchmark ($RUNS runs per case)"
status=0
if ! command -v "$BLENDER" >/dev/null; then
  echo "note: '$BLENDER' is not installed: the Blender benchmark is skipped"
else
  # The figures are only meaningful for the current sources: say when the installed add-on is older.
  ADDON="${XDG_CONFIG_HOME:-$HOME/.config}/blender/3.4/scripts/addons/shapeblend"
  if [ -d "$ADDON" ]; then
    for f in addon/shapeblend/*.py; do
      cmp -s "$f" "$ADDON/$(basename "$f")" ||
        { echo "warning: the installed add-on's $(basename "$f") differs from $f (reinstall: ./dev.sh setup)"; }
    done
    core=$(ls "$ADDON"/_core*.so 2>/dev/null | head -n1 || true)
    if [ -n "$core" ] && [ -n "$(find cpp bindings -newer "$core" -type f -print -quit)" ]; then
      echo "warning: engine sources are newer than the installed $core (reinstall: ./dev.sh setup)"
    fi
  fi
  "$BLENDER" -b --factory-startup --python-exit-code 1 --python bench/bench_blender.py -- \
    --runs "$RUNS" --pair "$PAIR" --json "$RESULTS/blender.json" 2>&1 | grep -v '^Info: Morph ' || status=$?
  [ "$status" -eq 0 ] || echo "the Blender benchmark failed (exit status $status); see the messages above" >&2
  step "Blender recombination benchmark (2.5 M triangles per model)"
  "$BLENDER" -b --factory-startup --python-exit-code 1 --python bench/bench_blender_recombine.py -- \
    --runs 3 --json "$RESULTS/blender_recombine.json" || status=$?
fi

step "summary (Markdown, also in $RESULTS/summary.md)"
"$PYTHON" bench/summary.py "$RESULTS/engine.json" "$RESULTS/blender.json" --analysis "$RESULTS/analysis.json" \
  --recombine "$RESULTS/recombine.json" --blender-recombine "$RESULTS/blender_recombine.json" \
  --spherical "$RESULTS/spherical.json" --smooth "$RESULTS/smooth.json" --source "$SOURCE" | tee "$RESULTS/summary.md"
step "quality benchmark (bench/quality.py: the aims of issues 12 and 13)"
QUALITY_ARGS=(--blender "$BLENDER")
[ -n "${SHAPEBLEND_QUALITY_CASES:-}" ] && QUALITY_ARGS+=(--case "$SHAPEBLEND_QUALITY_CASES")
[ -n "${SHAPEBLEND_QUALITY_METHODS:-}" ] && QUALITY_ARGS+=(--method "$SHAPEBLEND_QUALITY_METHODS")
[ "${SHAPEBLEND_QUALITY_SHEETS:-1}" = 0 ] && QUALITY_ARGS+=(--no-sheets)
if [ -x "$ROOT/.venv/bin/python" ] && "$ROOT/.venv/bin/python" -c "import shapeblend.quality" 2>/dev/null; then
  "$ROOT/.venv/bin/python" bench/quality.py "${QUALITY_ARGS[@]}" || status=$?
  { printf '\n## Quality (bench/quality.py, worst key per case and method)\n\n'; cat build/quality/quality.md; } \
    >>"$RESULTS/summary.md" 2>/dev/null || true
else
  echo "note: the quality benchmark needs the shapeblend wheel in .venv (./dev.sh setup): skipped"
fi
exit "$status"
