"""Directory mode: many SVG files rendered at once, a whole file per worker.

Input: the inputs of `tilerast render` (directories, glob patterns, files, or a list of
paths from --jobs-from) and an output folder; the render options. Output: one PNG per input,
at the input's path relative to its root (a directory, a pattern's folder, the list's common
folder; frontend.batch_jobs finds them), and a `Summary` (done, failed with their one-line
errors, skipped, seconds).

How it is run (`run_batch`): the parent loads the kernels by rendering a tiny drawing, then
forks a pool of file workers once for the whole batch. Each worker parses, flattens, sets up
and bins a whole file itself and, where the cost model (tilerast.bin.tile_costs) puts the
frame below `POOL_COST`, rasterizes it in-process and writes its PNG (beside its destination,
renamed into place); files go out in chunks and only a few words of metadata a file come
back, one message a chunk (frontend.batch_pool). A file above it comes back as
its flattened frame (`Deferred`: the CommandList and viewport, so it is parsed and flattened
once) and is rendered after the small ones by the parent through one TilePool of all the
workers, as a single large file is (past DEFER_BYTES of held frames, it is parsed again
there instead). A frame of more than one block renders in blocks (frontend.blocks). A worker
that dies fails the file it was drawing (the others of its share go to the next worker);
Ctrl-C kills the workers at once.
"""
from __future__ import annotations

import os
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING

# the inputs' side, named here too: the API is frontend.batch
from .batch_jobs import SUFFIXES, BatchUsageError, find_jobs, is_pattern  # noqa: F401
from .batch_pool import FilePool, clean_temporaries, one_line  # noqa: F401 (API too)

if TYPE_CHECKING:   # numpy and the kernels are imported where a file is rendered
    from tilerast.frame import RenderSettings

    from .text.fontdb import FontOptions

# Above this estimated cost (units of about 4 us, tilerast.bin.tile_costs) a file is worth the
# tile pool: about 1 s of work, where a lone worker finishing it would leave the others idle
# at the end of a batch (a small icon is 100-2,000 units).
POOL_COST = 250_000.0
# The deferred files' frames (CommandLists) the parent keeps until the tile pool's turn, in
# pickled bytes: beyond it a large file is parsed and flattened again there rather than held
# (a 1 s file's frame is a few MiB to some tens; a batch of many stays within memory).
DEFER_BYTES = 512 << 20
# The warm-up drawing: what small icons use most (plain and translucent fills batched, a
# concave polygon's tessellation, a gradient, strokes, a hairline, an embedded image drawn
# smaller than its pixels), so that the kernels are loaded once before the file workers fork;
# a kernel first met in a worker loads there, in each worker again (40-170 ms apiece, which
# was 0.34 s of CPU a worker over 300 icons before the fills, triangles and image were here).
_WARM_SVG = ('<svg xmlns="http://www.w3.org/2000/svg" xmlns:xlink="http://www.w3.org/1999/xlink"'
             ' width="16" height="16">'
             '<linearGradient id="g"><stop offset="0" stop-color="red"/>'
             '<stop offset="1" stop-color="blue"/></linearGradient>'
             '<rect width="16" height="16" fill="url(#g)"/>'
             '<rect x="2" y="2" width="5" height="5" fill="#0a0"/>'
             '<polygon points="1,1 15,2 8,8 14,14 2,13" fill="#00f" fill-opacity="0.7"/>'
             '<polygon points="3,9 6,15 1,15" fill="#f0f"/>'
             '<path d="M1 1 C 5 9 9 1 15 15" stroke="black" fill="none"/>'
             '<line x1="0" y1="8" x2="16" y2="9" stroke="#000" stroke-width="0.2"/>'
             + "".join(f'<rect x="{i}" y="{i % 5}" width="1" height="2" fill="#{i:x}{i:x}0"/>'
                       for i in range(16))   # a batch of plain fills (fill_batch.MIN_BATCH)
             + '<image x="8" y="0" width="2" height="2" xlink:href="data:image/png;base64,'
             'iVBORw0KGgoAAAANSUhEUgAAAAgAAAAICAYAAADED76LAAAAIklEQVR4XmNk+M/w/z/jfwbG/4wM2GmwPC5'
             'JRgagzDAwAQAxMmf1MFghVgAAAABJRU5ErkJggg=="/>'   # an 8 x 8 checkerboard
             '<circle cx="8" cy="8" r="4" fill="green" opacity="0.5"/></svg>').encode()


@dataclass(frozen=True)
class Options:
    """What every file of a batch is rendered with."""
    settings: RenderSettings
    width: int | None = None
    height: int | None = None
    scale: float | None = None
    image_filter: str = "trilinear"
    debug_tiles: bool = False
    fonts: FontOptions | None = None   # None: the defaults (api.font_options)


@dataclass
class Summary:
    done: int = 0
    skipped: int = 0
    failed: list = field(default_factory=list)   # (source, one-line error)
    seconds: float = 0.0

    def line(self) -> str:
        return (f"{self.done} done, {len(self.failed)} failed, {self.skipped} skipped, "
                f"{self.seconds:.1f} s")


def render_job(src: Path, dst: Path, opts: Options, allow_defer: bool = False) -> dict:
    """Render one file in this process and write its PNG. Returns its metadata: status
    ("done", "failed", or "defer" when allow_defer and the frame is worth the tile pool:
    then "frame" holds what the parent renders it from, see `Deferred`), warnings, seconds."""
    import numpy as np

    from tilerast.png import write_png_atomic
    from tilerast.render import RenderResult, prepare, raster_in_process
    from tilerast.setup import max_canvas_check
    from tilerast.viewport import Viewport

    from .api import output_size
    from .blocks import needs_blocks
    from .svg import SvgError, load_scene
    t0 = time.perf_counter()
    try:
        scene = load_scene(src, base_dir=reference_folder(src), fonts=opts.fonts)
        w, h = output_size(scene, opts.width, opts.height, opts.scale)
        s = opts.settings
        max_canvas_check(w, h, s.max_pixels)
        vp = Viewport.fit(scene.width, scene.height, w, h)
        cl = flatten_for(scene, vp, s, opts.image_filter)
        warnings = list(scene.warnings)
        if needs_blocks(w, h):   # more than one frame: blocks, as a single render does
            return _blocks_or_defer(cl, vp, warnings, src, dst, opts, allow_defer, t0)
        job = prepare(cl, vp, s, {}, warnings)
        if allow_defer and float(job.costs.sum()) >= POOL_COST:
            return _deferred(cl, vp, warnings[:len(scene.warnings)], src)
        image = np.zeros((h, w, 4), np.uint8)
        counts = np.zeros((len(job.bins.tri_off) - 1, 5), np.int64)
        raster_in_process(job, image, counts, _scratch)
        if opts.debug_tiles:
            from tilerast.bin import tile_grid
            from tilerast.debug import tile_overlay
            tx, ty = tile_grid(w, h, s.tile_size)
            image = tile_overlay(image, RenderResult(image, {}, s.tile_size, tx, ty, counts,
                                                     np.zeros(tx * ty, np.int16)))
        write_png_atomic(image, dst)
    except (SvgError, ValueError, OSError, MemoryError) as e:
        return {"status": "failed", "src": str(src), "error": one_line(e),
                "seconds": time.perf_counter() - t0, "warnings": []}
    return {"status": "done", "src": str(src), "warnings": warnings,
            "seconds": time.perf_counter() - t0}


# The raster's stencil and tile state, kept from file to file (tilerast.render.raster_in_process)
_scratch: dict = {}
# The folders files were read from, resolved (symbolic links followed), by the name given:
# load_scene resolves each file's path for its relative <image> references, a few system
# calls a path component, where a batch's files share a few folders. Forgotten at the start
# of each batch (new_batch): a folder may have moved between two.
_resolved: dict = {}


def new_batch() -> None:
    """Forget the folders resolved by earlier batches of this process."""
    _resolved.clear()


def reference_folder(src: Path):
    """The folder `src`'s relative references are read from, as load_scene finds it (the
    resolved file's folder), resolved once per folder; None (load_scene's own) for a link."""
    if os.path.islink(src):
        return None
    folder = _resolved.get(src.parent)
    if folder is None:
        folder = _resolved[src.parent] = src.parent.resolve()
    return folder


@dataclass
class Deferred:
    """A file a worker parsed and flattened whose frame is worth the tile pool: the parent
    renders it from this (never parsing it again): its CommandList, viewport and the
    parser's and flattener's warnings."""
    commands: object   # tilerast.commands.CommandList
    viewport: object   # tilerast.viewport.Viewport
    warnings: list


def _deferred(cl, vp, warnings: list, src: Path) -> dict:
    return {"status": "defer", "src": str(src), "warnings": [], "seconds": 0.0,
            "frame": Deferred(cl, vp, warnings)}


def _blocks_or_defer(cl, vp, warnings, src, dst, opts, allow_defer, t0) -> dict:
    if allow_defer:
        return _deferred(cl, vp, warnings, src)
    r = _render_frame(Deferred(cl, vp, warnings), dst, opts, None)
    return {"status": "done", "src": str(src), "warnings": r, "seconds": time.perf_counter() - t0}


def flatten_for(scene, viewport, settings, image_filter: str = "trilinear", workers: int = 1):
    """The scene's CommandList for this frame, flattened as api.render_scene flattens it:
    filter pre-passes drawn for the frame's device matrix, size, sample rate and colour
    space."""
    from tilerast.commands import ImageFilter

    from .flatten import flatten_scene
    from .offscreen import Frame
    return flatten_scene(scene, viewport.scale, image_filter=ImageFilter[image_filter.upper()],
                         workers=workers, frame=Frame.of(viewport, settings))


def warm_up() -> None:
    """Load (or compile) the kernels a small file needs, so that workers forked next start
    with them."""
    from .api import render_svg
    render_svg(_WARM_SVG, workers=1)


def run_batch(jobs: list[tuple[Path, Path]], opts: Options, report=None) -> Summary:
    """Render every job; `report(metadata)` is called for each file as it finishes (warnings,
    progress). Files that fail are listed in the summary, never raised."""
    t0 = time.perf_counter()
    new_batch()
    summary = Summary()
    workers = min(opts.settings.worker_count, len(jobs))
    report = report or (lambda r: None)
    deferred = []   # (source, Deferred or None)
    kept = 0   # bytes of the deferred frames held

    def take(r):
        nonlocal kept
        if r["status"] == "defer":
            frame = r.get("frame")
            if frame is not None and kept + r.get("bytes", 0) > DEFER_BYTES:
                frame = None   # parsed again when its turn comes
            kept += r.get("bytes", 0) if frame is not None else 0
            deferred.append((r["src"], frame))
            return
        if r["status"] == "done":
            summary.done += 1
        else:
            summary.failed.append((r["src"], r["error"]))
        report(r)

    if workers <= 1:
        for src, dst in jobs:
            take(render_job(src, dst, opts))
    else:
        warm_up()
        pool = FilePool(workers, opts, render_job)
        try:
            for r in pool.run(jobs):
                take(r)
        except BaseException:
            pool.close(kill=True)
            raise
        pool.close()
        if deferred:
            _render_deferred(deferred, dict(jobs), opts, take)
    summary.seconds = time.perf_counter() - t0
    return summary


def _render_frame(d: Deferred, dst: Path, opts: Options, pool) -> list:
    """A flattened file's frame rendered (on `pool` where it repays it, in blocks where it
    is more than one frame) and written as a PNG; returns its warnings."""
    from tilerast.png import write_png_atomic
    from tilerast.render import render_commands

    from .blocks import needs_blocks, render_blocks
    vp = d.viewport
    if needs_blocks(vp.width, vp.height):
        result = render_blocks(d.commands, vp, opts.settings, pool)
    else:
        result = render_commands(d.commands, vp, opts.settings, pool, copy_frame=False)
    image = result.image
    if opts.debug_tiles:
        from tilerast.debug import tile_overlay
        image = tile_overlay(image, result)
    write_png_atomic(image, dst, opts.settings.worker_count)
    return list(d.warnings) + result.warnings


def _render_deferred(deferred: list, dst_of: dict, opts: Options, take) -> None:
    """The large files, one after another, each through one tile pool for them all: from
    the frame a worker flattened, or parsed again here where none was kept."""
    from tilerast.pool import TilePool, WorkerError

    from .svg import SvgError
    with TilePool(opts.settings.worker_count) as pool:
        for src, frame in deferred:
            t0 = time.perf_counter()
            try:
                if frame is None:
                    frame = _flattened(Path(src), opts)
                warnings = _render_frame(frame, dst_of[Path(src)], opts, pool)
                take({"status": "done", "src": src, "warnings": warnings,
                      "seconds": time.perf_counter() - t0})
            except (SvgError, WorkerError, ValueError, OSError, MemoryError) as e:
                take({"status": "failed", "src": src, "error": one_line(e), "warnings": [],
                      "seconds": time.perf_counter() - t0})


def _flattened(src: Path, opts: Options) -> Deferred:
    from tilerast.setup import max_canvas_check
    from tilerast.viewport import Viewport

    from .api import output_size
    from .svg import load_scene
    scene = load_scene(src, fonts=opts.fonts)
    w, h = output_size(scene, opts.width, opts.height, opts.scale)
    max_canvas_check(w, h, opts.settings.max_pixels)
    vp = Viewport.fit(scene.width, scene.height, w, h)
    cl = flatten_for(scene, vp, opts.settings, opts.image_filter,
                     opts.settings.worker_count)
    return Deferred(cl, vp, list(scene.warnings))
