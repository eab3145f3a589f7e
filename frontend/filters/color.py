"""Per-pixel colour primitives: feColorMatrix and feComponentTransfer.

Input: (4, h, w) float32 premultiplied planes. Output: new planes. Both work on straight
colour, as resvg does (unpremultiply, apply, clamp to 0..1, premultiply): the matrix in
one numba pass (its twin: tests/test_filters_kernels.py), the transfer functions (CSS
functions and feComponentTransfer, rarer) in numpy.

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

from tilerast.jit import njit

from .pixels import straight, unpremultiply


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


@njit
def _matrix(data, out, m):
    """Straight colour through the 4 x 5 matrix `m`, clamped, premultiplied again."""
    _, h, w = data.shape
    for y in range(h):
        for x in range(w):
            a = data[3, y, x]
            r = g = b = 0.0
            if a > 0:
                r = straight(data, 0, y, x, a)
                g = straight(data, 1, y, x, a)
                b = straight(data, 2, y, x, a)
            na = min(max(m[3, 0] * r + m[3, 1] * g + m[3, 2] * b + m[3, 3] * a + m[3, 4],
                         0.0), 1.0)
            for c in range(3):
                v = m[c, 0] * r + m[c, 1] * g + m[c, 2] * b + m[c, 3] * a + m[c, 4]
                out[c, y, x] = min(max(v, 0.0), 1.0) * na
            out[3, y, x] = na


def matrix_of(params: dict) -> np.ndarray:
    """The 4 x 5 matrix of a color_matrix primitive's params."""
    kind = params["type"]
    if kind == "matrix":
        return np.asarray(params["values"], np.float64).reshape(4, 5)
    m = np.zeros((4, 5))
    if kind == "luminanceToAlpha":
        m[3, :3] = (0.2125, 0.7154, 0.0721)
        return m
    m[:3, :3] = _saturate_matrix(params["value"]) if kind == "saturate" else \
        _hue_matrix(params["value"])
    m[3, 3] = 1.0
    return m


def color_matrix(data: np.ndarray, params: dict) -> np.ndarray:
    out = np.empty_like(data)
    _matrix(np.ascontiguousarray(data), out, matrix_of(params))
    return out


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
