"""The Python API: an SVG in, an (H, W, 4) uint8 straight-alpha RGBA numpy array out.

Input: an SVG path or bytes and render options. Output: `render_svg` returns the array;
`render_file` returns a `Rendered` with the array, the warnings and per-stage timings.

    from frontend.api import render_svg
    rgba = render_svg("drawing.svg", width=800, sample_rate=4)
"""
from __future__ import annotations

import math
import os
import sys
import time
from dataclasses import dataclass, field
from typing import TYPE_CHECKING

import numpy as np

from tilerast.commands import ImageFilter
from tilerast.render import RenderResult, RenderSettings, render_commands
from tilerast.setup import max_canvas_check
from tilerast.viewport import Viewport

from .blocks import needs_blocks, render_blocks
from .offscreen import Frame
from .flatten import flatten_scene
from .scene import Scene
from .svg import load_scene

if TYPE_CHECKING:   # a render on a pool is handed the pool; text is drawn where a file has it
    from tilerast.pool import TilePool

    from .text.fontdb import FontOptions


# While PATH draws are set up on a second thread during the flatten, the GIL changes hands
# every 0.5 ms instead of 5: that thread holds it only for short steps between its kernels,
# and each step waited up to a whole interval (bench/RESULTS.md, "Measurements behind
# constants").
STREAM_SWITCH_INTERVAL = 0.0005


@dataclass
class Rendered:
    image: np.ndarray
    result: RenderResult
    warnings: list = field(default_factory=list)
    timings: dict = field(default_factory=dict)


def _whole(v: float) -> int:
    # to nearest, halves up, as resvg and CairoSVG size a fractional width="487.211px" (487)
    return max(1, math.floor(v + 0.5))


def output_size(scene: Scene, width: int | None, height: int | None,
                scale: float | None) -> tuple[int, int]:
    """The output's pixel size: width and/or height as given (the other from the aspect
    ratio), or the SVG's own size times scale (1 by default); each rounded to nearest."""
    w0, h0 = scene.width, scene.height
    if scale is not None and (width or height):
        raise ValueError("scale cannot be combined with width or height")
    if width and height:
        return int(width), int(height)
    if width:
        return int(width), _whole(h0 * width / w0)
    if height:
        return _whole(w0 * height / h0), int(height)
    s = 1.0 if scale is None else float(scale)
    if not (s > 0 and math.isfinite(s)):
        raise ValueError(f"scale must be a positive number, not {scale}")
    return _whole(w0 * s), _whole(h0 * s)


def render_scene(scene: Scene, width: int, height: int, settings: RenderSettings,
                 image_filter: ImageFilter = ImageFilter.TRILINEAR, pool: TilePool | None = None,
                 timings: dict | None = None, copy_frame: bool = True,
                 progress=None) -> RenderResult:
    """Fit the scene's canvas into width x height (aspect kept, centred) and render it.
    copy_frame=False: a frame from `pool` may stay in its arena until the pool's next frame.
    progress(tiles, total): tilerast.pool.TilePool.raster's, on a pool's frame."""
    timings = {} if timings is None else timings
    settings = settings.validated()
    max_canvas_check(width, height, settings.max_pixels)   # before flattening allocates
    viewport = Viewport.fit(scene.width, scene.height, width, height)
    huge = needs_blocks(width, height)   # more than one frame: rendered in blocks
    # with more than one worker, PATH draws are set up and binned on a second thread while
    # the rest of the scene is flattened (tilerast.path_stream; it imports queue, threading)
    stream = None
    if settings.worker_count > 1 and not huge:
        from tilerast.path_stream import PathStream
        stream = PathStream(viewport.get_matrix(), width, height, settings.sample_rate,
                            settings.tile_size)
    # with more than one worker and no pool given, a pool for this frame, made and forked
    # only if the flatten uses it (a filter blur large enough, frontend.filters.bands); the
    # frame is then drawn on its warm workers
    own = _PoolOnDemand(settings.worker_count) \
        if pool is None and settings.worker_count > 1 and not huge else None
    try:
        t0 = time.perf_counter()
        switch = sys.getswitchinterval()
        try:
            if stream is not None:
                sys.setswitchinterval(STREAM_SWITCH_INTERVAL)
            frame = Frame.of(viewport, settings)
            commands = flatten_scene(scene, viewport.scale, image_filter=image_filter,
                                     workers=settings.worker_count, on_paths=stream,
                                     frame=frame, pool=pool or own)
        except BaseException:
            if stream is not None:
                stream.close()
            raise
        finally:
            sys.setswitchinterval(switch)
        timings["flatten"] = time.perf_counter() - t0
        if huge:
            return render_blocks(commands, viewport, settings, pool, timings)
        if own is not None and own.pool is not None and own.pool.started:
            # closed below: its frame need not be copied
            return render_commands(commands, viewport, settings, own.pool, timings, False,
                                   stream, progress)
        return render_commands(commands, viewport, settings, pool, timings, copy_frame,
                               stream, progress)
    finally:   # its workers exit while the caller goes on (a failed frame's are gone)
        if own is not None and own.pool is not None:
            own.pool.close(wait=False)


class _PoolOnDemand:
    """A TilePool of `workers` made on first use of any of its attributes but `workers`, so
    that a frame whose flatten needs none never imports the pool (tests/test_lazy_imports).
    As the pool's own, it is usable only in the process that made it: a flatten part forked
    from it (frontend.flatten_parallel) makes no pool of its own."""

    def __init__(self, workers: int):
        self.workers = workers
        self.pool = None
        self._owner = os.getpid()

    @property
    def usable_here(self) -> bool:   # TilePool.usable_here of the pool it makes here
        return os.getpid() == self._owner

    def __getattr__(self, name):
        if self.pool is None:
            from tilerast.pool import TilePool
            self.pool = TilePool(self.workers)
        return getattr(self.pool, name)


def font_options(font_dirs=(), system_fonts: bool = True, font_family: str | None = None,
                 serif_family: str | None = None, sans_serif_family: str | None = None,
                 cursive_family: str | None = None, fantasy_family: str | None = None,
                 monospace_family: str | None = None) -> FontOptions:
    """The fonts text is drawn with: extra folders, whether the system's fonts are read,
    the default family and the families standing for the generic ones."""
    from .text.fontdb import FontOptions
    if isinstance(font_dirs, (str, bytes)) or hasattr(font_dirs, "__fspath__"):
        font_dirs = (font_dirs,)
    return FontOptions(tuple(os.fspath(d) for d in font_dirs), bool(system_fonts),
                       font_family or FontOptions.font_family, serif_family,
                       sans_serif_family, cursive_family, fantasy_family, monospace_family)


def render_file(source, *, width: int | None = None, height: int | None = None,
                scale: float | None = None, settings: RenderSettings = RenderSettings(),
                image_filter: ImageFilter = ImageFilter.TRILINEAR,
                pool: TilePool | None = None, copy_frame: bool = True,
                fonts: FontOptions | None = None, progress=None) -> Rendered:
    timings: dict = {}
    t0 = time.perf_counter()
    # with more workers, a large document's walk runs in the flatten, in parts
    scene = load_scene(source, fonts=fonts, parts=settings.worker_count)
    timings["parse"] = time.perf_counter() - t0
    w, h = output_size(scene, width, height, scale)
    result = render_scene(scene, w, h, settings, image_filter, pool, timings, copy_frame,
                          progress)
    return Rendered(result.image, result, list(scene.warnings) + result.warnings,
                    result.timings)


def render_svg(source, width: int | None = None, height: int | None = None, *,
               scale: float | None = None, sample_rate: int = 4, workers: int | None = 1,
               tile_size: int = 64, color_space: str = "linear",
               background=(0.0, 0.0, 0.0, 0.0),
               image_filter: ImageFilter = ImageFilter.TRILINEAR, **font_kwargs) -> np.ndarray:
    """Render an SVG file or bytes to an (H, W, 4) uint8 straight-alpha RGBA array.
    Font keywords (see `font_options`): font_dirs, system_fonts, font_family, serif_family,
    sans_serif_family, cursive_family, fantasy_family, monospace_family."""
    settings = RenderSettings(sample_rate=sample_rate, tile_size=tile_size, workers=workers,
                              color_space=color_space, background=tuple(background))
    return render_file(source, width=width, height=height, scale=scale, settings=settings,
                       image_filter=image_filter, fonts=font_options(**font_kwargs)).image


def render_for_conformance(svg_path: str, width: int, height: int, **font_kwargs
                           ) -> np.ndarray:
    """The conformance harness's renderer form: sRGB blending, 4x4 samples, transparent;
    font keywords as for `render_svg`."""
    return render_svg(svg_path, width, height, sample_rate=4, color_space="srgb",
                      **font_kwargs)
