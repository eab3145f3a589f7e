"""The numpy stroker, piece type by piece type (the twin of frontend.stroke's kernels).

`stroke_triangles` builds the same points and triangles, in the same order, as
`frontend.stroke.stroke_triangles` (see that module's docstring for what they mean): the
segment rectangles, the joins, a round cap's dots, the caps. Each kind of piece is a few
array operations over all pieces at once; zero-area triangles are dropped at the end.
"""
from __future__ import annotations

import math

import numpy as np

from frontend.curves import Contours
from frontend.scene import LineCap, LineJoin

from .naive_geometry import fan_orientation


def _left(u: np.ndarray) -> np.ndarray:
    """Left normal (rotate +90 degrees in y-up axes) of (n, 2) vectors."""
    return np.stack([-u[:, 1], u[:, 0]], axis=1)


def _polygons(verts: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Fan q convex polygons of c vertices each, (q, c, 2), into q*(c-2) triangles."""
    q, c = verts.shape[:2]
    base = (np.arange(q) * c)[:, None]
    j = np.arange(1, c - 1)[None, :]
    tris = np.stack(np.broadcast_arrays(base, base + j, base + j + 1), axis=-1)
    return verts.reshape(-1, 2), tris.reshape(-1, 3)


def arc_steps(sweep: np.ndarray, h: float, tolerance: float) -> np.ndarray:
    """Chords per arc so that a chord's sagitta h(1 - cos(step/2)) stays within tolerance."""
    # At tolerance >= h any polygon is "within tolerance"; a step of at most 90 degrees
    # still keeps a dot a square and a round cap two chords rather than a flat edge.
    step = 2.0 * math.acos(max(1.0 - tolerance / h, math.sqrt(0.5)))
    return np.maximum(np.ceil(np.abs(sweep) / step), 1).astype(np.int64)


def _arcs(centre, start, sweep, end, h, tolerance) -> tuple[np.ndarray, np.ndarray]:
    """Sector fans: centre, then the arc from centre+start rotated by sweep to centre+end."""
    steps = arc_steps(sweep, h, tolerance)
    size = steps + 2                                  # centre + (steps + 1) arc points
    owner = np.repeat(np.arange(len(steps)), size)
    first = np.cumsum(size) - size
    i = np.arange(len(owner)) - first[owner]          # 0 = centre, 1.. = arc points
    angle = sweep[owner] * np.maximum(i - 1, 0) / steps[owner]
    cs, sn = np.cos(angle), np.sin(angle)
    v = start[owner]
    pts = centre[owner] + np.where((i == 0)[:, None], 0.0,
                                   np.stack([v[:, 0] * cs - v[:, 1] * sn,
                                             v[:, 0] * sn + v[:, 1] * cs], axis=1))
    pts[first + size - 1] = end                       # exact, so the arc meets the rectangle
    tri_owner = np.repeat(np.arange(len(steps)), steps)
    j = np.arange(len(tri_owner)) - np.repeat(np.cumsum(steps) - steps, steps)
    f = first[tri_owner]
    return pts, np.stack([f, f + 1 + j, f + 2 + j], axis=1)


def _joins(V, d0, d1, n0h, n1h, h, join, miter_limit, tolerance):
    """Join polygons at vertices V between unit directions d0 -> d1 (n0h, n1h: h * normals)."""
    cross = d0[:, 0] * d1[:, 1] - d0[:, 1] * d1[:, 0]
    dot = np.einsum("ij,ij->i", d0, d1)
    turn = np.arctan2(cross, dot)                     # in [-pi, pi]; 0 = straight on
    keep = turn != 0.0
    V, d0, d1, n0h, n1h, dot, turn = (x[keep] for x in (V, d0, d1, n0h, n1h, dot, turn))
    side = np.where(turn > 0, -1.0, 1.0)[:, None]     # the outer side is right of a left turn
    a, b = V + side * n0h, V + side * n1h
    if join == LineJoin.ROUND:
        return [_arcs(V, side * n0h, turn, b, h, tolerance)]
    if join == LineJoin.BEVEL:
        return [_polygons(np.stack([V, a, b], axis=1))]
    # (miter length / width)^2 = 2 / (1 + dot); SVG bevels only when it EXCEEDS limit^2.
    # Written as a product so that a reversal (dot = -1) never fits, without dividing by 0.
    fits = miter_limit * miter_limit * (1.0 + dot) >= 2.0
    tip = V[fits] + side[fits] * (n0h[fits] + n1h[fits]) / (1.0 + dot[fits])[:, None]
    out = [_polygons(np.stack([V[fits], a[fits], tip, b[fits]], axis=1))]
    o = ~fits
    if join == LineJoin.MITER:
        out.append(_polygons(np.stack([V[o], a[o], b[o]], axis=1)))
        return out
    # MITER_CLIP: walk both offset lines out to the clip line at limit * h along the outward
    # bisector; the bevel chord lies at h * cos(turn/2) <= h <= limit * h, so t >= 0.
    m = d0[o] - d1[o]
    m /= np.linalg.norm(m, axis=1)[:, None]
    reach = np.einsum("ij,ij->i", a[o] - V[o], m)
    t = ((miter_limit * h - reach) / np.einsum("ij,ij->i", d0[o], m))[:, None]
    out.append(_polygons(np.stack([V[o], a[o], a[o] + t * d0[o], b[o] - t * d1[o], b[o]], axis=1)))
    return out


def _caps(P, e, h, cap, tolerance):
    """Caps at end points P facing outward along unit directions e."""
    nh = _left(e) * h
    if cap == LineCap.ROUND:
        return [_arcs(P, nh, np.full(len(P), -math.pi), P - nh, h, tolerance)]
    if cap == LineCap.SQUARE:
        eh = e * h
        return [_polygons(np.stack([P + nh, P + nh + eh, P - nh + eh, P - nh], axis=1))]
    return []


def stroke_triangles(contours: Contours, width: float, cap: LineCap, join: LineJoin,
                     miter_limit: float, tolerance: float) -> tuple[np.ndarray, np.ndarray]:
    """Triangles whose union is the stroke of `contours` (see the module docstring)."""
    h = 0.5 * width
    miter_limit = max(miter_limit, 1.0)   # SVG: a limit below 1 is an error; 1 bevels every join
    pts, starts, closed = contours.points, np.asarray(contours.starts), contours.closed
    if not h > 0 or len(pts) == 0:
        return np.zeros((0, 2), np.float64), np.zeros((0, 3), np.int32)
    if not tolerance > 0:
        raise ValueError(f"tolerance must be positive, got {tolerance}")
    counts = np.diff(starts)
    contour = np.repeat(np.arange(len(counts)), counts)
    last = starts[1:] - 1
    loops = closed & (counts >= 2)
    # A segment starts at every point but a contour's last, and at a closed one's last too.
    is_last = np.zeros(len(pts), bool)
    is_last[last[counts > 0]] = True
    starts_segment = ~is_last
    starts_segment[last[loops]] = True
    seg_a = np.nonzero(starts_segment)[0]
    seg_b = seg_a + 1
    wraps = is_last[seg_a]
    seg_b[wraps] = starts[contour[seg_a[wraps]]]
    d = pts[seg_b] - pts[seg_a]
    u = d / np.hypot(d[:, 0], d[:, 1])[:, None]
    nh = _left(u) * h
    A, B = pts[seg_a], pts[seg_b]
    pieces = [_polygons(np.stack([A + nh, B + nh, B - nh, A - nh], axis=1))]

    # Joins: each segment with the next one of its contour, and a loop's last with its first.
    segs = np.where(counts >= 2, counts - 1 + loops, 0)
    seg_first = np.cumsum(segs) - segs
    seg_contour = contour[seg_a]
    inner = np.nonzero(seg_contour[1:] == seg_contour[:-1])[0]
    j0 = np.concatenate([inner, (seg_first + segs - 1)[loops]])
    j1 = np.concatenate([inner + 1, seg_first[loops]])
    if len(j0):
        pieces += _joins(B[j0], u[j0], u[j1], nh[j0], nh[j1], h, join, miter_limit, tolerance)

    lines = ~closed & (counts >= 2)
    ends = np.concatenate([starts[:-1][lines], last[lines]])
    faces = np.concatenate([-u[seg_first[lines]], u[(seg_first + segs - 1)[lines]]])
    dots = starts[:-1][counts == 1]
    if cap == LineCap.SQUARE:                        # a dot's square faces +x and -x
        x = np.repeat([[1.0, 0.0], [-1.0, 0.0]], len(dots), axis=0)
        ends, faces = np.concatenate([ends, dots, dots]), np.concatenate([faces, x])
    elif cap == LineCap.ROUND and len(dots):
        P = pts[dots]
        start = np.tile([h, 0.0], (len(dots), 1))
        pieces.append(_arcs(P, start, np.full(len(dots), 2 * math.pi), P + start, h, tolerance))
    if len(ends):
        pieces += _caps(pts[ends], faces, h, cap, tolerance)

    offsets = np.cumsum([0] + [len(p) for p, _ in pieces])
    points = np.concatenate([p for p, _ in pieces])
    tris = np.concatenate([t + o for (_, t), o in zip(pieces, offsets)]).astype(np.int32)
    return points, tris[fan_orientation(points, tris) != 0.0]
