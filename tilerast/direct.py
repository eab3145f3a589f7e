"""One-triangle draws: rasterize and blend in one pass, without the stencil.

Input: a setup triangle that is the only entry of its draw in this tile (and covers the tile
only in part), a solid premultiplied colour, the tile rectangle, N and the layer to blend
into. Output: the layer's pixels and samples blended in place.

A draw made of a single triangle cannot overlap itself, so its coverage is just "inside the
triangle": there is nothing to count. The row spans are the same exact integer intervals
`raster_tri.raster_triangle` computes (`span_start` / `span_next`: `triangle_span`'s
bounds, stepped down the sample rows), whole pixels are blended as a run of the planar row and only the pixels at the ends of the spans are blended per sample, so the
result is bit for bit what stencil-then-cover gives, without writing, summing and clearing
the stencil over the triangle's box (b_tris10k: most of each box is outside its triangle).
"""
from __future__ import annotations

import numpy as np

from .blend import bit_run, blend_pixels, blend_run, materialize
from .intdiv import floor_div, log2_or_minus1
from .jit import njit
from .limits import FIXED_ONE
from .raster_tri import HALF, span_next, span_start, triangle_edges, triangle_span


@njit
def draw_triangle_direct(xy, bbox, aliased, n, ox, oy, tw, th, pitch, edges, ts, l, color,
                         pix, bits):
    """`pix` (T,) int32 and `bits` (T,) uint64 are scratch for a row's edge pixels."""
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
    nshift = log2_or_minus1(n)
    slo = np.empty(n, np.int64)
    shi = np.empty(n, np.int64)
    span = span_start(edges, y0 * step + HALF)   # (aliased draws take triangle_span)
    for y in range(y0, y1):
        prow = (y - oy) * pitch - ox
        if aliased:  # the pixel centre decides for all N*N samples
            lo, hi = triangle_span(edges, step, HALF * n, y * step + HALF * n, x0, x1)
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
            lo, hi, span = span_next(span, x0 * n, x1 * n)
            slo[sy] = lo
            shi[sy] = hi
            if lo >= hi:
                f1 = f0
                continue
            f0 = max(f0, -floor_div(-lo, n, nshift))
            f1 = min(f1, floor_div(hi, n, nshift))
            a0 = min(a0, floor_div(lo, n, nshift))
            a1 = max(a1, -floor_div(-hi, n, nshift))
        if a0 >= a1:
            continue
        if f0 >= f1:
            f0 = a1
            f1 = a1
        if f0 < f1:   # (each call of a kernel taking arrays costs reference counts)
            blend_run(col, split, samp, prow + f0, prow + f1, nn, color)
        # the pixels at the span ends, [a0, f0) and [f1, a1): none has all N*N samples
        nb = 0
        x = a0
        while x < a1:
            if x == f0:
                x = f1
                if x >= a1:
                    break
            m = np.uint64(0)
            for sy in range(n):   # the row's samples [g0, g1) of the pixel, as a run of bits
                g0 = max(slo[sy], x * n)
                g1 = min(shi[sy], x * n + n)
                if g0 < g1:
                    m |= bit_run(sy * n + g0 - x * n, g1 - g0)
            if m:
                pix[nb] = prow + x
                bits[nb] = m
                nb += 1
            x += 1
        if nb:
            blend_pixels(col, split, samp, nblk, l, nn, color, pix, bits, nb)
