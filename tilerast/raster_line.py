"""Hairlines: Bresenham bands on the sample grid, into a tile's stencil.

Input: a setup segment as sample-grid cells (gx0, gy0) -> (gx1, gy1) (N cells per pixel,
already clipped to the screen), the tile rectangle and N. Output: +1 in the stencil for each
sample the line's band covers inside the tile.

A hairline is a band one pixel (N cells) thick across its major axis, centred on the cell
Bresenham visits, drawn with the stroke's width as alpha: a stroke thinner than a pixel keeps
its weight (w per pixel of major-axis run, as browsers' and resvg's hairlines do) instead of
vanishing between samples. At N = 1 it is the assignment's one-pixel Bresenham line.
The line is half-open (the end cell is not drawn, so polyline joints are drawn once) and
covers every octant. Along the major axis step k = 0 .. |d_major| - 1 visits
    minor(k) = minor0 + s_minor * floor((2 |d_minor| k + |d_major|) / (2 |d_major|)),
the closed form of Bresenham's error-accumulator loop (see tests/naive.py). The closed form
lets a tile start at its own first column instead of walking the line from its start, so the
result cannot depend on the tile size.
"""
from __future__ import annotations

from .jit import njit
from .raster_tri import add_sample, extend_region, touch_row


@njit
def _mark(st, gx, gy, n, ox, oy, pitch):
    px = gx // n
    py = gy // n
    p = (py - oy) * pitch + (px - ox)
    touch_row(st, py - oy, px - ox, px - ox + 1)
    if n == 1:
        st.pix_w[p] += 1
    else:
        add_sample(st, p, (gy - py * n) * n + (gx - px * n), n * n, 1)


@njit
def _k_range(start, sgn, length, lo, hi):
    """Steps k in [0, length) whose coordinate start + sgn*k lies in [lo, hi)."""
    if sgn > 0:
        k0 = max(0, lo - start)
        k1 = min(length, hi - start)
    else:
        k0 = max(0, start - hi + 1)
        k1 = min(length, start - lo + 1)
    return k0, k1


@njit
def raster_segment(cells, n, ox, oy, tw, th, pitch, st):
    gx0 = cells[0]
    gy0 = cells[1]
    dx = cells[2] - gx0
    dy = cells[3] - gy0
    sx = 1 if dx >= 0 else -1
    sy = 1 if dy >= 0 else -1
    adx = abs(dx)
    ady = abs(dy)
    lox = ox * n
    hix = (ox + tw) * n
    loy = oy * n
    hiy = (oy + th) * n
    hit = False
    b0 = -(n // 2)  # the band: N cells across the major axis, around the line's cell
    if adx >= ady:
        k0, k1 = _k_range(gx0, sx, adx, lox, hix)
        for k in range(k0, k1):
            gy = gy0 + sy * ((2 * ady * k + adx) // (2 * adx))
            for o in range(b0, b0 + n):
                if loy <= gy + o < hiy:
                    _mark(st, gx0 + sx * k, gy + o, n, ox, oy, pitch)
                    hit = True
    else:
        k0, k1 = _k_range(gy0, sy, ady, loy, hiy)
        for k in range(k0, k1):
            gx = gx0 + sx * ((2 * adx * k + ady) // (2 * ady))
            for o in range(b0, b0 + n):
                if lox <= gx + o < hix:
                    _mark(st, gx + o, gy0 + sy * k, n, ox, oy, pitch)
                    hit = True
    if hit:
        # the segment's pixel box grown by the band's pixel, clipped to the tile
        bx0 = max(min(cells[0], cells[2]) // n - 1, ox) - ox
        by0 = max(min(cells[1], cells[3]) // n - 1, oy) - oy
        bx1 = min(max(cells[0], cells[2]) // n + 2, ox + tw) - ox
        by1 = min(max(cells[1], cells[3]) // n + 2, oy + th) - oy
        extend_region(st.meta, bx0, by0, bx1, by1)
