"""How much faster two processes write a 4096^2 RGBA frame than one: the bound on a_rect's
2-worker speed-up, whose frame is one opaque rectangle (64 MB of pixel writes).

Input: none. Output (stdout): the median time of one process filling the whole frame in a
shared mapping (as the pool's arena is), of two processes each filling half of it at the
same time, and their ratio. numpy's fill is a plain store loop, as the resolve's is.

    python bench/write_bandwidth.py
"""
from __future__ import annotations

import mmap
import time

import numpy as np

from at_once import at_once

PIXELS = 4096 * 4096
ROUNDS = 15


def _median_fill(frame: np.ndarray) -> float:
    times = []
    for i in range(ROUNDS):
        t = time.perf_counter()
        frame.fill(i)
        times.append(time.perf_counter() - t)
    return sorted(times)[ROUNDS // 2]


def _half(frame, index) -> float:
    half = len(frame) // 2
    return _median_fill(frame[index * half:(index + 1) * half])


def main() -> None:
    arena = mmap.mmap(-1, PIXELS * 4)
    frame = np.ndarray(PIXELS, np.uint32, buffer=arena)
    frame.fill(1)   # every page mapped before timing
    one = _median_fill(frame)
    two = max(at_once(_half, [(frame, 0), (frame, 1)]))
    print(f"one process, whole frame: {one * 1e3:.1f} ms; two processes, half each at once: "
          f"{two * 1e3:.1f} ms; speed-up {one / two:.2f}")


if __name__ == "__main__":
    main()
