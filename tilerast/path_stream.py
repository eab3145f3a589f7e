"""PATH draws set up and binned while their CommandList is still being built.

Input: the frame's world -> screen affine, screen size, sample rate and tile size, then the
runs of draws a CommandListBuilder hands on (its `on_paths`). Output: `result(cl)` gives
the built list's PATH edges on screen and their bins as a `PathSetup`, the arrays that
setup_commands and bin_commands would compute, or None when `cl` is not the list streamed.

Each run goes through setup's edge pass and the path binner on one background thread while
the frontend goes on flattening (the kernels release the GIL), so with two workers these
two stages overlap the flatten instead of following it. A run of whole draws gives the
rows the whole list gives for those draws (see tilerast.threads); result() puts the runs
end to end. setup_commands and bin_commands take the result only for the frame it was
made for and where nothing after it changed what it covers (tilerast.setup, tilerast.bin).

The background thread writes each run's edges straight after the previous run's, into one
buffer that grows by doubling (`_Joined`), so the list's edges are whole once the flatten
ends: joining them afterwards was a serial copy into fresh pages (f_tigerlike at 4096^2:
2.8 M edges, 56 MB, 70-90 ms of CPU mostly in page faults) between the flatten and the
raster, while the other core idled. Only the runs done after the flatten (by result's
thread) are copied on afterwards.
"""
from __future__ import annotations

import queue
import threading
from typing import NamedTuple

import numpy as np

from .bin import tile_grid
from .bin_path import ENTRIES_PER_EDGE, bin_path_edges, merge_runs
from .commands import CommandList, Op
from .setup_edges import edge_pass


class PathSetup(NamedTuple):
    frame: tuple            # (affine, width, height, sample rate, tile size) it was made for
    edge_fx: np.ndarray     # as SetupScene.edge_fx / edge_draw
    edge_draw: np.ndarray
    bbox: np.ndarray        # (draws streamed, 4): PATH draws' boxes grown by their edges
    dropped: int
    cut: int
    bins: tuple             # the path fields of Bins (bin_path.bin_paths)


# The joined edges' first buffer: address space for 4 M edges (64 MB of edges, 16 MB of draw
# ids), whose pages cost nothing until written, so a scene of up to that many streamed edges
# (f_tigerlike at 4096^2: 2.8 M) never doubles it; each doubling copied the edges held into
# fresh pages, which took f_tigerlike's stream 60-120 ms of CPU near the end of the flatten.
RESERVED_ROWS = 1 << 22


class _Joined:
    """The edges of the runs taken so far, end to end: `fx[:rows]` and `draw[:rows]` (draw
    ids of the whole list). One thread at a time adds to it."""

    def __init__(self) -> None:
        self.fx = np.empty((0, 4), np.int32)
        self.draw = np.empty(0, np.int32)
        self.rows = 0
        self.runs = 0   # the first `runs` runs are in it

    def room(self, rows: int) -> tuple[np.ndarray, np.ndarray]:
        """Views of at least `rows` free rows after those held, for setup's edge pass to
        write into (the buffer doubled where it has not the room: the copy, and the page
        faults of the new rows, fall on this thread)."""
        need = self.rows + rows
        if need > len(self.fx):
            try:
                cap = max(need, 2 * len(self.fx), RESERVED_ROWS)
                fx, draw = np.empty((cap, 4), np.int32), np.empty(cap, np.int32)
            except MemoryError:   # no overcommit (vm.overcommit_memory=2): only what is needed
                cap = need
                fx, draw = np.empty((cap, 4), np.int32), np.empty(cap, np.int32)
            fx[:self.rows] = self.fx[:self.rows]
            draw[:self.rows] = self.draw[:self.rows]
            self.fx, self.draw = fx, draw
        return self.fx[self.rows:], self.draw[self.rows:]

    def add(self, fx: np.ndarray, draw: np.ndarray, first_draw: int) -> None:
        """Put a run's edges and their run-local draw ids after those held: in place where
        the edge pass wrote them into `room` (it writes elsewhere only where cut edges
        needed more rows), copied otherwise."""
        n = len(fx)
        out, out_draw = self.room(n)
        if n and fx.ctypes.data != out.ctypes.data:
            out[:n] = fx
            out_draw[:n] = draw
        out_draw[:n] += np.int32(first_draw)
        self.rows += n
        self.runs += 1


class PathStream:
    """Give it as a CommandListBuilder's on_paths; call result() once the list is built."""

    def __init__(self, world_to_screen, width: int, height: int, sample_rate: int,
                 tile_size: int) -> None:
        self.frame = (tuple(float(v) for v in world_to_screen), int(width), int(height),
                      int(sample_rate), int(tile_size))
        self._jobs: queue.Queue = queue.Queue()
        self._runs: list = []
        self._error: BaseException | None = None
        self._thread: threading.Thread | None = None
        self._joined = _Joined()   # added to by the stream's thread, then by result()'s

    def __call__(self, first_draw, draws, points, first_point, edges) -> None:
        if self._thread is None:
            self._thread = threading.Thread(target=self._work, daemon=True,
                                            name="tilerast-path-setup")
            self._thread.start()
        self._runs.append(None)   # its place, before a thread can fill it
        self._jobs.put((len(self._runs) - 1, first_draw, draws, points, first_point, edges))

    def _work(self) -> None:
        while (job := self._jobs.get()) is not None:
            self._do(job, self._joined.runs == job[0])

    def _do(self, job, join: bool = False) -> None:
        """Run a job; `join`: write its edges after the joined runs (only the stream's
        thread does, and only for the run after the last one joined)."""
        if self._error is None:
            try:
                self._runs[job[0]] = self._run(*job[1:], self._joined if join else None)
            except BaseException as e:   # raised by result(), never lost with a thread
                self._error = e

    def _help(self) -> None:
        """Run the runs still queued on this thread too, beside the stream's own, until the
        end mark (put back for the stream's thread)."""
        while True:
            try:
                job = self._jobs.get_nowait()
            except queue.Empty:   # the stream's thread took the end mark: nothing is left
                return
            if job is None:
                self._jobs.put(None)
                return
            self._do(job)

    def _run(self, first_draw, draws, pts, first_point, edges, joined: _Joined | None):
        m, w, h, n, tile = self.frame
        edges = edges - np.int32(first_point)
        op = np.array([d[0] for d in draws])
        count = np.array([d[4] for d in draws], np.int64)
        rule = np.array([d[1] for d in draws], np.uint8)
        flags = np.array([d[2] for d in draws], np.uint8)
        path = op == Op.PATH
        draw = np.repeat(np.flatnonzero(path).astype(np.int32), count[path])   # run's own ids
        bbox = np.zeros((len(draws), 4), np.int32)
        bbox[:, 0:2] = np.iinfo(np.int32).max    # as setup starts a PATH draw's box
        ne = len(edges)
        out = joined.room(ne + 16) if joined is not None else \
            (np.empty((ne + 16, 4), np.int32), np.empty(ne + 16, np.int32))
        # the frame is its own canvas: origin (0, 0) (setup takes no stream for a block)
        fx, fx_draw, dropped, cut = edge_pass(pts, *m, edges, draw, 0, 0, w, h, bbox, *out)
        binned = bbox.copy()   # empty boxes are zero by the time setup's boxes are binned
        binned[(binned[:, 0] >= binned[:, 2]) | (binned[:, 1] >= binned[:, 3])] = 0
        tiles_x, tiles_y = tile_grid(w, h, tile)
        bins = bin_path_edges(fx, fx_draw, 0, len(fx), flags, rule, binned, n, tile, tiles_x,
                              tiles_y, np.empty(ENTRIES_PER_EDGE * len(fx) + 64, np.int32))
        nfx = len(fx)
        if joined is not None:   # its edges are kept in `joined` only
            joined.add(fx, fx_draw, first_draw)
            fx = fx_draw = None
        return first_draw, len(draws), ne, nfx, fx, fx_draw, dropped, cut, bbox, bins

    def close(self, share: bool = False) -> None:
        """End the background thread, once the runs queued are done (on this thread too
        with share=True); result() does this too."""
        if self._thread is not None:
            self._jobs.put(None)
            if share:
                self._help()
            self._thread.join()
            self._thread = None

    def result(self, cl: CommandList) -> PathSetup | None:
        """The streamed runs put together, None unless they are exactly cl's PATH draws.
        The runs still queued when the list is built are shared with this thread."""
        self.close(share=True)
        if self._error is not None:
            raise self._error
        runs = self._runs
        ndraws = sum(r[1] for r in runs)
        op = cl.draws["op"]
        if (not runs or [r[0] for r in runs] != list(np.cumsum([0] + [r[1] for r in runs[:-1]]))
                or ndraws > len(op) or sum(r[2] for r in runs) != len(cl.edges)
                or (op[ndraws:] == Op.PATH).any()):
            return None
        joined = self._joined
        for r in runs[joined.runs:]:   # done after the flatten, on result()'s thread
            joined.add(r[4], r[5], r[0])
        edge_base = np.cumsum([0] + [r[3] for r in runs[:-1]])
        draw_base = [r[0] for r in runs]
        fx, fx_draw = joined.fx[:joined.rows], joined.draw[:joined.rows]
        if len(runs) == 1:   # a small list: its one run is the result as it is
            _, _, _, _, _, _, dropped, cut, bbox, bins = runs[0]
            return PathSetup(self.frame, fx, fx_draw, bbox, dropped, cut, bins)
        return PathSetup(
            self.frame, fx, fx_draw, np.concatenate([r[8] for r in runs]),
            sum(r[6] for r in runs), sum(r[7] for r in runs),
            merge_runs([r[9] for r in runs], edge_base, draw_base))
