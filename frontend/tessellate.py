"""Fill tessellation: `Contours` in, signed fan-tree triangles or contour edges out.

`fill_edges(contours)` gives the directed edges of every contour of 3+ points, closed:
(m, 2) int32 pairs of point indices, the input of a PATH draw (tilerast.raster_path, sparse
scanlines). `fill_triangles` gives the same winding numbers as triangles, for the FILL draws
that stay triangles (single triangles, which blend directly, and clipped fills).

Input: `fill_triangles(contours)` takes the polylines from `frontend.curves.flatten_path`
(user space, float64). Every contour is closed for filling, whether or not it ended with
CLOSE; contours of fewer than 3 points enclose nothing and are skipped.

Output: `(points, tris)`: points (n, 2) float64 (the contour points themselves, not copied)
and tris (m, 3) int32 indices into points. The triangles are NOT a partition of the filled
area: they overlap, and each one carries a sign, the sign of its orientation
(cross(b - a, c - a) > 0 is +1). The backend adds that sign to every sample a triangle
covers and applies the fill rule (nonzero / evenodd) to the sum.

Why it works: a closed polygon p_a ... p_b (closed by the chord p_b p_a) is the triangle
(p_a, p_m, p_b), m = (a + b) // 2, plus the two closed chains p_a..p_m and p_m..p_b: the
chords p_m p_a and p_b p_m of the halves run against the triangle's edges p_a p_m and p_m p_b,
so the signed edge sums (and with them the winding numbers at every point off the edges)
add up. Recursing until a chain has two points leaves n - 2 triangles for n points, for any
polygon: concave, self-intersecting, touching, nested, in either direction; over several
contours the sums add, as winding numbers do.

Why a fan tree rather than the plain fan (p_0, p_i, p_i+1): both give n - 2 triangles and the
same sums, but every triangle of the plain fan reaches back to p_0 across the whole shape,
so each sample is covered (and each tile binned) by many cancelling triangles. Splitting at
the middle keeps triangles local: on a 5,000-point circle the triangles' bounding boxes add
up to 2.8 times the circle's box instead of 800 times, on a 200,000-point comb the
triangles' total area is 2.7x the polygon's instead of 330x. Each level of the recursion is
one pass over all chains of all contours, so ~log2(n) passes in all, in one numba kernel
(per-call numpy overhead dominated the many small paths of real drawings).
"""
from __future__ import annotations

import numpy as np

from frontend.curves import Contours
from tilerast.jit import njit


@njit
def _fan_tree(points, starts):
    """The fan-tree triangles of every contour of 3+ points, level by level (one level's
    chains in contour order, left halves before right halves); zero-area ones dropped."""
    k = len(starts) - 1
    lo = np.empty(k, np.int64)
    hi = np.empty(k, np.int64)
    cnt = 0
    total = 0
    for i in range(k):
        c = starts[i + 1] - starts[i]
        if c >= 3:                      # fewer points enclose nothing
            lo[cnt] = starts[i]
            hi[cnt] = starts[i] + c - 1
            cnt += 1
            total += c - 2
    tris = np.empty((total, 3), np.int32)
    t = 0
    while cnt:
        nlo = np.empty(2 * cnt, np.int64)
        nhi = np.empty(2 * cnt, np.int64)
        m = 0
        for side in range(2):
            for i in range(cnt):
                mid = (lo[i] + hi[i]) // 2
                if side == 0:
                    a, b, c = points[lo[i]], points[mid], points[hi[i]]
                    # A zero-area triangle covers no sample (edge functions all zero on a
                    # line) and adds nothing to the winding sum: dead weight for the binner.
                    if (b[0] - a[0]) * (c[1] - a[1]) - (b[1] - a[1]) * (c[0] - a[0]) != 0.0:
                        tris[t, 0] = lo[i]
                        tris[t, 1] = mid
                        tris[t, 2] = hi[i]
                        t += 1
                    if mid - lo[i] >= 2:    # chains of 3+ points split again
                        nlo[m] = lo[i]
                        nhi[m] = mid
                        m += 1
                elif hi[i] - mid >= 2:
                    nlo[m] = mid
                    nhi[m] = hi[i]
                    m += 1
        lo, hi, cnt = nlo, nhi, m
    return tris[:t].copy()


@njit
def ring_edges(starts):
    """The edges of every contour of 3+ points (contour i is points starts[i]:starts[i+1]):
    p_j -> p_j+1, the last back to the first; (m, 2) int32."""
    edges = np.empty((ring_edge_count(starts), 2), np.int32)
    ring_edges_into(starts, edges)
    return edges


@njit
def ring_edge_count(starts):
    total = 0
    for i in range(len(starts) - 1):
        if starts[i + 1] - starts[i] >= 3:
            total += starts[i + 1] - starts[i]
    return total


@njit
def ring_edges_into(starts, edges):
    """ring_edges into `edges` (ring_edge_count rows)."""
    m = 0
    for i in range(len(starts) - 1):
        s, e = starts[i], starts[i + 1]
        if e - s < 3:
            continue
        for j in range(s, e):
            edges[m, 0] = j
            edges[m, 1] = j + 1 if j + 1 < e else s
            m += 1


def fill_edges(contours: Contours) -> np.ndarray:
    """(m, 2) int32: each contour of 3+ points as its edges p_i -> p_i+1, the last back to
    its first point."""
    return ring_edges(np.asarray(contours.starts, np.int64))


def fill_triangles(contours: Contours) -> tuple[np.ndarray, np.ndarray]:
    """Signed fan tree per contour (see the module docstring); zero-area triangles dropped."""
    points = np.ascontiguousarray(contours.points, np.float64)
    if len(points) >= np.iinfo(np.int32).max:
        raise ValueError("too many points for int32 triangle indices")
    return contours.points, _fan_tree(points, np.asarray(contours.starts, np.int64))
