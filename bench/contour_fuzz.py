"""How often random contour blends give an invalid in-between (README, contour limits; issue 15 item 3):
seeded random star-shaped loops (8–60 vertices at sorted random angles, radii 1 ± noise), ten blends of
each kind (one loop into another, a loop with a hole into one without, one loop splitting into two), 21
slices per blend, each checked as a key shape itself (simple loops that neither cross nor touch).

    python bench/contour_fuzz.py [noise ...]      (default: 0.15 0.35)
"""
from __future__ import annotations

import sys

import numpy as np

import shapeblend
from shapeblend import _core


def blob(rng, n, cx=0.0, cy=0.0, size=1.0, noise=0.15):
    a = np.sort(rng.uniform(0, 2 * np.pi, n))
    r = size * (1 + noise * rng.uniform(-1, 1, n))
    return np.c_[cx + r * np.cos(a), cy + r * np.sin(a)]


def cases(seed: int, noise: float):
    rng = np.random.default_rng(seed)
    yield "one into one", [[blob(rng, rng.integers(8, 60), noise=noise)], [blob(rng, rng.integers(8, 60), noise=noise)]]
    yield "hole closing", [[blob(rng, 40, size=1.5, noise=noise), blob(rng, 20, 0.3, 0.2, 0.3, noise=noise)],
                           [blob(rng, 40, size=1.4, noise=noise)]]
    yield "split", [[blob(rng, rng.integers(20, 60), size=1.2, noise=noise)],
                    [blob(rng, rng.integers(8, 40), -0.7, 0, 0.5, noise), blob(rng, rng.integers(8, 40), 0.7, 0, 0.5, noise)]]


def first_bad_slice(keys):
    seq = shapeblend.blend_contours(keys)
    for w in np.linspace(0, 1, 21):
        s = seq.slice(w)
        try:
            _core.check_contours(s)  # the engine's key checks
        except shapeblend.InvalidInputError as error:
            return w, str(error)
    return None


def main(noises):
    for noise in noises:
        bad: dict[str, list] = {}
        for seed in range(10):
            for kind, keys in cases(seed, noise):
                found = first_bad_slice(keys)
                bad.setdefault(kind, [])
                if found is not None:
                    bad[kind].append((seed, round(float(found[0]), 2)))
        total = sum(len(v) for v in bad.values())
        print(f"radii ±{100 * noise:.0f} %: {total} of 30 blends with an invalid slice; "
              + "; ".join(f"{kind} {len(v)}/10 {v}" for kind, v in bad.items()))


if __name__ == "__main__":
    main([float(a) for a in sys.argv[1:]] or [0.15, 0.35])
