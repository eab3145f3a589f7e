"""One tilerast render split into its stages, for the benchmarks (bench only).

Input: an SVG path, the output size, sample rate, tile size and a pool (or None for one
worker). Output: `staged_render` returns the image and a dict of seconds per stage:
parse, flatten, setup, bin, raster (raster + resolve), encode (PNG, as the CLI writes it),
and render = flatten + setup + bin + raster, the figure compared with the peers' render
times (parse and encode are left out on both sides).
"""
from __future__ import annotations

import io
import time
from pathlib import Path

from frontend.api import render_scene
from frontend.svg import load_scene
from tilerast.png import write_png
from tilerast.render import RenderSettings

REPO = Path(__file__).resolve().parents[1]
SHARED = REPO.parent / "shared"
BENCH_SCENES = SHARED / "bench-scenes"
SEED_SVG = SHARED / "seed-svg"


def staged_render(svg: Path, size: int, n: int = 4, tile: int = 64, pool=None,
                  color_space: str = "linear", encode: bool = True):
    timings: dict = {}
    t0 = time.perf_counter()
    scene = load_scene(svg)
    timings["parse"] = time.perf_counter() - t0
    settings = RenderSettings(sample_rate=n, tile_size=tile, color_space=color_space,
                              workers=pool.workers if pool is not None else 1)
    r = render_scene(scene, size, size, settings, pool=pool, timings=timings, copy_frame=False)
    if encode:
        t0 = time.perf_counter()
        write_png(io.BytesIO(), r.image, settings.workers)   # as the CLI writes
        timings["encode"] = time.perf_counter() - t0
    timings["render"] = sum(timings[k] for k in ("flatten", "setup", "bin", "raster"))
    return r, timings
