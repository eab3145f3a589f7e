"""feMorphology (erode, dilate) and feConvolveMatrix: neighbourhood kernels (numba).

Input: (4, h, w) float32 premultiplied planes and device-pixel parameters. Output: new
planes. Each kernel has a naive twin in tests/test_filters_kernels.py.

Morphology as resvg (crates/resvg/src/filter/morphology.rs): the window is
2·ceil(r) pixels wide, an even count, from x - ceil(r) to x + ceil(r) - 1 (so not centred:
kept, as the references show it), capped at the buffer's size (the radius cap: a larger
window sees nothing more); pixels outside the buffer are not part of the window. A min or
max over a rectangle is one over rows, then one over columns.

Convolution as resvg (convolve_matrix.rs): the kernel is applied flipped, edgeMode
duplicate / wrap / none, on premultiplied planes (straight colour with preserveAlpha),
then divided by the divisor and biased; colour is clamped to 0..alpha.
"""
from __future__ import annotations

import math

import numpy as np

from tilerast.jit import njit


@njit
def _window_rows(src, dst, before, size, take_max):
    """dst[i, j] = min / max of src[i, j - before .. j - before + size - 1], in bounds."""
    rows, n = src.shape
    for i in range(rows):
        for j in range(n):
            lo = max(j - before, 0)
            hi = min(j - before + size, n)
            v = 0.0 if take_max else 1.0
            for k in range(lo, hi):
                x = src[i, k]
                if take_max:
                    if x > v:
                        v = x
                elif x < v:
                    v = x
            dst[i, j] = v


def _axis(rows: np.ndarray, radius: float, n: int, take_max: bool) -> np.ndarray:
    size = min(int(math.ceil(radius)) * 2, n)
    out = np.empty_like(rows)
    _window_rows(np.ascontiguousarray(rows), out, size // 2, size, take_max)
    return out


def morphology(data: np.ndarray, op: str, rx: float, ry: float) -> np.ndarray:
    c, h, w = data.shape
    take_max = op == "dilate"
    out = _axis(data.reshape(c * h, w), rx, w, take_max).reshape(c, h, w)
    cols = np.ascontiguousarray(out.transpose(0, 2, 1)).reshape(c * w, h)
    out = _axis(cols, ry, h, take_max).reshape(c, w, h).transpose(0, 2, 1)
    return np.ascontiguousarray(out)


EDGE_MODES = {"duplicate": 0, "wrap": 1, "none": 2}


@njit
def _convolve(src, dst, kernel, tx, ty, divisor, bias, edge, preserve):
    _, h, w = src.shape
    rows, cols = kernel.shape
    for y in range(h):
        for x in range(w):
            acc = np.zeros(4)
            for oy in range(rows):
                for ox in range(cols):
                    sx, sy = x - tx + ox, y - ty + oy
                    if edge == 2:
                        if sx < 0 or sx >= w or sy < 0 or sy >= h:
                            continue
                    elif edge == 0:
                        sx, sy = min(max(sx, 0), w - 1), min(max(sy, 0), h - 1)
                    else:
                        sx, sy = sx % w, sy % h
                    k = kernel[rows - oy - 1, cols - ox - 1]
                    for ch in range(4):
                        acc[ch] += src[ch, sy, sx] * k
            if preserve:
                a = src[3, y, x]
            else:
                a = acc[3] / divisor + bias
            ab = min(max(a, 0.0), 1.0)
            for ch in range(3):
                v = acc[ch] / divisor + bias * a
                if preserve:
                    v = min(max(v, 0.0), 1.0) * ab
                else:
                    v = min(max(v, 0.0), ab)
                dst[ch, y, x] = v
            dst[3, y, x] = ab


def convolve(data: np.ndarray, p: dict) -> np.ndarray:
    """`data` premultiplied; with preserveAlpha the colour is made straight first."""
    src = data.astype(np.float64)
    if p["preserve_alpha"]:
        a = src[3]
        with np.errstate(divide="ignore", invalid="ignore"):
            src[:3] = np.where(a > 0, src[:3] / np.where(a > 0, a, 1.0), 0.0)
    out = np.empty_like(src)
    kernel = np.asarray(p["matrix"], np.float64).reshape(p["order_y"], p["order_x"])
    _convolve(src, out, kernel, p["target_x"], p["target_y"], float(p["divisor"]),
              float(p["bias"]), EDGE_MODES[p["edge_mode"]], bool(p["preserve_alpha"]))
    return out.astype(np.float32)
