"""Where markers go on a path and which way they point: resvg's vertex rules
(crates/usvg/src/parser/marker.rs), which follow SVG 2.

Input: a `PathData` (user space). Output: `segments(path)` (or, for a polyline,
`polyline_ends(path)`, only its first and last segments) as ('M', p) | ('L', p) |
('C', c1, c2, p) | ('Z',) tuples; `marker_vertices(segs, kind)` -> (point, segment index)
for the start, mid or end markers; `vertex_angle(segs, index)` -> the `auto` angle there
(degrees).

- start is the first MOVE, end the last vertex (a CLOSE's end is its subpath's start), mid
  every vertex in between, MOVEs and the ends of CLOSEs included;
- `auto` is the bisector of the incoming and outgoing directions, from control points,
  skipping those that coincide with the vertex (resvg's calc_vertex_angle).
"""
from __future__ import annotations

import math

import numpy as np

from frontend.scene import PathData, Verb

_MOVE, _LINE = int(Verb.MOVE), int(Verb.LINE)
_EPS = 1e-9   # resvg compares control points with 4-ulp f32 equality; this is as strict
# a polyline's verbs as bytes (MOVE, then LINEs), sliced to a path's length; longer paths
# than this take the general walk (`segments`)
_POLYLINE = bytes([_MOVE]) + bytes([_LINE]) * 4095


def segments(path: PathData) -> list[tuple]:
    """The path as ('M', p) | ('L', p) | ('C', c1, c2, p) | ('Z',), quads as cubics."""
    out, i = [], 0
    pts = [tuple(p) for p in path.points.tolist()]
    prev = start = (0.0, 0.0)
    for v in path.verbs.tolist():
        if v == Verb.MOVE:
            prev = start = pts[i]
            out.append(("M", prev))
            i += 1
        elif v == Verb.LINE:
            prev = pts[i]
            out.append(("L", prev))
            i += 1
        elif v == Verb.QUAD:
            q, p = pts[i], pts[i + 1]
            c1 = ((prev[0] + 2 * q[0]) / 3, (prev[1] + 2 * q[1]) / 3)
            c2 = ((p[0] + 2 * q[0]) / 3, (p[1] + 2 * q[1]) / 3)
            out.append(("C", c1, c2, p))
            prev = p
            i += 2
        elif v == Verb.CUBIC:
            out.append(("C", pts[i], pts[i + 1], pts[i + 2]))
            prev = pts[i + 2]
            i += 3
        else:
            out.append(("Z",))
            prev = start
    return out


def _same(a, b) -> bool:
    return abs(a[0] - b[0]) <= _EPS and abs(a[1] - b[1]) <= _EPS


def _norm(rad: float) -> float:
    v = math.fmod(rad, 2 * math.pi)
    return v + 2 * math.pi if v < 0 else v


def _angle(p1, p2, p3, p4) -> float:
    """The bisector (degrees) of the directions p1->p2 and p3->p4."""
    a_in = _norm(math.atan2(p2[1] - p1[1], p2[0] - p1[0]))
    a_out = _norm(math.atan2(p4[1] - p3[1], p4[0] - p3[0]))
    d = (a_out - a_in) * 0.5
    a = a_in + d
    if abs(d) > math.pi / 2:
        a -= math.pi
    return math.degrees(_norm(a))


def _line(p, q) -> float:
    return _angle(p, q, p, q)


def _curves(prev, c1, x, c2, nxt) -> float:
    if _same(c1, x):
        return _angle(prev, x, x, c2)
    if _same(x, c2):
        return _angle(c1, x, x, nxt)
    return _angle(c1, x, x, c2)


def _subpath_start(segs, idx):
    for s in reversed(segs[:idx]):
        if s[0] == "M":
            return s[1]
    return (0.0, 0.0)


def _prev_vertex(segs, idx):
    s = segs[idx - 1]
    return s[-1] if s[0] != "Z" else _subpath_start(segs, idx)


def vertex_angle(segs, idx) -> float:
    """resvg's calc_vertex_angle: the marker angle at segment `idx`."""
    if idx == 0:
        if len(segs) < 2:
            return 0.0
        (k1, *a), (k2, *b) = segs[0], segs[1]
        if k1 == "M" and k2 == "L":
            return _line(a[0], b[0])
        if k1 == "M" and k2 == "C":
            return _line(a[0], b[2]) if _same(a[0], b[0]) else _line(a[0], b[0])
        return 0.0
    s1, s2 = segs[idx - 1], segs[idx]
    if idx == len(segs) - 1:
        if s2[0] == "L":
            return _line(_prev_vertex(segs, idx), s2[1])
        if s2[0] == "C":
            return _line(s2[1], s2[3]) if _same(s2[2], s2[3]) else _line(s2[2], s2[3])
        if s2[0] == "Z" and s1[0] == "L":
            return _line(s1[1], _subpath_start(segs, idx))
        if s2[0] == "Z" and s1[0] == "C":
            nxt = _subpath_start(segs, idx)
            return _curves(_prev_vertex(segs, idx), s1[2], s1[3], nxt, nxt)
        return 0.0
    s1, s2 = segs[idx], segs[idx + 1]
    k = (s1[0], s2[0])
    if k == ("M", "L"):
        return _line(s1[1], s2[1])
    if k == ("M", "C"):
        return _line(s1[1], s2[1])
    if k == ("L", "L"):
        return _angle(_prev_vertex(segs, idx), s1[1], s1[1], s2[1])
    if k == ("C", "C"):
        return _curves(_prev_vertex(segs, idx), s1[2], s1[3], s2[1], s2[3])
    if k == ("L", "C"):
        prev = _prev_vertex(segs, idx)
        return _curves(prev, prev, s1[1], s2[1], s2[3])
    if k == ("C", "L"):
        return _curves(_prev_vertex(segs, idx), s1[2], s1[3], s2[1], s2[1])
    if k == ("L", "M"):
        return _line(_prev_vertex(segs, idx), s1[1])
    if k == ("C", "M"):
        if _same(s1[3], s1[2]):
            return _line(_prev_vertex(segs, idx), s1[3])
        return _line(s1[2], s1[3])
    if k == ("L", "Z"):
        return _angle(_prev_vertex(segs, idx), s1[1], s1[1], _subpath_start(segs, idx))
    if s2[0] == "Z" and s1[0] != "Z":
        return _line(_prev_vertex(segs, idx), _subpath_start(segs, idx))
    return 0.0


def polyline_ends(path: PathData):
    """The segments that start and end markers read, for a path of one MOVE and LINEs
    (polylines, lines): the first two and the last two, in `segments`' form (the end
    angle only looks at the last segment and the vertex before it). None otherwise."""
    verbs = path.verbs
    n = len(verbs)
    # the verbs' bytes against a polyline's: one comparison, not an array test per verb
    if n < 3 or verbs.dtype != np.uint8 or verbs.tobytes() != _POLYLINE[:n]:
        return None
    pts = path.points
    p = pts[:2].tolist() + pts[max(n - 2, 2):n].tolist()
    return [("M", tuple(p[0]))] + [("L", tuple(q)) for q in p[1:]]


def marker_vertices(segs, kind: str) -> list[tuple[tuple, int]]:
    """(point, segment index) for the markers of `kind` ('start', 'mid', 'end')."""
    if not segs:
        return []
    if kind == "start":
        return [(segs[0][1], 0)] if segs[0][0] == "M" else []
    if kind == "mid":
        return [(segs[i][-1], i) for i in range(1, len(segs) - 1) if segs[i][0] != "Z"]
    last = len(segs) - 1
    if segs[last][0] in ("L", "C"):
        return [(segs[last][-1], last)]
    if segs[last][0] == "Z":
        return [(_subpath_start(segs, last), last)]
    return []
