"""One huge canvas on a 2-worker LocalCluster: its time and every process's peak memory.

Input: a scene of ../shared/bench-scenes (default b_tris10k), `--size` (default 65,536: a
65,536 x 65,536 canvas, 4 Gpx, 16 GiB of RGBA), `--sample-rate` (default 4), `--tile-size`.
Output (stdout): `cat /proc/loadavg` before, the bands, the wall time of the render into a
tiled BigTIFF (frontend.dask_render.render_canvas), the file's size, and the peak resident
memory (ru_maxrss) of each worker process and of the client. The workers are started for the
run, so their peak is this render's.

    python bench/canvas_memory.py [--scene b_tris10k] [--size 65536]
"""
from __future__ import annotations

import argparse
import os
import resource
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
SCENES = ROOT.parent / "shared" / "bench-scenes"


def _peak_mib() -> float:
    return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024.0   # KiB on Linux


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--scene", default="b_tris10k")
    ap.add_argument("--size", type=int, default=65536)
    ap.add_argument("--sample-rate", type=int, default=4)
    ap.add_argument("--tile-size", type=int, default=64)
    ap.add_argument("--workers", type=int, default=2)
    a = ap.parse_args()
    from dask.distributed import Client, LocalCluster

    from frontend.batch_cli import _band_rows, _lcm
    from frontend.dask_render import render_canvas
    from frontend.batch import flatten_for
    from frontend.svg import load_scene
    from tilerast.band import band_rows
    from tilerast.render import RenderSettings
    from tilerast.tiff import TIFF_TILE
    from tilerast.viewport import Viewport
    scene = load_scene(SCENES / f"{a.scene}.svg")
    vp = Viewport.fit(scene.width, scene.height, a.size, a.size)
    settings = RenderSettings(sample_rate=a.sample_rate, tile_size=a.tile_size, workers=1)
    cl = flatten_for(scene, vp, settings)
    step = _lcm(a.tile_size, TIFF_TILE)
    bands = band_rows(a.size, step, max(step, _band_rows(a.size)))
    print("loadavg before:", open("/proc/loadavg").read().strip())
    print(f"{a.scene} at {a.size}x{a.size}, {a.sample_rate}x{a.sample_rate} samples, "
          f"{a.tile_size} px tiles: {len(bands)} bands of {bands[0][1]} rows")
    with LocalCluster(n_workers=a.workers, threads_per_worker=1, processes=True,
                      dashboard_address=":0") as cluster, Client(cluster) as client, \
            tempfile.TemporaryDirectory(prefix="tilerast-canvas-", dir=ROOT.parent) as tmp:
        client.wait_for_workers(a.workers)
        out = Path(tmp) / "canvas.tif"
        done = [0]

        def report(rows):
            done[0] += rows
            if done[0] % (a.size // 8) < rows:
                print(f"  {done[0]} rows, {time.perf_counter() - t0:.0f} s", flush=True)

        t0 = time.perf_counter()
        render_canvas(cl, vp, settings, client, out, bands, report)
        dt = time.perf_counter() - t0
        peaks = client.run(_peak_mib)
        size = out.stat().st_size
    print(f"wall {dt:.1f} s, {a.size * a.size / dt / 1e6:.1f} Mpx/s, TIFF {size / 2**20:.0f} MiB")
    for addr, mib in sorted(peaks.items()):
        print(f"worker {addr}: peak RSS {mib:.0f} MiB")
    print(f"client: peak RSS {_peak_mib():.0f} MiB")
    print("loadavg after:", open("/proc/loadavg").read().strip())


if __name__ == "__main__":
    os.environ.setdefault("NUMBA_CACHE_DIR", str(ROOT / ".numba_cache"))
    sys.path.insert(0, str(ROOT))
    main()
