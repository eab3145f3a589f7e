"""Resolve: a tile's samples become straight-alpha RGBA8 pixels of the output frame.

Input: layer 0 of a `TileState`, the encoding table from `color.encode_lut` and the tile
rectangle. Output: the tile's rows written into the (H, W, 4) uint8 frame.

The box filter is the mean of the N*N samples, summed in float64 in sample order: a sum of at
most 64 float32 values of one pixel, so a uniform pixel resolves to exactly its one stored
value, the same as averaging N*N copies of it. Then un-premultiply, clamp, and encode
(linear light -> sRGB, or sRGB as is) through the table; alpha is rounded to 8 bits.
"""
from __future__ import annotations

import numpy as np

from .jit import njit


@njit
def encode_pixel(r, g, b, a, lut, out, y, x):
    if not (a > 0.0):
        out[y, x, 0] = 0
        out[y, x, 1] = 0
        out[y, x, 2] = 0
        out[y, x, 3] = 0
        return
    top = lut.shape[0] - 1
    inv = 1.0 / a
    for c, v in enumerate((r, g, b)):
        s = v * inv
        s = 0.0 if s < 0.0 else (1.0 if s > 1.0 else s)
        out[y, x, c] = lut[int(s * top + 0.5)]
    aa = 1.0 if a > 1.0 else a
    out[y, x, 3] = int(aa * 255.0 + 0.5)


@njit
def resolve_tile(ts, nn, ox, oy, tw, th, pitch, lut, out):
    if ts.mode[0] == 0:
        c = ts.const[0]
        encode_pixel(float(c[0]), float(c[1]), float(c[2]), float(c[3]), lut, out, oy, ox)
        # the pixel's four bytes as one word, stored a row at a time: a fill LLVM turns into
        # wide stores (a 4096^2 frame of one colour: 16 ms byte by byte, 8 ms so)
        px = np.empty(4, np.uint8)
        px[:] = out[oy, ox]
        word = px.view(np.uint32)[0]
        rows = out.reshape(out.shape[0], out.shape[1] * 4).view(np.uint32)
        for y in range(oy, oy + th):
            rows[y, ox:ox + tw] = word
        return
    for y in range(th):
        for x in range(tw):
            p = y * pitch + x
            b = ts.split[0, p]
            if b >= 0:
                acc0 = 0.0
                acc1 = 0.0
                acc2 = 0.0
                acc3 = 0.0
                base = b * nn
                for k in range(nn):
                    acc0 += ts.samp[0, 0, base + k]
                    acc1 += ts.samp[0, 1, base + k]
                    acc2 += ts.samp[0, 2, base + k]
                    acc3 += ts.samp[0, 3, base + k]
                encode_pixel(acc0 / nn, acc1 / nn, acc2 / nn, acc3 / nn, lut, out, oy + y, ox + x)
            else:
                encode_pixel(float(ts.col[0, 0, p]), float(ts.col[0, 1, p]),
                             float(ts.col[0, 2, p]), float(ts.col[0, 3, p]), lut, out,
                             oy + y, ox + x)
