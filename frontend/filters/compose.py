"""Primitives that place and combine buffers: feOffset, feFlood, feComposite, feBlend,
feMerge, feTile.

Input: (4, h, w) float32 premultiplied planes (frontend.filters.pixels), all the size of
the filter region. Output: new planes of the same size. numpy, whole-plane operations,
except source-over (every feMerge, feBlend normal and drop shadow), one numba pass.

As resvg: feOffset moves by whole device pixels (the offset truncated toward zero);
feComposite's Porter-Duff operators take `in` as the source and `in2` as the
destination, arithmetic clamps alpha to 0..1 and colour to 0..alpha; feBlend draws `in`
over `in2` with the mode (the W3C compositing formula: the separable modes on straight
colours, the non-separable ones through luminosity and saturation); feTile repeats the
input's subregion from its own origin.
"""
from __future__ import annotations

import numpy as np

from tilerast.jit import njit


def offset(data: np.ndarray, dx: float, dy: float) -> np.ndarray:
    """Shift by (int(dx), int(dy)) pixels, transparent where nothing moves in."""
    ix, iy = int(dx), int(dy)   # Rust's `as i32`: toward zero
    _, h, w = data.shape
    out = np.zeros(data.shape, np.float32)
    if abs(ix) >= w or abs(iy) >= h:
        return out
    out[:, max(iy, 0):h + min(iy, 0), max(ix, 0):w + min(ix, 0)] = \
        data[:, max(-iy, 0):h - max(iy, 0), max(-ix, 0):w - max(ix, 0)]
    return out


def flood(h: int, w: int, color) -> np.ndarray:
    """A plane set of one straight colour (r, g, b, a), premultiplied; alpha in 1/255
    steps as resvg's 8-bit flood (`Opacity::to_u8`)."""
    r, g, b, a = color
    a = np.float32(round(a * 255.0) / 255.0)
    if a == 0:   # untouched zero pages: a transparent flood costs nothing until read
        return np.zeros((4, h, w), np.float32)
    out = np.empty((4, h, w), np.float32)
    for i, v in enumerate((r * a, g * a, b * a, a)):
        out[i] = v
    return out


@njit
def _over(src, dst, out):
    _, h, w = src.shape
    for y in range(h):
        for x in range(w):
            k = 1.0 - src[3, y, x]
            for c in range(4):
                out[c, y, x] = src[c, y, x] + dst[c, y, x] * k


def over(src: np.ndarray, dst: np.ndarray) -> np.ndarray:
    """Source-over of premultiplied planes, one pass (twin: tests/test_filters_kernels.py)."""
    out = np.empty(src.shape, np.float32)
    _over(np.ascontiguousarray(src, np.float32), np.ascontiguousarray(dst, np.float32), out)
    return out


def composite(op: str, k, src: np.ndarray, dst: np.ndarray) -> np.ndarray:
    sa, da = src[3], dst[3]
    if op == "over":
        return over(src, dst)
    if op == "in":
        return src * da
    if op == "out":
        return src * (1.0 - da)
    if op == "atop":
        return src * da + dst * (1.0 - sa)
    if op == "xor":
        return src * (1.0 - da) + dst * (1.0 - sa)
    k1, k2, k3, k4 = (np.float32(v) for v in k)
    res = k1 * src * dst + k2 * src + k3 * dst + k4
    out = np.empty_like(src)
    out[3] = np.clip(np.nan_to_num(res[3]), 0.0, 1.0)
    out[:3] = np.clip(np.nan_to_num(res[:3]), 0.0, out[3])
    return out


def _lum(c):
    return 0.3 * c[0] + 0.59 * c[1] + 0.11 * c[2]


def _clip_color(c):
    lum = _lum(c)
    n, x = c.min(axis=0), c.max(axis=0)
    with np.errstate(divide="ignore", invalid="ignore"):
        lo = np.where(n < 0, lum + (c - lum) * lum / np.where(lum - n == 0, 1, lum - n), c)
        hi = np.where(x > 1, lum + (lo - lum) * (1 - lum) / np.where(x - lum == 0, 1, x - lum),
                      lo)
    return hi


def _set_lum(c, lum):
    return _clip_color(c + (lum - _lum(c)))


def _sat(c):
    return c.max(axis=0) - c.min(axis=0)


def _set_sat(c, s):
    n, x = c.min(axis=0), c.max(axis=0)
    rng = x - n
    with np.errstate(divide="ignore", invalid="ignore"):
        out = np.where(rng > 0, (c - n) * s / np.where(rng > 0, rng, 1), 0.0)
    return out


def _separable(mode, cb, cs):
    if mode == "multiply":
        return cb * cs
    if mode == "screen":
        return cb + cs - cb * cs
    if mode == "overlay":
        return _separable("hard-light", cs, cb)
    if mode == "darken":
        return np.minimum(cb, cs)
    if mode == "lighten":
        return np.maximum(cb, cs)
    if mode == "color-dodge":
        with np.errstate(divide="ignore", invalid="ignore"):
            return np.where(cb == 0, 0.0, np.where(cs >= 1, 1.0,
                                                   np.minimum(1.0, cb / (1 - cs))))
    if mode == "color-burn":
        with np.errstate(divide="ignore", invalid="ignore"):
            return np.where(cb >= 1, 1.0, np.where(cs <= 0, 0.0,
                                                   1 - np.minimum(1.0, (1 - cb) / cs)))
    if mode == "hard-light":
        return np.where(cs <= 0.5, cb * 2 * cs, _separable("screen", cb, 2 * cs - 1))
    if mode == "soft-light":
        d = np.where(cb <= 0.25, ((16 * cb - 12) * cb + 4) * cb, np.sqrt(cb))
        return np.where(cs <= 0.5, cb - (1 - 2 * cs) * cb * (1 - cb),
                        cb + (2 * cs - 1) * (d - cb))
    if mode == "difference":
        return np.abs(cb - cs)
    if mode == "exclusion":
        return cb + cs - 2 * cb * cs
    if mode == "hue":
        return _set_lum(_set_sat(cs, _sat(cb)), _lum(cb))
    if mode == "saturation":
        return _set_lum(_set_sat(cb, _sat(cs)), _lum(cb))
    if mode == "color":
        return _set_lum(cs, _lum(cb))
    if mode == "luminosity":
        return _set_lum(cb, _lum(cs))
    return cs   # normal


def blend(mode: str, src: np.ndarray, dst: np.ndarray) -> np.ndarray:
    """`src` drawn over `dst` with a blend mode (both premultiplied)."""
    if mode == "normal":
        return over(src, dst)
    sa, da = src[3], dst[3]
    with np.errstate(divide="ignore", invalid="ignore"):
        cs = np.where(sa > 0, src[:3] / np.where(sa > 0, sa, 1), 0.0)
        cb = np.where(da > 0, dst[:3] / np.where(da > 0, da, 1), 0.0)
    mixed = _separable(mode, np.clip(cb, 0, 1), np.clip(cs, 0, 1))
    out = np.empty_like(src)
    out[:3] = src[:3] * (1 - da) + dst[:3] * (1 - sa) + sa * da * mixed
    out[3] = sa + da - sa * da
    return out.astype(np.float32)


def merge(layers: list, h: int, w: int) -> np.ndarray:
    out = np.zeros((4, h, w), np.float32)
    for layer in layers:
        out = over(layer, out)
    return out


def tile(data: np.ndarray, sub: tuple) -> np.ndarray:
    """Repeat data[sub] (x0, y0, x1, y1) over the whole buffer, anchored at (x0, y0)."""
    x0, y0, x1, y1 = sub
    _, h, w = data.shape
    if x1 <= x0 or y1 <= y0:
        return np.zeros(data.shape, np.float32)
    cell = data[:, y0:y1, x0:x1]
    ys = (np.arange(h) - y0) % (y1 - y0)
    xs = (np.arange(w) - x0) % (x1 - x0)
    return np.ascontiguousarray(cell[:, ys][:, :, xs])
