"""Directory mode: many SVG files rendered at once, a whole file per worker.

Input: the inputs of `tilerast render` (directories, glob patterns, files, or a list of
paths from --jobs-from) and an output folder; the render options. Output: one PNG per input,
at the input's path relative to its root (a directory, a pattern's folder, the list's common
folder), and a `Summary` (done, failed with their one-line errors, skipped, seconds).

How it is run (`run_batch`): the parent loads the kernels by rendering a tiny drawing, then
forks a pool of file workers once for the whole batch. Each worker parses, flattens, sets up
and bins a whole file itself and, where the cost model (tilerast.bin.tile_costs) puts the
frame below `POOL_COST`, rasterizes it in-process and writes its PNG (beside its destination,
renamed into place); only a few words of metadata come back. A file above it is handed back
and rendered after the small ones by the parent through one TilePool of all the workers, as
a single large file is. A worker that dies fails the file it was drawing (the others of its
share go to the next worker); Ctrl-C kills the workers at once.
"""
from __future__ import annotations

import gc
import glob
import os
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING

if TYPE_CHECKING:   # numpy and the kernels are imported where a file is rendered
    from tilerast.frame import RenderSettings

    from .text.fontdb import FontOptions

SUFFIXES = (".svg", ".svgz")
# Above this estimated cost (units of about 4 us, tilerast.bin.tile_costs) a file is worth the
# tile pool: about 1 s of work, where a lone worker finishing it would leave the others idle
# at the end of a batch (a small icon is 100-2,000 units).
POOL_COST = 250_000.0
# Files a worker holds at once: one drawing, one waiting, so it never waits for the parent.
_QUEUE = 2
_WARM_SVG = (b'<svg xmlns="http://www.w3.org/2000/svg" width="16" height="16">'
             b'<linearGradient id="g"><stop offset="0" stop-color="red"/>'
             b'<stop offset="1" stop-color="blue"/></linearGradient>'
             b'<rect width="16" height="16" fill="url(#g)"/>'
             b'<path d="M1 1 C 5 9 9 1 15 15" stroke="black" fill="none"/>'
             b'<circle cx="8" cy="8" r="4" fill="green" opacity="0.5"/></svg>')


class BatchUsageError(ValueError):
    """Inputs that name no file to render, or an output that cannot hold them."""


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


def is_pattern(text: str) -> bool:
    return any(c in text for c in "*?[")


def _svgs_below(folder: Path) -> list[Path]:
    return sorted(p for p in folder.rglob("*") if p.suffix.lower() in SUFFIXES and p.is_file())


def find_jobs(inputs: list[str], out: Path, jobs_from: str | None = None,
              skip_existing: bool = False) -> tuple[list[tuple[Path, Path]], int]:
    """(source, destination) pairs for the inputs, and how many were skipped as existing."""
    if out.exists() and not out.is_dir():
        raise BatchUsageError(f"{out} is a file; the output of several files must be a folder")
    pairs: list[tuple[Path, Path]] = []
    for text in inputs:
        if is_pattern(text):
            fixed = []   # the pattern's folder: its parts before the first with a wildcard
            for part in Path(text).parts:
                if is_pattern(part):
                    break
                fixed.append(part)
            root = Path(*fixed) if fixed else Path(".")
            files = sorted(Path(p) for p in glob.glob(text, recursive=True)
                           if Path(p).is_file())
            pairs += [(f, f.relative_to(root)) for f in files]
        elif Path(text).is_dir():
            pairs += [(f, f.relative_to(text)) for f in _svgs_below(Path(text))]
        elif Path(text).is_file():
            pairs.append((Path(text), Path(Path(text).name)))
        else:
            raise BatchUsageError(f"{text}: no such file or folder")
    if jobs_from is not None:
        lines = Path(jobs_from).read_text().splitlines()
        files = [Path(t.strip()) for t in lines if t.strip() and not t.lstrip().startswith("#")]
        if files:
            root = Path(os.path.commonpath([f.resolve().parent for f in files]))
            pairs += [(f, f.resolve().relative_to(root)) for f in files]
    if not pairs:
        raise BatchUsageError("no .svg files to render in " + ", ".join(
            inputs + ([jobs_from] if jobs_from else [])))
    jobs, seen = [], set()
    for src, rel in pairs:
        dst = out / rel.with_suffix(".png")
        if dst in seen:
            continue   # named twice (a folder and a pattern over it): rendered once
        seen.add(dst)
        jobs.append((src, dst))
    if skip_existing:
        kept = [(s, d) for s, d in jobs if not d.exists()]
        return kept, len(jobs) - len(kept)
    return jobs, 0


def render_job(src: Path, dst: Path, opts: Options, allow_defer: bool = False) -> dict:
    """Render one file in this process and write its PNG. Returns its metadata: status
    ("done", "failed", or "defer" when allow_defer and the frame is worth the tile pool),
    warnings, seconds."""
    import numpy as np

    from tilerast.png import write_png_atomic
    from tilerast.render import RenderResult, prepare, raster_in_process
    from tilerast.setup import max_canvas_check
    from tilerast.viewport import Viewport

    from .api import output_size
    from .svg import SvgError, load_scene
    t0 = time.perf_counter()
    try:
        scene = load_scene(src, fonts=opts.fonts)
        w, h = output_size(scene, opts.width, opts.height, opts.scale)
        s = opts.settings
        max_canvas_check(w, h, s.max_pixels)
        vp = Viewport.fit(scene.width, scene.height, w, h)
        cl = flatten_for(scene, vp, s, opts.image_filter)
        warnings = list(scene.warnings)
        job = prepare(cl, vp, s, {}, warnings)
        if allow_defer and float(job.costs.sum()) >= POOL_COST:
            return {"status": "defer", "src": str(src), "warnings": [], "seconds": 0.0}
        image = np.zeros((h, w, 4), np.uint8)
        counts = np.zeros((len(job.bins.tri_off) - 1, 5), np.int64)
        raster_in_process(job, image, counts)
        if opts.debug_tiles:
            from tilerast.bin import tile_grid
            from tilerast.debug import tile_overlay
            tx, ty = tile_grid(w, h, s.tile_size)
            image = tile_overlay(image, RenderResult(image, {}, s.tile_size, tx, ty, counts,
                                                     np.zeros(tx * ty, np.int16)))
        write_png_atomic(image, dst)
    except (SvgError, ValueError, OSError, MemoryError) as e:
        return {"status": "failed", "src": str(src), "error": _one_line(e),
                "seconds": time.perf_counter() - t0, "warnings": []}
    return {"status": "done", "src": str(src), "warnings": warnings,
            "seconds": time.perf_counter() - t0}


def flatten_for(scene, viewport, settings, image_filter: str = "trilinear", workers: int = 1):
    """The scene's CommandList for this frame, flattened as api.render_scene flattens it:
    filter pre-passes drawn for the frame's device matrix, size, sample rate and colour
    space."""
    from tilerast.commands import ImageFilter

    from .flatten import flatten_scene
    from .offscreen import Frame
    return flatten_scene(scene, viewport.scale, image_filter=ImageFilter[image_filter.upper()],
                         workers=workers, frame=Frame.of(viewport, settings))


def clean_temporaries(jobs) -> None:
    """Remove the temporaries a killed or lost worker may have left beside the jobs' outputs
    (write_png_atomic's `.NAME.XXXXXXXX.tmp`)."""
    for folder in {Path(d).parent for _, d in jobs}:
        names = {f".{Path(d).name}." for s, d in jobs if Path(d).parent == folder}
        try:
            entries = os.listdir(folder)
        except OSError:
            continue
        for e in entries:
            if e.endswith(".tmp") and e.startswith(".") and \
                    e[:e.rfind(".", 0, len(e) - 4) + 1] in names:
                try:
                    os.unlink(folder / e)
                except OSError:
                    pass


def _one_line(e: BaseException) -> str:
    text = str(e).strip().splitlines()
    return text[0] if text else type(e).__name__


def warm_up() -> None:
    """Load (or compile) the kernels a small file needs, so that workers forked next start
    with them."""
    from .api import render_svg
    render_svg(_WARM_SVG, workers=1)


def _file_worker(conn, opts: Options, allow_defer: bool) -> None:
    from tilerast.pool import become_worker, parent_messages   # loaded by warm_up already
    become_worker()
    # a worker parses file after file, and parsed trees hold cycles: its collector runs, over
    # the objects made from now on only (the start-up's are frozen, see cli.main)
    gc.freeze()
    gc.enable()
    for src, dst in parent_messages(conn):
        try:
            r = render_job(Path(src), Path(dst), opts, allow_defer)
        except Exception as e:   # a bug: still reported for this file only
            r = {"status": "failed", "src": src, "seconds": 0.0, "warnings": [],
                 "error": f"internal error: {type(e).__name__}: {_one_line(e)}"}
        try:
            conn.send(r)
        except OSError:
            os._exit(1)


class FilePool:
    """Forked workers that each render whole files (render_job), fed a few at a time."""

    def __init__(self, workers: int, opts: Options, allow_defer: bool) -> None:
        import multiprocessing as mp   # here: a single file's command never forks file workers
        ctx = mp.get_context("fork")
        self.procs, self.conns = [], []
        for i in range(workers):
            parent, child = ctx.Pipe()
            p = ctx.Process(target=_file_worker, args=(child, opts, allow_defer), daemon=True,
                            name=f"tilerast-files-{i}")
            p.start()
            child.close()
            self.procs.append(p)
            self.conns.append(parent)
        self._held: dict = {}

    def run(self, jobs: list[tuple[Path, Path]]):
        """Yield each job's metadata as it comes (in the order they finish)."""
        from multiprocessing.connection import wait
        todo = list(reversed(jobs))
        held = self._held = {c: [] for c in self.conns}   # jobs sent to a worker, oldest first
        proc = dict(zip(self.conns, self.procs))

        def feed(c):
            while todo and len(held[c]) < _QUEUE:
                job = todo.pop()
                c.send((str(job[0]), str(job[1])))
                held[c].append(job)

        for c in self.conns:
            feed(c)
        while any(held.values()):
            live = [c for c in held if held[c]]
            ready = wait(live + [proc[c].sentinel for c in live], timeout=1.0)
            for c in live:
                if c in ready or proc[c].sentinel in ready:
                    try:
                        r = c.recv()
                    except (EOFError, OSError):   # the worker died drawing its oldest job
                        lost = held.pop(c)
                        clean_temporaries(lost[:1])
                        proc[c].join(timeout=1.0)
                        code = proc[c].exitcode
                        yield {"status": "failed", "src": str(lost[0][0]), "warnings": [],
                               "seconds": 0.0, "error": f"render worker died (exit {code})"}
                        todo.extend(reversed(lost[1:]))
                        if not held:
                            raise RuntimeError("every render worker died")
                        for other in held:
                            feed(other)
                        continue
                    held[c].pop(0)
                    feed(c)
                    yield r

    def close(self, kill: bool = False) -> None:
        """End the workers; kill=True (Ctrl-C, an error): at once, and the temporaries of
        the files they were drawing removed."""
        for c in self.conns:
            try:
                c.send(None)
            except OSError:
                pass
        for p in self.procs:
            if not kill:
                p.join(timeout=2.0)
            if p.is_alive():
                p.kill()
                p.join(timeout=1.0)
        for c in self.conns:
            c.close()
        self.procs, self.conns = [], []
        if kill:
            clean_temporaries([job for jobs in self._held.values() for job in jobs])


def run_batch(jobs: list[tuple[Path, Path]], opts: Options, report=None) -> Summary:
    """Render every job; `report(metadata)` is called for each file as it finishes (warnings,
    progress). Files that fail are listed in the summary, never raised."""
    t0 = time.perf_counter()
    summary = Summary()
    workers = min(opts.settings.worker_count, len(jobs))
    report = report or (lambda r: None)
    deferred = []

    def take(r):
        if r["status"] == "defer":
            deferred.append(r["src"])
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
        pool = FilePool(workers, opts, allow_defer=True)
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


def _render_deferred(sources: list[str], dst_of: dict, opts: Options, take) -> None:
    """The large files, one after another, each through one tile pool for them all."""
    from tilerast.pool import TilePool, WorkerError

    from .api import render_file
    from tilerast.png import write_png_atomic
    from .svg import SvgError
    from tilerast.commands import ImageFilter
    with TilePool(opts.settings.worker_count) as pool:
        for src in sources:
            t0 = time.perf_counter()
            dst = dst_of[Path(src)]
            try:
                r = render_file(Path(src), width=opts.width, height=opts.height,
                                scale=opts.scale, settings=opts.settings,
                                image_filter=ImageFilter[opts.image_filter.upper()], pool=pool,
                                copy_frame=False, fonts=opts.fonts)
                image = r.image
                if opts.debug_tiles:
                    from tilerast.debug import tile_overlay
                    image = tile_overlay(r.image, r.result)
                write_png_atomic(image, dst, opts.settings.worker_count)
                take({"status": "done", "src": src, "warnings": r.warnings,
                      "seconds": time.perf_counter() - t0})
            except (SvgError, WorkerError, ValueError, OSError, MemoryError) as e:
                take({"status": "failed", "src": src, "error": _one_line(e), "warnings": [],
                      "seconds": time.perf_counter() - t0})
