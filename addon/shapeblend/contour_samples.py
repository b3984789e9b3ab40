"""Procedural closed 2D contours for contour blending (numpy only, deterministic): each an (n, 2)
float64 array of vertices in order, the closing edge implied, counter-clockwise."""
from __future__ import annotations

import numpy as np

__all__ = ["circle", "polygon", "square", "star", "eight", "eight_to_seven_middle", "seven"]


def circle(n: int, r: float, cx: float = 0.0, cy: float = 0.0) -> np.ndarray:
    """n vertices on the circle of radius r about (cx, cy), the first on its +x side."""
    a = 2 * np.pi * np.arange(n) / n
    return np.c_[cx + r * np.cos(a), cy + r * np.sin(a)]


def polygon(corners, per_side: int) -> np.ndarray:
    """The closed polyline through `corners` (k, 2), each side cut into `per_side` edges."""
    corners = np.asarray(corners, float)
    s = np.arange(per_side)[:, None] / per_side
    return np.concatenate([c + s * (d - c) for c, d in zip(corners, np.roll(corners, -1, axis=0))])


def square(half: float = 1.0, per_side: int = 10) -> np.ndarray:
    return polygon([(-half, -half), (half, -half), (half, half), (-half, half)], per_side)


def star(inner: float = 0.45) -> np.ndarray:
    """A five-pointed star of radii 1 and `inner`, 10 vertices, the tips at even indices, one tip up."""
    a = np.pi / 2 + np.pi * np.arange(10) / 5
    r = np.where(np.arange(10) % 2 == 0, 1.0, inner)
    return np.c_[r * np.cos(a), r * np.sin(a)]


def eight() -> list[np.ndarray]:
    """An "8": a 1.2 × 2 outline with two round holes (3 loops)."""
    return [polygon([(-0.6, -1), (0.6, -1), (0.6, 1), (-0.6, 1)], 8), circle(16, 0.3, 0, 0.5), circle(16, 0.3, 0, -0.5)]


def eight_to_seven_middle() -> list[np.ndarray]:
    """The topological key-shape between eight() and seven(): the outline and the upper hole only."""
    return [polygon([(-0.6, -1), (0.5, -1), (0.6, 1), (-0.6, 1)], 8), circle(16, 0.2, 0, 0.6)]


def seven() -> list[np.ndarray]:
    """A "7": one loop."""
    return [polygon([(-0.1, -1), (0.2, -1), (0.6, 1), (-0.6, 1), (-0.6, 0.7), (0.25, 0.7)], 5)]
