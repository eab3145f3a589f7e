"""Where a small file's time goes in directory mode: CPU per stage, and inside the workers.

Input: `--files N` icons made as batch_throughput.make_icons makes them, rendered `--width`
px wide. Output (stdout), measured in CPU time (time.process_time: on a shared machine wall
time measures the share this process got):
- per stage, in this process, the mean CPU ms a file over a second pass (the first loads
  what a file meets first), each stage called as a file worker calls it (batch.render_job):
  parse and resolve, flatten, setup and binning, raster, PNG written; and the sources that
  cost most over that pass;
- with `--workers K`: `run_batch` as directory mode runs it, each file worker under cProfile
  (CPU time), the parent's CPU during the batch, and the workers' profile, cumulative, top
  `--top` rows (IPC, kernel loads after the fork, the pipeline).

    python bench/batch_profile.py [--files 300] [--width 64] [--workers 2] [--top 30]
"""
from __future__ import annotations

import argparse
import cProfile
import collections
import glob
import os
import pstats
import resource
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


def stages(jobs, width: int) -> None:
    import numpy as np

    from frontend.api import output_size
    from frontend.batch import flatten_for, reference_folder
    from frontend.svg import load_scene
    from tilerast.png import write_png_atomic
    from tilerast.render import RenderSettings, prepare, raster_in_process
    from tilerast.viewport import Viewport
    s = RenderSettings(workers=1)
    total, per_source = collections.defaultdict(float), collections.defaultdict(float)
    clock = time.process_time
    scratch: dict = {}   # kept from file to file, as a file worker keeps it
    for rnd in range(2):
        for src, dst in jobs:
            t = [clock()]
            scene = load_scene(src, base_dir=reference_folder(src))
            t.append(clock())
            w, h = output_size(scene, width, None, None)
            vp = Viewport.fit(scene.width, scene.height, w, h)
            cl = flatten_for(scene, vp, s)
            t.append(clock())
            job = prepare(cl, vp, s, {}, [])
            t.append(clock())
            image = np.zeros((h, w, 4), np.uint8)
            raster_in_process(job, image, np.zeros((len(job.bins.tri_off) - 1, 5), np.int64),
                              scratch)
            t.append(clock())
            write_png_atomic(image, dst.with_name(f"{dst.stem}.{rnd}.png"))
            t.append(clock())
            if rnd:
                for k, a, b in zip(("parse", "flatten", "setup+bin", "raster", "png"), t, t[1:]):
                    total[k] += b - a
                per_source[src.name.split("_", 1)[1]] += t[-1] - t[0]
    n = len(jobs)
    print("CPU ms a file:", ", ".join(f"{k} {v / n * 1e3:.2f}" for k, v in total.items()),
          f"| all {sum(total.values()) / n * 1e3:.2f}")
    print("costliest sources (CPU ms over all their copies):")
    for name, v in sorted(per_source.items(), key=lambda kv: -kv[1])[:10]:
        print(f"  {name:40s} {v * 1e3:8.1f}")


def in_workers(jobs, width: int, workers: int, top: int, tmp: Path) -> None:
    import tilerast.pool as pool
    from frontend import batch
    from tilerast.render import RenderSettings

    def parent_messages(conn):   # tilerast.pool.parent_messages, profiled until the end
        prof = cProfile.Profile(time.process_time)
        prof.enable()
        while True:
            try:
                msg = conn.recv()
            except (EOFError, OSError):
                msg = None
            if msg is None:
                prof.disable()
                prof.dump_stats(tmp / f"worker.{os.getpid()}.prof")
                os._exit(0)
            yield msg

    pool.parent_messages = parent_messages
    opts = batch.Options(RenderSettings(workers=workers), width=width)
    batch.warm_up()
    before = resource.getrusage(resource.RUSAGE_SELF)
    t0 = time.perf_counter()
    summary = batch.run_batch([(s, d.with_name(d.stem + ".w.png")) for s, d in jobs], opts)
    after = resource.getrusage(resource.RUSAGE_SELF)
    kids = resource.getrusage(resource.RUSAGE_CHILDREN)
    parent = after.ru_utime - before.ru_utime + after.ru_stime - before.ru_stime
    print(f"\nrun_batch, {workers} workers: {summary.line()}; wall {time.perf_counter() - t0:.2f} s,"
          f" parent CPU {parent:.3f} s, workers' CPU {kids.ru_utime + kids.ru_stime:.2f} s")
    pstats.Stats(*glob.glob(str(tmp / "worker.*.prof"))).sort_stats("cumulative").print_stats(top)


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--files", type=int, default=300)
    ap.add_argument("--width", type=int, default=64)
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--top", type=int, default=30)
    a = ap.parse_args()
    from batch_throughput import make_icons

    from frontend.batch import find_jobs, warm_up
    with tempfile.TemporaryDirectory(prefix="tilerast-profile-") as tmp:
        tmp = Path(tmp)
        make_icons(tmp / "icons", a.files)
        jobs, _ = find_jobs([str(tmp / "icons")], tmp / "out")
        print(time.strftime("%Y-%m-%d %H:%M:%S UTC", time.gmtime()), "loadavg",
              open("/proc/loadavg").read().strip())
        warm_up()
        stages(jobs, a.width)
        if a.workers > 1:
            in_workers(jobs, a.width, a.workers, a.top, tmp)


if __name__ == "__main__":
    os.environ.setdefault("NUMBA_CACHE_DIR", str(ROOT / ".numba_cache"))
    sys.path[:0] = [str(ROOT), str(ROOT / "bench")]
    main()
