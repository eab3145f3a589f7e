"""feTurbulence (Perlin turbulence and fractal noise, the spec's reference code) and
feDisplacementMap.

Input: the buffer size, where its pixel (0, 0) lies in device space relative to the user
space origin (`offset`), the device scale and the primitive's params. Output:
`turbulence(...)` -> (4, h, w) float32 premultiplied planes; `displacement(...)` moves
pixels of one buffer by the channels of another. The noise kernel has a naive twin in
tests/test_filters_kernels.py.

As resvg (crates/resvg/src/filter/turbulence.rs, displacement_map.rs): the lattice comes
from the spec's random generator seeded with `seed`; a pixel samples the noise at
((x + offset_x) / sx, (y + offset_y) / sy) in user units; fractal noise maps -1..1 to
0..1, turbulence sums |noise|; channels are 8-bit steps, straight, then premultiplied.
stitchTiles takes the buffer as the tile. The displacement reads the map's straight
channel c as an offset (c - 0.5) · scale, rounded to a whole pixel.
"""
from __future__ import annotations

import math

import numpy as np

from tilerast.jit import njit, njit_inline

RAND_M, RAND_A, RAND_Q, RAND_R = 2147483647, 16807, 127773, 2836
B_SIZE, PERLIN_N = 0x100, 0x1000


def _random(seed: int) -> int:
    # Rust's i32 `%` and `/` truncate toward zero; seeds stay positive here
    r = RAND_A * (seed % RAND_Q) - RAND_R * (seed // RAND_Q)
    return r + RAND_M if r <= 0 else r


def lattice(seed: int) -> tuple[np.ndarray, np.ndarray]:
    """The spec's init(): the permutation (2·256 + 2) and gradients (4, 2·256 + 2, 2)."""
    if seed <= 0:
        seed = -seed % (RAND_M - 1) + 1
    seed = min(seed, RAND_M - 1)
    sel = np.zeros(2 * B_SIZE + 2, np.int64)
    grad = np.zeros((4, 2 * B_SIZE + 2, 2), np.float64)
    for k in range(4):
        for i in range(B_SIZE):
            sel[i] = i
            for j in range(2):
                seed = _random(seed)
                grad[k, i, j] = ((seed % (2 * B_SIZE)) - B_SIZE) / B_SIZE
            s = math.sqrt(grad[k, i, 0] ** 2 + grad[k, i, 1] ** 2)
            grad[k, i] /= s
    for i in range(B_SIZE - 1, 0, -1):
        k = sel[i]
        seed = _random(seed)
        j = seed % B_SIZE
        sel[i], sel[j] = sel[j], k
    for i in range(B_SIZE + 2):
        sel[B_SIZE + i] = sel[i]
        grad[:, B_SIZE + i] = grad[:, i]
    return sel, grad


@njit_inline
def _noise2(ch, x, y, sel, grad, stitch, sw, sh, wx, wy):
    t = x + 4096.0
    bx0 = int(t)
    bx1 = bx0 + 1
    rx0 = t - int(t)
    rx1 = rx0 - 1.0
    t = y + 4096.0
    by0 = int(t)
    by1 = by0 + 1
    ry0 = t - int(t)
    ry1 = ry0 - 1.0
    if stitch:
        if bx0 >= wx:
            bx0 -= sw
        if bx1 >= wx:
            bx1 -= sw
        if by0 >= wy:
            by0 -= sh
        if by1 >= wy:
            by1 -= sh
    bx0 &= 0xff
    bx1 &= 0xff
    by0 &= 0xff
    by1 &= 0xff
    i = sel[bx0]
    j = sel[bx1]
    b00, b10, b01, b11 = sel[i + by0], sel[j + by0], sel[i + by1], sel[j + by1]
    sx = rx0 * rx0 * (3.0 - 2.0 * rx0)
    sy = ry0 * ry0 * (3.0 - 2.0 * ry0)
    u = rx0 * grad[ch, b00, 0] + ry0 * grad[ch, b00, 1]
    v = rx1 * grad[ch, b10, 0] + ry0 * grad[ch, b10, 1]
    a = u + sx * (v - u)
    u = rx0 * grad[ch, b01, 0] + ry1 * grad[ch, b01, 1]
    v = rx1 * grad[ch, b11, 0] + ry1 * grad[ch, b11, 1]
    b = u + sx * (v - u)
    return a + sy * (b - a)


@njit
def _turbulence(out, sel, grad, ox, oy, scx, scy, fx0, fy0, octaves, fractal, stitch):
    _, h, w = out.shape
    for y in range(h):
        for x in range(w):
            for ch in range(4):
                fx, fy = fx0, fy0
                sw = sh = wx = wy = 0
                if stitch:
                    if fx != 0.0:
                        lo, hi = math.floor(w * fx) / w, math.ceil(w * fx) / w
                        fx = lo if fx / lo < hi / fx else hi
                    if fy != 0.0:
                        lo, hi = math.floor(h * fy) / h, math.ceil(h * fy) / h
                        fy = lo if fy / lo < hi / fy else hi
                    sw, sh = int(w * fx + 0.5), int(h * fy + 0.5)
                    wx, wy = int(x * fx + 4096 + sw), int(y * fy + 4096 + sh)
                px = (x + ox) / scx * fx
                py = (y + oy) / scy * fy
                total, ratio = 0.0, 1.0
                for _ in range(octaves):
                    n = _noise2(ch, px, py, sel, grad, stitch, sw, sh, wx, wy)
                    total += (n if fractal else abs(n)) / ratio
                    px *= 2.0
                    py *= 2.0
                    ratio *= 2.0
                    if stitch:
                        sw *= 2
                        wx = 2 * wx - 4096
                        sh *= 2
                        wy = 2 * wy - 4096
                v = (total * 255.0 + 255.0) / 2.0 if fractal else total * 255.0
                out[ch, y, x] = math.floor(min(max(v, 0.0), 255.0) + 0.5) / 255.0


def turbulence(h: int, w: int, offset, scale, p: dict) -> np.ndarray:
    out = np.zeros((4, h, w), np.float64)
    if scale[0] < 1e-12 or scale[1] < 1e-12:
        return out.astype(np.float32)
    sel, grad = lattice(p["seed"])
    _turbulence(out, sel, grad, float(offset[0]), float(offset[1]), float(scale[0]),
                float(scale[1]), float(p["fx"]), float(p["fy"]), int(p["octaves"]),
                bool(p["fractal"]), bool(p["stitch"]))
    out[:3] *= out[3]
    return out.astype(np.float32)


def displacement(src: np.ndarray, dmap: np.ndarray, sx: float, sy: float,
                 p: dict) -> np.ndarray:
    """`dmap` is the (4, h, w) map as resvg reads it (premultiplied, though its docs say
    straight); sx, sy are the scale in device pixels, which resvg multiplies by the scale
    once more (kept: the references show it). The result takes src at the moved position,
    transparent where that falls outside."""
    _, h, w = src.shape
    ys, xs = np.mgrid[0:h, 0:w]
    dx = dmap[p["x"]] - 0.5
    dy = dmap[p["y"]] - 0.5
    # Rust's f32::round: half away from zero
    ox = np.sign(xs + dx * sx * p["scale"]) * np.floor(np.abs(xs + dx * sx * p["scale"]) + 0.5)
    oy = np.sign(ys + dy * sy * p["scale"]) * np.floor(np.abs(ys + dy * sy * p["scale"]) + 0.5)
    ox, oy = ox.astype(np.int64), oy.astype(np.int64)
    ok = (ox >= 0) & (ox < w) & (oy >= 0) & (oy < h)
    out = np.zeros(src.shape, np.float32)
    out[:, ok] = src[:, oy[ok], ox[ok]]
    return out
