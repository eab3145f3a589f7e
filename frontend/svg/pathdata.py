"""Path data (`d`) and point lists (`points`) into `PathData`.

Input: the attribute string. Output:
- `parse_path(d)` -> (PathData, error). PathData holds only absolute MOVE / LINE / QUAD /
  CUBIC / CLOSE; arcs are cubics of at most 90 degrees each. `error` is None, or a one-line
  message: SVG's error rule keeps everything before the first bad segment. The commands
  and their numbers come from `frontend.svg.pathscan`; this module draws them.
- `parse_points(text)` -> (points (n, 2) float64, error): the numbers up to the first bad
  token, an odd trailing coordinate dropped.
Neither raises on any input string.
"""
from __future__ import annotations

import math
import re
from itertools import chain

import numpy as np

from frontend.scene import VERB_POINTS, PathData, Verb

from .pathscan import scan_path
from .units import NUMBER, Viewport, length_attr


_POINT_SPLIT = re.compile("(%s)" % NUMBER)
_POINT_SEP = re.compile(r"[ \t\r\n]*,?[ \t\r\n]*")
_PLAIN_SEPS = frozenset({"", " ", ",", ", "})   # valid, and all that most files use
# what makes a number list not plain: another character, or two commas with only whitespace
# between them (a comma first is tested with lstrip; one alternation here, searched at every
# position, cost four times the two simple searches)
_NOT_PLAIN_CHAR = re.compile(r"[^0-9.eE+\-, \t\r\n]")
_TWO_COMMAS = re.compile(r",[ \t\r\n]*,")

_CASE = {c: (c.lower(), c.islower()) for c in "MmZzLlHhVvCcSsQqTtAa"}   # (lower, relative)
_VERB_POINTS = np.array([VERB_POINTS[Verb(i)] for i in range(len(Verb))], np.int64)
_M, _L, _Q, _C, _Z = int(Verb.MOVE), int(Verb.LINE), int(Verb.QUAD), int(Verb.CUBIC), \
    int(Verb.CLOSE)


def _arc_to_cubics(x0, y0, rx, ry, phi_deg, large, sweep, x, y) -> list[tuple]:
    """SVG 2 appendix B.2.4 endpoint-to-centre conversion, then one cubic per <= 90 degrees.
    Returns control/end point triples; a zero radius gives an empty list (the caller draws a
    line), equal endpoints give nothing at all, and None when the centre form cannot be
    computed in doubles (a radius whose square is 0, near 1e-160, or radii near 1.8e308):
    the caller draws a line, as resvg (kurbo) does for radii up to 1e-5."""
    phi = math.radians(phi_deg % 360.0)
    cphi, sphi = math.cos(phi), math.sin(phi)
    dx2, dy2 = (x0 - x) / 2.0, (y0 - y) / 2.0
    x1p, y1p = cphi * dx2 + sphi * dy2, -sphi * dx2 + cphi * dy2
    rx, ry = abs(rx), abs(ry)
    if rx * rx == 0.0 or ry * ry == 0.0:
        return None
    lam = (x1p * x1p) / (rx * rx) + (y1p * y1p) / (ry * ry)
    if lam > 1.0:   # radii too small: scale them up until the ellipse just fits (B.2.5)
        s = math.sqrt(lam)
        rx, ry = rx * s, ry * s
    num = rx * rx * ry * ry - rx * rx * y1p * y1p - ry * ry * x1p * x1p
    den = rx * rx * y1p * y1p + ry * ry * x1p * x1p
    coef = math.sqrt(max(num, 0.0) / den) if den > 0 else 0.0
    if large == sweep:
        coef = -coef
    cxp, cyp = coef * rx * y1p / ry, -coef * ry * x1p / rx
    cx = cphi * cxp - sphi * cyp + (x0 + x) / 2.0
    cy = sphi * cxp + cphi * cyp + (y0 + y) / 2.0
    ux, uy = (x1p - cxp) / rx, (y1p - cyp) / ry
    vx, vy = (-x1p - cxp) / rx, (-y1p - cyp) / ry
    theta1 = math.atan2(uy, ux)
    dtheta = math.atan2(ux * vy - uy * vx, ux * vx + uy * vy)
    if not math.isfinite(dtheta):   # NaN: the segment count below cannot be computed
        return None
    if not sweep and dtheta > 0:
        dtheta -= 2 * math.pi
    elif sweep and dtheta < 0:
        dtheta += 2 * math.pi
    n = max(1, int(math.ceil(abs(dtheta) / (math.pi / 2) - 1e-9)))
    step = dtheta / n
    k = 4.0 / 3.0 * math.tan(step / 4.0)   # cubic handle length for a unit-circle arc of `step`
    out = []
    t = theta1
    for i in range(n):
        c1, s1 = math.cos(t), math.sin(t)
        t2 = t + step
        c2, s2 = math.cos(t2), math.sin(t2)
        pts = ((c1 - k * s1, s1 + k * c1), (c2 + k * s2, s2 - k * c2), (c2, s2))
        tri = [(cx + rx * px * cphi - ry * py * sphi, cy + rx * px * sphi + ry * py * cphi)
               for px, py in pts]
        if i == n - 1:
            tri[2] = (x, y)   # land exactly on the endpoint
        out.append(tri)
        t = t2
    return out


def parse_path(d: str | None) -> tuple[PathData, str | None]:
    verbs: list[int] = []
    pts: list[tuple[float, float]] = []
    if not d:
        return PathData.empty(), None
    cx = cy = sx = sy = 0.0          # current point, subpath start
    last_ctrl = None                 # reflected control point source for S / T
    last_cmd = ""
    errors: list[str] = []
    open_subpath = False             # a MOVE is emitted and not yet closed
    for cmd, args in scan_path(d, errors):
        lc, rel = _CASE[cmd]
        ox, oy = (cx, cy) if rel else (0.0, 0.0)
        if not open_subpath and lc != "m" and lc != "z":
            verbs.append(_M)       # drawing after a closepath starts at the subpath start
            pts.append((cx, cy))
            open_subpath = True
        ctrl = None
        # the commonest commands tested first (a tiger-like file is mostly curves and lines)
        if lc == "c":
            p1 = (args[0] + ox, args[1] + oy)
            p2 = (args[2] + ox, args[3] + oy)
            cx, cy = args[4] + ox, args[5] + oy
            verbs.append(_C)
            pts.extend((p1, p2, (cx, cy)))
            ctrl = p2
        elif lc == "l":
            cx, cy = args[0] + ox, args[1] + oy
            verbs.append(_L)
            pts.append((cx, cy))
        elif lc == "m":
            cx, cy = args[0] + ox, args[1] + oy
            sx, sy = cx, cy
            if verbs and verbs[-1] == _M:
                pts[-1] = (cx, cy)     # consecutive movetos: only the last one counts
            else:
                verbs.append(_M)
                pts.append((cx, cy))
            open_subpath = True
        elif lc == "z":
            if verbs and verbs[-1] != _Z:
                verbs.append(_Z)
            cx, cy = sx, sy
            open_subpath = False
        elif lc in "hv":
            if lc == "h":
                cx = args[0] + ox
            else:
                cy = args[0] + oy
            verbs.append(_L)
            pts.append((cx, cy))
        elif lc == "s":
            p1 = (2 * cx - last_ctrl[0], 2 * cy - last_ctrl[1]) \
                if last_cmd in "cs" and last_ctrl else (cx, cy)
            p2 = (args[0] + ox, args[1] + oy)
            cx, cy = args[2] + ox, args[3] + oy
            verbs.append(_C)
            pts.extend((p1, p2, (cx, cy)))
            ctrl = p2
        elif lc in "qt":
            if lc == "q":
                p1 = (args[0] + ox, args[1] + oy)
                end = args[2:]
            else:
                p1 = (2 * cx - last_ctrl[0], 2 * cy - last_ctrl[1]) \
                    if last_cmd in "qt" and last_ctrl else (cx, cy)
                end = args
            cx, cy = end[0] + ox, end[1] + oy
            verbs.append(_Q)
            pts.extend((p1, (cx, cy)))
            ctrl = p1
        else:   # arc
            x, y = args[5] + ox, args[6] + oy
            tris = None
            if args[0] != 0.0 and args[1] != 0.0 and (x, y) != (cx, cy):
                tris = _arc_to_cubics(cx, cy, args[0], args[1], args[2], args[3] != 0.0,
                                      args[4] != 0.0, x, y)
            if tris is None:   # a zero radius, or radii too large to compute: a line
                if (x, y) != (cx, cy):
                    verbs.append(_L)
                    pts.append((x, y))
            else:
                for tri in tris:
                    verbs.append(_C)
                    pts.extend(tri)
            cx, cy = x, y
        last_ctrl = ctrl
        last_cmd = lc
    error = errors[0] if errors else None
    path = _build(verbs, pts)
    if not np.isfinite(path.points).all():   # coordinates that overflowed to infinity:
        bad = ~np.isfinite(path.points).all(axis=1)   # an error at the first such segment
        ends = np.cumsum(_VERB_POINTS[path.verbs])
        cut = int(np.searchsorted(ends, int(np.argmax(bad)), side="right"))
        keep = int(ends[cut - 1]) if cut else 0
        path = PathData(path.verbs[:cut], path.points[:keep])
        error = "path data: a coordinate is out of range"
    if len(path.verbs) and path.verbs[-1] == _M:    # a trailing lone moveto draws nothing
        path = PathData(path.verbs[:-1], path.points[:-1])
    return path, error


def parse_points(text: str | None) -> tuple[np.ndarray, str | None]:
    """The `points` of a polyline or polygon as an (n, 2) array, fast for huge lists and for
    the three-point lists that many-element documents repeat ten thousand times."""
    if not text:
        return np.zeros((0, 2), np.float64), None
    values = _plain_numbers(text)
    error = None
    if values is None:
        values, error = _numbers_in_turn(text)
    nums = np.array(values, np.float64)
    # Only a number past 1.8e308 is not finite; then the sum is not either (which it may
    # also be for finite numbers: the array decides).
    if not math.isfinite(sum(values)):
        bad = ~np.isfinite(nums)
        if bad.any():
            nums = nums[:int(np.argmax(bad))]
            error = "points: a number is out of range"
    if len(nums) % 2:
        nums = nums[:-1]
        error = error or "points: an odd number of coordinates, the last one is ignored"
    return nums.reshape(-1, 2), error


def _plain_numbers(text: str) -> list[float] | None:
    """The numbers of a list in the plain form (whitespace and/or one comma between whole
    numbers, no comma first), read with str.split and float; None for any other text. With
    the characters limited to digits, signs, points and e/E, float() accepts exactly what
    the grammar's number matches, and "1-2" (two numbers to the grammar) is no float."""
    if _NOT_PLAIN_CHAR.search(text) or _TWO_COMMAS.search(text) or \
            text.lstrip(" \t\r\n").startswith(","):
        return None
    try:
        return list(map(float, text.replace(",", " ").split()))
    except ValueError:
        return None


def _numbers_in_turn(text: str) -> tuple[list[float], str | None]:
    """The numbers of any point list up to its first bad separator, and the error there."""
    # Split once in C: parts alternate separator, number, separator, ..., separator. Only the
    # few distinct separators are validated in Python, so 200,000 points stay fast.
    parts = _POINT_SPLIT.split(text)
    seps = parts[0::2]
    distinct = set(seps)
    bad_seps = set() if distinct <= _PLAIN_SEPS else \
        {sep for sep in distinct if not _POINT_SEP.fullmatch(sep)}
    if "," in seps[0]:
        bad_seps.add(seps[0])
    error = None
    count = len(parts) // 2
    if bad_seps:
        count = next(i for i, sep in enumerate(seps) if sep in bad_seps)
        error = "points: invalid data after %d numbers" % count
    return list(map(float, parts[1:2 * count:2])), error   # numpy's doubles, correctly rounded


# The cubic handle length that best approximates a quarter circle of radius 1.
KAPPA = 0.5522847498307936


def _build(verbs: list[int], pts: list[tuple[float, float]]) -> PathData:
    # fromiter over the flattened pairs: a fifth faster than np.array's nested-sequence
    # discovery for the 4-17 points of a basic shape, the same doubles
    flat = np.fromiter(chain.from_iterable(pts), np.float64, 2 * len(pts))
    return PathData(np.array(verbs, np.uint8), flat.reshape(-1, 2))


def _fixed(verbs: np.ndarray, flat: tuple) -> PathData:
    """A basic shape's path: a copy of its verbs, made once (a copy is half the time of an
    array from a list), and its points from one flat tuple (fromiter over the pairs'
    chain took twice as long), the same doubles."""
    return PathData(verbs.copy(), np.fromiter(flat, np.float64, len(flat)).reshape(-1, 2))


_RECT = np.array([_M, _L, _L, _L, _Z], np.uint8)
_ROUND_RECT = np.array([_M, _L, _C, _L, _C, _L, _C, _L, _C, _Z], np.uint8)
_ELLIPSE = np.array([_M, _C, _C, _C, _C, _Z], np.uint8)


def rect_path(x: float, y: float, w: float, h: float, rx: float = 0.0, ry: float = 0.0
              ) -> PathData:
    """A closed rectangle, clockwise from the top-left, with elliptical corners if rx, ry > 0."""
    if rx <= 0 or ry <= 0:
        return _fixed(_RECT, (x, y, x + w, y, x + w, y + h, x, y + h))
    kx, ky = rx * KAPPA, ry * KAPPA
    r, b = x + w, y + h
    return _fixed(_ROUND_RECT, (
        x + rx, y, r - rx, y,
        r - rx + kx, y, r, y + ry - ky, r, y + ry, r, b - ry,
        r, b - ry + ky, r - rx + kx, b, r - rx, b, x + rx, b,
        x + rx - kx, b, x, b - ry + ky, x, b - ry, x, y + ry,
        x, y + ry - ky, x + rx - kx, y, x + rx, y))


def ellipse_path(cx: float, cy: float, rx: float, ry: float) -> PathData:
    """A closed ellipse as four cubics, starting at the rightmost point, clockwise on screen."""
    kx, ky = rx * KAPPA, ry * KAPPA
    return _fixed(_ELLIPSE, (
        cx + rx, cy,
        cx + rx, cy + ky, cx + kx, cy + ry, cx, cy + ry,
        cx - kx, cy + ry, cx - rx, cy + ky, cx - rx, cy,
        cx - rx, cy - ky, cx - kx, cy - ry, cx, cy - ry,
        cx + kx, cy - ry, cx + rx, cy - ky, cx + rx, cy))


def poly_path(points: np.ndarray, closed: bool) -> PathData:
    """A polyline (or a polygon when `closed`) through `points`, built without a Python loop."""
    n = len(points)
    template = _POLY_VERBS.get((n, closed))
    if template is None:
        template = np.empty(n + (1 if closed else 0), np.uint8)
        template[:] = _L
        template[0] = _M
        if closed:
            template[-1] = _Z
        if n <= _POLY_CACHED:
            _POLY_VERBS[(n, closed)] = template
        else:
            return PathData(template, np.ascontiguousarray(points, np.float64))
    # a copy of the verbs made before: a fifth of making them (10,000 triangles), and each
    # path owns its arrays as before
    return PathData(template.copy(), np.ascontiguousarray(points, np.float64))


_POLY_VERBS: dict = {}   # (point count, closed) -> the verbs of such a polyline or polygon
_POLY_CACHED = 64        # short lists recur (triangles, quads); a long one is its own


SHAPES = frozenset({"rect", "circle", "ellipse", "line", "polyline", "polygon", "path"})


def _rect(el, vp: Viewport):
    x, y = length_attr(el.get("x"), vp, "x"), length_attr(el.get("y"), vp, "y")
    w = length_attr(el.get("width"), vp, "x", None)
    h = length_attr(el.get("height"), vp, "y", None)
    if w == 0.0 and h == 0.0:
        # Both exactly zero: the point-cloud seed files' one-pixel point.
        return _build([_M], [(x, y)]), True, None
    if w is None or h is None or w <= 0 or h <= 0:
        return None, False, None
    rx = length_attr(el.get("rx"), vp, "x", None)
    ry = length_attr(el.get("ry"), vp, "y", None)
    rx = None if rx is not None and rx < 0 else rx      # negative is invalid, i.e. auto
    ry = None if ry is not None and ry < 0 else ry
    rx, ry = (rx if rx is not None else ry), (ry if ry is not None else rx)
    rx, ry = min(rx or 0.0, w / 2.0), min(ry or 0.0, h / 2.0)
    return rect_path(x, y, w, h, rx, ry), False, None


def _ellipse(el, vp: Viewport):
    cx, cy = length_attr(el.get("cx"), vp, "x"), length_attr(el.get("cy"), vp, "y")
    if el.tag == "circle":
        rx = ry = length_attr(el.get("r"), vp, "xy")
    else:
        rx = length_attr(el.get("rx"), vp, "x", None)
        ry = length_attr(el.get("ry"), vp, "y", None)
        rx = None if rx is not None and rx < 0 else rx   # negative is invalid, i.e. auto
        ry = None if ry is not None and ry < 0 else ry
        rx, ry = (rx if rx is not None else ry), (ry if ry is not None else rx)
    if rx is None or ry is None or rx <= 0 or ry <= 0:
        return None, False, None
    return ellipse_path(cx, cy, rx, ry), False, None


def shape_geometry(el, vp: Viewport, points_of=None
                   ) -> tuple[PathData | None, bool, str | None]:
    """A basic shape or <path> element as (path or None when it draws nothing, is-point,
    warning or None). `points_of(el)`, when given, stands for parse_points of a polyline's
    or polygon's `points` (frontend.svg.docvalues reads them for the whole document)."""
    tag = el.tag
    if tag == "rect":
        return _rect(el, vp)
    if tag in ("circle", "ellipse"):
        return _ellipse(el, vp)
    if tag == "line":
        p = [(length_attr(el.get(a), vp, a[0]), length_attr(el.get(b), vp, b[0]))
             for a, b in (("x1", "y1"), ("x2", "y2"))]
        return _build([_M, _L], p), False, None
    if tag in ("polyline", "polygon"):
        pts, msg = parse_points(el.get("points")) if points_of is None else points_of(el)
        if len(pts) < 2:
            return None, False, msg
        return poly_path(pts, tag == "polygon"), False, msg
    path, msg = parse_path(el.get("d"))
    return (None if path.is_empty() else path), False, msg
