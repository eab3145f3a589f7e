"""Setup's triangle kernels: triangles clipped to the guard box and put on screen.

Input: triangle vertices in canvas pixels (float64), their draw ids, the screen (width x
height canvas pixels from the whole pixel (ox, oy) on). Output: `clip_triangles` fans each
triangle clipped to the guard box around (ox, oy); `triangle_pass` gives the triangles kept
(finite, on screen, not degenerate), snapped to 1/FIXED_ONE px, with their pixel boxes,
orientation and draw ids, and those reaching beyond the guard box for clip_triangles
(tilerast.setup calls both; see its SetupScene contract).
"""
from __future__ import annotations

import numpy as np

from .jit import njit, njit_inline
from .limits import FIXED_ONE, GUARD_PX


@njit_inline
def _clip_triangle(xs, ys, cx, cy, bound, out_x, out_y):
    """Sutherland-Hodgman clip of one triangle to the box [cx - bound, cx + bound] x
    [cy - bound, cy + bound] (cx, cy, bound: whole numbers, so the box's sides are exact).

    An edge is always intersected with its endpoints in a canonical order, so two triangles
    that share an edge get bit-identical clip points and stay watertight."""
    px = np.empty(9)
    py = np.empty(9)
    n = 3
    for i in range(3):
        px[i] = xs[i]
        py[i] = ys[i]
    qx = np.empty(9)
    qy = np.empty(9)
    for plane in range(4):
        axis = plane >> 1
        sgn = 1.0 if (plane & 1) == 0 else -1.0
        centre = cx if axis == 0 else cy
        m = 0
        for i in range(n):
            j = (i + 1) % n
            ci = ((px[i] if axis == 0 else py[i]) - centre) * sgn
            cj = ((px[j] if axis == 0 else py[j]) - centre) * sgn
            in_i = ci <= bound
            in_j = cj <= bound
            if in_i:
                qx[m] = px[i]
                qy[m] = py[i]
                m += 1
            if in_i != in_j:
                # canonical order: lexicographically smaller endpoint first
                ax, ay, bx, by = px[i], py[i], px[j], py[j]
                if (bx < ax) or (bx == ax and by < ay):
                    ax, ay, bx, by = bx, by, ax, ay
                ca = ((ax if axis == 0 else ay) - centre) * sgn
                cb = ((bx if axis == 0 else by) - centre) * sgn
                t = (bound - ca) / (cb - ca)
                if axis == 0:
                    qx[m] = centre + bound * sgn
                    qy[m] = ay + t * (by - ay)
                else:
                    qx[m] = ax + t * (bx - ax)
                    qy[m] = centre + bound * sgn
                m += 1
        n = m
        for i in range(n):
            px[i] = qx[i]
            py[i] = qy[i]
        if n == 0:
            break
    for i in range(n):
        out_x[i] = px[i]
        out_y[i] = py[i]
    return n


@njit
def clip_triangles(coords, draw, ox, oy, bound):
    """Clip each (x0,y0,x1,y1,x2,y2) row to the guard box around (ox, oy) and fan the
    result."""
    nt = coords.shape[0]
    out = np.empty((nt * 5, 6))
    out_draw = np.empty(nt * 5, np.int32)
    xs = np.empty(3)
    ys = np.empty(3)
    cx = np.empty(9)
    cy = np.empty(9)
    m = 0
    for t in range(nt):
        for k in range(3):
            xs[k] = coords[t, 2 * k]
            ys[k] = coords[t, 2 * k + 1]
        n = _clip_triangle(xs, ys, float(ox), float(oy), bound, cx, cy)
        for k in range(1, n - 1):
            out[m, 0] = cx[0]
            out[m, 1] = cy[0]
            out[m, 2] = cx[k]
            out[m, 3] = cy[k]
            out[m, 4] = cx[k + 1]
            out[m, 5] = cy[k + 1]
            out_draw[m] = draw[t]
            m += 1
    return out[:m], out_draw[:m]


@njit
def triangle_pass(pts, tris, draw, ox, oy, width, height):
    """One pass over triangles given as (pts, tris), in canvas pixels: drop non-finite,
    off-screen (the screen: width x height from the whole pixel (ox, oy) on), degenerate and
    empty-box ones; list those beyond the guard box around (ox, oy) for clipping; snap the
    rest, relative to (ox, oy). Every caller passes tris as int32 (as a CommandList holds
    them): one compiled specialization.

    Returns (xy, bbox, positive, draw, far, dropped): snapped vertices (1/FIXED_ONE px),
    pixel boxes [x0, y0, x1, y1) clipped to the screen, area > 0, the kept triangles' draws,
    the indices of the far triangles, and the count of non-finite ones."""
    n = tris.shape[0]
    xy = np.empty((n, 6), np.int64)
    bbox = np.empty((n, 4), np.int32)
    positive = np.empty(n, np.bool_)
    out_draw = np.empty(n, np.int32)
    far = np.empty(n, np.int64)
    c = np.empty(6)
    m = 0
    nfar = 0
    dropped = 0
    for t in range(n):
        ok = True
        for k in range(3):
            c[2 * k] = pts[tris[t, k], 0]
            c[2 * k + 1] = pts[tris[t, k], 1]
        for k in range(6):
            if not np.isfinite(c[k]):
                ok = False
        if not ok:
            dropped += 1
            continue
        x0 = min(c[0], min(c[2], c[4]))
        x1 = max(c[0], max(c[2], c[4]))
        y0 = min(c[1], min(c[3], c[5]))
        y1 = max(c[1], max(c[3], c[5]))
        if x1 < ox or y1 < oy or x0 > ox + width or y0 > oy + height:
            continue
        if max(ox - x0, x1 - ox) >= GUARD_PX or max(oy - y0, y1 - oy) >= GUARD_PX:
            far[nfar] = t
            nfar += 1
            continue
        for k in range(6):   # snapped in the canvas, then moved by whole pixels
            xy[m, k] = np.int64(np.rint(c[k] * FIXED_ONE)) - (oy if k & 1 else ox) * FIXED_ONE
        area = ((xy[m, 2] - xy[m, 0]) * (xy[m, 5] - xy[m, 1])
                - (xy[m, 4] - xy[m, 0]) * (xy[m, 3] - xy[m, 1]))
        if area == 0:
            continue
        bx0 = max(min(xy[m, 0], min(xy[m, 2], xy[m, 4])) // FIXED_ONE, 0)
        by0 = max(min(xy[m, 1], min(xy[m, 3], xy[m, 5])) // FIXED_ONE, 0)
        bx1 = min(max(xy[m, 0], max(xy[m, 2], xy[m, 4])) // FIXED_ONE + 1, width)
        by1 = min(max(xy[m, 1], max(xy[m, 3], xy[m, 5])) // FIXED_ONE + 1, height)
        if bx0 >= bx1 or by0 >= by1:
            continue
        bbox[m, 0] = bx0
        bbox[m, 1] = by0
        bbox[m, 2] = bx1
        bbox[m, 3] = by1
        positive[m] = area > 0
        out_draw[m] = draw[t]
        m += 1
    return xy[:m], bbox[:m], positive[:m], out_draw[:m], far[:nfar], dropped
