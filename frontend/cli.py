"""The `tilerast` command line.

Input: argv. Output: PNG files (render) or a window (view), and an exit status:
0 rendered (warnings about partly broken input go to stderr), 1 could not render,
2 bad usage, 130 interrupted. Every error is one line on stderr, never a traceback.

    tilerast render IN.svg -o OUT.png [--width W [--height H] | --scale S] [--sample-rate N]
        [--workers K] [--tile-size T] [--color-space linear|srgb]
        [--background COLOR|transparent] [--filter nearest|bilinear|trilinear]
        [--debug-tiles] [--max-pixels P] [--timings]
        [--font-dir DIR]... [--no-system-fonts] [--font-family F] [--serif-family F]
        [--sans-serif-family F] [--cursive-family F] [--fantasy-family F]
        [--monospace-family F]
    tilerast render IN_DIR|PATTERN|FILE... -o OUT_DIR ...   many files (frontend.batch_cli)
    tilerast render BIG.svg -o BIG.tif ...     a canvas in bands, as a tiled BigTIFF
    IN.svg may be .svgz (gzip), or - for standard input; OUT.png may be - for standard output
    tilerast view [PATH]
    tilerast compile [--force]     the kernels, ahead of time: renders then start faster

A PNG is written to a temporary file beside its destination and renamed into place, so a
failed render never leaves half a file nor destroys an existing one; once it is in place, a
render of one file ends the process at once (_exit_now: no interpreter teardown). A render
that ran on numba's JIT then starts the kernels' ahead-of-time compile in the background,
once (tilerast.aot.start_background_build; TILERAST_BACKGROUND_COMPILE=0 turns it off). Start-up
imports only what the file needs: numpy and the kernels are imported by main, the tile
pool, directory mode and the fonts where they are used.
"""
from __future__ import annotations

import argparse
import gc
import os
import sys
import time
import warnings
from pathlib import Path

from .font_args import add_font_arguments, fonts_of

# numpy, numba and the kernels are imported by main, not here: see there why
from tilerast.limits import DEFAULT_MAX_PIXELS, DEFAULT_TILE_SIZE, MAX_SAMPLE_RATE, \
    MAX_TILE_SIZE, MIN_TILE_SIZE

EXIT_FAILED = 1
EXIT_USAGE = 2
EXIT_INTERRUPTED = 130


STDIO = "-"   # the input or output path that means standard input or standard output


class UsageError(Exception):
    pass


def check_render_args(a) -> None:
    """What argparse cannot say: which render options do not go together."""
    if a.scale is not None and (a.width is not None or a.height is not None):
        raise UsageError("--scale cannot be combined with --width or --height")
    if not a.input and not getattr(a, "jobs_from", None):
        raise UsageError("name an input: an .svg file, a folder, a pattern or - (see --help)")
    if str(a.output) == STDIO and (len(a.input) != 1 or (a.input[0] != STDIO
                                                          and not Path(a.input[0]).is_file())):
        raise UsageError("only one file can go to standard output")


class _Parser(argparse.ArgumentParser):
    def error(self, message: str):  # one line instead of usage + message
        raise UsageError(message)


def _positive_int(text: str) -> int:
    try:
        v = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"not a whole number: {text!r}") from None
    if v < 1:
        raise argparse.ArgumentTypeError(f"must be at least 1: {text}")
    return v


def _positive_float(text: str) -> float:
    try:
        v = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"not a number: {text!r}") from None
    if not v > 0 or v == float("inf"):
        raise argparse.ArgumentTypeError(f"must be a positive number: {text}")
    return v


def _background(text: str) -> tuple[float, float, float, float]:
    from .svg.color import parse_color
    if text.strip().lower() in ("transparent", "none"):
        return (0.0, 0.0, 0.0, 0.0)
    c = parse_color(text)
    if c is None:
        raise argparse.ArgumentTypeError(f"not a colour: {text!r}")
    return (c.r, c.g, c.b, c.a)


def build_parser() -> argparse.ArgumentParser:
    p = _Parser(prog="tilerast", description="Tile-parallel supersampling SVG rasterizer.")
    sub = p.add_subparsers(dest="command", parser_class=_Parser)
    r = sub.add_parser("render", help="render SVG to PNG")
    r.add_argument("input", nargs="*",
                   help="an .svg or .svgz file, or - for standard input; or folders, glob "
                        "patterns and files of them (directory mode, frontend.batch_cli)")
    r.add_argument("-o", "--output", required=True,
                   help="the .png file (or - for standard output; a .tif: in bands, as a "
                        "tiled BigTIFF), or a folder")
    r.add_argument("--width", type=_positive_int, metavar="W",
                   help="output width in pixels (the height follows the aspect ratio unless "
                        "--height is given too)")
    r.add_argument("--height", type=_positive_int, metavar="H",
                   help="output height in pixels (the width follows unless --width is given)")
    r.add_argument("--scale", type=_positive_float, metavar="S",
                   help="multiply the SVG's own size (not with --width or --height)")
    r.add_argument("--sample-rate", type=int, default=4, choices=range(1, MAX_SAMPLE_RATE + 1),
                   metavar="N", help="N x N samples per pixel, 1..8 (default 4)")
    r.add_argument("--workers", type=_positive_int, metavar="K",
                   help="processes (default: one per CPU this process may use)")
    r.add_argument("--tile-size", type=_positive_int, default=DEFAULT_TILE_SIZE, metavar="T",
                   help=f"tile edge in pixels, {MIN_TILE_SIZE}..{MAX_TILE_SIZE} "
                        f"(default {DEFAULT_TILE_SIZE}; the output is the same for any)")
    r.add_argument("--color-space", choices=("linear", "srgb"), default="linear",
                   help="blend in linear light (default) or in sRGB values, as browsers do")
    r.add_argument("--background", type=_background, default=(0.0, 0.0, 0.0, 0.0),
                   metavar="COLOR", help="a CSS colour under the drawing, or transparent "
                                         "(default)")
    r.add_argument("--filter", choices=("nearest", "bilinear", "trilinear"), default="trilinear",
                   help="image filter (default trilinear: mip-mapped when minifying, "
                        "bicubic when magnifying)")
    r.add_argument("--debug-tiles", action="store_true", help="draw the per-tile overlay")
    r.add_argument("--max-pixels", type=_positive_int, default=DEFAULT_MAX_PIXELS, metavar="P",
                   help=f"refuse a canvas of more pixels (default {DEFAULT_MAX_PIXELS})")
    r.add_argument("--timings", action="store_true", help="print per-stage timings")
    add_font_arguments(r)
    from . import batch_cli   # its modules import numpy: see main
    batch_cli.add_arguments(r)
    v = sub.add_parser("view", help="open the interactive viewer")
    v.add_argument("path", nargs="?", help="an .svg file or a directory (default: ask)")
    v.add_argument("--workers", type=_positive_int, metavar="K",
                   help="processes (default: one per CPU this process may use)")
    c = sub.add_parser("compile", help="compile the kernels ahead of time (a few minutes), so "
                                       "that a render starts without numba")
    c.add_argument("--force", action="store_true", help="even if they are compiled already")
    return p


def _jobs(src: Path, dst: Path) -> list[tuple[Path, Path]]:
    if str(src) == STDIO:   # one document from standard input, to a file or standard output
        return [(src, dst if str(dst) == STDIO or not dst.is_dir() else dst / "stdin.png")]
    if not src.exists():
        raise FileNotFoundError(f"{src}: no such file")
    if dst.is_dir():
        return [(src, dst / src.with_suffix(".png").name)]
    return [(src, dst)]


def _render_one(src: Path, dst: Path, a, settings, pool) -> None:
    from tilerast.commands import ImageFilter
    filt = ImageFilter[a.filter.upper()]
    fonts = fonts_of(a)
    # the frame is written out before the pool renders the next one: no copy needed
    source = sys.stdin.buffer.read() if str(src) == STDIO else src
    early = _early_pool(a, settings, source) if pool is None else None
    written = False
    try:
        _render_and_write(source, src, dst, a, settings, early or pool, filt, fonts)
        written = True
    finally:   # written: its workers leave at nice 19 while this process ends at once
        if early is not None:   # (tilerast.pool.leave); else at once, as it is joined at exit
            early.close(wait=False, later=written)


def _render_and_write(source, src: Path, dst: Path, a, settings, pool, filt, fonts) -> None:
    from tilerast.png import write_png, write_png_atomic

    from .api import render_file
    from .progress import TileProgress
    with TileProgress(a.quiet) as bar:   # shown after a second of tiles on a pool
        r = render_file(source, width=a.width, height=a.height, scale=a.scale,
                        settings=settings, image_filter=filt, pool=pool, copy_frame=False,
                        fonts=fonts, progress=bar.tiles)
    for w in r.warnings:
        print(f"tilerast: warning: {src.name}: {w}", file=sys.stderr)
    image = r.image
    if a.debug_tiles:
        from tilerast.debug import tile_overlay   # draws text: imports PIL.ImageDraw, ImageFont
        image = tile_overlay(r.image, r.result)
    t0 = time.perf_counter()
    if str(dst) == STDIO:
        write_png(sys.stdout.buffer, image, settings.worker_count)
        sys.stdout.buffer.flush()
    else:
        write_png_atomic(image, dst, settings.worker_count)
    r.timings["encode"] = time.perf_counter() - t0
    if a.timings:
        parts = " ".join(f"{k}={v * 1000:.1f}ms" for k, v in r.timings.items())
        print(f"tilerast: {src.name}: {parts} workers={r.result.workers_used}", file=sys.stderr)


# A pool is forked before the parse (_early_pool) for a file of at least this many bytes,
# whose parse alone outlasts the fork (b_tris10k's 0.97 MB parse in 0.18-0.27 s; a fork
# about 10-20 ms), at an output of at least this many pixels, whose frame repays a pool
# (tilerast.render.OWN_POOL_COST) unless it is nearly empty.
EARLY_POOL_BYTES = 64 << 10
EARLY_POOL_PIXELS = 1024 * 1024


def _early_pool(a, settings, source):
    """A TilePool forked now, before the parse, whose workers map the frame's pages while the
    parent parses and flattens (TilePool.start_for), or None: for the compiled kernels, two
    workers or more, a size given whole (--width and --height) within one frame (no blocks)
    and an input big enough (EARLY_POOL_BYTES, EARLY_POOL_PIXELS)."""
    from tilerast import jit

    from .blocks import needs_blocks
    w, h = a.width, a.height
    if not (jit.AOT_LOADED and settings.worker_count > 1 and w and h):
        return None
    size = len(source) if isinstance(source, bytes) else source.stat().st_size
    if size < EARLY_POOL_BYTES or w * h < EARLY_POOL_PIXELS or w * h > settings.max_pixels \
            or needs_blocks(w, h):
        return None
    from tilerast.pool import TilePool
    return TilePool(settings.worker_count).start_for(w, h)


def cmd_render(a, startup_done=lambda: None) -> int:
    from . import batch_cli
    from .progress import compile_notice
    from tilerast.render import RenderSettings
    settings = RenderSettings(sample_rate=a.sample_rate, tile_size=a.tile_size,
                              workers=a.workers, color_space=a.color_space,
                              background=a.background, max_pixels=a.max_pixels).validated()
    if batch_cli.is_batch(a) or batch_cli.is_canvas(a):   # folders, patterns, --dask, .tif
        startup_done()
        from .batch import BatchUsageError
        try:
            rc = batch_cli.run(a, settings)
        except BatchUsageError as e:   # inputs that name no file, an output that is a file
            raise UsageError(str(e)) from None
        _compile_in_background(a.quiet)
        return rc
    compile_notice(a.quiet)
    # a pool is made for the frame only if the frame repays forking one
    # (tilerast.render.OWN_POOL_COST)
    for src, dst in _jobs(Path(a.input[0]), Path(a.output)):
        _render_one(src, dst, a, settings, None)
    _compile_in_background(a.quiet)
    global _ends_now
    _ends_now = True
    return 0


def _compile_in_background(quiet: bool) -> None:
    """After a render on numba's JIT: compile the kernels ahead of time, once, in the
    background (tilerast.aot.start_background_build), so that later renders start fast
    without anyone running `tilerast compile`."""
    from tilerast import jit
    if jit.AOT_LOADED:   # the usual case: nothing more to import
        return
    from tilerast import aot

    from .precompile import HARVEST_MODULE
    if aot.start_background_build(HARVEST_MODULE) and not quiet:
        print("tilerast: compiling the kernels ahead of time in the background (nice 19, a "
              f"few minutes, once per version; {aot.BACKGROUND_ENV}=0 turns it off): later "
              "renders start without numba", file=sys.stderr)


def _one_line(e: BaseException) -> str:
    text = str(e).strip().splitlines()
    return text[0] if text else type(e).__name__


def main(argv: list[str] | None = None) -> int:
    """Run the command line argv; None: this process's own (sys.argv), and the process ends
    when main returns (the `tilerast` script, `python -m frontend.cli`)."""
    # Start-up (numpy's and numba's imports, numba's set-up on the first kernel call, the
    # kernels' loading) makes some 100k objects that live as long as the process. The cycle
    # collector would walk them again and again while they are made (~60 ms of a small
    # render), so it stays off until the first of several files is rendered or the viewer
    # starts. Processes forked meanwhile keep it off: a pool worker's frame loop makes no
    # cycles, and a child flattening part of a scene ends after its part. At exit the
    # interpreter's own collections would walk them all once more (0.1-0.2 s): a process
    # that ends with main freezes them first, as nothing needs them collected (the memory
    # goes back with the process).
    global _ends_now
    _ends_now = False
    collecting = gc.isenabled()
    gc.disable()
    try:
        rc = _main(argv, gc.enable if collecting else lambda: None)
    finally:
        if argv is None:
            gc.freeze()
        if collecting:
            gc.enable()
    if argv is None and _ends_now:
        _exit_now(rc)
    return rc


# Set by a render of one file, once its output is closed (and renamed into place): nothing
# the process holds after that is of use to anyone (see _exit_now).
_ends_now = False


def _exit_now(rc: int) -> None:
    """End the process at once, once a single file's render has written its output: the
    interpreter's teardown (every module and object freed, multiprocessing's exit hook
    joining the pool's workers) took 55-70 ms of the command's wall time after the PNG was
    complete (b_tris10k at 4096^2: bench/RESULTS.md, "The whole command's timeline"). The
    atexit hooks there are by then are multiprocessing's (it joins workers that end on
    their own anyway: tilerast.pool.leave) and logging's (no handler is configured): none
    writes anything. What must not be lost is flushed: stdout (a PNG on standard output)
    and stderr (warnings, --timings)."""
    for stream in (sys.stdout, sys.stderr):
        try:
            stream.flush()
        except (OSError, ValueError):   # a closed pipe: nothing more can reach it
            pass
    os._exit(rc)


def _failures() -> tuple:
    """The errors that mean a file could not be rendered, not a bug: those of the SVG reader
    and the tile pool are among them once their modules are loaded (an error of a module
    that was not imported cannot have been raised), so start-up imports neither for this."""
    kinds = [ValueError, OSError, MemoryError]
    for module, name in (("frontend.svg.parse", "SvgError"), ("tilerast.pool", "WorkerError")):
        if module in sys.modules:
            kinds.append(getattr(sys.modules[module], name))
    return tuple(kinds)


def _main(argv: list[str] | None, startup_done) -> int:
    # numpy's overflow and invalid-value RuntimeWarnings are two lines each and say nothing
    # to a user; what they lead to (skipped geometry) is reported as one warning line
    warnings.simplefilter("ignore", RuntimeWarning)
    try:
        a = build_parser().parse_args(argv)
        if a.command == "render":
            check_render_args(a)
            return cmd_render(a, startup_done)
        if a.command == "view":
            from .viewer import run_viewer
            startup_done()
            return run_viewer(a.path, workers=a.workers)
        if a.command == "compile":
            from .precompile import build
            return build(force=a.force)
        raise UsageError("choose a command: render, view or compile (see tilerast --help)")
    except UsageError as e:
        print(f"tilerast: error: {e}", file=sys.stderr)
        return EXIT_USAGE
    except KeyboardInterrupt:
        print("tilerast: interrupted", file=sys.stderr)
        return EXIT_INTERRUPTED
    except Exception as e:
        if isinstance(e, _failures()):
            print(f"tilerast: error: {_one_line(e)}", file=sys.stderr)
            return EXIT_FAILED
        # a bug: still one line, and the exit status says it failed
        print(f"tilerast: internal error: {type(e).__name__}: {_one_line(e)}", file=sys.stderr)
        return EXIT_FAILED


if __name__ == "__main__":
    sys.exit(main())
