"""Resolve: a tile's samples become straight-alpha RGBA8 pixels of the output frame.

Input: layer 0 of a `TileState`, the encoding table from `color.encode_lut` and the tile
rectangle. Output: the tile's rows written into the (H, W, 4) uint8 frame.

The box filter is the mean of the N*N samples, summed in float64 in sample order: a sum of at
most 64 float32 values of one pixel, so a uniform pixel resolves to exactly its one stored
value, the same as averaging N*N copies of it. Then un-premultiply, clamp, and encode
(linear light -> sRGB, or sRGB as is) through the table; alpha is rounded to 8 bits.
"""
from __future__ import annotations

import sys

import numpy as np

from .jit import njit, njit_inline

# Where the bytes R, G, B, A of a pixel sit in its word of the frame (frame_words): the
# frame's byte order is R, G, B, A in memory whatever the machine's.
_LITTLE = sys.byteorder == "little"
SHIFT_R, SHIFT_G, SHIFT_B, SHIFT_A = (np.uint32(v) for v in (
    (0, 8, 16, 24) if _LITTLE else (24, 16, 8, 0)))


@njit_inline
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
def resolve_tile(ts, nn, ox, oy, tw, th, pitch, lut, out, words, rgba, codes):
    """`words` is `out` seen as (H, W) uint32 (frame_words); `rgba` (4, T) float64 and
    `codes` (4, T) int32 are scratch for a row."""
    if ts.mode[0] == 0:
        encode_pixel(float(ts.const[0, 0]), float(ts.const[0, 1]), float(ts.const[0, 2]),
                     float(ts.const[0, 3]), lut, out, oy, ox)
        # the pixel's four bytes as one word, stored a row at a time: a fill LLVM turns into
        # wide stores (a 4096^2 frame of one colour: 16 ms byte by byte, 8 ms so); the word
        # view is made once a run, not once a tile (with cover_draw's allocations moved out
        # too, a_rect's raster 23.3 -> 21 ms)
        word = words[oy, ox]
        for y in range(np.uint64(oy), np.uint64(oy + th)):
            for x in range(np.uint64(ox), np.uint64(ox + tw)):
                words[y, x] = word
        return
    # Row by row: the pixels' premultiplied colours in float64 (a split pixel's the mean of
    # its samples), then the arithmetic of encode_pixel lane by lane in one pass LLVM
    # vectorizes (int32 codes: AVX2 converts doubles to int32 in vectors, not to int64),
    # then the table lookups. 16-17 ns a pixel pixel by pixel, 9-10 ns so (2-core EPYC).
    top = lut.shape[0] - 1
    col = ts.col[0]
    split = ts.split[0]
    samp = ts.samp[0]
    nnu = np.uint64(nn)
    twu = np.uint64(tw)
    for y in range(th):
        prow = np.uint64(y * pitch)
        for c in range(4):
            cu = np.uint64(c)
            for x in range(twu):
                rgba[cu, x] = col[cu, prow + x]
        for x in range(twu):
            b = split[prow + x]
            if b >= 0:
                acc0 = 0.0
                acc1 = 0.0
                acc2 = 0.0
                acc3 = 0.0
                base = np.uint64(b) * nnu
                for k in range(base, base + nnu):
                    acc0 += samp[0, k]
                    acc1 += samp[1, k]
                    acc2 += samp[2, k]
                    acc3 += samp[3, k]
                rgba[0, x] = acc0 / nn
                rgba[1, x] = acc1 / nn
                rgba[2, x] = acc2 / nn
                rgba[3, x] = acc3 / nn
        for x in range(twu):
            a = rgba[3, x]
            inv = 1.0 / a if a > 0.0 else 0.0   # a pixel with no alpha is written as zeros
            for c in range(3):
                cu = np.uint64(c)
                v = rgba[cu, x] * inv
                v = 0.0 if v < 0.0 else (1.0 if v > 1.0 else v)
                codes[cu, x] = np.int32(v * top + 0.5)
            aa = 1.0 if a > 1.0 else a
            codes[3, x] = np.int32(aa * 255.0 + 0.5) if a > 0.0 else np.int32(0)
        # each pixel's four bytes as one word, one store (four byte stores, each with its
        # index checks, were a quarter of the resolve); codes are >= 0, so unsigned indices
        oyu = np.uint64(oy + y)
        for x in range(twu):
            word = (np.uint32(lut[np.uint64(codes[0, x])]) << SHIFT_R) | \
                (np.uint32(lut[np.uint64(codes[1, x])]) << SHIFT_G) | \
                (np.uint32(lut[np.uint64(codes[2, x])]) << SHIFT_B) | \
                (np.uint32(codes[3, x]) << SHIFT_A)
            words[oyu, np.uint64(ox) + x] = word if rgba[3, x] > 0.0 else np.uint32(0)


@njit_inline
def frame_words(out):
    """The (H, W, 4) uint8 frame as (H, W) uint32 words, one a pixel (a view)."""
    return out.reshape(out.shape[0], out.shape[1] * 4).view(np.uint32)
