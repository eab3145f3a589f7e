"""Curve flattening: a `PathData` (MOVE / LINE / QUAD / CUBIC / CLOSE) in, polylines out.

Input: `flatten_path(path, tolerance)` takes a scene path in user units and the largest
distance (user units) the polyline may stray from the true curve; the caller derives it
from a pixel tolerance and the transform's scale.

Output: a `Contours`, one polyline per subpath, in the same user space (float64). Its
invariants, which `tessellate` and `stroke` rely on:
- no two consecutive points of a contour are equal, and a closed contour does not repeat
  its first point at the end (the closing edge is implicit);
- a subpath that never moves the pen (MOVE alone, MOVE LINE to the same point, MOVE
  CLOSE) is a 1-point contour, because round and square caps draw it as a dot.

How: every segment is written as a cubic (a line is a cubic with evenly spaced controls, a
quad is degree-elevated exactly, a MOVE is a cubic collapsed onto its point) and cut into
`n` equal parameter steps with Wang's formula, n = ceil(sqrt(3/4 * M / tolerance)), where
M is the largest second difference of the control points. That bound holds for the
distance between the curve and its chord at equal parameters, which is never less than
the distance to the polyline, so the deviation is at most `tolerance`. One numba kernel
walks the verbs and writes the points: a path costs microseconds, not a dozen numpy calls
(10,000 small polygons took 3 s that way).
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from frontend.scene import PathData, Verb
from tilerast.bin_path import copy_rows
from tilerast.jit import njit, njit_inline

# More steps than this for one segment means the curve spans ~3e9 tolerances (the caller
# clips to the screen first), so the cap only bounds memory on pathological input.
MAX_SEGMENT_STEPS = 1 << 16

# Second differences below this fraction of the coordinates are float rounding (a line's
# controls at thirds of 1e30 differ from collinear by ~1e14): about 4500 ulps of float64.
ROUNDING = 1e-12

# Far subdivision depth: enough to shrink a segment from 1e30 to screen size (2^100 ~ 1e30);
# each level keeps at most a few pieces that still straddle the keep box.
MAX_FAR_DEPTH = 100



@dataclass(frozen=True)
class Contours:
    """Polylines: contour i is points[starts[i]:starts[i+1]], closed[i] if it ended in CLOSE."""
    points: np.ndarray   # (n, 2) float64
    starts: np.ndarray   # (k+1,) int64 offsets
    closed: np.ndarray   # (k,) bool

    def __len__(self) -> int:
        return len(self.closed)

    def contour(self, i: int) -> np.ndarray:
        return self.points[self.starts[i]:self.starts[i + 1]]

    @staticmethod
    def from_polylines(polylines, closed) -> "Contours":
        """Build from a list of (n_i, 2) arrays, enforcing the invariants (duplicates dropped)."""
        pts = [np.asarray(p, np.float64).reshape(-1, 2) for p in polylines]
        counts = np.array([len(p) for p in pts], np.int64)
        points = np.concatenate(pts) if pts else np.zeros((0, 2), np.float64)
        return _drop_duplicates(points, np.repeat(np.arange(len(pts)), counts),
                                np.asarray(closed, bool).reshape(len(pts)))


def _drop_duplicates(points: np.ndarray, contour_id: np.ndarray, closed: np.ndarray) -> Contours:
    """Remove consecutive equal points and a closed contour's repeated first point."""
    k = len(closed)
    n = len(points)
    same_as_prev = np.zeros(n, bool)
    if n > 1:
        same_as_prev[1:] = (contour_id[1:] == contour_id[:-1]) & np.all(points[1:] == points[:-1], axis=1)
    keep = ~same_as_prev
    points, contour_id = points[keep], contour_id[keep]
    starts = np.zeros(k + 1, np.int64)
    np.cumsum(np.bincount(contour_id, minlength=k), out=starts[1:])
    # After the first pass the new last point differs from the dropped one, hence from the
    # first point too, so one more pass over the closing points is enough.
    first, last = starts[:-1], starts[1:] - 1
    repeat = closed & (last > first)
    repeat[repeat] = np.all(points[last[repeat]] == points[first[repeat]], axis=1)
    if repeat.any():
        keep = np.ones(len(points), bool)
        keep[last[repeat]] = False
        points, contour_id = points[keep], contour_id[keep]
        np.cumsum(np.bincount(contour_id, minlength=k), out=starts[1:])
    return Contours(np.ascontiguousarray(points), starts, closed.copy())


@njit_inline
def _steps(c, tolerance):
    """Wang's formula for the cubic c (4, 2): equal parameter steps keeping within tolerance."""
    ax = c[0, 0] - 2.0 * c[1, 0] + c[2, 0]
    ay = c[0, 1] - 2.0 * c[1, 1] + c[2, 1]
    bx = c[1, 0] - 2.0 * c[2, 0] + c[3, 0]
    by = c[1, 1] - 2.0 * c[2, 1] + c[3, 1]
    d1 = ax * ax + ay * ay
    d2 = bx * bx + by * by
    if np.isnan(d1) or np.isnan(d2):
        return 1
    dd = np.sqrt(max(d1, d2))
    scale = 0.0
    for j in range(4):
        scale = max(scale, abs(c[j, 0]), abs(c[j, 1]))
    if dd <= ROUNDING * scale:
        return 1  # a line written as a cubic: what is left is rounding, not curvature
    n = np.ceil(np.sqrt(0.75 * dd / tolerance))  # 3/4 = d(d-1)/8, d = 3
    if not n >= 1.0:
        return 1
    return MAX_SEGMENT_STEPS if n > MAX_SEGMENT_STEPS else int(n)


@njit_inline
def _controls(verbs, points, out, owner, closed):
    """Cubic control points (v, 4, 2) of every verb but CLOSE, in path order, with SVG's
    implicit MOVE to the subpath start where drawing goes on after a CLOSE (a CLOSE after a
    CLOSE is dropped), into `out`, their contour ids into `owner` and the contours' closed
    flags into `closed` (each 2 * len(verbs) + 1 long). Returns the cubics and contours."""
    m = 0
    k = -1
    pi = 0
    cx = cy = sx = sy = 0.0
    prev = -1
    for v in verbs:
        if v == 4:                       # CLOSE
            if prev != 4 and k >= 0:
                closed[k] = True
            prev = 4
            continue
        if prev == 4 and v != 0:         # drawing after CLOSE: an explicit MOVE first
            k += 1
            closed[k] = False
            for j in range(4):
                out[m, j, 0] = sx
                out[m, j, 1] = sy
            owner[m] = k
            m += 1
            cx, cy = sx, sy
        prev = v
        c = out[m]
        c[0, 0], c[0, 1] = cx, cy
        if v == 0:                       # MOVE: a cubic collapsed onto its point
            k += 1
            closed[k] = False
            cx, cy = points[pi, 0], points[pi, 1]
            sx, sy = cx, cy
            pi += 1
            for j in range(4):
                c[j, 0], c[j, 1] = cx, cy
        elif v == 1:                     # LINE: controls at thirds, one step
            ex, ey = points[pi, 0], points[pi, 1]
            pi += 1
            c[1, 0], c[1, 1] = cx + (ex - cx) / 3.0, cy + (ey - cy) / 3.0
            c[2, 0], c[2, 1] = cx + (ex - cx) * (2.0 / 3.0), cy + (ey - cy) * (2.0 / 3.0)
            c[3, 0], c[3, 1] = ex, ey
            cx, cy = ex, ey
        elif v == 2:                     # QUAD: exact degree elevation
            qx, qy = points[pi, 0], points[pi, 1]
            ex, ey = points[pi + 1, 0], points[pi + 1, 1]
            pi += 2
            c[1, 0], c[1, 1] = cx + (qx - cx) * (2.0 / 3.0), cy + (qy - cy) * (2.0 / 3.0)
            c[2, 0], c[2, 1] = ex + (qx - ex) * (2.0 / 3.0), ey + (qy - ey) * (2.0 / 3.0)
            c[3, 0], c[3, 1] = ex, ey
            cx, cy = ex, ey
        else:                            # CUBIC
            for j in range(3):
                c[j + 1, 0], c[j + 1, 1] = points[pi + j, 0], points[pi + j, 1]
            pi += 3
            cx, cy = c[3, 0], c[3, 1]
        owner[m] = k
        m += 1
    return m, k + 1



@njit_inline
def _box_side(c, box):
    """1: every control point inside the box; -1: all beyond one of its sides; 0: neither."""
    inside = True
    for side in range(4):
        beyond = True
        for j in range(4):
            v = c[j, side & 1]
            out = v < box[side & 1] if side < 2 else v > box[2 + (side & 1)]
            if not out:
                beyond = False
            if out:
                inside = False
        if beyond:
            return -1
    return 1 if inside else 0


@njit_inline
def _chord(c, out):
    """The line from c's start to its end, as a cubic (one flattening step)."""
    for d in range(2):
        a, b = c[0, d], c[3, d]
        out[0, d] = a
        out[1, d] = a + (b - a) / 3.0
        out[2, d] = a + (b - a) * (2.0 / 3.0)
        out[3, d] = b


@njit_inline
def _refine_far(ctrl, m, owner, box):
    """Split segments that reach outside `box` (de Casteljau halves) until each piece is
    inside it or wholly beyond one side; pieces beyond become chords. Off-box geometry
    changes coverage only outside the box (a curve stays in its control hull), and a 1e30
    control point no longer asks for 2^16 flattening steps."""
    out = np.empty((m + 8, 4, 2))
    own = np.empty(m + 8, np.int64)
    stack = np.empty((4 * MAX_FAR_DEPTH + 8, 4, 2))
    depth = np.empty(4 * MAX_FAR_DEPTH + 8, np.int64)
    q = 0
    # arrays are copied element by element, not as `stack[0] = ctrl[i]`: see
    # tilerast.bin_path.copy_rows
    for i in range(m):
        top = 0
        copy_rows(stack, ctrl[i:i + 1], 1)
        depth[0] = 0
        top = 1
        while top > 0:
            top -= 1
            c = stack[top]
            side = _box_side(c, box)
            if side == 0 and depth[top] < MAX_FAR_DEPTH:
                d = depth[top] + 1
                for k in range(2):
                    c0, c1, c2, c3 = c[0, k], c[1, k], c[2, k], c[3, k]
                    l01 = (c0 + c1) * 0.5
                    l12 = (c1 + c2) * 0.5
                    l23 = (c2 + c3) * 0.5
                    a = (l01 + l12) * 0.5
                    b = (l12 + l23) * 0.5
                    mid = (a + b) * 0.5
                    stack[top, 0, k], stack[top, 1, k] = mid, b
                    stack[top, 2, k], stack[top, 3, k] = l23, c3
                    stack[top + 1, 0, k], stack[top + 1, 1, k] = c0, l01
                    stack[top + 1, 2, k], stack[top + 1, 3, k] = a, mid
                depth[top] = d
                depth[top + 1] = d
                top += 2                 # the left half is on top: pieces come out in order
                continue
            if q == out.shape[0]:
                grown = np.empty((2 * q, 4, 2))
                copy_rows(grown, out, q)
                out = grown
                g2 = np.empty(2 * q, np.int64)
                copy_rows(g2, own, q)
                own = g2
            if side == 1:
                copy_rows(out[q:q + 1], stack[top:top + 1], 1)
            else:
                _chord(c, out[q])
            own[q] = owner[i]
            q += 1
    return out, q, own


@njit_inline
def _all_inside(ctrl, m, box):
    """Every one of the m cubics wholly inside the box."""
    for i in range(m):
        if _box_side(ctrl[i], box) != 1:
            return False
    return True


@njit
def flatten_kernel(verbs, points, tolerance, box):
    """flatten_path's kernel: (points, contour starts, closed flags)."""
    n = 2 * len(verbs) + 1
    ctrl, owner, closed, steps = flatten_scratch(n)
    ctrl, owner, m, k, total, steps = flatten_pieces(verbs, points, tolerance, box, ctrl, owner,
                                                     closed, steps)
    out = np.empty((total, 2))
    starts = np.zeros(k + 1, np.int64)
    q = evaluate_pieces(ctrl, owner, closed, m, k, steps, out, starts)
    return out[:q].copy(), starts, closed[:k].copy()


@njit
def flatten_scratch(n):
    """Room for flatten_pieces on a path of up to (n - 1) / 2 verbs: its cubics, their owners, the
    contours' closed flags, the cubics' steps."""
    return (np.empty((n, 4, 2)), np.empty(n, np.int64), np.empty(n, np.bool_),
            np.empty(n, np.int64))


@njit
def flatten_pieces(verbs, points, tolerance, box, ctrl, owner, closed, steps):
    """A path's cubics (into the scratch arrays of flatten_scratch, or new ones where the keep box
    splits them into more), their steps, and how many cubics, contours and points there
    are: (ctrl, owner, m, k, total, steps)."""
    m, k = _controls(verbs, points, ctrl, owner, closed)
    # a path wholly inside the box (nearly every path) has nothing to refine: _refine_far
    # would copy it piece by piece (7 of a small polygon's 9 us, measured)
    if np.isfinite(box).any() and not _all_inside(ctrl, m, box):
        ctrl, m, owner = _refine_far(ctrl, m, owner, box)
        steps = np.empty(m, np.int64)
    total = 0
    for i in range(m):
        steps[i] = _steps(ctrl[i], tolerance)
        total += steps[i]
    return ctrl, owner, m, k, total, steps


@njit
def evaluate_pieces(ctrl, owner, closed, m, k, steps, out, starts):
    """The points of flatten_pieces' cubics into `out` (at least `total` rows), the k contours'
    starts into starts[:k + 1]; returns how many points were written."""
    starts[0] = 0
    q = 0
    for i in range(m):
        c = ctrl[i]
        n = steps[i]
        fresh = q == starts[owner[i]]    # the first point of its contour is always kept
        for j in range(1, n + 1):
            # step j of n sits at t = j/n, so t = 1 is exact and lands on the end point
            t = j / n
            mt = 1.0 - t
            w0 = mt * mt * mt
            w1 = 3.0 * mt * mt * t
            w2 = 3.0 * mt * t * t
            w3 = t * t * t
            x = w0 * c[0, 0] + w1 * c[1, 0] + w2 * c[2, 0] + w3 * c[3, 0]
            y = w0 * c[0, 1] + w1 * c[1, 1] + w2 * c[2, 1] + w3 * c[3, 1]
            if not fresh and x == out[q - 1, 0] and y == out[q - 1, 1]:
                continue                 # consecutive equal points
            fresh = False
            out[q, 0] = x
            out[q, 1] = y
            q += 1
        starts[owner[i] + 1] = q
        if i + 1 == m or owner[i + 1] != owner[i]:
            f = starts[owner[i]]
            if closed[owner[i]] and q - 1 > f and out[q - 1, 0] == out[f, 0] \
                    and out[q - 1, 1] == out[f, 1]:
                q -= 1                   # a closed contour does not repeat its first point
                starts[owner[i] + 1] = q
    return q


NO_BOX = np.array([-np.inf, -np.inf, np.inf, np.inf])
MOVE = int(Verb.MOVE)


def flatten_path(path: PathData, tolerance: float, keep_box=None) -> Contours:
    """Flatten every subpath of `path` into a polyline within `tolerance` of the curves.

    `keep_box` (x0, y0, x1, y1), in the path's units, is where accuracy matters (the flattener
    passes the canvas plus the backend's guard band): curve pieces wholly beyond one side of
    it become straight lines, which changes coverage only outside the box."""
    if not tolerance > 0:
        raise ValueError(f"tolerance must be positive, got {tolerance}")
    verbs = np.asarray(path.verbs, np.uint8)
    if len(verbs) and verbs[0] != MOVE:
        raise ValueError("a path must start with MOVE")
    points = np.ascontiguousarray(np.asarray(path.points, np.float64).reshape(-1, 2))
    box = NO_BOX if keep_box is None else np.asarray(keep_box, np.float64)
    out, starts, closed = flatten_kernel(verbs, points, float(tolerance), box)
    return Contours(out, starts, closed)
