"""Stroke outlines: `Contours` in, closed loops whose nonzero winding is the SVG stroke area out.

Input: `stroke_outline(contours, width, cap, join, miter_limit, tolerance)`, the arguments of
`frontend.stroke.stroke_triangles` (polylines in user space, no consecutive duplicates).
Output: `(points, loop_starts)`: points (n, 2) float64 and the first point of each closed
loop (and n at the end), ready for `tessellate.ring_edges`. Every loop turns the same way,
so the winding number is never negative and nonzero is the stroke area.

Why it is the stroke area: take the pieces of frontend.stroke (segment rectangles, joins,
caps), each as its boundary loop turned the same way; their sum has, at every point, the
winding number "how many pieces cover it", whose nonzero set is the union. Split each
rectangle's end sides at the vertex V; then at a vertex the join piece's two sides through V
cancel against those halves, and what is left is, on the outer side, the join's outer
boundary (bevel edge, miter tip, arc) and on the inner side the path a -> V -> b between the
two rectangles' corners. Along a side, a rectangle's edge and the next piece's edge on the
same line are one edge. A side with a miter therefore passes through the miter tip only.

The inner side takes the same short cut where it is safe: the path a -> V -> b is replaced
by the point X where the two inner offset lines meet. That removes the loop X a V b, a kite
inside both rectangles (so covered at least twice there, and still at least once without
it), provided the turn is at most 90 degrees and each of the two segments is at least twice
h*sin(turn) long (so the kites at a segment's two ends do not overlap). So a smooth curve's
flattened polyline costs two edges per segment, one per side, where the pieces cost seven.
What moves is within rounding of the exact boundary (the merged corners are the same points).

A loop per open contour (left side forward, end cap, right side back, start cap), two per
closed contour (left side, right side back), one per dot (a round cap's disk polygon or a
square cap's square); butt dots draw nothing. Round arcs use frontend.stroke's chords.
"""
from __future__ import annotations

import math

import numpy as np

from frontend.curves import Contours
from frontend.scene import LineCap, LineJoin
from frontend.stroke import _chords, _segments, arc_step
from tilerast.jit import njit

_ROUND_CAP, _SQUARE = int(LineCap.ROUND), int(LineCap.SQUARE)
_ROUND_JOIN, _BEVEL = int(LineJoin.ROUND), int(LineJoin.BEVEL)
_MITER, _MITER_CLIP = int(LineJoin.MITER), int(LineJoin.MITER_CLIP)


@njit
def _put(points, p, x, y, write):
    if write:
        points[p, 0] = x
        points[p, 1] = y
    return p + 1


@njit
def _arc_inside(points, p, write, cx, cy, vx, vy, sweep, n):
    """The arc's points strictly between centre + v and centre + v rotated by sweep."""
    for i in range(1, n):
        angle = sweep * float(i) / float(n)
        cs, sn = math.cos(angle), math.sin(angle)
        p = _put(points, p, cx + (vx * cs - vy * sn), cy + (vx * sn + vy * cs), write)
    return p


@njit
def _vertex_side(points, p, write, vx, vy, d0x, d0y, d1x, d1y, dot, turn, s, h, join, limit,
                 step, len0, len1):
    """The points that side s (+1 left of the direction, -1 right) takes at the vertex V
    between the unit directions d0 and d1 (see the module docstring)."""
    n0x, n0y, n1x, n1y = -d0y * h, d0x * h, -d1y * h, d1x * h
    ax, ay = vx + s * n0x, vy + s * n0y
    bx, by = vx + s * n1x, vy + s * n1y
    inner = (turn > 0.0) == (s > 0.0)    # a left turn bends towards the left side
    if turn == 0.0:
        tip = True                        # straight on: both sides meet at one point
    elif inner:
        tip = dot >= 0.0 and 2.0 * h * abs(math.sin(turn)) <= min(len0, len1)
    else:
        # (miter length / width)^2 = 2 / (1 + dot); SVG bevels only when it EXCEEDS limit^2
        tip = (join == _MITER or join == _MITER_CLIP) and limit * limit * (1.0 + dot) >= 2.0
    if tip:
        return _put(points, p, vx + s * (n0x + n1x) / (1.0 + dot),
                    vy + s * (n0y + n1y) / (1.0 + dot), write)
    p = _put(points, p, ax, ay, write)
    if inner:
        p = _put(points, p, vx, vy, write)
    elif join == _ROUND_JOIN:
        p = _arc_inside(points, p, write, vx, vy, s * n0x, s * n0y, turn, _chords(turn, step))
    elif join == _MITER_CLIP:
        # both offset lines out to the clip line at limit * h along the outward bisector
        mx, my = d0x - d1x, d0y - d1y
        ln = math.sqrt(mx * mx + my * my)
        mx, my = mx / ln, my / ln
        reach = (ax - vx) * mx + (ay - vy) * my
        t = (limit * h - reach) / (d0x * mx + d0y * my)
        p = _put(points, p, ax + t * d0x, ay + t * d0y, write)
        p = _put(points, p, bx - t * d1x, by - t * d1y, write)
    return _put(points, p, bx, by, write)


@njit
def _cap(points, p, write, px, py, ex, ey, h, cap, n):
    """What a cap at P facing the unit direction e adds between P + r and P - r, where r is
    e turned left (h long): nothing for butt, two corners for square, an arc for round."""
    rx, ry = -ey * h, ex * h
    if cap == _ROUND_CAP:
        return _arc_inside(points, p, write, px, py, rx, ry, -math.pi, n)
    if cap == _SQUARE:
        p = _put(points, p, px + rx + ex * h, py + ry + ey * h, write)
        p = _put(points, p, px - rx + ex * h, py - ry + ey * h, write)
    return p


@njit
def _reverse(points, a, b, write):
    if write:
        for i in range((b - a) // 2):
            for c in range(2):
                t = points[a + i, c]
                points[a + i, c] = points[b - 1 - i, c]
                points[b - 1 - i, c] = t


@njit
def _side(points, p, write, pts, seg, u, seglen, joins_of, turn, dot, s, h, join, limit,
          step, first, ns, closed):
    """One side of a contour in its direction: from the first segment's start (open) or
    the closing vertex (closed) through every vertex to the last segment's end."""
    if closed:
        q = joins_of[ns - 1]
        p = _vertex(points, p, write, pts, seg, u, seglen, turn, dot, q, first + ns - 1, first,
                    s, h, join, limit, step)
    else:
        a = seg[first, 0]
        p = _put(points, p, pts[a, 0] - s * u[first, 1] * h, pts[a, 1] + s * u[first, 0] * h,
                 write)
    for k in range(ns - 1):
        p = _vertex(points, p, write, pts, seg, u, seglen, turn, dot, joins_of[k], first + k,
                    first + k + 1, s, h, join, limit, step)
    if not closed:
        last = first + ns - 1
        b = seg[last, 1]
        p = _put(points, p, pts[b, 0] - s * u[last, 1] * h, pts[b, 1] + s * u[last, 0] * h,
                 write)
    return p


@njit
def _vertex(points, p, write, pts, seg, u, seglen, turn, dot, q, s0, s1, s, h, join, limit,
            step):
    v = seg[s0, 1]
    return _vertex_side(points, p, write, pts[v, 0], pts[v, 1], u[s0, 0], u[s0, 1], u[s1, 0],
                        u[s1, 1], dot[q], turn[q], s, h, join, limit, step, seglen[s0],
                        seglen[s1])


@njit
def _emit(points, loops, write, pts, starts, closed, seg, u, turn, dot, h, cap, join, limit,
          step):
    """Writes (when `write`) every loop; returns (points, loops) used."""
    seglen = np.empty(len(seg))
    for k in range(len(seg)):
        a, b = seg[k, 0], seg[k, 1]
        seglen[k] = math.hypot(pts[b, 0] - pts[a, 0], pts[b, 1] - pts[a, 1])
    inner = 0
    for i in range(len(closed)):
        c = starts[i + 1] - starts[i]
        if c >= 2:
            inner += c - 2 + closed[i]
    joins_of = np.empty(max(len(seg), 1), np.int64)   # a contour's joins, vertex order
    n_cap = _chords(math.pi, step)
    p = nl = 0
    s = j = loop = 0
    for i in range(len(closed)):
        a, e = starts[i], starts[i + 1]
        c = e - a
        if c == 1:
            if cap == _ROUND_CAP or cap == _SQUARE:
                if write:
                    loops[nl] = p
                nl += 1
                x, y = pts[a, 0], pts[a, 1]
                if cap == _ROUND_CAP:    # the disk, turning as the rectangles do
                    p = _put(points, p, x + 0.0, y + h, write)
                    p = _arc_inside(points, p, write, x, y, 0.0, h, -2.0 * math.pi,
                                    _chords(2.0 * math.pi, step))
                else:
                    p = _put(points, p, x - h, y + h, write)
                    p = _put(points, p, x + h, y + h, write)
                    p = _put(points, p, x + h, y - h, write)
                    p = _put(points, p, x - h, y - h, write)
            continue
        if c < 2:
            continue
        ns = c - 1 + closed[i]
        for k in range(c - 2 + closed[i]):
            joins_of[k] = j
            j += 1
        if closed[i]:
            joins_of[ns - 1] = inner + loop
            loop += 1
        if write:
            loops[nl] = p
        nl += 1
        p = _side(points, p, write, pts, seg, u, seglen, joins_of, turn, dot, 1.0, h, join,
                  limit, step, s, ns, closed[i])
        if closed[i]:
            if write:
                loops[nl] = p
            nl += 1
        else:
            last = s + ns - 1
            b = seg[last, 1]
            p = _cap(points, p, write, pts[b, 0], pts[b, 1], u[last, 0], u[last, 1], h, cap,
                     n_cap)
        r = p
        p = _side(points, p, write, pts, seg, u, seglen, joins_of, turn, dot, -1.0, h, join,
                  limit, step, s, ns, closed[i])
        _reverse(points, r, p, write)
        if not closed[i]:
            a0 = seg[s, 0]
            p = _cap(points, p, write, pts[a0, 0], pts[a0, 1], -u[s, 0], -u[s, 1], h, cap,
                     n_cap)
        s += ns
    return p, nl


def stroke_outline(contours: Contours, width: float, cap: LineCap, join: LineJoin,
                   miter_limit: float, tolerance: float) -> tuple[np.ndarray, np.ndarray]:
    """Closed loops whose nonzero area is the stroke of `contours` (see the module
    docstring): (points, loop starts with the point count appended)."""
    h = 0.5 * width
    miter_limit = max(miter_limit, 1.0)   # SVG: a limit below 1 is an error; 1 bevels every join
    pts = np.ascontiguousarray(contours.points, np.float64)
    if not h > 0 or len(pts) == 0:
        return np.zeros((0, 2), np.float64), np.zeros(1, np.int64)
    if not tolerance > 0:
        raise ValueError(f"tolerance must be positive, got {tolerance}")
    starts = np.asarray(contours.starts, np.int64)
    closed = np.asarray(contours.closed, np.bool_)
    seg, u, joins, cross, dot = _segments(pts, starts, closed)
    args = (pts, starts, closed, seg, u, np.arctan2(cross, dot), dot, float(h), int(cap),
            int(join), float(miter_limit), arc_step(h, tolerance))
    none = np.empty((0, 2))
    npts, nloops = _emit(none, np.empty(0, np.int64), False, *args)
    points = np.empty((npts, 2))
    loops = np.empty(nloops + 1, np.int64)
    _emit(points, loops, True, *args)
    loops[nloops] = npts
    return points, loops
