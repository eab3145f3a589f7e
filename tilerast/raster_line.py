"""Hairlines: strokes thinner than a pixel, as per-pixel coverage in a tile's stencil.

Input: a setup segment (x0, y0, x1, y1) in fixed point (1/FIXED_ONE px, clipped to the
screen), whether the draw is aliased, and the tile rectangle. Output: coverage added to
`Stencil.pix_a` for the tile's pixels the line touches, their rows marked for the cover loop.

An anti-aliased hairline is a line one pixel thick, box-filtered (Wu's algorithm, as Skia's
and resvg's anti-aliased hairlines are): along the major axis, pixel column i gets the
length h <= 1 of the segment inside it, and the line's height v at the column's centre splits
h between the two rows whose centres bracket v: row j = floor(v - 1/2) gets h (1 - f) and row
j + 1 gets h f, with f = v - 1/2 - j. The coverage per pixel of major-axis run is exactly 1,
so the stroke's width, carried as the draw's alpha, keeps the ink of a thin stroke. Being a
pixel-level filter it is the same at every sample rate: the cover blends the coverage over
all N*N samples of the pixel.

An aliased hairline is the assignment's Bresenham line: each column whose centre lies in the
half-open [u0, u1) gets the one row nearest the line at that centre, coverage 1 (Bresenham's
midpoint choice, in closed form). Half-open ends draw a polyline's joints once.

Every column is computed from the segment's endpoints alone (exact integers and one float64
division), so a tile computes the values any other tiling would: the result cannot depend
on the tile size. A pixel gets at most one contribution per segment, added in float32 in the
draw's segment order; the cover clamps the sum to 1.
"""
from __future__ import annotations

import numpy as np

from .jit import njit, njit_inline
from .limits import FIXED_ONE
from .raster_tri import extend_region, touch_row

F = FIXED_ONE
HALF = FIXED_ONE // 2


@njit_inline
def _add(st, u, v, a, swap, ox, oy, tw, th, pitch):
    """Coverage a for the pixel at major u, minor v (screen pixels); True if it is in the tile."""
    x, y = (v, u) if swap else (u, v)
    lx = x - ox
    ly = y - oy
    if a <= 0.0 or lx < 0 or lx >= tw or ly < 0 or ly >= th:
        return False
    st.pix_a[ly * pitch + lx] += np.float32(a)
    touch_row(st, ly, lx, lx + 1)
    return True


@njit_inline
def _span(u0, v0, u1, v1, swap, aliased, ox, oy, tw, th, pitch, st):
    """The columns of a segment along its major axis u (|du| >= |dv|), left to right."""
    if u1 < u0:
        u0, v0, u1, v1 = u1, v1, u0, v0
    du = u1 - u0
    dv = v1 - v0
    lo = oy if swap else ox
    hi = lo + (th if swap else tw)
    hit = False
    if aliased:   # the columns whose centre lies in [u0, u1)
        i0 = (u0 - HALF + F - 1) // F
        i1 = (u1 - HALF + F - 1) // F
    else:         # the columns the segment overlaps
        i0 = u0 // F
        i1 = (u1 + F - 1) // F
    for i in range(max(i0, lo), min(i1, hi)):
        # twice du times the minor coordinate at the column centre, in fixed point: exact
        c2 = 2 * v0 * du + dv * (2 * i * F + F - 2 * u0)
        if aliased:
            hit |= _add(st, i, c2 // (2 * du * F), 1.0, swap, ox, oy, tw, th, pitch)
            continue
        h = (min(u1, (i + 1) * F) - max(u0, i * F)) / F
        t = (c2 - F * du) / (2.0 * du * F)   # v - 1/2 in pixels
        j = int(np.floor(t))
        f = t - j
        hit |= _add(st, i, j, h * (1.0 - f), swap, ox, oy, tw, th, pitch)
        hit |= _add(st, i, j + 1, h * f, swap, ox, oy, tw, th, pitch)
    return hit


@njit
def raster_segment(seg, aliased, ox, oy, tw, th, pitch, st):
    x0 = seg[0]
    y0 = seg[1]
    x1 = seg[2]
    y1 = seg[3]
    if abs(x1 - x0) >= abs(y1 - y0):
        hit = _span(x0, y0, x1, y1, False, aliased, ox, oy, tw, th, pitch, st)
    else:
        hit = _span(y0, x0, y1, x1, True, aliased, ox, oy, tw, th, pitch, st)
    if hit:
        # the segment's pixel box grown by the row the filter reaches across, in the tile
        bx0 = max(min(x0, x1) // F - 1, ox) - ox
        by0 = max(min(y0, y1) // F - 1, oy) - oy
        bx1 = min(max(x0, x1) // F + 2, ox + tw) - ox
        by1 = min(max(y0, y1) // F + 2, oy + th) - oy
        extend_region(st.meta, bx0, by0, bx1, by1)
