"""Fill tessellation: `Contours` in, a signed triangle fan out (stencil-then-cover input).

Input: `fill_triangles(contours)` takes the polylines from `frontend.curves.flatten_path`
(user space, float64). Every contour is closed for filling, whether or not it ended with
CLOSE; contours of fewer than 3 points enclose nothing and are skipped.

Output: `(points, tris)`: points (n, 2) float64 (the contour points themselves, not copied)
and tris (m, 3) int32 indices into points. The triangles are NOT a partition of the filled
area: they overlap, and each one carries a sign, the sign of its orientation
(cross(b - a, c - a) > 0 is +1). The backend adds that sign to every sample a triangle
covers and applies the fill rule (nonzero / evenodd) to the sum.

Why a fan works: for a closed polygon p0 p1 ... p(n-1), the triangles (p0, pi, pi+1) for
i = 1..n-2 have edges p_i p_i+1 (the polygon's own edges) and the diagonals p0 p_i, each
diagonal used once in each direction by neighbouring triangles. A ray from any point not on
an edge crosses the diagonals' contributions in cancelling pairs, so the sum over triangles
of sign * inside is the polygon's winding number at that point; over several contours the
sums add, as winding numbers do. That holds for any polygon: concave, self-intersecting,
touching, nested, in either direction. Cost: O(n) triangles, built with array arithmetic.
"""
from __future__ import annotations

import numpy as np

from frontend.curves import Contours


def fan_orientation(points: np.ndarray, tris: np.ndarray) -> np.ndarray:
    """Twice the signed area of each triangle: > 0 counter-clockwise in y-up axes."""
    a, b, c = points[tris[:, 0]], points[tris[:, 1]], points[tris[:, 2]]
    ab, ac = b - a, c - a
    return ab[:, 0] * ac[:, 1] - ab[:, 1] * ac[:, 0]


def fill_triangles(contours: Contours) -> tuple[np.ndarray, np.ndarray]:
    """Signed fan per contour, pivoting on its first point; zero-area triangles dropped."""
    points = contours.points
    starts = np.asarray(contours.starts, np.int64)
    if len(points) >= np.iinfo(np.int32).max:
        raise ValueError("too many points for int32 triangle indices")
    counts = np.diff(starts)
    fans = np.maximum(counts - 2, 0)          # a contour of n points gives n - 2 triangles
    total = int(fans.sum())
    if total == 0:
        return points, np.zeros((0, 3), np.int32)
    contour = np.repeat(np.arange(len(counts)), fans)
    # Triangle j of contour c is (start, start + 1 + j, start + 2 + j).
    j = np.arange(total) - np.repeat(np.cumsum(fans) - fans, fans)
    pivot = starts[:-1][contour]
    tris = np.empty((total, 3), np.int32)
    tris[:, 0] = pivot
    tris[:, 1] = pivot + 1 + j
    tris[:, 2] = pivot + 2 + j
    # A zero-area triangle covers no sample (edge functions all zero on a line) and adds
    # nothing to the winding sum, so it is dead weight for the binner.
    tris = tris[fan_orientation(points, tris) != 0.0]
    return points, tris
