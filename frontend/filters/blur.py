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
  direct Gaussian convolution its largest error on a unit step is at most 3.5 % of full
  scale (3.2 % at σ = 4, where the odd widths overshoot the variance most), under 0.6 %
  from σ = 10 up (tests/test_filters_kernels.py measures both);
- smaller σ: resvg's recursive (IIR) filter, four causal and anti-causal passes per axis
  (Alvarez and Mazorra), its values cut to 8-bit steps as resvg stores them: at most 6 %
  of full scale off the direct Gaussian on a unit step (5.3 % at σ = 1);
- pixels outside the buffer are transparent (edgeMode is not read, as in resvg).
"""
from __future__ import annotations

import math

import numpy as np

from tilerast.jit import njit

BOX_SIGMA = 2.0     # resvg's BLUR_SIGMA_THRESHOLD: box passes from here up
TINY_SIGMA = 0.05   # resvg: smaller deviations do not blur
PASSES = 5          # resvg's box_blur STEPS
IIR_STEPS = 4       # resvg's iir_blur steps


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
    m_ideal = (12.0 * sigma * sigma - n * wl * wl - 4.0 * n * wl - 3.0 * n) / (-4.0 * wl - 4.0)
    m = int(math.copysign(math.floor(abs(m_ideal) + 0.5), m_ideal))   # Rust's f32::round
    return [wl if i < m else wl + 2 for i in range(PASSES)]


@njit
def _box_cols(src, dst, r):
    """A centred box of width 2r + 1 along y of the (c, h, w) planes, zero outside: a row
    of running sums at a time, so the inner loop runs along contiguous rows (and
    vectorises). The x passes run on the transposed planes."""
    c, h, w = src.shape
    inv = 1.0 / (2 * r + 1)
    acc = np.zeros(w)
    for k in range(c):
        acc[:] = 0.0
        for i in range(min(r, h)):
            for j in range(w):
                acc[j] += src[k, i, j]
        for i in range(h):
            if i + r < h:
                for j in range(w):
                    acc[j] += src[k, i + r, j]
            for j in range(w):
                dst[k, i, j] = acc[j] * inv
            if i - r >= 0:
                for j in range(w):
                    acc[j] -= src[k, i - r, j]


def iir_coefficients(sigma: float) -> tuple[float, float]:
    """(lambda, nu) of the recursive filter for σ over IIR_STEPS passes (resvg's
    gen_coefficients)."""
    lam = sigma * sigma / (2.0 * IIR_STEPS)
    return lam, (1.0 + 2.0 * lam - math.sqrt(1.0 + 4.0 * lam)) / (2.0 * lam)


@njit
def _iir_plane(buf, nu_x, nu_y, steps, post):
    """resvg's gaussianiir2d on one (h, w) float64 plane, in place: `steps` causal and
    anti-causal passes per axis (nu = 0 skips an axis), then the scale `post`; values
    are then cut to 8-bit steps as resvg stores them."""
    h, w = buf.shape
    if nu_x != 0.0:
        for y in range(h):
            for _ in range(steps):
                for x in range(1, w):
                    buf[y, x] += nu_x * buf[y, x - 1]
                for x in range(w - 1, 0, -1):
                    buf[y, x - 1] += nu_x * buf[y, x]
    if nu_y != 0.0:
        for x in range(w):
            for _ in range(steps):
                for y in range(1, h):
                    buf[y, x] += nu_y * buf[y - 1, x]
                for y in range(h - 1, 0, -1):
                    buf[y - 1, x] += nu_y * buf[y, x]
    for y in range(h):
        for x in range(w):
            v = math.floor(buf[y, x] * post * 255.0)
            buf[y, x] = min(max(v, 0.0), 255.0) / 255.0


def iir_blur(data: np.ndarray, sx: float, sy: float) -> np.ndarray:
    """resvg's IIR blur of the (4, h, w) planes (for σ under BOX_SIGMA)."""
    lx, nx = iir_coefficients(sx) if sx > 0 else (1.0, 1.0)
    ly, ny = iir_coefficients(sy) if sy > 0 else (1.0, 1.0)
    post = (math.sqrt(nx * ny) / math.sqrt(lx * ly)) ** (2 * IIR_STEPS)
    out = data.astype(np.float64)
    for plane in out:
        _iir_plane(plane, nx if sx > 0 else 0.0, ny if sy > 0 else 0.0, IIR_STEPS, post)
    return out.astype(np.float32)


def _box_passes(src: np.ndarray, sigma: float) -> np.ndarray:
    """The five box passes of σ along y into a new array (`src` is not written)."""
    buffers = [np.empty_like(src), np.empty_like(src)]
    for size in box_sizes(sigma):
        if size > 1:
            dst = buffers[0] if src is not buffers[0] else buffers[1]
            _box_cols(src, dst, (size - 1) // 2)
            src = dst
    return src


def gaussian_blur(data: np.ndarray, sx: float, sy: float) -> np.ndarray:
    """Blur the (4, h, w) planes by device deviations sx (along x) and sy (along y) into
    a new array."""
    if sx <= 0 and sy <= 0:
        return data.copy()
    if not (sx >= BOX_SIGMA or sy >= BOX_SIGMA):
        return iir_blur(data, sx, sy)
    out = np.ascontiguousarray(data, dtype=np.float32)
    if sx > 0:   # a transposed copy each way costs less than running sums along a row
        cols = _box_passes(np.ascontiguousarray(out.transpose(0, 2, 1)), sx)
        out = np.ascontiguousarray(cols.transpose(0, 2, 1))
    if sy > 0:
        out = _box_passes(out, sy)
    return out if out is not data else out.copy()
