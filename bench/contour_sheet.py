"""Contact sheet of 2D contour blending (README, issue 15): one row per case, slices at w = 0, 0.1, … 1,
written as an SVG (filled even-odd, as Blender fills curves) with no dependency beyond numpy.

    python bench/contour_sheet.py [docs/contour_sheet.svg]
"""
from __future__ import annotations

import sys

import numpy as np

import shapeblend


def circle(n, r, cx=0.0, cy=0.0):
    a = 2 * np.pi * np.arange(n) / n
    return np.c_[cx + r * np.cos(a), cy + r * np.sin(a)]


def polygon(corners, per_side):
    corners = np.asarray(corners, float)
    s = np.arange(per_side)[:, None] / per_side
    return np.concatenate([c + s * (d - c) for c, d in zip(corners, np.roll(corners, -1, axis=0))])


def star(inner=0.45):
    a = np.pi / 2 + np.pi * np.arange(10) / 5
    r = np.where(np.arange(10) % 2 == 0, 1.0, inner)
    return np.c_[r * np.cos(a), r * np.sin(a)]


def cases():
    square = polygon([(-1, -1), (1, -1), (1, 1), (-1, 1)], 10)
    yield "square → two circles (a split)", shapeblend.blend_contours([[square], [circle(32, 0.4, -0.5), circle(32, 0.4, 0.5)]])
    outer8 = polygon([(-0.6, -1), (0.6, -1), (0.6, 1), (-0.6, 1)], 8)
    middle = polygon([(-0.6, -1), (0.5, -1), (0.6, 1), (-0.6, 1)], 8)
    seven = polygon([(-0.1, -1), (0.2, -1), (0.6, 1), (-0.6, 1), (-0.6, 0.7), (0.25, 0.7)], 5)
    yield "8 → key-shape (t = 0.5) → 7", shapeblend.blend_contours(
        [[outer8, circle(16, 0.3, 0, 0.5), circle(16, 0.3, 0, -0.5)], [middle, circle(16, 0.2, 0, 0.6)], [seven]])
    yield "star → circle, smooth", shapeblend.blend_contours([[star()], [circle(40, 0.7)]])
    yield "star → circle, sharp tips (§2.4.2)", shapeblend.blend_contours([[star()], [circle(40, 0.7)]], sharp=100)
    yield "square → circle, sweep from the top (§2.4.4)", shapeblend.blend_contours(
        [[square], [circle(40, 1.0)]], sweep=("y", -0.6))


def main() -> None:
    path = sys.argv[1] if len(sys.argv) > 1 else "docs/contour_sheet.svg"
    ws = np.linspace(0, 1, 11)
    cell, label = 64, 230
    rows = list(cases())
    out = [f'<svg xmlns="http://www.w3.org/2000/svg" width="{label + cell * len(ws)}" height="{cell * len(rows) + 20}" '
           'font-family="sans-serif" font-size="12">', '<rect width="100%" height="100%" fill="white"/>']
    for i, w in enumerate(ws):
        out.append(f'<text x="{label + cell * i + cell / 2}" y="14" text-anchor="middle">w = {w:.1f}</text>')
    for r, (name, seq) in enumerate(rows):
        y0 = 20 + r * cell
        out.append(f'<text x="6" y="{y0 + cell / 2 + 4}">{name}</text>')
        for i, w in enumerate(ws):
            cx, cy, scale = label + cell * i + cell / 2, y0 + cell / 2, cell * 0.4
            d = " ".join("M " + " L ".join(f"{cx + scale * x:.2f},{cy - scale * y:.2f}" for x, y in loop) + " Z"
                         for loop in seq.slice(w))
            out.append(f'<path d="{d}" fill="#3b6ea8" fill-rule="evenodd" stroke="#1b2e48" stroke-width="0.6"/>')
    out.append("</svg>")
    with open(path, "w", encoding="utf-8") as f:
        f.write("\n".join(out) + "\n")
    print(f"wrote {path}: {len(rows)} cases × {len(ws)} slices")


if __name__ == "__main__":
    main()
