"""feGaussianBlur: separable blurs over planar premultiplied buffers (numba kernels).

Input: an `Img` (frontend.filters.pixels) and the standard deviations in device pixels.
Output: `gaussian_blur(data, sx, sy)` -> a new (4, h, w) float32 array; `device_sigmas`
turns user-space deviations into device ones as resvg does.

What resvg does (crates/resvg/src/filter/mod.rs, box_blur.rs), and so do we:
- σ is scaled by the transform's axis scales (sqrt(a² + c²), sqrt(b² + d²)); both σ
  zero: the input unchanged; a σ under 0.05 is 0 (no blur along that axis);
- σ ≥ 2 on either axis: five successive box blurs per axis, of odd widths chosen so that
  their variance sums to σ² (the "ideal averaging filter width" of Kovesi's
  boxes-for-gauss, widths wl and wl + 2); the spec allows this approximation. Against the
  direct Gaussian convolution its largest error on a unit step is under 1.5 % of full
  scale for σ from 2 up (tests/test_filters_blur.py measures it);
- smaller σ: resvg runs an IIR approximation; we convolve with the sampled Gaussian itself
  (radius ceil(3σ), weights normalised), which is what that recursion approximates;
- pixels outside the buffer are transparent (edgeMode is not read, as in resvg).
"""
from __future__ import annotations

import math

import numpy as np

from tilerast.jit import njit

BOX_SIGMA = 2.0     # resvg's BLUR_SIGMA_THRESHOLD: box passes from here up
TINY_SIGMA = 0.05   # resvg: smaller deviations do not blur
PASSES = 5          # resvg's box_blur STEPS


def device_sigmas(sx: float, sy: float, ts) -> tuple[float, float] | None:
    """Deviations in device pixels under the user -> device affine `ts` (an Affine), or
    None when the blur does nothing."""
    dx = sx * math.hypot(ts.a, ts.c)
    dy = sy * math.hypot(ts.b, ts.d)
    if abs(dx) < 1e-12 and abs(dy) < 1e-12:
        return None
    return (0.0 if dx < TINY_SIGMA else dx), (0.0 if dy < TINY_SIGMA else dy)


def box_sizes(sigma: float) -> list[int]:
    """resvg's create_box_gauss: PASSES odd box widths whose variances sum to about σ²."""
    if sigma <= 0:
        return [1] * PASSES
    n = float(PASSES)
    w_ideal = math.sqrt(12.0 * sigma * sigma / n) + 1.0
    wl = int(math.floor(w_ideal))
    if wl % 2 == 0:
        wl -= 1
    m = round((12.0 * sigma * sigma - n * wl * wl - 4.0 * n * wl - 3.0 * n) / (-4.0 * wl - 4.0))
    return [wl if i < m else wl + 2 for i in range(PASSES)]


@njit
def _box_rows(src, dst, r):
    """A centred box of width 2r + 1 along the last axis of (rows, n), zero outside."""
    rows, n = src.shape
    inv = 1.0 / (2 * r + 1)
    for i in range(rows):
        acc = 0.0
        for j in range(min(r, n)):
            acc += src[i, j]
        for j in range(n):
            if j + r < n:
                acc += src[i, j + r]
            dst[i, j] = acc * inv
            if j - r >= 0:
                acc -= src[i, j - r]


@njit
def _convolve_rows(src, dst, kernel):
    """A centred kernel of odd length along the last axis of (rows, n), zero outside."""
    rows, n = src.shape
    r = len(kernel) // 2
    for i in range(rows):
        for j in range(n):
            acc = 0.0
            for k in range(-r, r + 1):
                jj = j + k
                if 0 <= jj < n:
                    acc += src[i, jj] * kernel[k + r]
            dst[i, j] = acc


def gaussian_kernel(sigma: float) -> np.ndarray:
    r = max(1, int(math.ceil(3.0 * sigma)))
    x = np.arange(-r, r + 1, dtype=np.float64)
    k = np.exp(-x * x / (2.0 * sigma * sigma))
    return (k / k.sum()).astype(np.float32)


def _along_rows(rows: np.ndarray, sigma: float, use_box: bool) -> np.ndarray:
    """Blur each row of a (rows, n) float32 array."""
    if sigma <= 0:
        return rows
    a = np.ascontiguousarray(rows)
    b = np.empty_like(a)
    if not use_box:
        _convolve_rows(a, b, gaussian_kernel(sigma))
        return b
    for size in box_sizes(sigma):
        if size > 1:
            _box_rows(a, b, (size - 1) // 2)
            a, b = b, a
    return a


def gaussian_blur(data: np.ndarray, sx: float, sy: float) -> np.ndarray:
    """Blur the (4, h, w) planes by device deviations sx (along x) and sy (along y)."""
    c, h, w = data.shape
    use_box = sx >= BOX_SIGMA or sy >= BOX_SIGMA
    out = _along_rows(data.reshape(c * h, w), sx, use_box).reshape(c, h, w)
    if sy > 0:
        cols = np.ascontiguousarray(out.transpose(0, 2, 1)).reshape(c * w, h)
        out = _along_rows(cols, sy, use_box).reshape(c, w, h).transpose(0, 2, 1)
    return np.ascontiguousarray(out, dtype=np.float32)
