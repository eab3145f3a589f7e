"""Viewer frame times: is the window live enough? (pytest-benchmark, not part of the test run)

Input: the seed illustration 05_lion.svg (../shared), a 1024x768 window on SDL's dummy
driver, a persistent pool of 2 workers (and, as the baseline in the same run, 1 worker:
in-process). Output: the median time of one viewer frame (render
through the pool, then the window composed) for
- an interactive frame: a drag step, drawn at 1x1 (target < 50 ms), and
- a refined frame: the view moved, drawn at 4x4 once input stopped (target < 250 ms),
with the per-stage split (setup, bin, raster) of the last frame in `extra_info`.

    python -m pytest bench/test_bench_viewer.py --benchmark-columns=median,min,max
"""
from __future__ import annotations

import os

os.environ.setdefault("SDL_VIDEODRIVER", "dummy")

import pygame
import pytest

from frontend.viewer import REFINE_DELAY, Viewer
from tests.shared_data import SEED_SVG, require

LION = SEED_SVG / "cmu462" / "illustration" / "05_lion.svg"
ROUNDS = 25          # medians of 25 frames: steady against the odd slow frame on a shared box


class Clock:
    def __init__(self) -> None:
        self.t = 0.0

    def __call__(self) -> float:
        return self.t


@pytest.fixture(scope="module", params=[2, 1], ids=["workers2", "workers1"])
def viewer(request):
    require(LION)
    pygame.display.init()
    clock = Clock()
    v = Viewer([LION], workers=request.param, size=(1024, 768), sample_rate=4, clock=clock)
    v.clock_ = clock
    v.pump()                  # flatten, warm the kernels, fork the pool
    yield v
    v.close()
    pygame.quit()


def _frame(v: Viewer, n: int, step: list[int]) -> None:
    """One frame after a 1 px drag step: at 1x1 while input is fresh, else refined."""
    step[0] = -step[0]        # back and forth, so the view stays where it is on average
    v.handle(pygame.event.Event(pygame.MOUSEBUTTONDOWN, pos=(500, 400), button=1))
    v.handle(pygame.event.Event(pygame.MOUSEMOTION, pos=(500 + step[0], 400), rel=(0, 0),
                                buttons=(1, 0, 0)))
    v.handle(pygame.event.Event(pygame.MOUSEBUTTONUP, pos=(500 + step[0], 400), button=1))
    if n > 1:
        v.clock_.t += REFINE_DELAY + 1.0
    assert v.render_if_needed() and v.frame_n == n


@pytest.mark.parametrize("n", [1, 4], ids=["interactive-1x1", "refined-4x4"])
def test_viewer_frame(benchmark, viewer, n):
    step = [1]
    for _ in range(3):        # both sample rates flattened, the pool's arena sized
        _frame(viewer, n, step)
    benchmark.pedantic(_frame, args=(viewer, n, step), rounds=ROUNDS, iterations=1)
    benchmark.extra_info.update({k: round(v * 1e3, 2) for k, v in
                                 viewer.result.timings.items()})
    benchmark.extra_info["workers_used"] = viewer.result.workers_used
    benchmark.extra_info["loadavg"] = open("/proc/loadavg").read().split()[:3]
