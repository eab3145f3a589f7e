"""One-triangle draws: rasterize and blend in one pass, without the stencil.

Input: a setup triangle that is the only entry of its draw in this tile (and covers the tile
only in part), a solid premultiplied colour, the tile rectangle, N and the layer to blend
into. Output: the layer's pixels and samples blended in place.

A draw made of a single triangle cannot overlap itself, so its coverage is just "inside the
triangle": there is nothing to count. The row spans are the same exact integer intervals
`raster_tri.raster_triangle` computes (`_span`), whole pixels are blended as a run of the
planar row and only the pixels at the ends of the spans are blended per sample, so the
result is bit for bit what stencil-then-cover gives, without writing, summing and clearing
the stencil over the triangle's box (b_tris10k: most of each box is outside its triangle).
"""
from __future__ import annotations

import numpy as np

from .blend import blend_pixel_full, blend_pixel_mask, blend_run, materialize
from .jit import njit
from .limits import FIXED_ONE
from .raster_tri import HALF, _span, triangle_edges


@njit
def _blend_edge_pixels(col, split, samp, nblk, l, prow, xa, xb, n, slo, shi, color, mask):
    """Pixels [xa, xb) of a row, each covered by the samples within the N row spans."""
    nn = n * n
    for x in range(xa, xb):
        cnt = 0
        for sy in range(n):
            g0 = max(slo[sy], x * n)
            g1 = min(shi[sy], x * n + n)
            for sx in range(n):
                cov = g0 <= x * n + sx < g1
                mask[sy * n + sx] = cov
                cnt += cov
        if cnt == nn:
            blend_pixel_full(col, split, samp, prow + x, nn, color)
        elif cnt:
            blend_pixel_mask(col, split, samp, nblk, l, prow + x, nn, color, mask)


@njit
def draw_triangle_direct(xy, bbox, aliased, n, ox, oy, tw, th, pitch, edges, ts, l, color,
                         mask):
    if not triangle_edges(xy, n, edges):
        return
    x0 = max(bbox[0], ox)
    y0 = max(bbox[1], oy)
    x1 = min(bbox[2], ox + tw)
    y1 = min(bbox[3], oy + th)
    if x0 >= x1 or y0 >= y1:
        return
    materialize(ts, l)
    col = ts.col[l]
    split = ts.split[l]
    samp = ts.samp[l]
    nblk = ts.nblk
    nn = n * n
    step = FIXED_ONE * n
    slo = np.empty(n, np.int64)
    shi = np.empty(n, np.int64)
    for y in range(y0, y1):
        prow = (y - oy) * pitch - ox
        if aliased:  # the pixel centre decides for all N*N samples
            lo, hi = _span(edges, step, HALF * n, y * step + HALF * n, x0, x1)
            if lo < hi:
                blend_run(col, split, samp, prow + lo, prow + hi, nn, color)
            continue
        # the same span loop as raster_tri.raster_triangle, written out here on purpose:
        # as a shared helper it cost 10-15 % of b_tris10k's raster (measured)
        f0 = x0
        f1 = x1
        a0 = x1
        a1 = x0
        for sy in range(n):
            lo, hi = _span(edges, FIXED_ONE, HALF, y * step + FIXED_ONE * sy + HALF,
                           x0 * n, x1 * n)
            slo[sy] = lo
            shi[sy] = hi
            if lo >= hi:
                f1 = f0
                continue
            f0 = max(f0, -((-lo) // n))
            f1 = min(f1, hi // n)
            a0 = min(a0, lo // n)
            a1 = max(a1, -((-hi) // n))
        if a0 >= a1:
            continue
        if f0 >= f1:
            f0 = a1
            f1 = a1
        _blend_edge_pixels(col, split, samp, nblk, l, prow, a0, f0, n, slo, shi, color, mask)
        blend_run(col, split, samp, prow + f0, prow + f1, nn, color)
        _blend_edge_pixels(col, split, samp, nblk, l, prow, f1, a1, n, slo, shi, color, mask)
