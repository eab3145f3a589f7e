"""Setup's kernels for PATH edges and hairline segments: both on screen in one pass each.

Input: world or canvas points, the edges' or segments' point indices and draw ids, the
screen (width x height canvas pixels from the whole pixel (ox, oy) on). Output:
`edge_pass` the PATH edges kept, snapped, cut at the guard box, with their draws' boxes
grown; `segment_pass` the HAIRLINE segments clipped to the screen and snapped, with their
pixel boxes (tilerast.setup and tilerast.path_stream call them; see setup's SetupScene
contract).
"""
from __future__ import annotations

import numpy as np

from .bin_path import grow
from .jit import njit, njit_inline
from .limits import FIXED_ONE, GUARD_PX


@njit_inline
def _put_edge(out, out_draw, m, x0, y0, x1, y1, d, ox, oy):
    """Snap and append one edge (canvas pixels, snapped relative to (ox, oy)) unless it
    snaps to a point."""
    out[m, 0] = np.int64(np.rint(x0 * FIXED_ONE)) - ox * FIXED_ONE
    out[m, 1] = np.int64(np.rint(y0 * FIXED_ONE)) - oy * FIXED_ONE
    out[m, 2] = np.int64(np.rint(x1 * FIXED_ONE)) - ox * FIXED_ONE
    out[m, 3] = np.int64(np.rint(y1 * FIXED_ONE)) - oy * FIXED_ONE
    if out[m, 0] == out[m, 2] and out[m, 1] == out[m, 3]:
        return m
    out_draw[m] = d
    return m + 1


@njit
def edge_pass(pts, ma, mb, mc, md, me, mf, edges, draw, ox, oy, width, height, draw_bbox, out,
              out_draw):
    """PATH edges on screen (see SetupScene), from the world points `pts` and the world ->
    canvas affine (ma .. mf, applied here as Affine.apply does, the same arithmetic), the
    screen being width x height canvas pixels from the whole pixel (ox, oy) on, its fixed
    point the canvas's moved by (ox, oy) (tilerast.viewport.Viewport.snap_frame): those
    wholly above, below or right of the screen dropped, the rest snapped; an edge reaching
    beyond the guard box is cut where it crosses its sides first, the part above, below or
    right of it dropped and the part left of it moved onto its left side. A cut point is
    computed once and ends both pieces, so consecutive pieces stay joined. Grows
    draw_bbox[d] by the pixel box of every kept edge, to the screen's right side for a draw
    with a piece dropped right of the screen (its area may reach that side although no kept
    edge does). Writes into `out` / `out_draw` (grown here when cut edges need more rows).
    Returns (edge_fx, draw, dropped, cut)."""
    n = edges.shape[0]
    g = GUARD_PX - 1.0
    xl = ox - g   # the guard box around the origin, in canvas pixels (whole numbers: exact)
    xr = ox + g
    yt = oy - g
    yb = oy + g
    px = np.empty(4)
    py = np.empty(4)
    m = 0
    dropped = 0
    cut = 0
    right = np.zeros(draw_bbox.shape[0], np.bool_)
    for e in range(n):
        if m + 3 > out.shape[0]:   # (checked here, not in a call per edge: refcounts)
            out = grow(out, m + 3)
            out_draw = grow(out_draw, m + 3)
        wx = pts[edges[e, 0], 0]
        wy = pts[edges[e, 0], 1]
        x0 = ma * wx + mc * wy + me
        y0 = mb * wx + md * wy + mf
        wx = pts[edges[e, 1], 0]
        wy = pts[edges[e, 1], 1]
        x1 = ma * wx + mc * wy + me
        y1 = mb * wx + md * wy + mf
        if not (np.isfinite(x0) and np.isfinite(y0) and np.isfinite(x1) and np.isfinite(y1)):
            dropped += 1
            continue
        if min(y0, y1) >= oy + height or max(y0, y1) <= oy:
            continue   # no sample row crossed, no vertex beside a tile
        if min(x0, x1) >= ox + width:
            right[draw[e]] = True   # no row crossed left of a sample, no vertex left of a tile
            continue
        if max(max(abs(x0 - ox), abs(x1 - ox)), max(abs(y0 - oy), abs(y1 - oy))) < g:
            # _put_edge written out: a call per edge taking arrays costs reference counts
            out[m, 0] = np.int64(np.rint(x0 * FIXED_ONE)) - ox * FIXED_ONE
            out[m, 1] = np.int64(np.rint(y0 * FIXED_ONE)) - oy * FIXED_ONE
            out[m, 2] = np.int64(np.rint(x1 * FIXED_ONE)) - ox * FIXED_ONE
            out[m, 3] = np.int64(np.rint(y1 * FIXED_ONE)) - oy * FIXED_ONE
            if out[m, 0] != out[m, 2] or out[m, 1] != out[m, 3]:
                out_draw[m] = draw[e]
                m += 1
            continue
        cut += 1
        # the part inside yt <= y <= yb (Liang-Barsky in y), cut points exactly on the lines;
        # a horizontal edge here lies on screen rows, so inside
        dy = y1 - y0
        ta = max(0.0, ((yt if dy > 0 else yb) - y0) / dy) if dy != 0.0 else 0.0
        tb = min(1.0, ((yb if dy > 0 else yt) - y0) / dy) if dy != 0.0 else 1.0
        if ta > 0.0 or tb < 1.0:
            cx0 = x0 + ta * (x1 - x0)
            cx1 = x0 + tb * (x1 - x0)
            cy0 = (yt if dy > 0 else yb) if ta > 0.0 else y0
            cy1 = (yb if dy > 0 else yt) if tb < 1.0 else y1
            x0, y0, x1, y1 = cx0, cy0, cx1, cy1
        # cut at the box's left and right sides; left pieces move onto x = xl
        k = 1
        px[0] = x0
        py[0] = y0
        ts = (xl, xr) if x1 >= x0 else (xr, xl)
        for lim in ts:
            if (x0 < lim) != (x1 < lim):
                t = (lim - x0) / (x1 - x0)
                px[k] = lim
                py[k] = y0 + t * (y1 - y0)
                k += 1
        px[k] = x1
        py[k] = y1
        for i in range(k):
            ax = px[i]
            bx = px[i + 1]
            if max(ax, bx) > xr or (ax == xr and bx == xr):
                right[draw[e]] = True
                continue
            if min(ax, bx) < xl or (ax == xl and bx == xl):
                ax = xl
                bx = xl
            m = _put_edge(out, out_draw, m, ax, py[i], bx, py[i + 1], draw[e], ox, oy)
    kept = np.zeros(draw_bbox.shape[0], np.bool_)
    for e in range(m):
        d = out_draw[e]
        kept[d] = True
        bx0 = min(max(min(out[e, 0], out[e, 2]) // FIXED_ONE, 0), width)
        by0 = min(max(min(out[e, 1], out[e, 3]) // FIXED_ONE, 0), height)
        bx1 = min(max(max(out[e, 0], out[e, 2]) // FIXED_ONE + 1, 0), width)
        by1 = min(max(max(out[e, 1], out[e, 3]) // FIXED_ONE + 1, 0), height)
        draw_bbox[d, 0] = min(draw_bbox[d, 0], bx0)
        draw_bbox[d, 1] = min(draw_bbox[d, 1], by0)
        draw_bbox[d, 2] = max(draw_bbox[d, 2], bx1)
        draw_bbox[d, 3] = max(draw_bbox[d, 3], by1)
    for d in range(draw_bbox.shape[0]):
        if kept[d] and right[d]:
            draw_bbox[d, 2] = width
    return out[:m], out_draw[:m], dropped, cut


_INT64_MIN = np.int64(-2**63)


@njit
def _snap(v):
    """v * FIXED_ONE rounded half to even, as int64; a value out of its range (NaN, a
    clipped coordinate of an overflowed segment) as INT64_MIN, what numpy's cast gives
    on x86 (the twin casts with numpy)."""
    f = np.rint(v * FIXED_ONE)
    if not -9223372036854775808.0 <= f < 9223372036854775808.0:   # [-2**63, 2**63)
        return _INT64_MIN
    return np.int64(f)


@njit
def segment_pass(pts, segs, draw, ox, oy, width, height):
    """HAIRLINE segments on screen, in one pass (the screen: width x height canvas pixels
    from the whole pixel (ox, oy) on): the non-finite dropped (counted), each clipped to the
    screen (Liang-Barsky), snapped relative to (ox, oy), those that snap to a point
    dropped. Returns (seg_fx (S, 4) int64, seg_draw (S,) int32, seg_bbox (S, 4) int32,
    dropped): the pixel boxes grown by a pixel (a hairline's filter reaches the row beyond
    its centre), clipped to the screen. tests/naive.py's screen_segments is its twin."""
    n = segs.shape[0]
    out = np.empty((n, 4), np.int64)
    out_draw = np.empty(n, np.int32)
    box = np.empty((n, 4), np.int32)
    q = np.empty(4)
    r = np.empty(4)
    m = 0
    dropped = 0
    for i in range(n):
        x0 = pts[segs[i, 0], 0]
        y0 = pts[segs[i, 0], 1]
        x1 = pts[segs[i, 1], 0]
        y1 = pts[segs[i, 1], 1]
        if not (np.isfinite(x0) and np.isfinite(y0) and np.isfinite(x1) and np.isfinite(y1)):
            dropped += 1
            continue
        dx = x1 - x0
        dy = y1 - y0
        q[0], r[0] = -dx, x0 - ox
        q[1], r[1] = dx, (ox + width) - x0
        q[2], r[2] = -dy, y0 - oy
        q[3], r[3] = dy, (oy + height) - y0
        t0 = 0.0
        t1 = 1.0
        keep = True
        for k in range(4):
            if q[k] == 0:
                if r[k] < 0:
                    keep = False
                continue
            t = r[k] / q[k]
            if q[k] < 0:
                t0 = np.maximum(t0, t)
            else:
                t1 = np.minimum(t1, t)
        if not (keep and t0 <= t1):
            continue
        a = _snap(x0 + t0 * dx) - ox * FIXED_ONE
        b = _snap(y0 + t0 * dy) - oy * FIXED_ONE
        c = _snap(x0 + t1 * dx) - ox * FIXED_ONE
        d = _snap(y0 + t1 * dy) - oy * FIXED_ONE
        if a == c and b == d:
            continue
        out[m, 0] = a
        out[m, 1] = b
        out[m, 2] = c
        out[m, 3] = d
        out_draw[m] = draw[i]
        box[m, 0] = min(max(min(a, c) // FIXED_ONE - 1, 0), width)
        box[m, 1] = min(max(min(b, d) // FIXED_ONE - 1, 0), height)
        box[m, 2] = min(max(max(a, c) // FIXED_ONE + 2, 0), width)
        box[m, 3] = min(max(max(b, d) // FIXED_ONE + 2, 0), height)
        m += 1
    return out[:m], out_draw[:m], box[:m], dropped
