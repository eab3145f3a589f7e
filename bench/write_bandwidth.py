"""How much faster two processes write a 4096^2 RGBA frame than one: the bound on a_rect's
2-worker speed-up, whose frame is one opaque rectangle (64 MB of pixel writes).

Input: none. Output (stdout): the median time of one process filling the whole frame in a
shared mapping (as the pool's arena is), of two processes each filling half of it at the
same time, and their ratio. numpy's fill is a plain store loop, as the resolve's is.

    python bench/write_bandwidth.py
"""
from __future__ import annotations

import mmap
import multiprocessing as mp
import time

import numpy as np

PIXELS = 4096 * 4096
ROUNDS = 15


def _median_fill(frame: np.ndarray) -> float:
    times = []
    for i in range(ROUNDS):
        t = time.perf_counter()
        frame.fill(i)
        times.append(time.perf_counter() - t)
    return sorted(times)[ROUNDS // 2]


def _half(frame, index, start, results) -> None:
    start.wait()
    half = len(frame) // 2
    results.put(_median_fill(frame[index * half:(index + 1) * half]))


def main() -> None:
    arena = mmap.mmap(-1, PIXELS * 4)
    frame = np.ndarray(PIXELS, np.uint32, buffer=arena)
    frame.fill(1)   # every page mapped before timing
    one = _median_fill(frame)
    ctx = mp.get_context("fork")
    results, start = ctx.Queue(), ctx.Event()
    procs = [ctx.Process(target=_half, args=(frame, i, start, results)) for i in range(2)]
    for p in procs:
        p.start()
    start.set()
    two = max(results.get() for _ in procs)
    for p in procs:
        p.join()
    print(f"one process, whole frame: {one * 1e3:.1f} ms; two processes, half each at once: "
          f"{two * 1e3:.1f} ms; speed-up {one / two:.2f}")


if __name__ == "__main__":
    main()
