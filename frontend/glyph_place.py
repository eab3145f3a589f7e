"""Placing cached glyphs: the kernel that turns glyph instances into a span's PATH edges.

Input: the glyph arena of frontend.glyph_cache (flattened glyphs in font units: points,
contour starts, each glyph's first contour and box), per instance its arena glyph and its
glyph-to-world affine, the instances' ranges per shape, and the keep box in world units.
Output: per shape its point count, and the placed points and edges in the layout
`CommandListBuilder.indexed_draws` takes for PATH draws (one edge per point, indices into
the shape's own points). The naive twin is tests/naive.py's `place_glyphs`.
"""
from __future__ import annotations

import numpy as np

from tilerast.jit import njit, njit_inline


@njit_inline
def _misses(box, t, keep):
    """Whether the box (x0, y0, x1, y1) placed by the affine t lies wholly beyond one side
    of keep (x0, y0, x1, y1): then its contours wind around no point of keep."""
    lo_x = lo_y = np.inf
    hi_x = hi_y = -np.inf
    for cx in (box[0], box[2]):
        for cy in (box[1], box[3]):
            x = t[0] * cx + t[2] * cy + t[4]
            y = t[1] * cx + t[3] * cy + t[5]
            lo_x, hi_x = min(lo_x, x), max(hi_x, x)
            lo_y, hi_y = min(lo_y, y), max(hi_y, y)
    return hi_x < keep[0] or hi_y < keep[1] or lo_x > keep[2] or lo_y > keep[3]


@njit
def place_glyphs(points, starts, first, box, glyph, xf, sstart, keep):
    """Shape s is instances sstart[s]:sstart[s+1]; instance i is arena glyph glyph[i]
    (contours first[g]:first[g+1] of points/starts, box[g]) placed by the affine xf[i].
    Instances whose placed box misses `keep` are left out. Returns per shape its point
    count, and all shapes' placed points and edges (p_j -> p_j+1, a contour's last back to
    its first; indices into the shape's own points), one edge per point, in shape order."""
    ns = len(sstart) - 1
    live = np.zeros(len(glyph), np.bool_)
    npts = np.zeros(ns, np.int64)
    total = 0
    for s in range(ns):
        for i in range(sstart[s], sstart[s + 1]):
            g = glyph[i]
            n = starts[first[g + 1]] - starts[first[g]]
            if n > 0 and not _misses(box[g], xf[i], keep):
                live[i] = True
                npts[s] += n
        total += npts[s]
    out = np.empty((total, 2), np.float64)
    edges = np.empty((total, 2), np.int32)
    q = 0
    for s in range(ns):
        base = q
        for i in range(sstart[s], sstart[s + 1]):
            if not live[i]:
                continue
            g = glyph[i]
            a, b, c, d, e, f = xf[i, 0], xf[i, 1], xf[i, 2], xf[i, 3], xf[i, 4], xf[i, 5]
            for k in range(first[g], first[g + 1]):
                start = q - base
                for j in range(starts[k], starts[k + 1]):
                    x = points[j, 0]
                    y = points[j, 1]
                    out[q, 0] = a * x + c * y + e
                    out[q, 1] = b * x + d * y + f
                    edges[q, 0] = q - base
                    edges[q, 1] = q - base + 1
                    q += 1
                edges[q - 1, 1] = start
    return npts, out, edges
