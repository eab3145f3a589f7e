"""feGaussianBlur: separable blurs over planar premultiplied buffers (numba kernels).

Input: (4, h, w) float32 premultiplied planes and the standard deviations in device
pixels. Output: `gaussian_blur(data, sx, sy)` -> a new (4, h, w) float32 array;
`along_y(src, sigma, nu, plan, last)` is one axis of it (the axis the kernels run on; x runs
on transposed planes), which frontend.filters.bands also runs band by band on the pool;
`device_sigmas` turns user-space deviations into device ones as resvg does.

What it does, as resvg does (crates/resvg/src/filter/mod.rs, box_blur.rs, iir_blur.rs):
- σ is scaled by the transform's axis scales (sqrt(a² + c²), sqrt(b² + d²)); both σ
  zero: the input unchanged; a σ under 0.05 is 0 (no blur along that axis);
- σ ≥ 2 on either axis (resvg's BLUR_SIGMA_THRESHOLD): five successive box blurs per
  axis, of odd widths chosen so that their variance sums to σ² (Kovesi's "ideal
  averaging filter width", widths wl and wl + 2); the spec allows this approximation. Against the
  direct Gaussian convolution its largest error on a unit step is at most 3.5 % of full
  scale (3.2 % at σ = 4, where the odd widths overshoot the variance most), under 0.6 %
  from σ = 10 up (tests/test_filters_kernels.py measures both);
- both σ under 2: resvg's recursive (IIR) filter, four causal and anti-causal passes
  per axis (Alvarez and Mazorra), its values cut to 8-bit steps as resvg stores them: at
  most 6 % of full scale off the direct Gaussian on a unit step (5.3 % at σ = 1). The
  spec's exact kernel for small σ was tried in its place and lost a conformance case
  against resvg's references (bench/RESULTS.md, "Exact small blurs"), so resvg's filter
  stays;
- pixels outside the buffer are transparent (edgeMode is not read, as in resvg).
Each output column depends only on its own input column, summed in a fixed order (the
8-bit cut is per pixel), so a blur cut into bands of columns (or of rows, for the x axis)
gives the same bytes.
"""
from __future__ import annotations

import math
from typing import NamedTuple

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


def reach(sigma: float, box: bool) -> int:
    """How far (whole pixels) a blur of σ along one axis looks: the box radii added up,
    or (box False) the recursive filter's, whose tail is counted out to 3σ."""
    if sigma <= 0:
        return 0
    if box:
        return sum((size - 1) // 2 for size in box_sizes(sigma))
    return int(math.ceil(3.0 * sigma))


def iir_coefficients(sigma: float) -> tuple[float, float]:
    """(lambda, nu) of the recursive filter for σ over IIR_STEPS passes (resvg's
    gen_coefficients)."""
    lam = sigma * sigma / (2.0 * IIR_STEPS)
    return lam, (1.0 + 2.0 * lam - math.sqrt(1.0 + 4.0 * lam)) / (2.0 * lam)


class Plan(NamedTuple):
    """How a blur of (sx, sy) runs: box passes on both axes, or the recursive filter on
    both, with its final scale `post` (resvg's gaussianiir2d)."""
    box: bool
    nu_x: float
    nu_y: float
    post: float


def plan(sx: float, sy: float) -> Plan:
    if sx >= BOX_SIGMA or sy >= BOX_SIGMA:
        return Plan(True, 0.0, 0.0, 1.0)
    lx, nx = iir_coefficients(sx) if sx > 0 else (1.0, 1.0)
    ly, ny = iir_coefficients(sy) if sy > 0 else (1.0, 1.0)
    post = (math.sqrt(nx * ny) / math.sqrt(lx * ly)) ** (2 * IIR_STEPS)
    return Plan(False, nx, ny, post)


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


@njit
def _iir_cols(buf, nu, steps):
    """resvg's recursive passes along y of the (c, h, w) float64 planes, in place: `steps`
    causal and anti-causal passes per column, a row at a time (so the inner loop runs
    along contiguous rows); each column sees resvg's operations in resvg's order."""
    c, h, w = buf.shape
    for k in range(c):
        for _ in range(steps):
            for i in range(1, h):
                for j in range(w):
                    buf[k, i, j] += nu * buf[k, i - 1, j]
            for i in range(h - 1, 0, -1):
                for j in range(w):
                    buf[k, i - 1, j] += nu * buf[k, i, j]


@njit
def _iir_store(buf, post, dst):
    """The recursive filter's scale, then resvg's cut to 8-bit steps, into float32."""
    c, h, w = buf.shape
    for k in range(c):
        for i in range(h):
            for j in range(w):
                v = math.floor(buf[k, i, j] * post * 255.0)
                dst[k, i, j] = min(max(v, 0.0), 255.0) / 255.0


def _box_passes(src: np.ndarray, sigma: float) -> np.ndarray:
    """The five box passes of σ along y into a new array (`src` is not written)."""
    first, buffers = src, [np.empty_like(src), np.empty_like(src)]
    for size in box_sizes(sigma):
        if size > 1:
            dst = buffers[0] if src is not buffers[0] else buffers[1]
            _box_cols(src, dst, (size - 1) // 2)
            src = dst
    return src if src is not first else src.copy()   # a σ whose boxes are all 1 wide


def along_y(src: np.ndarray, sigma: float, nu: float, p: Plan, last: bool) -> np.ndarray:
    """The (c, h, w) planes blurred along y by σ > 0 (`nu`: its recursive coefficient)
    under plan `p`, into a new C-contiguous array (`src` is not written): float32 from the
    box passes; from the recursive filter float64, or after the `last` axis float32, cut
    to 8-bit steps."""
    if p.box:
        return _box_passes(np.ascontiguousarray(src, dtype=np.float32), sigma)
    buf = np.array(src, dtype=np.float64, order="C")   # a copy: the passes write it
    _iir_cols(buf, nu, IIR_STEPS)
    if not last:
        return buf
    out = np.empty(buf.shape, np.float32)
    _iir_store(buf, p.post, out)
    return out


def along_x(src: np.ndarray, sigma: float, nu: float, p: Plan, last: bool) -> np.ndarray:
    """along_y along x: the column kernels on a transposed copy (a transposed copy each
    way costs less than running sums along a row, which do not vectorise)."""
    cols = along_y(np.ascontiguousarray(src.transpose(0, 2, 1)), sigma, nu, p, last)
    return np.ascontiguousarray(cols.transpose(0, 2, 1))


def gaussian_blur(data: np.ndarray, sx: float, sy: float) -> np.ndarray:
    """Blur the (4, h, w) planes by device deviations sx (along x) and sy (along y) into
    a new float32 array, in this process."""
    if sx <= 0 and sy <= 0:
        return np.array(data, dtype=np.float32)
    p = plan(sx, sy)
    out = data
    if sx > 0:
        out = along_x(out, sx, p.nu_x, p, last=sy <= 0)
    if sy > 0:
        out = along_y(out, sy, p.nu_y, p, last=True)
    return out
