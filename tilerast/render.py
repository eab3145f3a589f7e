"""The recipe: CommandList in, pixels out, one call per stage.

Input: a `CommandList`, a `Viewport` and `RenderSettings`. Output: a `RenderResult` with the
(H, W, 4) uint8 straight-alpha RGBA image, per-stage timings and per-tile counters.

    setup_commands -> bin_commands -> raster+resolve (in-process, or on a TilePool)
"""
from __future__ import annotations

import os
import time
from dataclasses import dataclass, field

import numpy as np

from . import color
from .bin import Bins, bin_commands, tile_costs, tile_grid
from .blend import new_tile_state
from .commands import CommandList
from .limits import DEFAULT_MAX_PIXELS, DEFAULT_TILE_SIZE, MAX_SAMPLE_RATE, MAX_TILE_SIZE, \
    MIN_TILE_SIZE
from .raster_tri import new_stencil
from .setup import SetupScene, layer_depth, max_canvas_check, setup_commands
from .tile import raster_tiles
from .viewport import Viewport

# Below this estimated work (bin.tile_costs: about 4 us a unit) a render stays in-process: the
# pool's dispatch costs a few milliseconds, more than such a frame takes.
IN_PROCESS_COST = 4000.0
# A pool that has not forked yet (a batch's, before its first frame) first pays its fork,
# 30-50 ms for a parent with numba loaded; ten times the in-process threshold (40,000 units,
# about 0.16 s of work at 4 us a unit) is where two workers' saving repays it.
COLD_POOL_FACTOR = 10.0
# A pool made for one frame also forks its workers, they take their copy-on-write page faults,
# and it tears them down: about 0.1 s of CPU on 2 CPUs, some 25,000 units. Two workers save
# half the work at best (when the other CPU is idle), so it pays from about twice that, and
# loses when the CPUs are shared. Measured on 2 CPUs: d_image8x at 4096^2 (56,000 units)
# rasterized in 0.14-0.19 s in-process against 0.31-0.41 s on such a pool while another
# process kept one CPU busy (and 0.16-0.19 s against 0.2 s when both were idle, before the
# texel-centre shortcut); b_tris10k at 1024^2 (62,000 units): 0.18 s against 0.22 s.
OWN_POOL_COST = 100_000.0


@dataclass(frozen=True)
class RenderSettings:
    sample_rate: int = 4
    tile_size: int = DEFAULT_TILE_SIZE
    workers: int | None = None          # None: one per CPU
    color_space: str = "linear"
    background: tuple[float, float, float, float] = (0.0, 0.0, 0.0, 0.0)  # straight sRGB
    max_pixels: int = DEFAULT_MAX_PIXELS

    def validated(self) -> "RenderSettings":
        if not 1 <= self.sample_rate <= MAX_SAMPLE_RATE:
            raise ValueError(f"sample rate must be 1..{MAX_SAMPLE_RATE}, not {self.sample_rate}")
        if not MIN_TILE_SIZE <= self.tile_size <= MAX_TILE_SIZE:
            raise ValueError(f"tile size must be {MIN_TILE_SIZE}..{MAX_TILE_SIZE}, "
                             f"not {self.tile_size}")
        if self.workers is not None and self.workers < 1:
            raise ValueError("workers must be at least 1")
        color.check_color_space(self.color_space)
        return self

    @property
    def worker_count(self) -> int:
        return self.workers or os.cpu_count() or 1


@dataclass
class RenderResult:
    image: np.ndarray
    timings: dict = field(default_factory=dict)   # seconds per stage
    tile_size: int = DEFAULT_TILE_SIZE
    tiles_x: int = 0
    tiles_y: int = 0
    tile_counts: np.ndarray | None = None   # (tiles, 5): draws, partial, full, segments, cycles
    tile_worker: np.ndarray | None = None   # (tiles,) worker that drew each tile (0 in-process)
    workers_used: int = 1
    warnings: list = field(default_factory=list)   # one line each: what setup had to skip


@dataclass(frozen=True)
class RasterJob:
    """Everything a worker needs for one frame (all arrays: they go to shared memory)."""
    scene: SetupScene
    bins: Bins
    order: np.ndarray        # tile ids, heaviest first
    costs: np.ndarray        # estimated work per tile (bin.tile_costs), computed once
    background: np.ndarray   # (4,) float32 premultiplied blend space
    lut: np.ndarray
    sample_rate: int
    tile_size: int
    width: int
    height: int
    layers: int


def prepare(cl: CommandList, viewport: Viewport, settings: RenderSettings,
            timings: dict, warnings: list | None = None, paths=None) -> RasterJob:
    """Setup and binning; `paths`: a path_stream.PathStream that cl's builder fed, whose
    PATH setup is taken where it was made for this frame."""
    s = settings.validated()
    w, h = viewport.width, viewport.height
    max_canvas_check(w, h, s.max_pixels)
    t0 = time.perf_counter()
    paths = paths.result(cl) if paths is not None else None
    scene, stats = setup_commands(cl, viewport.get_matrix(), w, h, s.color_space,
                                  s.worker_count, paths)
    if stats.dropped_nonfinite and warnings is not None:
        warnings.append(f"{stats.dropped_nonfinite} triangles or lines with non-finite "
                        "coordinates (NaN or infinity) were skipped")
    t1 = time.perf_counter()
    bins = bin_commands(scene, w, h, s.tile_size, s.sample_rate, s.worker_count, paths)
    costs = tile_costs(bins, scene, s.tile_size)
    order = np.argsort(-costs, kind="stable").astype(np.int32)
    t2 = time.perf_counter()
    timings["setup"] = t1 - t0
    timings["bin"] = t2 - t1
    bg = color.to_blend_space(np.array([s.background]), s.color_space)[0]
    return RasterJob(scene, bins, order, costs, bg, color.encode_lut(s.color_space),
                     s.sample_rate, s.tile_size, w, h, layer_depth(scene.draw_op) + 1)


def raster_in_process(job: RasterJob, out: np.ndarray, counts: np.ndarray) -> None:
    st = new_stencil(job.tile_size, job.sample_rate)
    ts = new_tile_state(job.layers, job.tile_size, job.sample_rate)
    raster_tiles(job.order, job.scene, job.bins, st, ts, job.sample_rate, job.tile_size,
                 job.width, job.height, job.background, job.lut, out, counts)


def render_commands(cl: CommandList, viewport: Viewport,
                    settings: RenderSettings = RenderSettings(), pool=None,
                    timings: dict | None = None, copy_frame: bool = True,
                    paths=None) -> RenderResult:
    """Render `cl` as seen through `viewport`: in-process, on `pool` (a TilePool), or on a pool
    of `settings.workers` made for this frame only, when the frame repays forking one.
    copy_frame=False lets a frame from `pool` be a view of its arena, valid until the pool's
    next frame (a pool made for this frame hands its frame over without a copy anyway).
    `paths`: the path_stream.PathStream cl's builder fed, if any (see prepare)."""
    from .pool import TilePool  # the pool forks this module's kernels; import it on demand

    timings = {} if timings is None else timings
    warnings: list = []
    job = prepare(cl, viewport, settings, timings, warnings, paths)
    tiles_x, tiles_y = tile_grid(job.width, job.height, job.tile_size)
    t0 = time.perf_counter()
    cost = float(job.costs.sum())
    warm = pool is not None and pool.started
    need = IN_PROCESS_COST if warm else (IN_PROCESS_COST * COLD_POOL_FACTOR if pool is not None
                                         else OWN_POOL_COST)
    workers = pool.workers if pool is not None else settings.worker_count
    if workers > 1 and cost >= need:
        if pool is not None:
            image, counts, worker = pool.raster(job, copy=copy_frame)
        else:
            with TilePool(workers) as own:
                image, counts, worker = own.raster(job, copy=False)
        used = workers
    else:
        image = np.zeros((job.height, job.width, 4), np.uint8)
        counts = np.zeros((tiles_x * tiles_y, 5), np.int64)
        raster_in_process(job, image, counts)
        worker = np.zeros(tiles_x * tiles_y, np.int16)
        used = 1
    timings["raster"] = time.perf_counter() - t0
    return RenderResult(image, dict(timings), job.tile_size, tiles_x, tiles_y, counts, worker,
                        used, warnings)
