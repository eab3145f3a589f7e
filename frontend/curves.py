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
the distance to the polyline, so the deviation is at most `tolerance`. Everything after the
verb bookkeeping is array arithmetic over all segments at once.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from frontend.scene import PathData, Verb

# More steps than this for one segment means the curve spans ~3e9 tolerances (the caller
# clips to the screen first), so the cap only bounds memory on pathological input.
MAX_SEGMENT_STEPS = 1 << 16

_POINTS_PER_VERB = np.array([1, 1, 2, 3, 0], np.int64)  # indexed by Verb value
_DRAWING = (Verb.LINE, Verb.QUAD, Verb.CUBIC)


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


def _normalise(verbs: np.ndarray, points: np.ndarray):
    """Drop a CLOSE that repeats a CLOSE, and start a new subpath (an explicit MOVE to the
    old subpath's start, as SVG says) where drawing continues after a CLOSE."""
    verbs = np.asarray(verbs, np.uint8)
    points = np.asarray(points, np.float64).reshape(-1, 2)
    if len(verbs) and verbs[0] != Verb.MOVE:
        raise ValueError("a path must start with MOVE")
    is_close = verbs == Verb.CLOSE
    double = np.zeros(len(verbs), bool)
    double[1:] = is_close[1:] & is_close[:-1]
    verbs = verbs[~double]
    follows_close = np.zeros(len(verbs), bool)
    follows_close[1:] = (verbs[:-1] == Verb.CLOSE) & np.isin(verbs[1:], _DRAWING)
    if follows_close.any():
        offsets = np.concatenate([[0], np.cumsum(_POINTS_PER_VERB[verbs])])
        last_move = np.maximum.accumulate(np.where(verbs == Verb.MOVE, np.arange(len(verbs)), 0))
        at = np.nonzero(follows_close)[0]
        points = np.insert(points, offsets[at], points[offsets[last_move[at]]], axis=0)
        verbs = np.insert(verbs, at, Verb.MOVE)
    return verbs, points


def _cubic_controls(verbs: np.ndarray, points: np.ndarray) -> np.ndarray:
    """(v, 4, 2) cubic control points for every verb that is not CLOSE."""
    offsets = np.concatenate([[0], np.cumsum(_POINTS_PER_VERB[verbs])])
    first = offsets[:-1]
    ctrl = np.empty((len(verbs), 4, 2), np.float64)
    start = points[np.maximum(first - 1, 0)]        # the current point before each verb
    end = points[np.maximum(offsets[1:] - 1, 0)]
    ctrl[:, 0] = start
    ctrl[:, 3] = end
    # LINE: controls at thirds, so the second differences vanish and one step is taken.
    ctrl[:, 1] = start + (end - start) / 3.0
    ctrl[:, 2] = start + (end - start) * (2.0 / 3.0)
    q = verbs == Verb.QUAD
    qc = points[first[q]]
    ctrl[q, 1] = start[q] + (qc - start[q]) * (2.0 / 3.0)   # exact degree elevation
    ctrl[q, 2] = end[q] + (qc - end[q]) * (2.0 / 3.0)
    c = verbs == Verb.CUBIC
    ctrl[c, 1] = points[first[c]]
    ctrl[c, 2] = points[first[c] + 1]
    m = verbs == Verb.MOVE
    ctrl[m] = points[first[m]][:, None, :]
    return ctrl


def segment_steps(ctrl: np.ndarray, tolerance: float) -> np.ndarray:
    """Wang's formula for (v, 4, 2) cubics: equal parameter steps keeping within tolerance."""
    d1 = ctrl[:, 0] - 2.0 * ctrl[:, 1] + ctrl[:, 2]
    d2 = ctrl[:, 1] - 2.0 * ctrl[:, 2] + ctrl[:, 3]
    m = np.sqrt(np.maximum(np.einsum("ij,ij->i", d1, d1), np.einsum("ij,ij->i", d2, d2)))
    with np.errstate(invalid="ignore", over="ignore"):
        n = np.ceil(np.sqrt(0.75 * m / tolerance))   # 3/4 = d(d-1)/8 for degree d = 3
    return np.clip(np.nan_to_num(n, nan=1.0), 1, MAX_SEGMENT_STEPS).astype(np.int64)


def flatten_path(path: PathData, tolerance: float) -> Contours:
    """Flatten every subpath of `path` into a polyline within `tolerance` of the curves."""
    if not tolerance > 0:
        raise ValueError(f"tolerance must be positive, got {tolerance}")
    verbs, points = _normalise(path.verbs, path.points)
    contour_of_verb = np.cumsum(verbs == Verb.MOVE) - 1
    k = int(contour_of_verb[-1]) + 1 if len(verbs) else 0
    closed = np.zeros(k, bool)
    closed[contour_of_verb[verbs == Verb.CLOSE]] = True
    live = verbs != Verb.CLOSE
    ctrl = _cubic_controls(verbs, points)[live]
    steps = segment_steps(ctrl, tolerance)
    # One output point per step: step j of n sits at t = j/n, j = 1..n, so t = 1 is exact and
    # lands on the segment's end point; a MOVE is one step onto its own point.
    owner = np.repeat(np.arange(len(ctrl)), steps)
    first_slot = np.cumsum(steps) - steps
    t = ((np.arange(len(owner)) - first_slot[owner] + 1) / steps[owner])[:, None]
    mt = 1.0 - t
    c = ctrl[owner]
    out = (mt * mt * mt) * c[:, 0] + (3.0 * mt * mt * t) * c[:, 1] \
        + (3.0 * mt * t * t) * c[:, 2] + (t * t * t) * c[:, 3]
    return _drop_duplicates(out, contour_of_verb[live][owner], closed)
