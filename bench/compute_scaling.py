"""How much arithmetic two processes get done, against one, on this machine right now: the
ceiling on any 2-worker speed-up, whatever the renderer does.

Input: none. Output (stdout): the median time of one process running a fixed loop of
integer arithmetic (no memory traffic beyond the interpreter's own), the medians of two
processes running it at the same time, and the throughput ratio 2 * one / slower of two.
On a machine whose two CPUs are both fully its own the ratio is 2.0; a virtual machine whose
CPUs share host cores, or run slower when both are busy, shows less.

    python bench/compute_scaling.py
"""
from __future__ import annotations

import time

from at_once import at_once

ROUNDS = 9
LOOP = 2_000_000   # 0.2-0.4 s a round in CPython 3.11 on this machine, as fast as it ran


def _spin() -> None:
    x = 0
    for i in range(LOOP):
        x += i * i


def _median_spin() -> float:
    times = []
    for _ in range(ROUNDS):
        t = time.perf_counter()
        _spin()
        times.append(time.perf_counter() - t)
    return sorted(times)[ROUNDS // 2]


def main() -> None:
    one = _median_spin()
    two = sorted(at_once(_median_spin, [(), ()]))
    print(f"one process {one * 1e3:.0f} ms a round; two at once {two[0] * 1e3:.0f} and "
          f"{two[1] * 1e3:.0f} ms; throughput 2 * one / slower = {2 * one / two[1]:.2f}x")


if __name__ == "__main__":
    main()
