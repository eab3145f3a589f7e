"""Progress on a terminal: a bar for batches, canvases and frames, and the cold-cache notice.

Input: counts of work done (files; rows of a canvas rendered band by band; tiles of a frame
handed to the tile pool, TileProgress). Output: a tqdm bar on stderr (done / total, rate,
time left), shown only when both stdout and stderr are terminals and not --quiet; lines
printed meanwhile (warnings, errors) go above the bar.

tqdm rather than rich: one small pure-Python package with no dependencies of its own, which
hides itself on a pipe and prints lines above a live bar (tqdm.write); rich's richer
layouts would be unused here.
"""
from __future__ import annotations

import glob
import os
import sys

# A cold kernel cache is compiled on the first render: measured 2026-12-19 on the shared
# 2-CPU machine at a load of 4-5, the kernels of a first directory render took 1.9 minutes
# and those of 25 mixed scenes 2.1; a busier machine takes longer.
COMPILE_MINUTES = "2-5"


def on_terminal() -> bool:
    return sys.stdout.isatty() and sys.stderr.isatty()


class Progress:
    """A bar over `total` units, or nothing (quiet, or not on a terminal)."""

    def __init__(self, total: int, unit: str, quiet: bool = False, desc: str | None = None,
                 delay: float = 0.0) -> None:
        self._bar = None
        if not quiet and on_terminal():
            from tqdm import tqdm
            self._bar = tqdm(total=total, unit=unit, desc=desc, file=sys.stderr,
                             dynamic_ncols=True, delay=delay, leave=False)

    def update(self, n: int = 1) -> None:
        if self._bar is not None:
            self._bar.update(n)

    def write(self, line: str) -> None:
        """A line on stderr, above the bar when there is one."""
        if self._bar is not None:
            self._bar.write(line, file=sys.stderr)
        else:
            print(line, file=sys.stderr)

    def close(self) -> None:
        if self._bar is not None:
            self._bar.close()
            self._bar = None

    def __enter__(self) -> "Progress":
        return self

    def __exit__(self, *exc) -> None:
        self.close()


class TileProgress:
    """A bar of a frame's tiles (TilePool.raster's progress calls), made at the first call,
    once the total is known, and shown only if the frame takes more than a second."""

    def __init__(self, quiet: bool = False) -> None:
        self._quiet = quiet
        self._bar: Progress | None = None
        self._done = 0

    def tiles(self, done: int, total: int) -> None:
        if self._bar is None:
            self._bar = Progress(total, "tile", self._quiet, delay=1.0)
        self._bar.update(done - self._done)
        self._done = done

    def __enter__(self) -> "TileProgress":
        return self

    def __exit__(self, *exc) -> None:
        if self._bar is not None:
            self._bar.close()


def cache_is_cold() -> bool:
    """Whether no kernel of this version has been compiled yet (numba's index files, or the
    ahead-of-time module, in tilerast.jit's cache folder)."""
    from tilerast import jit   # names the folder without importing numba
    if os.environ.get("NUMBA_DISABLE_JIT") == "1" or jit.AOT_LOADED:
        return False
    return not (glob.glob(os.path.join(jit.CACHE_DIR, "**", "*.nbi"), recursive=True)
                or jit.aot_built())


def compile_notice(quiet: bool = False) -> None:
    """Say once, before a first render on a cold cache, that it compiles and for how long."""
    if not quiet and cache_is_cold():
        from tilerast.aot import BACKGROUND_ENV
        print(f"tilerast: compiling the kernels on first use (about {COMPILE_MINUTES} minutes "
              "on 2 CPUs, once per version; later runs load them), then all of them ahead of "
              f"time in the background ({BACKGROUND_ENV}=0 turns that off)", file=sys.stderr)
