"""The worker pool: tiles rasterized in parallel by forked processes over shared memory.

Input: a `RasterJob` (from render.prepare). Output: the (H, W, 4) uint8 frame, the per-tile
counters and the worker that drew each tile.

How it is built:
- The arena is one anonymous shared mapping (mmap MAP_SHARED | MAP_ANONYMOUS) made before the
  workers are forked, so parent and workers see the same pages and nothing is ever named in
  /dev/shm: a killed process cannot leak a segment. Each frame the parent sends every worker
  only a small layout (names, dtypes, shapes, offsets) through its pipe; the frame is written
  by the workers straight into the arena.
- The job's input arrays reach the workers without a copy on the frame the workers are forked
  for: they exist before the fork, so the workers inherit them (copy-on-write pages that
  nobody writes). Later frames on the same workers copy their inputs into the arena.
- Workers are forked after the kernels are compiled or loaded in the parent, so they start
  warm. If a frame needs a bigger arena, the pool forks a new set of workers around one.
- A pool can also be forked before its first job exists (`start_for`: the CLI forks it
  before the parse, on the compiled kernels): its workers map the frame's pages while the
  parent parses (populate), on the CPU that is idle then, and the job's inputs are copied
  into the arena, up to _EARLY_COPY_LIMIT (beyond it the workers are forked anew at the
  frame).
- Tiles are handed out heaviest first in chunks of shrinking cost through a counter in the
  arena under a lock, so a worker that finishes early takes the next chunk.
- The same workers also run band work for the frontend (`run_bands`: a task function, the
  number of bands, arrays in the arena), claimed band by band through the same counter;
  it is how a filter's blur is spread over the pool.
- A worker that dies fails the frame with `WorkerError` within a second; workers ignore SIGINT
  (the parent handles Ctrl-C) and are killed by the kernel if the parent dies (PDEATHSIG).
"""
from __future__ import annotations

import ctypes
import mmap
import multiprocessing as mp
import multiprocessing.connection
import os
import signal

import numpy as np

from .bin import Bins
from .blend import new_tile_state
from .raster_tri import new_stencil
from .setup import SetupScene
from .tile import raster_tiles, variant_ready

_ALIGN = 64
_PR_SET_PDEATHSIG = 1
# Chunks, guided: each takes 1/(_SHARE * workers) of the estimated cost not yet handed out,
# and no chunk less than 1/_TAIL of a worker's share of the whole, so the first chunks are
# large (few rounds of the lock) and the last small, and the workers finish within a small
# chunk of each other (equal chunks left them further apart: bench/RESULTS.md, "Measurements
# behind constants").
_SHARE = 4
_TAIL = 100
# madvise's MADV_POPULATE_WRITE (Linux 5.14; Python 3.11's mmap does not name it)
_MADV_POPULATE_WRITE = 23
# Room beyond the frame in the arena of a pool forked before its job (start_for): the job's
# inputs go there (f_tigerlike's at 4096^2, the largest bench scene's, take about 60 MB).
# The pages are only reserved: none is touched unless an input lands on it.
_INPUT_ROOM = 256 << 20
# Inputs a pool forked before its first job (start_for) copies into its arena, at most:
# copying into fresh shared pages costs about as much as writing a new frame (f_tigerlike's
# 60 MB took the parent 75 ms, where the workers forked at the frame inherit them for
# nothing), so a job with more forks its workers anew at the frame, as a pool made for it
# would (the early fork's 10-20 ms lost, the raster as before).
_EARLY_COPY_LIMIT = 16 << 20


class WorkerError(RuntimeError):
    pass


def _aligned(n: int) -> int:
    return (n + _ALIGN - 1) // _ALIGN * _ALIGN


def _chunks(order: np.ndarray, costs: np.ndarray, workers: int) -> np.ndarray:
    """Cut the heaviest-first tile order into runs of shrinking estimated cost: the first
    tile of each run (and len(order) at the end)."""
    c = np.cumsum(costs[order])
    total = float(c[-1]) if len(c) else 0.0
    smallest = total / (workers * _TAIL)
    ends, done = [], 0.0
    while smallest > 0 and done < total:   # at most workers * _TAIL rounds
        done += max((total - done) / (_SHARE * workers), smallest)
        ends.append(done)
    cuts = np.searchsorted(c, ends[:-1], side="right")
    return np.unique(np.concatenate([[0], cuts, [len(order)]])).astype(np.int64)


# The job's arrays while a fresh set of workers is forked (each worker keeps its copy of this
# name as it was at its fork); empty otherwise, so the parent holds no frame's arrays.
_inherited: dict = {}


def _views(arena, layout):
    """The frame's arrays: arena views, or (offset None) the arrays inherited at the fork."""
    return {name: _inherited[name] if off is None else
            np.ndarray(shape, dtype=np.dtype(dt), buffer=arena, offset=off)
            for name, (dt, shape, off) in layout.items()}


def _inheritable(a: np.ndarray) -> bool:
    """An array the kernels see with the same type as an arena view (numba compiles one
    version per array type; the warm-up before the fork compiles exactly these)."""
    return a.flags.c_contiguous and a.flags.writeable and a.flags.aligned


def _raster_views(v: dict, msg: dict, tiles: np.ndarray, scratch: dict) -> None:
    """Run the tile kernel on `tiles` of the frame laid out in the arena views `v`."""
    sc = SetupScene(**{k: v["sc." + k] for k in SetupScene._fields})
    bins = Bins(**{k: v["bins." + k] for k in Bins._fields})
    n, t, layers = msg["sample_rate"], msg["tile_size"], msg["layers"]
    key = (t, n, layers)
    if key not in scratch:
        scratch.clear()
        scratch[key] = (new_stencil(t, n), new_tile_state(layers, t, n))
    st, ts = scratch[key]
    raster_tiles(tiles, sc, bins, st, ts, n, t, msg["width"], msg["height"], v["background"],
                 v["lut"], v["image"], v["counts"], 0)


def become_worker() -> None:
    """In a forked worker: Ctrl-C is the parent's to handle, and the kernel kills this
    process if the parent dies (PDEATHSIG), so no worker outlives the command."""
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    try:
        ctypes.CDLL(None).prctl(_PR_SET_PDEATHSIG, signal.SIGKILL)
    except (OSError, AttributeError):
        pass


# The message that asks a worker to end at the lowest priority (see leave), sent by a parent
# that ends soon after (the CLI's pool); None asks it to end at once
LEAVE_LATER = "leave at the lowest priority"


def parent_messages(conn):
    """The parent's messages on `conn`, one at a time; the worker process ends (exit 0)
    when the parent sends None, LEAVE_LATER or the pipe closes (see leave)."""
    while True:
        try:
            msg = conn.recv()
        except (EOFError, OSError):   # the parent is gone: nobody waits for this exit
            leave(later=True)
        if msg is None or msg == LEAVE_LATER:
            leave(later=msg is not None)
        yield msg


def leave(later: bool) -> None:
    """End this worker; later=True: at the lowest priority (nice 19), for a worker nobody
    waits for. Its exit, the kernel unmapping its copy of the parent (50-70 ms of CPU for a
    parent with numba and a 4096^2 frame), then takes only CPU time nobody else wants: the
    CLI's pool ends while its parent encodes the frame on both CPUs, and the exit no longer
    takes a CPU from that encode. As the worker maps the frame meanwhile, the parent is
    seldom the last process to unmap it, and does not pay for freeing its pages
    (bench/RESULTS.md, "The whole command's timeline"). Not for a parent that goes on: on
    a loaded machine a nice-19 exit can take seconds, and multiprocessing joins its
    children when the parent's interpreter exits; such a parent sends None: they end at
    once."""
    if later:
        try:
            os.nice(19)
        except OSError:   # a priority that cannot be lowered: ends as it is
            pass
    os._exit(0)


def _claim(counter, lock) -> int:
    """The next chunk or band of the frame or step: the shared counter, incremented."""
    with lock:
        c = int(counter[0])
        counter[0] = c + 1
    return c


def _run_bands(v: dict, msg: dict, lock) -> None:
    """One step of band work: task(views, band, bands, *args) for each band this worker
    claims, until none is left."""
    task, bands, args = msg["task"], msg["bands"], msg["args"]
    while (c := _claim(v["counter"], lock)) < bands:
        task(v, c, bands, *args)


def _worker_main(index: int, conn, arena, lock) -> None:
    become_worker()
    scratch: dict = {}
    for msg in parent_messages(conn):
        if "populate" in msg:   # no reply: the parent's next message waits behind it
            populate(arena, msg["populate"])
            continue
        try:
            v = _views(arena, msg["layout"])
            if "task" in msg:
                _run_bands(v, msg, lock)
                conn.send(("done", index))
                continue
            order, cuts, counter = v["order"], v["chunks"], v["counter"]
            nchunks = len(cuts) - 1
            while (c := _claim(counter, lock)) < nchunks:
                tiles = order[cuts[c]:cuts[c + 1]]
                _raster_views(v, msg, tiles, scratch)
                v["worker"][tiles] = index
            _inherited.clear()   # only the frame this worker was forked for reads them
            conn.send(("done", index))
        except BaseException as e:  # report, never hang the parent
            try:
                conn.send(("error", f"{type(e).__name__}: {e}"))
            except OSError:
                os._exit(1)


def populate(arena, nbytes: int) -> None:
    """Map the arena's first `nbytes` into this process's page tables, each page zeroed by
    whichever process maps it first, so that writing them later takes no page fault. A
    fresh 4096^2 frame's 64 MiB took 73-80 ms of CPU in page faults when the raster first
    wrote it, and 42-44 ms in a worker even where another process had zeroed them (a shared
    page is mapped per process, and not at fork). A kernel without MADV_POPULATE_WRITE
    (before 5.14) leaves them to fault as before."""
    try:
        arena.madvise(_MADV_POPULATE_WRITE, 0, min(nbytes, len(arena)))
    except (OSError, ValueError):
        pass


class TilePool:
    """A persistent set of forked workers. Use as a context manager, or call close()."""

    def __init__(self, workers: int) -> None:
        self.workers = max(1, int(workers))
        self._procs: list = []
        self._conns: list = []
        self._arena = None
        self._capacity = 0
        self._lock = None
        self._owner = os.getpid()   # a process forked from the owner must not use it
        self._early = False   # forked by start_for, no frame drawn yet

    def __enter__(self) -> "TilePool":
        return self

    def __exit__(self, *exc) -> None:
        self.close()

    def _new_arena(self, capacity: int) -> None:
        self.close()
        self._capacity = max(capacity, 1 << 20)
        self._arena = mmap.mmap(-1, self._capacity)

    def _fork(self) -> None:
        ctx = mp.get_context("fork")
        self._lock = ctx.Lock()
        for i in range(self.workers):
            parent, child = ctx.Pipe()
            p = ctx.Process(target=_worker_main, args=(i, child, self._arena, self._lock),
                            daemon=True, name=f"tilerast-worker-{i}")
            p.start()
            child.close()
            self._procs.append(p)
            self._conns.append(parent)

    def close(self, abandon: bool = False, wait: bool = True, later: bool = False) -> None:
        """End the workers: each is asked to exit and given a second, or, with abandon=True
        (a frame left unfinished: Ctrl-C, a dead worker), killed at once, as the tiles it is
        drawing are of no use (a worker finishes its chunk before it reads a message).
        wait=False (idle workers, a frame's own pool once its frame is drawn): each is asked
        to exit and left to do so while the caller goes on; multiprocessing reaps it (at
        the next process started, or at exit). A worker's exit, the unmapping of its copy
        of the parent, took 50-70 ms of the command's wall time between the raster and the
        PNG (f_tigerlike at 4096^2); it overlaps the PNG's encode. later=True (with
        wait=False, for a process that ends soon after: the CLI's pool): they exit at the
        lowest priority (leave), after the encode has had the CPUs."""
        stop_workers(self._procs, self._conns, None if abandon else 1.0, join=wait or abandon,
                     later=later and not wait and not abandon)
        self._procs, self._conns = [], []
        # Dropped, not closed: frames handed out without a copy hold the mapping (numpy keeps
        # the mmap as their base, without a buffer export that close() would see), and it is
        # unmapped when the last of them goes.
        self._arena = None

    def start(self) -> "TilePool":
        """Fork the workers now, through a tiny frame, rather than at the first frame that
        repays a fork (a render keeps smaller ones in-process until then): for a pool that
        will serve many frames, such as an interactive viewer's."""
        if not self._procs:
            from .commands import CommandListBuilder
            from .frame import RenderSettings, prepare
            from .viewport import Viewport
            b = CommandListBuilder()
            b.fill([[0, 0], [8, 0], [0, 8]], [[0, 1, 2]], 0, b.solid_paint((0, 0, 0, 1)))
            self.raster(prepare(b.build(), Viewport.fit(8, 8, 8, 8), RenderSettings(), {}))
        return self

    def start_for(self, width: int, height: int) -> "TilePool":
        """Fork the workers now, before the job of a width x height frame exists (the CLI:
        before the parse, while the second CPU has nothing to do), around an arena whose
        first bytes will hold that frame, and let each worker map the frame's pages
        meanwhile (populate), which the raster then writes without a page fault. The job's
        inputs are copied into the arena at its frame, as on a pool's later frames. For
        the compiled kernels (tilerast.jit.AOT_LOADED): the workers have every kernel from
        the fork, where with numba's JIT each would load the tile kernel on its own."""
        if not self._procs:
            frame = _aligned(width * height * 4)
            self._new_arena(frame + _INPUT_ROOM)
            self._fork()
            for c in self._conns:
                c.send({"populate": frame})
            self._early = True
        return self

    @property
    def started(self) -> bool:
        """Whether the workers are forked (the next frame pays no fork)."""
        return bool(self._procs)

    @property
    def usable_here(self) -> bool:
        """Whether this process owns the pool (a process forked from its owner, such as a
        flatten part's, holds a copy of it whose workers are not its own)."""
        return os.getpid() == self._owner

    def pids(self) -> list[int]:
        return [p.pid for p in self._procs]

    def raster(self, job, copy: bool = True,
               progress=None) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Render `job`; the frame and counters are copies, or with copy=False views of the
        arena that stay valid until this pool's next frame (the pool may be closed).
        `progress(tiles, total)`, if given, is called about ten times a second while the
        workers draw, with the tiles handed out to them so far."""
        ntiles = len(job.bins.tri_off) - 1
        arrays = {"sc." + k: getattr(job.scene, k) for k in SetupScene._fields}
        # the tile kernels never read the draw of each PATH edge (the bins' entries carry
        # it): an empty array of its type, not f_tigerlike's 11 MB at 4096^2, goes across
        arrays["sc.edge_draw"] = np.zeros(0, job.scene.edge_draw.dtype)
        arrays.update({"bins." + k: getattr(job.bins, k) for k in Bins._fields})
        arrays.update(order=job.order, chunks=_chunks(job.order, job.costs, self.workers),
                      background=job.background, lut=job.lut,
                      counter=np.zeros(1, np.int64))
        outputs = {"image": ((job.height, job.width, 4), np.uint8),
                   "counts": ((ntiles, 5), np.int64), "worker": ((ntiles,), np.int16)}
        # the frame first (where start_for's workers mapped its pages), then the counters,
        # then room for every input: later frames copy theirs in
        offsets, off = {}, 0
        for name, (shape, dt) in outputs.items():
            offsets[name] = off
            off += _aligned(int(np.prod(shape)) * np.dtype(dt).itemsize)
        for name, a in arrays.items():
            offsets[name] = off
            off += _aligned(a.nbytes)
        fresh = off > self._capacity or not self._procs
        if self._early and not fresh and \
                sum(a.nbytes for a in arrays.values()) > _EARLY_COPY_LIMIT:
            self.close(wait=False)   # its workers leave at once (see _EARLY_COPY_LIMIT)
            fresh = True
        self._early = False
        if fresh:
            self._new_arena(max(off, self._capacity * 2))
        # the counter is written by the workers: it is shared, never inherited
        inherited = {name: a for name, a in arrays.items()
                     if fresh and name != "counter" and _inheritable(a)}
        layout = {name: (a.dtype.str, a.shape, None if name in inherited else offsets[name])
                  for name, a in arrays.items()}
        layout.update({name: (np.dtype(dt).str, shape, offsets[name])
                       for name, (shape, dt) in outputs.items()})
        msg = {"layout": layout, "sample_rate": job.sample_rate, "tile_size": job.tile_size,
               "layers": job.layers, "width": job.width, "height": job.height}
        global _inherited
        _inherited = inherited
        try:
            v = _views(self._arena, layout)
            for name, a in arrays.items():
                if name not in inherited:
                    v[name][...] = a
            if fresh:
                # compile or load the kernel here, for exactly the array types the workers
                # will see (arena views and inherited arrays), on no tiles; then fork, and the
                # workers start warm
                _raster_views(v, msg, np.zeros(0, np.int32), {})
                self._fork()
            elif not variant_ready(job.scene, job.bins):
                # a tile kernel variant the workers were not forked with: compiled here once,
                # and the workers load it from the cache, rather than each compiling it
                _raster_views(v, msg, np.zeros(0, np.int32), {})
        finally:
            _inherited = {}
        try:
            for c in self._conns:
                c.send(msg)
            cuts, counter, total = v["chunks"], v["counter"], len(job.order)
            # a chunk counter past the last chunk: workers that found no chunk left
            self._wait(None if progress is None else
                       lambda: progress(int(cuts[min(int(counter[0]), len(cuts) - 1)]), total))
            if progress is not None:
                progress(total, total)
        except BaseException:
            self.close(abandon=True)  # a frame that did not finish leaves no worker behind
            raise
        if copy:
            return v["image"].copy(), v["counts"].copy(), v["worker"].copy()
        return v["image"], v["counts"], v["worker"]

    def run_bands(self, steps, arrays: dict, outputs: dict,
                  scratch: dict | None = None) -> dict:
        """Run band work on the workers: for each step (task, bands, args) in turn,
        task(views, band, bands, *args) for every band in range(bands), each band on the
        worker that claims it, the next step only once every band of this one is done.
        `views` maps the names of `arrays` (copied into the arena) and of `outputs`
        (name -> (shape, dtype), made in the arena, not cleared: the bands write all of
        them) and of `scratch` (the same, for buffers between steps) to arena views.
        `task` must be a module-level function (it is sent by name);
        its kernels should be compiled or loaded in this process first, so that workers
        forked here start warm. Returns a copy of each output."""
        arrays = dict(arrays, counter=np.zeros(1, np.int64))
        sized = [(n, a.shape, a.dtype) for n, a in arrays.items()] + \
            [(n, tuple(shape), np.dtype(dt))
             for n, (shape, dt) in {**(scratch or {}), **outputs}.items()]
        layout, off = {}, 0
        for name, shape, dt in sized:
            layout[name] = (dt.str, shape, off)
            off += _aligned(int(np.prod(shape)) * dt.itemsize)
        if off > self._capacity or not self._procs:
            self._new_arena(max(off, self._capacity * 2))
            self._fork()
        v = _views(self._arena, layout)
        for name, a in arrays.items():
            v[name][...] = a
        try:
            for task, bands, args in steps:
                v["counter"][0] = 0
                for c in self._conns:
                    c.send({"layout": layout, "task": task, "bands": int(bands),
                            "args": tuple(args)})
                self._wait()
        except BaseException:
            self.close(abandon=True)   # as a frame that did not finish
            raise
        return {name: v[name].copy() for name in outputs}

    def _wait(self, tick=None) -> None:
        pending = {c: p for c, p in zip(self._conns, self._procs)}
        while pending:
            ready = mp.connection.wait(list(pending) + [p.sentinel for p in pending.values()],
                                       timeout=1.0 if tick is None else 0.1)
            if tick is not None:
                tick()
            for r in ready:
                if r in pending:
                    try:
                        status, detail = r.recv()
                    except (EOFError, OSError):   # its end closed: the worker is gone
                        _raise_dead(pending[r], wait=1.0)
                    if status != "done":
                        raise WorkerError(f"a render worker failed: {detail}")
                    del pending[r]
            for c, p in list(pending.items()):
                if not p.is_alive() and not c.poll():
                    _raise_dead(p, wait=0.0)


def stop_workers(procs: list, conns: list, grace: float | None, join: bool = True,
                 later: bool = False) -> None:
    """Ends forked workers: each is sent None (its exit message) and given `grace` seconds to
    leave, or, with grace=None, killed at once; a worker still alive then is killed. Then
    their pipes are closed. join=False: only sent None (later=True: LEAVE_LATER, see leave),
    and their pipes closed (each ends on its own). The tile pool and directory mode's file
    pool both end so."""
    for c in conns:
        try:
            c.send(LEAVE_LATER if later and not join else None)
        except OSError:
            pass
    for p in procs if join else ():
        if grace is not None:
            p.join(timeout=grace)
        if p.is_alive():
            p.kill()
            p.join(timeout=1.0)
    for c in conns:
        c.close()


def _raise_dead(p, wait: float) -> None:
    p.join(timeout=wait)   # a killed worker's pipe closes a moment before it is reaped
    code = p.exitcode
    how = f"signal {-code}" if code is not None and code < 0 else f"exit {code}"
    raise WorkerError(f"render worker {p.name} died ({how})")
