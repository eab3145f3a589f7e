"""UNION fills (clipped strokes) as PATH edges: snapped triangles in, directed edges out.

Input: setup's snapped triangles (`tri_xy` (T, 6) int64, their orientation `positive`, their
draw, sorted by draw) and which draws are UNION fills. Output: `(edge_fx, edge_draw, keep)`:
the edges of those draws' triangles, each triangle turned so that it adds +1 inside; and
the mask of the triangles that stay triangles.

Why it is the same picture: a UNION draw covers a sample when any of its triangles does.
The winding number of the triangles' edges at a sample is the number of triangles covering
it (each adds exactly +1, whatever its orientation was, as the triangle path counts it), so
nonzero over the edges is that union, sample for sample (raster_path's crossing rule is the
triangle path's top-left rule).

Why it is cheaper: the stroker writes each piece of a stroke as a fan, so consecutive
triangles share an edge, run once each way. Such a pair cancels exactly (the same crossings
with opposite signs) and is dropped here: a segment's rectangle is 4 edges, not 2 triangles,
a round join's fan is its outline. The tile then walks each draw's edges once, instead of
spanning every triangle into the stencil and covering it.
"""
from __future__ import annotations

import numpy as np

from .jit import njit


@njit
def _oriented(xy, positive, out):
    """The triangle's three directed edges (x0, y0, x1, y1), turned so it adds +1."""
    ax, ay = xy[0], xy[1]
    if positive:
        bx, by, cx, cy = xy[2], xy[3], xy[4], xy[5]
    else:
        bx, by, cx, cy = xy[4], xy[5], xy[2], xy[3]
    out[0, 0], out[0, 1], out[0, 2], out[0, 3] = ax, ay, bx, by
    out[1, 0], out[1, 1], out[1, 2], out[1, 3] = bx, by, cx, cy
    out[2, 0], out[2, 1], out[2, 2], out[2, 3] = cx, cy, ax, ay


@njit
def _walk(tri_xy, positive, tri_draw, union_draw, out, out_draw, write):
    """One pass over the union triangles: each one's edges, less those that cancel against
    the previous triangle's; written to out when `write`. Returns how many."""
    prev = np.empty((3, 4), np.int64)
    cur = np.empty((3, 4), np.int64)
    prev_alive = np.zeros(3, np.bool_)
    cur_alive = np.zeros(3, np.bool_)
    prev_d = -1
    m = 0
    for t in range(tri_xy.shape[0]):
        d = tri_draw[t]
        if not union_draw[d]:
            continue
        _oriented(tri_xy[t], positive[t], cur)
        for k in range(3):
            cur_alive[k] = True
            if prev_d != d:
                continue
            for q in range(3):
                if (prev_alive[q] and prev[q, 0] == cur[k, 2] and prev[q, 1] == cur[k, 3]
                        and prev[q, 2] == cur[k, 0] and prev[q, 3] == cur[k, 1]):
                    prev_alive[q] = False
                    cur_alive[k] = False
                    break
        m = _flush(prev, prev_alive, prev_d, out, out_draw, m, write)
        for k in range(3):
            for c in range(4):
                prev[k, c] = cur[k, c]
            prev_alive[k] = cur_alive[k]
        prev_d = d
    return _flush(prev, prev_alive, prev_d, out, out_draw, m, write)


@njit
def _flush(edges, alive, d, out, out_draw, m, write):
    if d < 0:
        return m
    for q in range(3):
        if alive[q]:
            if write:
                for c in range(4):
                    out[m, c] = edges[q, c]
                out_draw[m] = d
            m += 1
    return m


@njit
def union_edges(tri_xy, positive, tri_draw, union_draw):
    keep = np.empty(tri_xy.shape[0], np.bool_)
    for t in range(tri_xy.shape[0]):
        keep[t] = not union_draw[tri_draw[t]]
    none = np.empty((0, 4), np.int32)
    m = _walk(tri_xy, positive, tri_draw, union_draw, none, np.empty(0, np.int32), False)
    out = np.empty((m, 4), np.int32)
    out_draw = np.empty(m, np.int32)
    _walk(tri_xy, positive, tri_draw, union_draw, out, out_draw, True)
    return out, out_draw, keep


@njit
def merge_by_draw(a_fx, a_draw, b_fx, b_draw):
    """Two edge lists, each sorted by draw, as one (a's edges first within a draw)."""
    n = a_fx.shape[0] + b_fx.shape[0]
    fx = np.empty((n, 4), np.int32)
    draw = np.empty(n, np.int32)
    i = 0
    j = 0
    for k in range(n):
        if j >= b_fx.shape[0] or (i < a_fx.shape[0] and a_draw[i] <= b_draw[j]):
            for c in range(4):   # not fx[k] = a_fx[i]: see bin_path.copy_rows
                fx[k, c] = a_fx[i, c]
            draw[k] = a_draw[i]
            i += 1
        else:
            for c in range(4):
                fx[k, c] = b_fx[j, c]
            draw[k] = b_draw[j]
            j += 1
    return fx, draw
