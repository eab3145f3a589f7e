"""One filter blur in this process against the same blur cut into bands on a warm pool of
two workers (frontend.filters.bands), square planes of several sizes (bench only).

Why: POOL_PIXELS, the size from which a blur goes to the pool, is where the pool's cost
(the planes copied into its arena and out, a message to each worker per step, the
workers woken) falls below the second core's saving. Each size is checked for the same
bytes both ways.

Input: `--sizes` (default 128 256 384 512 1024 2048), `--sigma` (default 8; one under 2
runs the recursive filter), `--repeat` (default 3, the best of them is kept). Output
(stdout): per size the two times in ms and their ratio; first the cost of an empty band
step and of an 8x8 blur on the pool.

    python bench/filter_blur_pool.py [--sigma 1.5]
"""
from __future__ import annotations

import argparse
import os
import time

import numpy as np

from frontend.filters import bands
from frontend.filters.blur import gaussian_blur
from tilerast.pool import TilePool


def best(fn, repeat: int) -> float:
    times = []
    for _ in range(repeat):
        t0 = time.perf_counter()
        fn()
        times.append(time.perf_counter() - t0)
    return min(times)


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--sizes", type=int, nargs="+", default=[128, 256, 384, 512, 1024, 2048])
    ap.add_argument("--sigma", type=float, default=8.0)
    ap.add_argument("--repeat", type=int, default=3)
    a = ap.parse_args()
    bands.POOL_PIXELS = 0   # every blur below goes to the pool
    with TilePool(2) as pool:
        tiny = np.zeros((4, 8, 8), np.float32)
        bands.blur(tiny, a.sigma, a.sigma, pool)   # forks the workers, warms the kernels
        empty = best(lambda: pool.run_bands([(_nothing, 2, ())], {}, {"x": ((1,), np.int8)}),
                     20)
        small = best(lambda: bands.blur(tiny, a.sigma, a.sigma, pool), 20)
        print(f"loadavg {os.getloadavg()[0]:.1f}; σ {a.sigma}; an empty band step "
              f"{empty * 1e3:.2f} ms, an 8x8 blur on the pool {small * 1e3:.2f} ms")
        rng = np.random.default_rng(0)
        for n in a.sizes:
            d = rng.random((4, n, n), dtype=np.float32)
            assert np.array_equal(gaussian_blur(d, a.sigma, a.sigma),
                                  bands.blur(d, a.sigma, a.sigma, pool))
            here = best(lambda: gaussian_blur(d, a.sigma, a.sigma), a.repeat)
            there = best(lambda: bands.blur(d, a.sigma, a.sigma, pool), a.repeat)
            print(f"{n}²: in-process {here * 1e3:.1f} ms, pool {there * 1e3:.1f} ms, "
                  f"ratio {there / here:.2f}", flush=True)


def _nothing(v, band, bands_) -> None:
    pass


if __name__ == "__main__":
    main()
