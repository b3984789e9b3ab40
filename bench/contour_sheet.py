"""Contact sheet of 2D contour blending (README, issue 15): one row per case, slices at w = 0, 0.1, … 1,
filled even-odd (as Blender fills curves) by a small scanline rasterizer, written as a PNG with no
dependency beyond numpy (and zlib).

    python bench/contour_sheet.py [docs/contour_sheet.png]
"""
from __future__ import annotations

import struct
import sys
import zlib

import numpy as np

import shapeblend
from shapeblend.contour_samples import circle, eight, eight_to_seven_middle, seven, square, star


def cases():
    yield "square → two circles (a split)", shapeblend.blend_contours(
        [[square()], [circle(32, 0.4, -0.5), circle(32, 0.4, 0.5)]])
    yield "8 → key-shape (t = 0.5) → 7", shapeblend.blend_contours([eight(), eight_to_seven_middle(), seven()])
    yield "star → circle, smooth", shapeblend.blend_contours([[star()], [circle(40, 0.7)]])
    yield "star → circle, sharp tips (§2.4.2)", shapeblend.blend_contours([[star()], [circle(40, 0.7)]], sharp=100)
    yield "square → circle, sweep from the top (§2.4.4)", shapeblend.blend_contours(
        [[square()], [circle(40, 1.0)]], sweep=("y", -0.6))


def fill(image: np.ndarray, loops, x0: int, y0: int, cell: int, color) -> None:
    """Even-odd scanline fill of closed (n, 2) loops in [-1.25, 1.25]² into one cell of image (H, W, 3)."""
    scale = cell / 2.5
    edges = [(l * scale + cell / 2, np.roll(l, -1, axis=0) * scale + cell / 2) for l in loops]
    for row in range(cell):
        y = cell - 1 - row + 0.5  # image rows grow downwards
        xs = []
        for a, b in edges:
            hit = (a[:, 1] <= y) != (b[:, 1] <= y)
            s = (y - a[hit, 1]) / (b[hit, 1] - a[hit, 1])
            xs.append(a[hit, 0] + s * (b[hit, 0] - a[hit, 0]))
        xs = np.sort(np.concatenate(xs)) if xs else np.zeros(0)
        for left, right in zip(xs[0::2], xs[1::2]):
            lo, hi = int(np.clip(np.ceil(left - 0.5), 0, cell)), int(np.clip(np.floor(right - 0.5) + 1, 0, cell))
            image[y0 + row, x0 + lo:x0 + hi] = color


def write_png(path: str, image: np.ndarray) -> None:
    h, w, _ = image.shape
    raw = b"".join(b"\x00" + image[r].astype(np.uint8).tobytes() for r in range(h))
    def chunk(kind, data):
        return struct.pack(">I", len(data)) + kind + data + struct.pack(">I", zlib.crc32(kind + data) & 0xffffffff)
    with open(path, "wb") as f:
        f.write(b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", struct.pack(">IIBBBBB", w, h, 8, 2, 0, 0, 0))
                + chunk(b"IDAT", zlib.compress(raw, 9)) + chunk(b"IEND", b""))


def main() -> None:
    path = sys.argv[1] if len(sys.argv) > 1 else "docs/contour_sheet.png"
    ws = np.linspace(0, 1, 11)
    cell, gap = 72, 4
    rows = list(cases())
    image = np.full((len(rows) * (cell + gap) + gap, len(ws) * (cell + gap) + gap, 3), 255, np.uint8)
    for r, (name, seq) in enumerate(rows):
        for i, w in enumerate(ws):
            x0, y0 = gap + i * (cell + gap), gap + r * (cell + gap)
            image[y0:y0 + cell, x0:x0 + cell] = (236, 240, 245) if w not in (0, 1) and not any(
                abs(w - t) < 1e-9 for t in seq.key_times) else (250, 228, 200)  # key slices tinted
            fill(image, seq.slice(w), x0, y0, cell, (40, 80, 140))
    write_png(path, image)
    print(f"wrote {path}: {len(rows)} rows ({', '.join(name for name, _ in rows)}) × {len(ws)} slices, w = 0 … 1")


if __name__ == "__main__":
    main()
