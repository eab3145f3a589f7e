"""The batch side of `tilerast render`: many files, Dask, and huge canvases to BigTIFF.

Input: the parsed `render` arguments. Output: the files, lines on stderr (a progress bar on
a terminal, warnings, each failed file with its error, a summary line) and the exit status:
0, or 1 when any file failed.

    tilerast render DIR|PATTERN|FILE... -o OUT_DIR [--jobs-from LIST] [--skip-existing]
        [--dask tcp://host:8786 | --dask local:N] [--quiet]
    tilerast render BIG.svg -o BIG.tif --width 60000 [--dask ...]   in bands, never whole

Several inputs, a folder, a glob pattern (quoted, so that the shell leaves it) or
--jobs-from go to directory mode (frontend.batch), or with --dask to the cluster
(frontend.dask_render). One input with a .tif or .tiff output is a canvas rendered in bands
(tilerast.band) by threads of this process, or by the cluster, into a tiled BigTIFF; there
--max-pixels bounds a band, not the canvas (whose sides stay within MAX_CANVAS_SIDE).
"""
from __future__ import annotations

import sys
from pathlib import Path

from .batch import Options, find_jobs, flatten_for, is_pattern, run_batch
from .progress import Progress, compile_notice

TIFF_SUFFIXES = (".tif", ".tiff")


def add_arguments(r) -> None:
    r.add_argument("--jobs-from", metavar="FILE",
                   help="also render the files listed in FILE, one path a line")
    r.add_argument("--skip-existing", action="store_true",
                   help="leave the files whose output exists already")
    r.add_argument("--dask", metavar="ADDRESS",
                   help="render on a Dask cluster: its scheduler (tcp://host:8786) or local:N")
    r.add_argument("--quiet", action="store_true",
                   help="no progress bar, compile notice or summary line")


def is_canvas(a) -> bool:
    return len(a.input) == 1 and Path(a.output).suffix.lower() in TIFF_SUFFIXES


def is_batch(a) -> bool:
    """Anything but one input that is neither a folder nor a pattern (a file, or a missing
    one, which then fails as a file does)."""
    return bool(a.jobs_from or a.dask or len(a.input) != 1 or Path(a.input[0]).is_dir()
                or is_pattern(a.input[0]))


def _options(a, settings) -> Options:
    from .font_args import fonts_of
    return Options(settings, a.width, a.height, a.scale, a.filter, a.debug_tiles, fonts_of(a))


def run(a, settings) -> int:
    if is_canvas(a):
        return run_canvas(a, settings)
    return run_files(a, settings)


def run_files(a, settings) -> int:
    out = Path(a.output)
    if len(a.input) == 1 and Path(a.input[0]).is_file() and out.suffix.lower() == ".png" \
            and not a.jobs_from:   # one file on the cluster, to the file named
        jobs, skipped = [(Path(a.input[0]), out)], 0
        if a.skip_existing and out.exists():
            jobs, skipped = [], 1
    else:
        jobs, skipped = find_jobs(list(a.input), out, a.jobs_from, a.skip_existing)
    opts = _options(a, settings)
    if not a.dask:
        compile_notice(a.quiet)
    with Progress(len(jobs), "file", a.quiet) as bar:
        def report(r):
            for w in r["warnings"]:
                bar.write(f"tilerast: warning: {Path(r['src']).name}: {w}")
            bar.update(1)

        if a.dask:
            from .dask_render import connect, run_jobs
            with connect(a.dask) as client:
                summary = run_jobs([(str(s), str(d)) for s, d in jobs], client, opts, report)
        else:
            summary = run_batch(jobs, opts, report)
    summary.skipped = skipped
    for src, err in summary.failed:
        print(f"tilerast: error: {src}: {err}", file=sys.stderr)
    if not a.quiet or summary.failed:
        print(f"tilerast: {summary.line()}", file=sys.stderr)
    return 1 if summary.failed else 0


def run_canvas(a, settings) -> int:
    """One file's canvas in bands into a BigTIFF, never held whole."""
    from tilerast.band import band_rows
    from tilerast.tiff import TIFF_TILE
    from tilerast.viewport import Viewport

    from .api import output_size
    from .font_args import fonts_of
    from .svg import load_scene
    src = Path(a.input[0])
    if not src.is_file():
        raise FileNotFoundError(f"{src}: no such file")
    compile_notice(a.quiet)
    scene = load_scene(src, fonts=fonts_of(a))
    width, height = output_size(scene, a.width, a.height, a.scale)
    vp = Viewport.fit(scene.width, scene.height, width, height)
    cl = flatten_for(scene, vp, settings, a.filter, settings.worker_count)
    for w in scene.warnings:   # the parser's and the flattener's
        print(f"tilerast: warning: {src.name}: {w}", file=sys.stderr)
    step = _lcm(settings.tile_size, TIFF_TILE)
    bands = band_rows(height, step, max(step, _band_rows(width)))
    with Progress(height, "row", a.quiet, desc=src.name, delay=1.0) as bar:
        if a.dask:
            from .dask_render import connect, render_canvas
            with connect(a.dask) as client:
                warnings = render_canvas(cl, vp, settings, client, Path(a.output), bands,
                                         bar.update)
        else:
            warnings = render_canvas_local(cl, vp, settings, Path(a.output), bands, bar.update)
    for w in warnings:
        print(f"tilerast: warning: {src.name}: {w}", file=sys.stderr)
    return 0


def _lcm(a: int, b: int) -> int:
    from math import gcd
    return a * b // gcd(a, b)


def _band_rows(width: int) -> int:
    from .dask_render import BAND_ROWS
    # about BAND_ROWS rows of a 65,536-wide canvas: the same bytes a band whatever the width
    return max(1, BAND_ROWS * 65536 // max(width, 1))


def render_canvas_local(cl, viewport, settings, out_path: Path, bands, report=None) -> list:
    """render_canvas on this machine: bands on `settings.worker_count` threads (the kernels
    release the GIL), at most two a thread in flight, written in order. Returns the setup's
    warnings."""
    from dataclasses import replace

    from concurrent.futures import ThreadPoolExecutor

    from tilerast.band import FrameSetup
    from tilerast.tiff import compress_band, write_tiff
    frame = FrameSetup(cl, viewport, replace(settings, workers=1))
    threads = max(1, settings.worker_count)

    def one(rows):
        return compress_band(frame.render_rows(*rows))

    def in_order(pool):
        pending = []
        todo = iter(bands)
        for rows in todo:
            pending.append((rows, pool.submit(one, rows)))
            if len(pending) >= 2 * threads:
                break
        while pending:
            (a, b), fut = pending.pop(0)
            tiles = fut.result()
            nxt = next(todo, None)
            if nxt is not None:
                pending.append((nxt, pool.submit(one, nxt)))
            if report is not None:
                report(b - a)
            yield tiles

    with ThreadPoolExecutor(threads) as pool:
        try:
            write_tiff(out_path, viewport.width, viewport.height, in_order(pool))
        except BaseException:
            pool.shutdown(wait=False, cancel_futures=True)
            raise
    return frame.warnings
