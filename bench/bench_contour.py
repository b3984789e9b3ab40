"""Benchmark of 2D contour blending (seed 002 §2.1, issue 15's aim: <= 50 ms).

    python bench/bench_contour.py [--runs N] [--json PATH]

Two 500-vertex contours, a five-lobed flower (r = 1 + 0.25 cos 5θ) into a square of side 1.6 turned by
10°, the whole sequence at the defaults: the initial I-mesh, 2 levels of 1-to-4 subdivision, the
variational optimization and the 6 baked slices (key_count=6). Prints the median and the minimum of
`runs` calls after one warm-up call, with the engine's own stage times (ms) of the median run.
"""
from __future__ import annotations

import argparse
import json
import time

import numpy as np

import shapeblend


def flower(n: int = 500) -> np.ndarray:
    a = 2 * np.pi * np.arange(n) / n
    r = 1 + 0.25 * np.cos(5 * a)
    return np.c_[r * np.cos(a), r * np.sin(a)]


def square(n: int = 500, side: float = 1.6, degrees: float = 10.0) -> np.ndarray:
    s = np.arange(n // 4)[:, None] / (n // 4)
    h = side / 2
    corners = np.array([(-h, -h), (h, -h), (h, h), (-h, h)])
    loop = np.concatenate([c + s * (d - c) for c, d in zip(corners, np.roll(corners, -1, axis=0))])
    t = np.radians(degrees)
    return loop @ np.array([[np.cos(t), np.sin(t)], [-np.sin(t), np.cos(t)]])


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--runs", type=int, default=20)
    parser.add_argument("--json")
    args = parser.parse_args()
    keys = [[flower()], [square()]]
    shapeblend.blend_contours(keys)  # warm-up
    runs = []
    for _ in range(args.runs):
        start = time.perf_counter()
        seq = shapeblend.blend_contours(keys)
        runs.append(((time.perf_counter() - start) * 1e3, seq.report))
    runs.sort(key=lambda r: r[0])
    median_ms, report = runs[len(runs) // 2]
    t = report["timings_ms"]
    print(f"contour blend, 500 + 500 vertices, subdivision 2 ({report['vertices']} I-mesh vertices, "
          f"{report['triangles']} triangles), 6 baked slices: median {median_ms:.1f} ms (min {runs[0][0]:.1f} ms) "
          f"over {args.runs} runs; engine: initial {t['initial']:.1f}, subdivide {t['subdivide']:.1f}, "
          f"optimize {t['optimize']:.1f}, I-mesh total {t['total']:.1f} ms; aim <= 50 ms")
    if args.json:
        with open(args.json, "w", encoding="utf-8") as f:
            json.dump({"median_ms": median_ms, "min_ms": runs[0][0], "report": report}, f, indent=1)


if __name__ == "__main__":
    main()
