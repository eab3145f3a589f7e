"""Stroke tessellation: `Contours` in, triangles whose union is the SVG stroke area out.

Input: `stroke_triangles(contours, width, cap, join, miter_limit, tolerance)` takes the
polylines from `frontend.curves.flatten_path` (user space, float64, no consecutive
duplicates), the stroke width, cap, join and miter limit of the scene's `Stroke`, and the
distance (user units) a round join or cap's polygon may stay inside its true arc.

Output: `(points, tris)`: points (n, 2) float64, tris (m, 3) int32 indices into points.
The triangles overlap freely and carry no sign: the backend covers a sample if ANY
triangle covers it, so each piece of the outline below is emitted as a convex polygon on
its own, fanned into triangles, and nothing needs to be merged.

The stroke area, as SVG 2 defines it, is the union of
- per segment, the rectangle of half-width h = width/2 on both sides of it;
- per join (interior vertices, and every vertex of a closed contour), on the outer side of
  the turn, with a, b the outer corners of the two rectangles at the vertex V:
  bevel: triangle V a b; miter: quad V a tip b where the offset lines meet, replaced by the
  bevel when miter length / width = 1 / cos(turn/2) exceeds the limit; miter-clip: the
  miter cut by the line perpendicular to the bisector at distance limit * h from V;
  round: the circular sector of radius h from a to b;
- per end of an open contour: butt nothing, square the rectangle h beyond the end, round
  the half disk; a 1-point contour (zero-length subpath) is a disk for round caps, a
  square of side `width` along +x (as browsers draw it) for square caps, nothing for butt.
Hairlines (strokes thinner than a pixel) are the caller's business.

How: two numba kernels and one numpy call, since per-call numpy overhead dominated the many
small paths of real drawings. `stroke_segments` walks the contours once for the segments,
their unit directions and the joins between consecutive segments; np.arctan2 gives the turn of
every join (numba's libm atan2 and numpy's SIMD one differ in the last bit, and the round
joins' chords follow the angle); `_emit` counts the output, then writes points and
triangles into arrays of that size. Pieces come out in this order: segment rectangles,
joins (for miter and miter-clip the full miters first, then the bevels or clipped miters),
a round cap's dots, then caps at contour starts, contour ends, and a square cap's dots
(+x then -x).
"""
from __future__ import annotations

import math

import numpy as np

from frontend.curves import Contours
from frontend.scene import LineCap, LineJoin
from tilerast.jit import njit, njit_inline

_ROUND_CAP, _SQUARE = int(LineCap.ROUND), int(LineCap.SQUARE)
_ROUND_JOIN, _BEVEL, _MITER = int(LineJoin.ROUND), int(LineJoin.BEVEL), int(LineJoin.MITER)


def arc_step(h: float, tolerance: float) -> float:
    """The largest angle per chord whose sagitta h(1 - cos(step/2)) stays within tolerance."""
    # At tolerance >= h any polygon is "within tolerance"; a step of at most 90 degrees
    # still keeps a dot a square and a round cap two chords rather than a flat edge.
    return 2.0 * math.acos(max(1.0 - tolerance / h, math.sqrt(0.5)))


@njit
def arc_chords(sweep, step):
    """Chords for an arc of `sweep` radians, at least one."""
    return max(int(np.ceil(abs(sweep) / step)), 1)


@njit
def stroke_segments(pts, starts, closed):
    """Segments (start, end point index) in contour order with their unit directions, and
    the joins (pairs of segments: each contour's consecutive ones, then every loop's last
    with its first) with the cross and dot products of their directions."""
    ns = inner = loops = 0
    for i in range(len(closed)):
        c = starts[i + 1] - starts[i]
        if c >= 2:
            ns += c - 1 + closed[i]
            inner += c - 2 + closed[i]
            loops += closed[i]
    seg = np.empty((ns, 2), np.int64)
    u = np.empty((ns, 2))
    joins = np.empty((inner + loops, 2), np.int64)
    s = j = 0
    k = inner                            # the loops' joins come after all others
    for i in range(len(closed)):
        a, e = starts[i], starts[i + 1]
        if e - a < 2:
            continue
        first = s
        for p in range(a, e - 1 + closed[i]):
            if s > first:
                joins[j, 0], joins[j, 1] = s - 1, s
                j += 1
            b = p + 1 if p + 1 < e else a
            seg[s, 0], seg[s, 1] = p, b
            dx, dy = pts[b, 0] - pts[p, 0], pts[b, 1] - pts[p, 1]
            ln = np.hypot(dx, dy)
            u[s, 0], u[s, 1] = dx / ln, dy / ln
            s += 1
        if closed[i]:
            joins[k, 0], joins[k, 1] = s - 1, first
            k += 1
    cross = np.empty(len(joins))
    dot = np.empty(len(joins))
    for q in range(len(joins)):
        s0, s1 = joins[q, 0], joins[q, 1]
        cross[q] = u[s0, 0] * u[s1, 1] - u[s0, 1] * u[s1, 0]
        dot[q] = u[s0, 0] * u[s1, 0] + u[s0, 1] * u[s1, 1]
    return seg, u, joins, cross, dot


@njit
def _put(points, p, x, y):
    points[p, 0] = x
    points[p, 1] = y
    return p + 1


@njit
def _fan(points, tris, first, t, p):
    """Fan the convex polygon points[first:p] into tris from row t; returns the next row.
    Zero-area triangles cover no sample: dropped."""
    for j in range(first + 1, p - 1):
        abx, aby = points[j, 0] - points[first, 0], points[j, 1] - points[first, 1]
        acx, acy = points[j + 1, 0] - points[first, 0], points[j + 1, 1] - points[first, 1]
        if abx * acy - aby * acx != 0.0:
            tris[t, 0], tris[t, 1], tris[t, 2] = first, j, j + 1
            t += 1
    return t


@njit
def _arc(points, p, cx, cy, vx, vy, sweep, n, ex, ey):
    """Sector of n chords: the centre, then centre + v rotated by 0 .. sweep, ending at e."""
    p = _put(points, p, cx + 0.0, cy + 0.0)
    for i in range(n):
        angle = sweep * float(i) / float(n)
        cs, sn = math.cos(angle), math.sin(angle)
        p = _put(points, p, cx + (vx * cs - vy * sn), cy + (vx * sn + vy * cs))
    return _put(points, p, ex, ey)       # exact, so the arc meets the rectangle


@njit
def _cap(points, p, px, py, ex, ey, h, cap, n):
    """Cap at P facing outward along the unit direction e (cap is round or square)."""
    nx, ny = -ey * h, ex * h
    if cap == _ROUND_CAP:
        return _arc(points, p, px, py, nx, ny, -math.pi, n, px - nx, py - ny)
    hx, hy = ex * h, ey * h
    p = _put(points, p, px + nx, py + ny)
    p = _put(points, p, px + nx + hx, py + ny + hy)
    p = _put(points, p, px - nx + hx, py - ny + hy)
    return _put(points, p, px - nx, py - ny)


@njit
def _join(points, p, vx, vy, d0x, d0y, d1x, d1y, turn, dot, h, join, limit, step, full):
    """The join at V from unit direction d0 to d1 (see the module docstring). For miter
    and miter-clip, writes only a full miter if `full`, else only a bevel or clipped miter;
    returns p unchanged when this join is not of that kind."""
    side = -1.0 if turn > 0 else 1.0     # the outer side is right of a left turn
    n0x, n0y, n1x, n1y = -d0y * h, d0x * h, -d1y * h, d1x * h
    ax, ay = vx + side * n0x, vy + side * n0y
    bx, by = vx + side * n1x, vy + side * n1y
    if join == _ROUND_JOIN:
        return _arc(points, p, vx, vy, side * n0x, side * n0y, turn, arc_chords(turn, step),
                    bx, by)
    # (miter length / width)^2 = 2 / (1 + dot); SVG bevels only when it EXCEEDS limit^2.
    # Written as a product so that a reversal (dot = -1) never fits, without dividing by 0.
    fits = join != _BEVEL and limit * limit * (1.0 + dot) >= 2.0
    if join != _BEVEL and fits != full:
        return p
    p = _put(points, p, vx, vy)
    p = _put(points, p, ax, ay)
    if fits:
        p = _put(points, p, vx + side * (n0x + n1x) / (1.0 + dot),
                 vy + side * (n0y + n1y) / (1.0 + dot))
    elif join != _BEVEL and join != _MITER:
        # MITER_CLIP: walk both offset lines out to the clip line at limit * h along the
        # outward bisector; the bevel chord lies at h * cos(turn/2) <= h <= limit * h, so
        # t >= 0.
        mx, my = d0x - d1x, d0y - d1y
        ln = math.sqrt(mx * mx + my * my)
        mx, my = mx / ln, my / ln
        reach = (ax - vx) * mx + (ay - vy) * my
        t = (limit * h - reach) / (d0x * mx + d0y * my)
        p = _put(points, p, ax + t * d0x, ay + t * d0y)
        p = _put(points, p, bx - t * d1x, by - t * d1y)
    return _put(points, p, bx, by)


@njit
def _sizes(starts, closed, n_seg, turn, cap, join, step):
    """Points and triangles (an upper bound: zero-area ones are dropped) of every piece."""
    npts, ntri = 4 * n_seg, 2 * n_seg
    for q in range(len(turn)):
        if turn[q] == 0.0:               # straight on: the rectangles meet exactly
            continue
        if join == _ROUND_JOIN:
            n = arc_chords(turn[q], step)
            npts, ntri = npts + n + 2, ntri + n
        else:
            npts, ntri = npts + 5, ntri + 3   # at most a clipped miter's pentagon
    lines = dots = 0
    for i in range(len(closed)):
        c = starts[i + 1] - starts[i]
        dots += c == 1
        lines += c >= 2 and not closed[i]
    if cap == _ROUND_CAP:
        n_cap, n_dot = arc_chords(math.pi, step), arc_chords(2.0 * math.pi, step)
        npts += 2 * lines * (n_cap + 2) + dots * (n_dot + 2)
        ntri += 2 * lines * n_cap + dots * n_dot
    elif cap == _SQUARE:                 # two squares per line and per dot
        npts, ntri = npts + 8 * (lines + dots), ntri + 4 * (lines + dots)
    return npts, ntri


@njit_inline
def _caps(points, tris, p, t, pts, starts, closed, u, h, cap, step):
    """A round cap's dots, then the caps at line starts, at line ends, and a square cap's
    dots facing +x, then -x. Returns the next point and triangle rows."""
    if cap == _ROUND_CAP:
        n = arc_chords(2.0 * math.pi, step)
        for i in range(len(closed)):
            if starts[i + 1] - starts[i] == 1:
                x, y = pts[starts[i], 0], pts[starts[i], 1]
                f = p
                p = _arc(points, p, x, y, h, 0.0, 2.0 * math.pi, n, x + h, y + 0.0)
                t = _fan(points, tris, f, t, p)
    n = arc_chords(math.pi, step)
    for end in range(4 if cap == _SQUARE else 2):
        s = 0
        for i in range(len(closed)):
            a, e = starts[i], starts[i + 1]
            if e - a >= 2:
                first, last = s, s + e - a - 2
                s = last + 1 + closed[i]
                if closed[i] or end >= 2:
                    continue
                if end == 0:
                    v, ex, ey = a, -u[first, 0], -u[first, 1]
                else:
                    v, ex, ey = e - 1, u[last, 0], u[last, 1]
            elif e - a == 1 and end >= 2:
                v, ex, ey = a, 1.0 if end == 2 else -1.0, 0.0
            else:
                continue
            f = p
            p = _cap(points, p, pts[v, 0], pts[v, 1], ex, ey, h, cap, n)
            t = _fan(points, tris, f, t, p)
    return p, t


@njit
def _emit(pts, starts, closed, seg, u, joins, turn, dot, h, cap, join, limit, step):
    """The points and triangles of every piece, in the order of the module docstring."""
    npts, ntri = _sizes(starts, closed, len(seg), turn, cap, join, step)
    points = np.empty((npts, 2))
    tris = np.empty((ntri, 3), np.int32)
    p = t = 0
    for s in range(len(seg)):
        a, b = seg[s, 0], seg[s, 1]
        nx, ny = -u[s, 1] * h, u[s, 0] * h
        f = p
        p = _put(points, p, pts[a, 0] + nx, pts[a, 1] + ny)
        p = _put(points, p, pts[b, 0] + nx, pts[b, 1] + ny)
        p = _put(points, p, pts[b, 0] - nx, pts[b, 1] - ny)
        p = _put(points, p, pts[a, 0] - nx, pts[a, 1] - ny)
        t = _fan(points, tris, f, t, p)
    for phase in range(1 if join == _ROUND_JOIN or join == _BEVEL else 2):
        for q in range(len(joins)):
            if turn[q] != 0.0:
                s0, s1, v = joins[q, 0], joins[q, 1], seg[joins[q, 0], 1]
                f = p
                p = _join(points, p, pts[v, 0], pts[v, 1], u[s0, 0], u[s0, 1], u[s1, 0],
                          u[s1, 1], turn[q], dot[q], h, join, limit, step, phase == 0)
                t = _fan(points, tris, f, t, p)
    if cap == _ROUND_CAP or cap == _SQUARE:
        p, t = _caps(points, tris, p, t, pts, starts, closed, u, h, cap, step)
    return points[:p], tris[:t]


def stroke_geometry(contours: Contours, width: float, miter_limit: float, tolerance: float):
    """What both strokers start from: None when there is nothing to stroke, else (pts,
    starts, closed, seg, u, joins, cross, dot, turn, h, miter limit, arc step)."""
    h = 0.5 * width
    miter_limit = max(miter_limit, 1.0)   # SVG: a limit below 1 is an error; 1 bevels every join
    pts = np.ascontiguousarray(contours.points, np.float64)
    if not h > 0 or len(pts) == 0:
        return None
    if not tolerance > 0:
        raise ValueError(f"tolerance must be positive, got {tolerance}")
    starts = np.asarray(contours.starts, np.int64)
    closed = np.asarray(contours.closed, np.bool_)
    seg, u, joins, cross, dot = stroke_segments(pts, starts, closed)
    return (pts, starts, closed, seg, u, joins, cross, dot, np.arctan2(cross, dot), float(h),
            float(miter_limit), arc_step(h, tolerance))


def stroke_triangles(contours: Contours, width: float, cap: LineCap, join: LineJoin,
                     miter_limit: float, tolerance: float) -> tuple[np.ndarray, np.ndarray]:
    """Triangles whose union is the stroke of `contours` (see the module docstring)."""
    g = stroke_geometry(contours, width, miter_limit, tolerance)
    if g is None:
        return np.zeros((0, 2), np.float64), np.zeros((0, 3), np.int32)
    pts, starts, closed, seg, u, joins, _, dot, turn, h, limit, step = g
    return _emit(pts, starts, closed, seg, u, joins, turn, dot, h, int(cap), int(join), limit,
                 step)
