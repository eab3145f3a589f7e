"""Resolving and flattening a document in parts on forked processes.

Input: a fresh flattener (frontend.flatten.Flattener), a scene whose resolve walk has not
run (frontend.svg.deferred.DeferredScene), the base transform and a process count. Output:
the flattener's builder holds the document's draws in the serial order; the scene's
warnings list holds the serial warnings in the serial order (the parse's, the walk's, then
the flatten's); the flattener's `warnings` is that list again.

Where the document can be cut (frontend.svg.cuts: runs of elements in document order under
plain groups only), each forked child (copy-on-write: it has the whole element tree, its
ids and style sheets) resolves one run, flattens it and sends its CommandList back as
frontend.flatten_parallel's parts do (fork_part / receive_part); the parent resolves and
flattens the first run meanwhile, then joins the others in order. The walk's warnings of a
run are noted through the scene (each message once, as the whole walk notes them), the
flatten's are kept apart and follow them all. A child that fails or dies has its run done
again by the parent, so errors are the serial ones; so has one that sends nothing for far
longer than the parent's own run took (flatten_parallel.patience), and one whose <use>
copies, added to those before it, pass the walk's budget (resolve.MAX_USE_NODES): the
parent's walk then stops where the whole walk would, and the runs after it are dropped, as
the whole walk drops the rest. Where the document is not cut, it is resolved whole and flattened as any
scene (frontend.flatten_parallel.flatten_in_parts).
"""
from __future__ import annotations

import time

from .flatten_parallel import flatten_in_parts, fork_part, join_part, patience, reap, \
    receive_part


def _resolve_and_flatten(f, scene, skip, base):
    """In the process that runs it: the run's walk, then its flatten into `f`; the walk's
    new warnings and the run's <use> copies (the scene's count before it taken away)."""
    seen, uses = len(scene.warnings), scene.use_nodes
    root = scene.resolve_run(skip)
    f.run([(root, base, 1.0, None, 0)])
    return scene.warnings[seen:], scene.use_nodes - uses


def flatten_document(f, scene, base, workers: int) -> None:
    runs = scene.runs(workers) if workers > 1 else None
    if runs is None:
        flatten_in_parts(f, scene.root, base, workers)
        return
    walk_warnings, f.warnings = scene.warnings, []
    children = []   # (pid, read end, shared file) of the children not yet received
    try:
        for skip in runs[1:]:
            child = fork_part(f, lambda skip=skip: _resolve_and_flatten(f, scene, skip, base))
            if child is None:   # the parent does the rest
                break
            children.append(child)
        t0 = time.perf_counter()
        _resolve_and_flatten(f, scene, runs[0], base)
        wait = patience(time.perf_counter() - t0)
        for skip in runs[1:]:
            if scene.copies_exceeded(scene.use_nodes):
                break   # the walk stopped in an earlier run: the rest is dropped
            got = receive_part(children.pop(0), wait) if children else None
            if got is None or scene.copies_exceeded(scene.use_nodes + got[3][1]):
                _resolve_and_flatten(f, scene, skip, base)
                continue
            warnings, uses = got[3]
            for msg in warnings:
                scene.warn(msg)
            scene.use_nodes += uses
            join_part(f, got)
    finally:
        reap(children)
        scene.release()
    walk_warnings.extend(f.warnings)
    f.warnings = walk_warnings
