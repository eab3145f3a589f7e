"""Resolving and flattening a document in parts on forked processes.

Input: a fresh flattener (frontend.flatten.Flattener), a scene whose resolve walk has not
run (frontend.svg.deferred.DeferredScene), the base transform and a process count. Output:
the flattener's builder holds the document's draws in the serial order; the scene's
warnings list holds the serial warnings in the serial order (the parse's, the walk's, then
the flatten's); the flattener's `warnings` is that list again.

Where the document can be cut (frontend.svg.cuts: runs of elements in document order under
plain groups only), into RUNS_PER_PROCESS runs a process, the runs are taken one at a time:
the parent from the front, each forked child (copy-on-write: it has the whole element tree,
its ids and style sheets) from the back, until they meet (`Claims`: two counters in a shared
file, under a lock). So a child that gets little of a loaded machine's time takes fewer
runs, and the parent waits at most for the one each child is on. The parent resolves and
flattens its runs straight into its builder, in order; a child keeps a CommandList per run
and sends them all back when none is left, as frontend.flatten_parallel's parts do
(fork_part / receive_part), and the parent joins them in order. The walk's warnings of a
run are noted through the scene (each message once, as the whole walk notes them), the
flatten's are kept apart and follow them all. A run that a child did not send (it failed,
died, or sent nothing for far longer than the parent's own runs took:
flatten_parallel.patience) is done by the parent, so errors are the serial ones; so is one
whose <use> copies, added to those before it, pass the walk's budget
(resolve.MAX_USE_NODES): the parent's walk then stops where the whole walk would, and the
runs after it are dropped, as the whole walk drops the rest. Where the document is not
cut, it is resolved whole and flattened as any scene (flatten_parallel.flatten_in_parts).
"""
from __future__ import annotations

import fcntl
import mmap
import os
import struct
import time

from tilerast.commands import CommandListBuilder

from .flatten_parallel import flatten_in_parts, fork_part, patience, reap, receive_part

# Runs per process: more make the shares even out on a loaded machine, each costs a walk
# over the units outside it (b_tris10k: 10,000 at 0.3 us) and a CommandList to join.
RUNS_PER_PROCESS = 3


class Claims:
    """Runs 0 .. n-1, each taken once: `take(True)` the next from the front, `take(False)`
    the next from the back, None when none is left; shared by the processes forked after it
    is made (a counter pair in a shared file, read and changed under its lock)."""

    def __init__(self, n: int):
        self.fd = os.memfd_create("tilerast-runs")
        os.ftruncate(self.fd, 16)
        self.counters = mmap.mmap(self.fd, 16)
        self.counters[:] = struct.pack("qq", 0, n)

    def take(self, front: bool) -> int | None:
        fcntl.lockf(self.fd, fcntl.LOCK_EX)
        try:
            a, b = struct.unpack("qq", self.counters)
            if a >= b:
                return None
            a, b, took = (a + 1, b, a) if front else (a, b - 1, b - 1)
            self.counters[:] = struct.pack("qq", a, b)
            return took
        finally:
            fcntl.lockf(self.fd, fcntl.LOCK_UN)

    def close(self) -> None:
        self.counters.close()
        os.close(self.fd)


def _resolve_and_flatten(f, scene, skip, base, kept: list):
    """In the process that runs it: the run's walk, then its flatten into `f`; the walk's
    new warnings and the run's <use> copies (the scene's count before it taken away). The
    run's tree goes to `kept`, held till the flatten ends as a whole scene's is: the
    flattener's caches by object id (flatten.paint_count's, clip_cull's) must not see a
    freed group's id again on a later run's group."""
    seen, uses = len(scene.warnings), scene.use_nodes
    root = scene.resolve_run(skip)
    kept.append(root)
    f.run([(root, base, 1.0, None, 0)])
    return scene.warnings[seen:], scene.use_nodes - uses


def _child_runs(f, scene, cut, claims: Claims, base) -> dict:
    """In a child: the runs it takes from the back, each as run index -> (CommandList, the
    walk's warnings, the flatten's, <use> copies)."""
    done, noted, kept = {}, scene.noted(), []
    while (i := claims.take(False)) is not None:
        f.b, seen = CommandListBuilder(), len(f.warnings)
        # each run as if it were the child's first: all its warnings, its copies from none
        # (the parent drops the warnings noted before and adds the copies)
        scene.forget_since(noted)
        scene.use_nodes = 0
        walk, uses = _resolve_and_flatten(f, scene, cut.skip(i), base, kept)
        done[i] = (f.b.build(), walk, f.warnings[seen:], uses)
    f.b = CommandListBuilder()   # fork_part's own CommandList: none
    return done


def flatten_document(f, scene, base, workers: int) -> None:
    cut = scene.runs(RUNS_PER_PROCESS * workers) if workers > 1 else None
    if cut is None:
        flatten_in_parts(f, scene.root, base, workers)
        return
    walk_warnings, f.warnings = scene.warnings, []
    claims, kept = Claims(len(cut)), []
    children = []   # (pid, read end, shared file) of the children not yet received
    try:
        for _ in range(workers - 1):
            child = fork_part(f, lambda: _child_runs(f, scene, cut, claims, base))
            if child is None:   # the parent does the rest
                break
            children.append(child)
        t0, own = time.perf_counter(), 0   # the runs before `own` are the parent's
        while not scene.copies_exceeded(scene.use_nodes) and \
                (i := claims.take(True)) is not None:
            _resolve_and_flatten(f, scene, cut.skip(i), base, kept)
            own = i + 1
        wait = patience((time.perf_counter() - t0) / max(own, 1))
        sent = {}
        # where the parent took every run (a child found none) or the walk stopped, the
        # children are ended below without being waited for
        while children and own < len(cut) and not scene.copies_exceeded(scene.use_nodes):
            got = receive_part(children.pop(0), wait)
            if got is not None:
                sent.update(got[3])
                f.folded_deep |= got[2]
        for i in range(own, len(cut)):
            if scene.copies_exceeded(scene.use_nodes):
                break   # the walk stopped in an earlier run: the rest is dropped
            run = sent.get(i)
            if run is None or scene.copies_exceeded(scene.use_nodes + run[3]):
                _resolve_and_flatten(f, scene, cut.skip(i), base, kept)
                continue
            cl, walk, flat, uses = run
            for msg in walk:
                scene.warn(msg)
            scene.use_nodes += uses
            f.b.extend(cl)
            f.warnings.extend(flat)
    finally:
        reap(children)
        claims.close()
        scene.release()
    walk_warnings.extend(f.warnings)
    f.warnings = walk_warnings
