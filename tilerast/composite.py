"""Layer composites other than source-over: masks (clip, luminance) and the blend modes.

Input: a tile's `TileState` with layer l + 1 just closed (POP_LAYER), its `Composite` mode
(tilerast.commands), the opacity and the encode table `lut` (tilerast.color.encode_lut).
Output: layer l updated in place, sample by sample.

- CLIP / LUMINANCE (a mask layer): every sample of layer l is multiplied by the mask's
  alpha, or by its luminance 0.2125 R + 0.7154 G + 0.0721 B of the straight colour in
  8-bit sRGB codes times its alpha (as resvg and tiny-skia take a luminance mask, whatever
  the blend space). A clip is drawn opaque, so its samples are 0 or 1 and a clipped sample
  is its unclipped value times exactly 1 (or 0): clipping is exact per sample.
- The blend modes (MULTIPLY .. LUMINOSITY): CSS compositing's B(Cb, Cs) mixed as
  `(1 - ab) Cs + (1 - as) Cb + as ab B`, source-over's alpha, on premultiplied values in
  the blend space; the source is the closed layer times the opacity.
A pixel both layers hold as one colour is computed once; otherwise the lower layer's pixel
is split into its samples (tilerast.blend's representation), so the result is what per-sample
supersampling gives.
"""
from __future__ import annotations

import math

import numpy as np

from .blend import materialize, split_pixel
from .commands import Composite
from .jit import njit, njit_inline

CLIP = int(Composite.CLIP)
LUMINANCE = int(Composite.LUMINANCE)
MULTIPLY, SCREEN, OVERLAY, DARKEN, LIGHTEN, COLOR_DODGE, COLOR_BURN, HARD_LIGHT, \
    SOFT_LIGHT, DIFFERENCE, EXCLUSION, HUE, SATURATION, COLOR, LUMINOSITY = (
        int(Composite[name]) for name in (
            "MULTIPLY SCREEN OVERLAY DARKEN LIGHTEN COLOR_DODGE COLOR_BURN HARD_LIGHT "
            "SOFT_LIGHT DIFFERENCE EXCLUSION HUE SATURATION COLOR LUMINOSITY").split())
# resvg's (tiny-skia's) luminance coefficients, the linearRGB ones of SVG 1.1's mask
LUMA_R, LUMA_G, LUMA_B = 0.2125, 0.7154, 0.0721


@njit_inline
def mask_factor(mode, r, g, b, a, lut):
    if mode == CLIP or a <= 0.0:
        return a
    top = lut.shape[0] - 1
    inv = 1.0 / a
    cr = lut[min(top, int(r * inv * top + 0.5))]
    cg = lut[min(top, int(g * inv * top + 0.5))]
    cb = lut[min(top, int(b * inv * top + 0.5))]
    luma = (LUMA_R * cr + LUMA_G * cg + LUMA_B * cb) / 255.0
    return np.float32(min(1.0, luma) * a)


@njit_inline
def _scale_pixel(ts, l, p, f, nn):
    """Pixel p of layer l times f, however it is stored."""
    s = ts.split[l, p]
    for c in range(4):
        ts.col[l, c, p] *= f
    if s >= 0:
        for c in range(4):
            for k in range(s * nn, (s + 1) * nn):
                ts.samp[l, c, k] *= f


@njit
def apply_mask(ts, l, mode, tw, th, pitch, nn, lut):
    """Layer l times mask layer l + 1 (CLIP: its alpha; LUMINANCE: its luminance)."""
    m = l + 1
    if ts.mode[m] == 0:
        k = ts.const[m]
        f = mask_factor(mode, k[0], k[1], k[2], k[3], lut)
        if f == 1.0:
            return
        if ts.mode[l] == 0:
            for c in range(4):
                ts.const[l, c] *= f
            return
        for y in range(th):
            for x in range(tw):
                _scale_pixel(ts, l, y * pitch + x, f, nn)
        return
    materialize(ts, l)
    col = ts.col[l]
    split = ts.split[l]
    samp = ts.samp[l]
    for y in range(th):
        for x in range(tw):
            p = y * pitch + x
            mb = ts.split[m, p]
            if mb < 0:
                f = mask_factor(mode, ts.col[m, 0, p], ts.col[m, 1, p], ts.col[m, 2, p],
                                 ts.col[m, 3, p], lut)
                if f == 1.0:
                    continue
                if split[p] < 0:
                    for c in range(4):
                        col[c, p] *= f
                    continue
                _scale_pixel(ts, l, p, f, nn)
                continue
            db = split_pixel(col, split, samp, ts.nblk, l, p, nn)
            for k in range(nn):
                q = mb * nn + k
                f = mask_factor(mode, ts.samp[m, 0, q], ts.samp[m, 1, q], ts.samp[m, 2, q],
                                 ts.samp[m, 3, q], lut)
                for c in range(4):
                    samp[c, db * nn + k] *= f


@njit
def _separable(mode, cb, cs):
    """B(Cb, Cs) of a separable blend mode, straight values in 0..1."""
    if mode == MULTIPLY:
        return cb * cs
    if mode == SCREEN:
        return cb + cs - cb * cs
    if mode == OVERLAY:   # hard-light with the layers swapped
        if cb <= 0.5:
            return cs * 2.0 * cb
        t = 2.0 * cb - 1.0
        return cs + t - cs * t
    if mode == DARKEN:
        return min(cb, cs)
    if mode == LIGHTEN:
        return max(cb, cs)
    if mode == COLOR_DODGE:
        if cb == 0.0:
            return 0.0
        return 1.0 if cs >= 1.0 else min(1.0, cb / (1.0 - cs))
    if mode == COLOR_BURN:
        if cb >= 1.0:
            return 1.0
        return 0.0 if cs <= 0.0 else 1.0 - min(1.0, (1.0 - cb) / cs)
    if mode == HARD_LIGHT:
        if cs <= 0.5:
            return cb * 2.0 * cs
        t = 2.0 * cs - 1.0
        return cb + t - cb * t
    if mode == SOFT_LIGHT:
        if cs <= 0.5:
            return cb - (1.0 - 2.0 * cs) * cb * (1.0 - cb)
        d = ((16.0 * cb - 12.0) * cb + 4.0) * cb if cb <= 0.25 else math.sqrt(cb)
        return cb + (2.0 * cs - 1.0) * (d - cb)
    if mode == DIFFERENCE:
        return abs(cb - cs)
    return cb + cs - 2.0 * cb * cs   # EXCLUSION


@njit_inline
def _lum(r, g, b):
    return 0.3 * r + 0.59 * g + 0.11 * b


@njit
def _set_lum(r, g, b, lum, out):
    """CSS compositing's SetLum with ClipColor, into out[0:3]."""
    d = lum - _lum(r, g, b)
    r += d
    g += d
    b += d
    lo = min(r, min(g, b))
    hi = max(r, max(g, b))
    l = _lum(r, g, b)
    if lo < 0.0:
        s = l / (l - lo) if l != lo else 0.0
        r, g, b = l + (r - l) * s, l + (g - l) * s, l + (b - l) * s
    if hi > 1.0:
        s = (1.0 - l) / (hi - l) if hi != l else 0.0
        r, g, b = l + (r - l) * s, l + (g - l) * s, l + (b - l) * s
    out[0] = r
    out[1] = g
    out[2] = b


@njit
def _set_sat(r, g, b, sat, out):
    """CSS compositing's SetSat, into out[0:3]."""
    hi = max(r, max(g, b))
    lo = min(r, min(g, b))
    if hi <= lo:
        out[0] = out[1] = out[2] = 0.0
        return
    out[0] = (r - lo) * sat / (hi - lo)
    out[1] = (g - lo) * sat / (hi - lo)
    out[2] = (b - lo) * sat / (hi - lo)


@njit
def _blend_one(mode, src, dst, base, tmp):
    """The sample dst[:, base] (premultiplied planes) blended with src (premultiplied) by
    `mode`; tmp (3, 3) is scratch: the result, the straight source and backdrop."""
    sa = np.float64(src[3])
    da = np.float64(dst[3, base])
    if sa == 0.0:
        return
    out = tmp[0]
    cs = tmp[1]
    cb = tmp[2]
    for c in range(3):
        cs[c] = src[c] / sa
        cb[c] = dst[c, base] / da if da > 0.0 else 0.0
    if mode <= EXCLUSION:
        for c in range(3):
            out[c] = _separable(mode, cb[c], cs[c])
    elif mode == HUE or mode == SATURATION:
        hs, ls = (cs, cb) if mode == HUE else (cb, cs)   # hue from hs, saturation from ls
        sat = max(ls[0], max(ls[1], ls[2])) - min(ls[0], min(ls[1], ls[2]))
        _set_sat(hs[0], hs[1], hs[2], sat, out)
        _set_lum(out[0], out[1], out[2], _lum(cb[0], cb[1], cb[2]), out)
    elif mode == COLOR:
        _set_lum(cs[0], cs[1], cs[2], _lum(cb[0], cb[1], cb[2]), out)
    else:   # LUMINOSITY
        _set_lum(cb[0], cb[1], cb[2], _lum(cs[0], cs[1], cs[2]), out)
    for c in range(3):
        v = (1.0 - da) * src[c] + (1.0 - sa) * dst[c, base] + sa * da * out[c]
        dst[c, base] = np.float32(v)
    dst[3, base] = np.float32(sa + da - sa * da)


@njit
def blend_layer(ts, l, mode, opacity, tw, th, pitch, nn):
    """Pop layer l + 1: blend it, times `opacity`, onto layer l by the blend mode `mode`."""
    s = l + 1
    src = np.empty(4, np.float32)
    tmp = np.empty((3, 3))
    if ts.mode[s] == 0 and ts.const[s, 3] == 0.0:
        return
    materialize(ts, l)
    col = ts.col[l]
    split = ts.split[l]
    samp = ts.samp[l]
    for y in range(th):
        for x in range(tw):
            p = y * pitch + x
            sb = ts.split[s, p] if ts.mode[s] == 1 else -1
            if sb < 0:
                for c in range(4):
                    src[c] = (ts.const[s, c] if ts.mode[s] == 0 else ts.col[s, c, p]) * opacity
                if src[3] == 0.0:
                    continue
                if split[p] < 0:
                    _blend_one(mode, src, col, p, tmp)
                    continue
                db = split[p]
                for k in range(nn):
                    _blend_one(mode, src, samp, db * nn + k, tmp)
                continue
            db = split_pixel(col, split, samp, ts.nblk, l, p, nn)
            for k in range(nn):
                for c in range(4):
                    src[c] = ts.samp[s, c, sb * nn + k] * opacity
                _blend_one(mode, src, samp, db * nn + k, tmp)
