"""feGaussianBlur spread over the render's worker pool, band by band.

Input: (4, h, w) float32 premultiplied planes, the device deviations sx, sy, and the
render's `tilerast.pool.TilePool` or None. Output: `blur(data, sx, sy, pool)` -> the
blurred planes, a new array with the bytes of `blur.gaussian_blur(data, sx, sy)` for
every pool, worker count and band count.

How: one `TilePool.run_bands` call of two steps over the planes copied into the pool's
arena. The x step cuts the rows into bands: a worker takes a band, blurs its rows
(transposed, through the column kernels) and writes them to the middle buffer. The y
step then cuts the columns into bands, each blurred along y into the output. Every output
pixel is summed from its own row or column in the same order as in one piece
(frontend.filters.blur), so the cut changes no byte. The middle buffer never leaves the
arena.

When: only for planes of at least POOL_PIXELS pixels, on a pool this process owns with
more than one worker; smaller blurs stay in this process, where copying the planes in
and out of the arena and waking the workers would cost more than the second core saves.
"""
from __future__ import annotations

import numpy as np

from .blur import Plan, along_x, along_y, gaussian_blur, plan

# Below this many pixels (a 512² layer) a blur stays in-process: at 256² the pool lost
# (14.0 ms in-process, 15.1 ms on a warm pool of two), from 384² up it won (512²: 67.6 ->
# 46.2 ms; bench/filter_blur_pool.py, bench/RESULTS.md "Filter blurs on the pool"), and
# 512² keeps a margin for a busier machine; a cold pool first forks (30-50 ms).
POOL_PIXELS = 1 << 18
# Bands per worker and step: more than one, so that a worker slowed by other load leaves
# the rest of its share to the others (they claim bands from a shared counter).
BANDS_PER_WORKER = 4
_warm = False


def _cut(n: int, band: int, bands: int) -> tuple[int, int]:
    return n * band // bands, n * (band + 1) // bands


def _x_band(v: dict, band: int, bands: int, sx: float, p: Plan, dst: str) -> None:
    src = v["src"]
    i0, i1 = _cut(src.shape[1], band, bands)
    v[dst][:, i0:i1, :] = along_x(src[:, i0:i1, :], sx, p.nu_x, p, last=dst == "out")


def _y_band(v: dict, band: int, bands: int, sy: float, p: Plan, src_name: str) -> None:
    src = v[src_name]
    j0, j1 = _cut(src.shape[2], band, bands)
    v["out"][:, :, j0:j1] = along_y(src[:, :, j0:j1], sy, p.nu_y, p, last=True)


def on_pool(shape, pool) -> bool:
    """Whether a blur of planes of `shape` goes to `pool`."""
    return (pool is not None and pool.workers > 1 and pool.usable_here
            and shape[1] * shape[2] >= POOL_PIXELS)


def blur(data: np.ndarray, sx: float, sy: float, pool=None) -> np.ndarray:
    """gaussian_blur(data, sx, sy), on `pool`'s workers where it repays them."""
    global _warm
    if (sx <= 0 and sy <= 0) or not on_pool(data.shape, pool):
        return gaussian_blur(data, sx, sy)
    if not _warm:   # the kernels loaded here first: workers forked from now on start warm
        tiny = np.zeros((1, 2, 2), np.float32)
        gaussian_blur(tiny, 1.0, 2.0)
        gaussian_blur(tiny, 1.0, 1.0)
        _warm = True
    c, h, w = data.shape
    p = plan(sx, sy)
    steps = []
    if sx > 0:
        steps.append((_x_band, min(h, pool.workers * BANDS_PER_WORKER),
                      (sx, p, "mid" if sy > 0 else "out")))
    if sy > 0:
        steps.append((_y_band, min(w, pool.workers * BANDS_PER_WORKER),
                      (sy, p, "mid" if sx > 0 else "src")))
    # between the axes the recursive filter keeps float64 (as gaussian_blur does)
    mid = {"mid": ((c, h, w), np.float32 if p.box else np.float64)} if sx > 0 and sy > 0 \
        else {}
    src = np.ascontiguousarray(data, dtype=np.float32)
    return pool.run_bands(steps, {"src": src}, {"out": ((c, h, w), np.float32)}, mid)["out"]
