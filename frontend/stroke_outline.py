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
from frontend.stroke import arc_chords, stroke_geometry
from tilerast.jit import njit, njit_inline

_ROUND_CAP, _SQUARE = int(LineCap.ROUND), int(LineCap.SQUARE)
_ROUND_JOIN, _BEVEL = int(LineJoin.ROUND), int(LineJoin.BEVEL)
_MITER, _MITER_CLIP = int(LineJoin.MITER), int(LineJoin.MITER_CLIP)


@njit_inline
def _vertex(vx, vy, d0x, d0y, d1x, d1y, cross, dot, turn, s, h, join, limit, len0, len1):
    """What side s (+1 left of the direction, -1 right) takes at the vertex V between the
    unit directions d0 and d1 (see the module docstring), as (how, a, b, c, d): how = 1 is
    the one point a; 2 the points a, b; 3 a, c, b; 4 a, c, d, b; 5 a, the round join's arc,
    b. Scalars only: a helper taking arrays costs a reference count per call."""
    n0x, n0y, n1x, n1y = -d0y * h, d0x * h, -d1y * h, d1x * h
    ax, ay = vx + s * n0x, vy + s * n0y
    bx, by = vx + s * n1x, vy + s * n1y
    inner = (turn > 0.0) == (s > 0.0)    # a left turn bends towards the left side
    if turn == 0.0:
        tip = True                        # straight on: both sides meet at one point
    elif inner:
        tip = dot >= 0.0 and 2.0 * h * abs(cross) <= min(len0, len1)
    else:
        # (miter length / width)^2 = 2 / (1 + dot); SVG bevels only when it EXCEEDS limit^2
        tip = (join == _MITER or join == _MITER_CLIP) and limit * limit * (1.0 + dot) >= 2.0
    if tip:
        return (1, vx + s * (n0x + n1x) / (1.0 + dot), vy + s * (n0y + n1y) / (1.0 + dot),
                0.0, 0.0, 0.0, 0.0, 0.0, 0.0)
    if inner:
        return 3, ax, ay, bx, by, vx, vy, 0.0, 0.0
    if join == _ROUND_JOIN:
        return 5, ax, ay, bx, by, 0.0, 0.0, 0.0, 0.0
    if join == _MITER_CLIP:
        # both offset lines out to the clip line at limit * h along the outward bisector
        mx, my = d0x - d1x, d0y - d1y
        ln = math.sqrt(mx * mx + my * my)
        mx, my = mx / ln, my / ln
        reach = (ax - vx) * mx + (ay - vy) * my
        t = (limit * h - reach) / (d0x * mx + d0y * my)
        return 4, ax, ay, bx, by, ax + t * d0x, ay + t * d0y, bx - t * d1x, by - t * d1y
    return 2, ax, ay, bx, by, 0.0, 0.0, 0.0, 0.0


@njit
def _arc_inside(points, p, cx, cy, vx, vy, sweep, n):
    """The arc's points strictly between centre + v and centre + v rotated by sweep."""
    for i in range(1, n):
        angle = sweep * float(i) / float(n)
        cs, sn = math.cos(angle), math.sin(angle)
        points[p, 0] = cx + (vx * cs - vy * sn)
        points[p, 1] = cy + (vx * sn + vy * cs)
        p += 1
    return p


@njit
def _cap(points, p, px, py, ex, ey, h, cap, n):
    """What a cap at P facing the unit direction e adds between P + r and P - r, where r is
    e turned left (h long): nothing for butt, two corners for square, an arc for round."""
    rx, ry = -ey * h, ex * h
    if cap == _ROUND_CAP:
        return _arc_inside(points, p, px, py, rx, ry, -math.pi, n)
    if cap == _SQUARE:
        points[p, 0], points[p, 1] = px + rx + ex * h, py + ry + ey * h
        points[p + 1, 0], points[p + 1, 1] = px - rx + ex * h, py - ry + ey * h
        p += 2
    return p


@njit_inline
def _side(points, p, pts, seg, u, seglen, joins_of, cross, turn, dot, s, h, join, limit,
          step, first, ns, closed):
    """One side of a contour in its direction: from the first segment's start (open) or
    the closing vertex (closed) through every vertex to the last segment's end."""
    if not closed:
        a = seg[first, 0]
        points[p, 0] = pts[a, 0] - s * u[first, 1] * h
        points[p, 1] = pts[a, 1] + s * u[first, 0] * h
        p += 1
    for k in range(-1 if closed else 0, ns - 1):
        s0 = first + (k if k >= 0 else ns - 1)
        s1 = first + k + 1
        q = joins_of[k if k >= 0 else ns - 1]
        v = seg[s0, 1]
        vx, vy = pts[v, 0], pts[v, 1]
        how, ax, ay, bx, by, cx, cy, dx, dy = _vertex(
            vx, vy, u[s0, 0], u[s0, 1], u[s1, 0], u[s1, 1], cross[q], dot[q], turn[q], s, h,
            join, limit, seglen[s0], seglen[s1])
        points[p, 0], points[p, 1] = ax, ay
        p += 1
        if how == 1:
            continue
        if how == 5:
            p = _arc_inside(points, p, vx, vy, s * (-u[s0, 1] * h), s * (u[s0, 0] * h),
                            turn[q], arc_chords(turn[q], step))
        elif how >= 3:
            points[p, 0], points[p, 1] = cx, cy
            p += 1
            if how == 4:
                points[p, 0], points[p, 1] = dx, dy
                p += 1
        points[p, 0], points[p, 1] = bx, by
        p += 1
    if not closed:
        last = first + ns - 1
        b = seg[last, 1]
        points[p, 0] = pts[b, 0] - s * u[last, 1] * h
        points[p, 1] = pts[b, 1] + s * u[last, 0] * h
        p += 1
    return p


@njit_inline
def _reverse(points, a, b):
    for i in range((b - a) // 2):
        for c in range(2):
            t = points[a + i, c]
            points[a + i, c] = points[b - 1 - i, c]
            points[b - 1 - i, c] = t


@njit_inline
def _size(starts, closed, n_seg, turn, cap, join, step):
    """An upper bound of the points: per segment end and side one, per vertex and side at
    most four (a clipped miter) or a round join's arc, the caps and dots."""
    npts = 4 * n_seg
    for q in range(len(turn)):
        npts += 8
        if join == _ROUND_JOIN:
            npts += arc_chords(turn[q], step)
    n_cap, n_dot = arc_chords(math.pi, step), arc_chords(2.0 * math.pi, step)
    for i in range(len(closed)):
        c = starts[i + 1] - starts[i]
        if c == 1:
            npts += n_dot + 4
        elif c >= 2 and not closed[i]:
            npts += 2 * (n_cap + 2)
    return npts


@njit
def emit_outline(pts, starts, closed, seg, u, cross, turn, dot, h, cap, join, limit, step):
    """Every loop's points and the loops' starts (the point count appended)."""
    points = np.empty((_size(starts, closed, len(seg), turn, cap, join, step), 2))
    loops = np.empty(2 * len(closed) + 1, np.int64)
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
    n_cap = arc_chords(math.pi, step)
    p = nl = 0
    s = j = loop = 0
    for i in range(len(closed)):
        a, e = starts[i], starts[i + 1]
        c = e - a
        if c == 1:
            if cap == _ROUND_CAP or cap == _SQUARE:
                loops[nl] = p
                nl += 1
                x, y = pts[a, 0], pts[a, 1]
                if cap == _ROUND_CAP:
                    # the disk, turning as the rectangles do, on the corners the triangle
                    # stroker's dot has (from +x; the other way round)
                    points[p, 0], points[p, 1] = x + h, y + 0.0
                    p = _arc_inside(points, p + 1, x, y, h, 0.0, -2.0 * math.pi,
                                    arc_chords(2.0 * math.pi, step))
                else:
                    for dx, dy in ((-h, h), (h, h), (h, -h), (-h, -h)):
                        points[p, 0], points[p, 1] = x + dx, y + dy
                        p += 1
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
        loops[nl] = p
        nl += 1
        p = _side(points, p, pts, seg, u, seglen, joins_of, cross, turn, dot, 1.0, h, join,
                  limit, step, s, ns, closed[i])
        if closed[i]:
            loops[nl] = p
            nl += 1
        else:
            last = s + ns - 1
            b = seg[last, 1]
            p = _cap(points, p, pts[b, 0], pts[b, 1], u[last, 0], u[last, 1], h, cap, n_cap)
        r = p
        p = _side(points, p, pts, seg, u, seglen, joins_of, cross, turn, dot, -1.0, h, join,
                  limit, step, s, ns, closed[i])
        _reverse(points, r, p)
        if not closed[i]:
            a0 = seg[s, 0]
            p = _cap(points, p, pts[a0, 0], pts[a0, 1], -u[s, 0], -u[s, 1], h, cap, n_cap)
        s += ns
    loops[nl] = p
    return points[:p], loops[:nl + 1]


def stroke_outline(contours: Contours, width: float, cap: LineCap, join: LineJoin,
                   miter_limit: float, tolerance: float) -> tuple[np.ndarray, np.ndarray]:
    """Closed loops whose nonzero area is the stroke of `contours` (see the module
    docstring): (points, loop starts with the point count appended)."""
    g = stroke_geometry(contours, width, miter_limit, tolerance)
    if g is None:
        return np.zeros((0, 2), np.float64), np.zeros(1, np.int64)
    pts, starts, closed, seg, u, _, cross, dot, turn, h, limit, step = g
    return emit_outline(pts, starts, closed, seg, u, cross, turn, dot, h, int(cap), int(join),
                        limit, step)
