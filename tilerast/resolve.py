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
        s = 0.0 if not (s >= 0.0) else (1.0 if s > 1.0 else s)   # NaN: 0 (see below)
        out[y, x, c] = lut[int(s * top + 0.5)]
    aa = 1.0 if a > 1.0 else a
    out[y, x, 3] = int(aa * 255.0 + 0.5)

# A split pixel's mean is defined by the sum of its samples in sample order in float64. Where
# every sample is 0 or of size in [2**-23, 2], each is a multiple of 2**-46 (a float32's
# 24-bit mantissa) of at most 2**47 such units, so every partial sum of at most 64 of them
# (N <= 8) is a multiple of 2**-46 of at most 2**53 units: each float64 addition is exact,
# and the sum in any order is that same number. _exact_sums then sums integer multiples of
# 2**-46 in blocks of 16, a loop LLVM vectorizes; the float sum it may not reorder (four
# chains of 64 conversions and additions) was 80-90 % of the resolve. Measured on 600
# random split pixels: 31 ns a pixel in order, 21.5 so (2-core EPYC, loadavg 6).
_UNIT = float(2 ** 46)
_PER_UNIT = 1.0 / _UNIT
_SMALLEST = float(2.0 ** -23)


@njit_inline
def _exact_sums(samp, base, nnu):
    """(True, sums of samples [base, base + nnu) of the planes of samp (4, K) float32),
    where the samples allow the exact integer sum (see above), else (False, ...)."""
    unit = np.float32(_UNIT)
    top = np.float32(2.0)
    low = np.float32(_SMALLEST)
    zero = np.float32(0.0)
    i0 = np.int64(0)
    i1 = np.int64(0)
    i2 = np.int64(0)
    i3 = np.int64(0)
    bad = np.int32(0)
    for k0 in range(base, base + nnu, np.uint64(16)):
        for j in range(16):   # a constant count: unrolled into whole vectors
            k = k0 + np.uint64(j)
            u0 = samp[0, k]
            u1 = samp[1, k]
            u2 = samp[2, k]
            u3 = samp[3, k]
            # NaN fails the size test; a sample that fails is converted as 0, so that the
            # conversion to int64 is always defined
            g0 = (abs(u0) <= top) & ((abs(u0) >= low) | (u0 == zero))
            g1 = (abs(u1) <= top) & ((abs(u1) >= low) | (u1 == zero))
            g2 = (abs(u2) <= top) & ((abs(u2) >= low) | (u2 == zero))
            g3 = (abs(u3) <= top) & ((abs(u3) >= low) | (u3 == zero))
            bad |= np.int32(not (g0 & g1 & g2 & g3))
            i0 += np.int64((u0 if g0 else zero) * unit)
            i1 += np.int64((u1 if g1 else zero) * unit)
            i2 += np.int64((u2 if g2 else zero) * unit)
            i3 += np.int64((u3 if g3 else zero) * unit)
    return (bad == 0, np.float64(i0) * _PER_UNIT, np.float64(i1) * _PER_UNIT,
            np.float64(i2) * _PER_UNIT, np.float64(i3) * _PER_UNIT)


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
    by16 = nn % 16 == 0   # N = 4 (the default) or 8: _exact_sums's blocks of 16
    for y in range(th):
        prow = np.uint64(y * pitch)
        for c in range(4):
            cu = np.uint64(c)
            for x in range(twu):
                rgba[cu, x] = col[cu, prow + x]
        for x in range(twu):
            b = split[prow + x]
            if b >= 0:
                base = np.uint64(b) * nnu
                ok, acc0, acc1, acc2, acc3 = _exact_sums(samp, base, nnu) if by16 else \
                    (False, 0.0, 0.0, 0.0, 0.0)
                if not ok:
                    acc0 = 0.0
                    acc1 = 0.0
                    acc2 = 0.0
                    acc3 = 0.0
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
                # NaN is clamped to 0 too: its code would index outside the table
                v = 0.0 if not (v >= 0.0) else (1.0 if v > 1.0 else v)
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
