"""The recipe: CommandList in, pixels out, one call per stage.

Input: a `CommandList`, a `Viewport` and `RenderSettings`. Output: a `RenderResult` with the
(H, W, 4) uint8 straight-alpha RGBA image, per-stage timings and per-tile counters.

    setup_commands -> bin_commands (tilerast.frame.prepare) -> raster+resolve (in-process, or
    on a TilePool)
"""
from __future__ import annotations

import time
from dataclasses import dataclass, field

import numpy as np

from .bin import tile_grid
from .blend import new_tile_state
from .commands import CommandList
from .frame import RasterJob, RenderSettings, prepare   # noqa: F401 (RenderSettings: API)
from .limits import DEFAULT_TILE_SIZE
from .raster_tri import new_stencil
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
# loses when the CPUs are shared (bench/RESULTS.md, "Measurements behind constants").
OWN_POOL_COST = 100_000.0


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


def raster_in_process(job: RasterJob, out: np.ndarray, counts: np.ndarray,
                      scratch: dict | None = None) -> None:
    """`scratch`: a dict kept by a caller that renders frame after frame, where the stencil
    and tile state are kept for the next frame of the same tile size, sample rate and layer
    depth, as a pool worker keeps them (the kernels leave them ready for the next tile)."""
    key = (job.tile_size, job.sample_rate, job.layers)
    kept = None if scratch is None else scratch.get(key)
    if kept is None:
        kept = (new_stencil(job.tile_size, job.sample_rate),
                new_tile_state(job.layers, job.tile_size, job.sample_rate))
        if scratch is not None:
            scratch.clear()
            scratch[key] = kept
    st, ts = kept
    raster_tiles(job.order, job.scene, job.bins, st, ts, job.sample_rate, job.tile_size,
                 job.width, job.height, job.background, job.lut, out, counts, 0)


def render_commands(cl: CommandList, viewport: Viewport,
                    settings: RenderSettings = RenderSettings(), pool=None,
                    timings: dict | None = None, copy_frame: bool = True,
                    paths=None, progress=None) -> RenderResult:
    """Render `cl` as seen through `viewport`: in-process, on `pool` (a TilePool), or on a pool
    of `settings.workers` made for this frame only, when the frame repays forking one.
    copy_frame=False lets a frame from `pool` be a view of its arena, valid until the pool's
    next frame (a pool made for this frame hands its frame over without a copy anyway).
    `paths`: the path_stream.PathStream cl's builder fed, if any (see prepare).
    `progress(tiles, total)`: see TilePool.raster (a frame drawn in-process reports none)."""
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
            image, counts, worker = pool.raster(job, copy=copy_frame, progress=progress)
        else:
            # the pool forks this module's kernels (and imports multiprocessing): on demand
            from .pool import TilePool
            own = TilePool(workers)
            try:
                image, counts, worker = own.raster(job, copy=False, progress=progress)
            finally:   # its workers exit while the caller goes on (a failed frame's are gone)
                own.close(wait=False)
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
