"""The tile pool's workers' CPU time in one frame's raster: a pool forked at the frame
(TilePool's usual start: the frame's pages are faulted in by the raster) against one forked
before it (TilePool.start_for: the workers mapped the frame's pages first, populate).

Why: on a shared machine the raster's wall time says little; the workers' own CPU time
(utime + stime from /proc/PID/stat) moves only with the work they do. Each round renders
the same job on both pools, alternated, and the populate is given time to end before the
frame is sent (in the command it runs while the parent parses).

Input: scene names of ../shared/bench-scenes (default b_tris10k c_strokes2k), `--rounds`
(default 5), `--size` (default 4096). Output (stdout): per scene, the medians of the
workers' CPU ms in the raster for both pools, of their ratio, and the CPU the populate
took; /proc/loadavg per round.

    python bench/pool_populate.py [--rounds 5] [scene ...]
"""
from __future__ import annotations

import argparse
import os
import statistics
import time
from pathlib import Path

from frontend.api import output_size
from frontend.flatten import flatten_scene
from frontend.svg import load_scene
from tilerast.frame import RenderSettings, prepare
from tilerast.pool import TilePool
from tilerast.viewport import Viewport

SCENES = Path(__file__).resolve().parents[2] / "shared" / "bench-scenes"
TICK = os.sysconf("SC_CLK_TCK")


def cpu_ms(pids: list[int]) -> float:
    """utime + stime of the processes, in ms."""
    total = 0
    for pid in pids:
        fields = Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()
        total += int(fields[11]) + int(fields[12])
    return 1000.0 * total / TICK


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("scenes", nargs="*", default=["b_tris10k", "c_strokes2k"])
    ap.add_argument("--rounds", type=int, default=5)
    ap.add_argument("--size", type=int, default=4096)
    args = ap.parse_args()
    settings = RenderSettings(sample_rate=4, workers=2)
    for name in args.scenes:
        scene = load_scene(SCENES / f"{name}.svg")
        w, h = output_size(scene, args.size, args.size, None)
        vp = Viewport.fit(scene.width, scene.height, w, h)
        job = prepare(flatten_scene(scene, vp.scale), vp, settings, {})
        at_frame, early, populated, loads = [], [], [], []
        for _ in range(args.rounds):
            loads.append(Path("/proc/loadavg").read_text().split()[0])
            at_frame.append(_raster_cpu(TilePool(2), job))
            cpu, pop = _raster_cpu(TilePool(2), job, size=(w, h))
            early.append(cpu)
            populated.append(pop)
        print(f"{name}: workers' CPU in the raster, forked at the frame "
              f"{statistics.median(at_frame):.0f} ms, forked before it and populated "
              f"{statistics.median(early):.0f} ms (ratio "
              f"{statistics.median(e / a for e, a in zip(early, at_frame)):.2f}); the populate "
              f"{statistics.median(populated):.0f} ms; loadavg {' '.join(loads)}", flush=True)


def _raster_cpu(pool: TilePool, job, size=None):
    """The workers' CPU ms in one raster of job on a pool forked at the frame (size None:
    their time from the fork on, its copy-on-write faults included, as a command's own pool
    pays them in the raster), or forked before it by start_for(*size): then also the CPU
    its populate took before the frame."""
    pop = 0.0
    if size is not None:
        pool.start_for(*size)
        time.sleep(1.0)   # the populate ends meanwhile (in the command: during the parse)
        pop = cpu_ms(pool.pids())
    pool.raster(job, copy=False)
    spent = cpu_ms(pool.pids()) - pop
    pool.close()
    return spent if size is None else (spent, pop)


if __name__ == "__main__":
    main()
