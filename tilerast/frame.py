"""A frame's settings and its prepared job: what the in-process raster and a TilePool's
workers draw.

Input: a `CommandList`, a `Viewport` and `RenderSettings`. Output: `prepare` runs setup and
binning and returns the `RasterJob` (every array a worker needs). tilerast.render drives it;
tilerast.pool draws it (and its warm-up frame) without importing tilerast.render.
"""
from __future__ import annotations

import time
from dataclasses import dataclass

import numpy as np

from . import color
from .bin import Bins, bin_commands, tile_costs
from .commands import CommandList
from .cpus import usable_cpus
from .limits import DEFAULT_MAX_PIXELS, DEFAULT_TILE_SIZE, MAX_SAMPLE_RATE, MAX_TILE_SIZE, \
    MIN_TILE_SIZE
from .setup import SetupScene, layer_depth, max_canvas_check, max_side_check, setup_commands
from .viewport import Viewport


@dataclass(frozen=True)
class RenderSettings:
    sample_rate: int = 4
    tile_size: int = DEFAULT_TILE_SIZE
    workers: int | None = None          # None: one per CPU this process may use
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
        return self.workers or usable_cpus()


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


# the background in the blend space, by (straight colour, colour space): the same few values
# for every frame of a batch, where converting one took a tenth of a small icon's setup
_backgrounds: dict = {}


def _blend_background(rgba: tuple, color_space: str) -> np.ndarray:
    key = (tuple(rgba), color_space)
    bg = _backgrounds.get(key)
    if bg is None:
        bg = _backgrounds[key] = color.to_blend_space(np.array([key[0]]), color_space)[0]
    return bg


def prepare(cl: CommandList, viewport: Viewport, settings: RenderSettings,
            timings: dict, warnings: list | None = None, paths=None) -> RasterJob:
    """Setup and binning; `paths`: a path_stream.PathStream that cl's builder fed, whose
    PATH setup is taken where it was made for this frame."""
    s = settings.validated()
    w, h = viewport.width, viewport.height
    max_canvas_check(w, h, s.max_pixels)
    max_side_check(w, h)
    t0 = time.perf_counter()
    paths = paths.result(cl) if paths is not None else None
    world_to_canvas, origin = viewport.snap_frame()
    scene, stats = setup_commands(cl, world_to_canvas, w, h, s.color_space, s.worker_count,
                                  paths, origin)
    if stats.dropped_nonfinite and warnings is not None:
        warnings.append(f"{stats.dropped_nonfinite} triangles or lines with non-finite "
                        "coordinates (NaN or infinity) were skipped")
    t1 = time.perf_counter()
    bg = _blend_background(s.background, s.color_space).copy()
    bins = bin_commands(scene, w, h, s.tile_size, s.sample_rate, s.worker_count, paths,
                        clear=not bg.any())
    costs = tile_costs(bins, scene, s.tile_size)
    order = np.argsort(-costs, kind="stable").astype(np.int32)
    t2 = time.perf_counter()
    timings["setup"] = t1 - t0
    timings["bin"] = t2 - t1
    return RasterJob(scene, bins, order, costs, bg, color.encode_lut(s.color_space),
                     s.sample_rate, s.tile_size, w, h, layer_depth(scene.draw_op) + 1)
