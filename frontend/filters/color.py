"""Per-pixel colour primitives: feColorMatrix and feComponentTransfer.

Input: (4, h, w) float32 premultiplied planes. Output: new planes. Both work on straight
colour, as resvg does (unpremultiply, apply, clamp to 0..1, premultiply); numpy, whole
planes at a time (a 4x5 matrix product and a table lookup per pixel are memory-bound).

The matrices are resvg's (crates/resvg/src/filter/color_matrix.rs): saturate and
hueRotate change the colour only, luminanceToAlpha writes black with alpha =
0.2125 R + 0.7154 G + 0.0721 B. Transfer functions as component_transfer.rs: `table`
interpolates n + 1 values over n intervals, `discrete` takes n steps, `linear` is
slope * C + intercept, `gamma` amplitude * C^exponent + offset; an empty table is the
identity.
"""
from __future__ import annotations

import math

import numpy as np

from .pixels import unpremultiply


def _premultiply(rgb: np.ndarray, a: np.ndarray) -> np.ndarray:
    out = np.empty((4,) + a.shape, np.float32)
    out[3] = np.clip(a, 0.0, 1.0)
    out[:3] = np.clip(rgb, 0.0, 1.0) * out[3]
    return out


def _hue_matrix(deg: float) -> np.ndarray:
    c, s = math.cos(math.radians(deg)), math.sin(math.radians(deg))
    return np.array([[0.213 + 0.787 * c - 0.213 * s, 0.715 - 0.715 * c - 0.715 * s,
                      0.072 - 0.072 * c + 0.928 * s],
                     [0.213 - 0.213 * c + 0.143 * s, 0.715 + 0.285 * c + 0.140 * s,
                      0.072 - 0.072 * c - 0.283 * s],
                     [0.213 - 0.213 * c - 0.787 * s, 0.715 - 0.715 * c + 0.715 * s,
                      0.072 + 0.928 * c + 0.072 * s]], np.float32)


def _saturate_matrix(v: float) -> np.ndarray:
    v = max(v, 0.0)
    return np.array([[0.213 + 0.787 * v, 0.715 - 0.715 * v, 0.072 - 0.072 * v],
                     [0.213 - 0.213 * v, 0.715 + 0.285 * v, 0.072 - 0.072 * v],
                     [0.213 - 0.213 * v, 0.715 - 0.715 * v, 0.072 + 0.928 * v]], np.float32)


def color_matrix(data: np.ndarray, params: dict) -> np.ndarray:
    rgb = unpremultiply(data)
    a = data[3]
    kind = params["type"]
    if kind == "luminanceToAlpha":
        lum = 0.2125 * rgb[0] + 0.7154 * rgb[1] + 0.0721 * rgb[2]
        out = np.zeros_like(data)
        out[3] = np.clip(lum, 0.0, 1.0)
        return out
    if kind == "matrix":
        m = np.asarray(params["values"], np.float32).reshape(4, 5)
        straight = np.concatenate([rgb, a[None]], axis=0)
        res = np.tensordot(m[:, :4], straight, axes=1) + m[:, 4, None, None]
        return _premultiply(res[:3], res[3])
    m = _saturate_matrix(params["value"]) if kind == "saturate" else \
        _hue_matrix(params["value"])
    return _premultiply(np.tensordot(m, rgb, axes=1), a)


def transfer(func: tuple, c: np.ndarray) -> np.ndarray:
    """One transfer function over a straight channel plane."""
    kind, args = func
    if kind == "identity" or (kind in ("table", "discrete") and not args):
        return c
    if kind == "table":
        v = np.asarray(args, np.float32)
        n = len(v) - 1
        if n == 0:
            return np.full_like(c, v[0])
        k = np.minimum(np.floor(c * n).astype(np.int64), n)
        k1 = np.minimum(k + 1, n)
        return np.where(k == n, v[n], v[k] + (c - k / n) * n * (v[k1] - v[k]))
    if kind == "discrete":
        v = np.asarray(args, np.float32)
        n = len(v)
        return v[np.minimum(np.floor(c * n).astype(np.int64), n - 1)]
    if kind == "linear":
        slope, intercept = args
        return slope * c + intercept
    amplitude, exponent, offs = args
    return amplitude * np.power(c, exponent) + offs


def component_transfer(data: np.ndarray, funcs: tuple) -> np.ndarray:
    rgb = unpremultiply(data)
    chans = [rgb[0], rgb[1], rgb[2], data[3]]
    out = [np.clip(transfer(f, ch), 0.0, 1.0) for f, ch in zip(funcs, chans)]
    return _premultiply(np.stack(out[:3]), out[3])
