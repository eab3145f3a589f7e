"""Directory mode's file workers: forked once for a batch, fed chunks of files.

Input: the worker count, the batch's `Options` and the function that renders one file in a
worker (frontend.batch.render_job). Output: `FilePool.run(jobs)` yields each file's
metadata (status, warnings, seconds; a deferred file's frame) as its chunk comes back. Also
`clean_temporaries` (what a lost worker left beside its outputs) and `one_line` (an error's
first line), which Dask's side uses too.

Files go out in chunks (chunk_size, up to CHUNK_FILES) and come back one message a chunk:
per message the parent wakes, unpickles and feeds the next, which cost it about 0.3 ms of
CPU a file when each file was a message both ways (bench/RESULTS.md), on the CPUs the workers
share. Each worker notes in shared memory which file of its chunk it is drawing, so a worker
that dies fails that file alone; the rest of its chunks go to the other workers (the files
it had finished are drawn again: their reports were in the lost message; outputs are renamed
into place, so each is written whole).
"""
from __future__ import annotations

import gc
import os
import pickle
from pathlib import Path

# Chunks of files a worker holds at once: one drawing, one waiting, so it never waits for
# the parent.
_QUEUE = 2
# The most files a chunk holds: 16 icons are about 60 ms of a worker's work, so reports
# and the progress bar still come several times a second.
CHUNK_FILES = 16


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


def one_line(e: BaseException) -> str:
    text = str(e).strip().splitlines()
    return text[0] if text else type(e).__name__


def _file_worker(conn, opts, render, drawing, slot: int) -> None:
    from tilerast.pool import become_worker, parent_messages   # loaded by warm_up already
    become_worker()
    # a worker parses file after file, and parsed trees hold cycles: its collector runs, over
    # the objects made from now on only (the start-up's are frozen, see cli.main)
    gc.freeze()
    gc.enable()
    for chunk in parent_messages(conn):
        out = []
        for i, (src, dst) in enumerate(chunk):
            drawing[slot] = i   # which file of the chunk, should this process die on it
            try:
                out.append(render(Path(src), Path(dst), opts, True))
            except Exception as e:   # a bug: still reported for this file only
                out.append({"status": "failed", "src": src, "seconds": 0.0, "warnings": [],
                            "error": f"internal error: {type(e).__name__}: {one_line(e)}"})
        try:
            conn.send(out)
        except OSError:
            os._exit(1)
        drawing[slot] = -1   # between chunks (a death now is blamed on the next's first)


def chunk_size(jobs: int, workers: int) -> int:
    """Files sent to a worker in one message and reported back in one: up to CHUNK_FILES,
    fewer where the batch is small, so that every worker gets a share to the end."""
    return max(1, min(CHUNK_FILES, jobs // (workers * 8)))


class FilePool:
    """Forked workers that each render whole files (render_job), fed a few chunks at a
    time. Each worker notes in shared memory which file of its chunk it is drawing: one that
    dies fails that file, and the rest of its chunks go to the others (the files it had
    finished are drawn again: their reports were in the lost message)."""

    def __init__(self, workers: int, opts, render) -> None:
        """`render(src, dst, opts, allow_defer=True)`: batch.render_job, which a worker runs
        on each file of its chunks."""
        import multiprocessing as mp   # here: a single file's command never forks file workers
        ctx = mp.get_context("fork")
        self.drawing = ctx.RawArray("q", workers)   # per worker, its chunk's file in hand
        self.procs, self.conns = [], []
        for i in range(workers):
            parent, child = ctx.Pipe()
            p = ctx.Process(target=_file_worker, args=(child, opts, render,
                                                       self.drawing, i),
                            daemon=True, name=f"tilerast-files-{i}")
            p.start()
            child.close()
            self.procs.append(p)
            self.conns.append(parent)
        self._held: dict = {}

    def run(self, jobs: list[tuple[Path, Path]]):
        """Yield each job's metadata as it comes (in the order their chunks finish)."""
        from multiprocessing.connection import wait
        size = chunk_size(len(jobs), len(self.conns))
        todo = [jobs[i:i + size] for i in range(0, len(jobs), size)][::-1]
        held = self._held = {c: [] for c in self.conns}   # chunks sent to a worker, oldest first
        proc = dict(zip(self.conns, self.procs))
        slot = {c: i for i, c in enumerate(self.conns)}

        def feed(c):
            while todo and len(held[c]) < _QUEUE:
                chunk = todo.pop()
                c.send([(str(s), str(d)) for s, d in chunk])
                held[c].append(chunk)

        for c in self.conns:
            feed(c)
        while any(held.values()):
            live = [c for c in held if held[c]]
            ready = wait(live + [proc[c].sentinel for c in live], timeout=1.0)
            for c in live:
                if c in ready or proc[c].sentinel in ready:
                    try:
                        data = c.recv_bytes()
                    except (EOFError, OSError):   # the worker died drawing its oldest chunk
                        lost = held.pop(c)
                        at = min(max(int(self.drawing[slot[c]]), 0), len(lost[0]) - 1)
                        dead = lost[0][at]
                        clean_temporaries([dead])
                        proc[c].join(timeout=1.0)
                        code = proc[c].exitcode
                        yield {"status": "failed", "src": str(dead[0]), "warnings": [],
                               "seconds": 0.0, "error": f"render worker died (exit {code})"}
                        rest = lost[0][:at] + lost[0][at + 1:]
                        todo.extend(reversed([ch for ch in [rest] + lost[1:] if ch]))
                        if not held:
                            raise RuntimeError("every render worker died")
                        for other in held:
                            feed(other)
                        continue
                    results = pickle.loads(data)
                    for r in results:   # a deferred frame weighs its whole message (DEFER_BYTES)
                        r["bytes"] = len(data) if r["status"] == "defer" else 0
                    held[c].pop(0)
                    feed(c)
                    yield from results

    def close(self, kill: bool = False) -> None:
        """End the workers; kill=True (Ctrl-C, an error): at once, and the temporaries of
        the files they were drawing removed."""
        from tilerast.pool import stop_workers   # once a batch
        stop_workers(self.procs, self.conns, None if kill else 2.0)
        self.procs, self.conns = [], []
        if kill:
            clean_temporaries([job for chunks in self._held.values() for chunk in chunks
                               for job in chunk])
