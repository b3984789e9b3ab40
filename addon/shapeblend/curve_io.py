"""Blender Curve and Text objects as closed 2D contours for contour blending (seed 002 §2.1): reading
them, and writing loops as the closed poly splines of a curve.

Each closed spline is one loop, in the object's own x, y plane (its object transform is left out, so
letters standing side by side morph in place; the result stands where the source stands). A Text
object is read through the curve Blender makes of it (the evaluated object's `to_curve`, cleared
again: the text is never changed).

Bézier splines are sampled adaptively: each cubic segment (a point, its right handle, the next
point's left handle, the next point) is halved by de Casteljau's construction until both inner
control points lie within `tolerance` (0.1 % of the object's contour size, the diagonal of its control
points' box) of the chord and the control polygon is no longer than `max_edge` (1/48 of that size);
each accepted piece contributes its first point. The curve lies in the convex hull of its control
points, so every point of it is within `tolerance` of the polyline, straight segments cost one edge
(cut by `max_edge` only) and tight bends get many. Poly splines keep their points, long edges cut
evenly to `max_edge`.
"""
from __future__ import annotations

import numpy as np

from ._core import InvalidInputError

#: Object types read as contours.
CURVE_TYPES = {'CURVE', 'FONT'}
TOLERANCE = 1e-3   # of the contour size: the largest distance of the curve from its sampled polyline
MAX_EDGE = 1 / 48  # of the contour size: the longest sampled edge
_MAX_DEPTH = 12    # halvings of one Bézier segment at most (4096 pieces)


def is_curve_object(ob) -> bool:
    return ob is not None and ob.type in CURVE_TYPES


def object_loops(context, ob) -> list[np.ndarray]:
    """The closed loops of a Curve or Text object: (n, 2) float64 arrays in its local x, y plane.

    Raises InvalidInputError for another object type, an open spline, a NURBS spline, a curve that is
    not flat (z varying) or one without closed splines."""
    if ob.type == 'FONT':
        depsgraph = context.evaluated_depsgraph_get()
        evaluated = ob.evaluated_get(depsgraph)
        curve = evaluated.to_curve(depsgraph)
        try:
            return _curve_loops(curve, ob.name, "text")
        finally:
            evaluated.to_curve_clear()
    if ob.type != 'CURVE':
        raise InvalidInputError(f"'{ob.name}' is a {ob.type.lower()} object: the Contour method morphs Curve and "
                                "Text objects (every key shape must be one); use another method for meshes")
    return _curve_loops(ob.data, ob.name, "curve")


def _curve_loops(curve, name: str, kind: str) -> list[np.ndarray]:
    splines = list(curve.splines)
    if not splines:
        raise InvalidInputError(f"{kind} '{name}' has no splines: a key shape needs at least one closed contour")
    controls = []
    for i, spline in enumerate(splines):
        if not spline.use_cyclic_u:
            raise InvalidInputError(f"spline {i} of {kind} '{name}' is open: contours must be closed (select it in "
                                    "Edit Mode and use Curve > Toggle Cyclic)")
        if spline.type == 'BEZIER':
            controls.append(('BEZIER', _bezier_controls(spline)))
        elif spline.type == 'POLY':
            controls.append(('POLY', _poly_points(spline)[:, :3]))
        else:
            raise InvalidInputError(f"spline {i} of {kind} '{name}' is a {spline.type} spline: only Bézier and poly "
                                    "splines are read (convert it with Curve > Set Spline Type)")
    points = np.concatenate([c.reshape(-1, 3) for _kind, c in controls])
    size = float(np.linalg.norm(points.max(0) - points.min(0)))
    if not size > 0.0:
        raise InvalidInputError(f"{kind} '{name}' has no extent: its points coincide")
    if np.ptp(points[:, 2]) > TOLERANCE * size:
        raise InvalidInputError(f"{kind} '{name}' is not flat (its points differ in z by {np.ptp(points[:, 2]):.3g}): "
                                "contours are read in the object's x, y plane; flatten it (scale z to 0)")
    loops = []
    for kind_of, c in controls:
        loop = sample_bezier(c, TOLERANCE * size, MAX_EDGE * size) if kind_of == 'BEZIER' else \
            sample_poly(c[:, :2], MAX_EDGE * size)
        keep = np.linalg.norm(loop - np.roll(loop, 1, axis=0), axis=1) > 1e-9 * size  # repeated points
        loops.append(np.ascontiguousarray(loop[keep]))
    return loops


def _poly_points(spline) -> np.ndarray:
    """(m, 4): a poly spline's points (x, y, z, w)."""
    co = np.empty(4 * len(spline.points), np.float64)
    spline.points.foreach_get("co", co)
    return co.reshape(-1, 4)


def _bezier_controls(spline) -> np.ndarray:
    """(P, 3, 3): per Bézier point its left handle, point and right handle."""
    n = len(spline.bezier_points)
    out = np.empty((3, 3 * n), np.float64)
    for row, field in enumerate(("handle_left", "co", "handle_right")):
        spline.bezier_points.foreach_get(field, out[row])
    return out.reshape(3, n, 3).transpose(1, 0, 2)


def sample_bezier(controls: np.ndarray, tolerance: float, max_edge: float) -> np.ndarray:
    """(n, 2): the closed cyclic Bézier spline of `controls` (P, 3, 3) (left handle, point, right handle
    per point, x y z) sampled adaptively (the module's doc comment); every sample lies on the curve."""
    xy = controls[:, :, :2]
    out = []
    for i in range(len(xy)):
        j = (i + 1) % len(xy)
        _split(xy[i, 1], xy[i, 2], xy[j, 0], xy[j, 1], tolerance, max_edge, _MAX_DEPTH, out)
    return np.array(out)


def _split(p0, c1, c2, p3, tolerance, max_edge, depth, out):
    if depth == 0 or _flat_enough(p0, c1, c2, p3, tolerance, max_edge):
        out.append(p0)
        return
    a, b, c = (p0 + c1) / 2, (c1 + c2) / 2, (c2 + p3) / 2  # de Casteljau at the middle
    d, e = (a + b) / 2, (b + c) / 2
    m = (d + e) / 2
    _split(p0, a, d, m, tolerance, max_edge, depth - 1, out)
    _split(m, e, c, p3, tolerance, max_edge, depth - 1, out)


def _flat_enough(p0, c1, c2, p3, tolerance, max_edge) -> bool:
    length = np.linalg.norm(c1 - p0) + np.linalg.norm(c2 - c1) + np.linalg.norm(p3 - c2)
    return length <= max_edge and max(_segment_distance(c1, p0, p3), _segment_distance(c2, p0, p3)) <= tolerance


def _segment_distance(p, a, b) -> float:
    d = b - a
    s = float(np.clip(np.dot(p - a, d) / max(np.dot(d, d), 1e-300), 0.0, 1.0))
    return float(np.linalg.norm(a + s * d - p))


def sample_poly(points: np.ndarray, max_edge: float) -> np.ndarray:
    """(n, 2): the closed polyline `points` (m, 2) with every edge longer than max_edge cut evenly."""
    out = []
    for a, b in zip(points, np.roll(points, -1, axis=0)):
        pieces = max(1, int(np.ceil(np.linalg.norm(b - a) / max_edge)))
        out.extend(a + (b - a) * (np.arange(pieces)[:, None] / pieces))
    return np.array(out)


def bezier_point(controls: np.ndarray, segment: int, s: float) -> np.ndarray:
    """(2,): the point at parameter s in [0, 1] of Bézier segment `segment` of `controls` (P, 3, 3)."""
    i, j = segment, (segment + 1) % len(controls)
    p0, c1, c2, p3 = controls[i, 1, :2], controls[i, 2, :2], controls[j, 0, :2], controls[j, 1, :2]
    return (1 - s) ** 3 * p0 + 3 * (1 - s) ** 2 * s * c1 + 3 * (1 - s) * s ** 2 * c2 + s ** 3 * p3


# ---- writing ----------------------------------------------------------------------------

def write_loops(curve, loops):
    """Replaces the splines of `curve` with the closed (n, 2) loops, as cyclic poly splines."""
    curve.splines.clear()
    for loop in loops:
        spline = curve.splines.new('POLY')
        spline.points.add(len(loop) - 1)
        co = np.zeros((len(loop), 4), np.float64)
        co[:, :2], co[:, 3] = loop, 1.0
        spline.points.foreach_set("co", co.ravel())
        spline.use_cyclic_u = True
    curve.update_tag()


def clear_loops(curve):
    curve.splines.clear()
    curve.update_tag()


def written_loops(curve) -> list[np.ndarray]:
    """The (n, 2) loops of a curve written by write_loops."""
    return [_poly_points(spline)[:, :2].copy() for spline in curve.splines]
