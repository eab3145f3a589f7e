"""Rendering on a Dask cluster: batches of files, and one huge canvas in bands.

Input: a dask.distributed `Client` (`connect("tcp://host:8786")`, or "local:N" for a
LocalCluster of N single-threaded worker processes), the jobs or the canvas, the options.
Output: the PNGs (batches) or the BigTIFF (a canvas), and the same `batch.Summary` that
directory mode gives.

- Batches (`render_many`): the jobs go out in tasks of up to BATCH_FILES files (a few hundred,
  never a task a file: a task costs the scheduler about a millisecond), each worker renders
  its files in its own process (batch.render_job, as a file worker of directory mode does: a
  Dask worker is a daemonic process and cannot fork a pool) and writes the PNGs itself, beside
  their destinations and renamed into place; a task sends back only each file's status,
  warnings and seconds. A worker lost mid-task has the task run again elsewhere by Dask: its
  files are rendered again and renamed over, so every output exists once and whole.
- Kernels are loaded once per worker before the first task (`client.run(batch.warm_up)`),
  from the workers' numba cache (NUMBA_CACHE_DIR where they run: give them one shared folder,
  and a cluster compiles once).
- A canvas (`render_canvas`): the client parses and flattens once; the CommandList goes to
  every worker once (`scatter(broadcast=True)`); each task renders a band of whole tile rows
  (tilerast.band, the frame set up once per worker) and compresses it into TIFF tiles, which
  come back to the client and go straight into the file in order (tilerast.tiff). The client
  holds compressed bands only, a worker its band in flight.
"""
from __future__ import annotations

import math
import os
import time
import uuid
from contextlib import contextmanager
from dataclasses import replace
from pathlib import Path

from .batch import BatchUsageError, Options, Summary, clean_temporaries, new_batch, render_job

BATCH_FILES = 400
# Tasks per worker at least, where the files allow, so that a fast worker takes over a slow
# one's share near the end of the batch.
TASKS_PER_WORKER = 4
# A band's rows (rounded to whole tiles of both the render and the TIFF): 512 rows of a
# 65,536-wide canvas are 128 MiB of RGBA, a worker's main memory beside the frame's geometry.
BAND_ROWS = 512


@contextmanager
def connect(spec: str):
    """A Client for "local:N" (a LocalCluster of N worker processes, one thread each, closed
    with the client) or for a scheduler's address."""
    from dask.distributed import Client, LocalCluster
    if not spec.startswith("local:"):
        with Client(spec) as client:
            yield client
        return
    try:
        n = int(spec[6:])
    except ValueError:
        raise BatchUsageError(f"--dask local:N takes a number of workers, not {spec!r}") \
            from None
    if n < 1:
        raise BatchUsageError("--dask local:N needs at least one worker")
    import dask
    # without Dask's statistical profiler in its workers: its thread samples the task's stack
    # every 10 ms and took 15-20 % of a worker's CPU on small files (1,000 icons in one task:
    # 4.52-4.70 ms a file with it, 4.29 without, 3.85-4.35 in a plain process); a cluster of
    # the user's keeps the user's setting (distributed.worker.profile.enabled)
    with dask.config.set({"distributed.worker.profile.enabled": False}):
        cluster = LocalCluster(n_workers=n, threads_per_worker=1, processes=True,
                               dashboard_address=":0")
    with cluster, Client(cluster) as client:
        yield client


def _worker_count(client) -> int:
    return max(1, len(client.scheduler_info().get("workers", {})))


def _warm() -> None:
    import gc

    from .batch import warm_up
    warm_up()
    # as directory mode's file workers do (batch_pool): the collector then walks only the
    # objects made from now on, not the worker's own (Dask's state, the kernels) at every pass
    gc.freeze()


def _render_files(jobs: list, opts: Options) -> list:
    """A task: render these (source, destination) files in this worker's process."""
    new_batch()
    return [render_job(Path(s), Path(d), opts) for s, d in jobs]


def render_many(paths, out_dir, client, opts: Options | None = None, root=None,
                report=None) -> Summary:
    """Render SVG files on a Dask cluster: each of `paths` to out_dir / its path relative to
    `root` (default: their common folder) with .png; returns the Summary. `report(meta)` is
    called for each file as its task comes back."""
    from .batch import SUFFIXES
    t0 = time.perf_counter()
    paths = [Path(p) for p in paths]
    if opts is None:
        from tilerast.render import RenderSettings
        opts = Options(RenderSettings(workers=1))
    if root is None:
        root = Path(os.path.commonpath([p.resolve().parent for p in paths])) if paths else None
    jobs = []
    for p in paths:
        rel = p.resolve().relative_to(Path(root).resolve())
        if rel.suffix.lower() in SUFFIXES:
            rel = rel.with_suffix("")
        jobs.append((str(p), str(Path(out_dir) / rel.with_suffix(".png"))))
    return run_jobs(jobs, client, opts, report, t0)


def run_jobs(jobs: list, client, opts: Options, report=None, t0: float | None = None) -> Summary:
    """render_many for (source, destination) pairs."""
    from dask.distributed import as_completed
    t0 = time.perf_counter() if t0 is None else t0
    summary = Summary()
    if not jobs:
        return summary
    opts = replace(opts, settings=replace(opts.settings, workers=1))   # in-process
    workers = _worker_count(client)
    size = max(1, min(BATCH_FILES, math.ceil(len(jobs) / (workers * TASKS_PER_WORKER))))
    tasks = [jobs[i:i + size] for i in range(0, len(jobs), size)]
    client.run(_warm)
    futures = client.map(_render_files, tasks, opts=opts, pure=False)
    try:
        for fut in as_completed(futures):
            for r in fut.result():
                if r["status"] == "done":
                    summary.done += 1
                else:
                    summary.failed.append((r["src"], r["error"]))
                if report is not None:
                    report(r)
            fut.release()
    except BaseException:   # Ctrl-C, or the cluster gone: nothing left running for us
        client.cancel(futures, force=True)
        raise
    clean_temporaries(jobs)
    summary.seconds = time.perf_counter() - t0
    return summary


_frames: dict = {}   # per worker process: the FrameSetup of the canvas being rendered


def _render_band(cl, token: str, viewport, settings, row0: int, row1: int) -> tuple:
    """A task: one band of the canvas, as compressed TIFF tiles, with the setup's warnings
    (the same for every band)."""
    import numpy as np

    from tilerast.band import FrameSetup
    from tilerast.tiff import compress_band
    if token not in _frames:
        _frames.clear()   # one canvas at a time
        # Arrays that arrive through Dask's serialization can carry a dtype numpy converts
        # with a new view; a mip chain holds its image weakly (tilerast.mipmap) and would
        # lose such a view at once, so the list holds the exact arrays setup will use.
        cl.images[:] = [np.ascontiguousarray(i, dtype=np.uint8) for i in cl.images]
        _frames[token] = FrameSetup(cl, viewport, settings)
    frame = _frames[token]
    return frame.warnings, compress_band(frame.render_rows(row0, row1))


def render_canvas(cl, viewport, settings, client, out_path, bands, report=None) -> list:
    """Render the CommandList's canvas band by band on the cluster into a BigTIFF at
    `out_path`; `bands` from tilerast.band.band_rows; report(rows) after each band. Returns
    the setup's warnings (one line each)."""
    from tilerast.tiff import write_tiff
    token = uuid.uuid4().hex
    settings = replace(settings, workers=1)
    shared = client.scatter(cl, broadcast=True)   # once per worker, not once per task
    futures = [client.submit(_render_band, shared, token, viewport, settings, a, b,
                             pure=False, priority=-i) for i, (a, b) in enumerate(bands)]

    warnings: list = []

    def in_order():
        for fut, (a, b) in zip(futures, bands):
            warnings[:], tiles = fut.result()
            fut.release()
            if report is not None:
                report(b - a)
            yield tiles

    try:
        write_tiff(out_path, viewport.width, viewport.height, in_order())
    except BaseException:
        client.cancel(futures, force=True)
        raise
    return warnings
