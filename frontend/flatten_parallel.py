"""Flattening in parts on forked processes, for scenes large enough to repay a fork.

Input: a fresh flattener (frontend.flatten.Flattener: `run(stack)` walks a stack of
(node, ctm, opacity, clip, depth) into its builder `b`, noting `warnings` and `folded_deep`),
the scene's root group, the base transform and a process count. Output: the flattener's
builder holds the whole scene's draws in the serial order, and its warnings the serial ones.

The split is taken where the drawing fans out: below the root, through any chain of
single-child groups without opacity or clip (a document's wrapper <g>), the children are
cut into runs of about equal numbers of elements, in draw order.
The parent flattens the first run while each forked child flattens one more (on its copy
of the still empty flattener) and sends its CommandList back: pickled through a pipe, its
arrays through a shared memory file (memfd) the parent maps without copying; the parent's
builder then takes them as they are (`CommandListBuilder.extend`), so the one copy is the
final build's, as in a serial flatten. A child that fails (or dies) has its run flattened
again by the parent, so errors surface as in a serial flatten; where no process or shared
file can be had, the parent flattens the runs left itself. Scenes with images stay
serial: an image's texels would travel back through the pipe for nothing. A filtered
group's image is worth its trip: making it (frontend.filters.apply) costs far more.
`fork_part`, `receive_part`, `join_part` and `reap` are the parts' machinery, which
frontend.resolve_parallel's parts (a run of a document resolved and flattened) share.
"""
from __future__ import annotations

import mmap
import os
import pickle
import select
import time

import numpy as np

from tilerast.commands import CommandListBuilder

from .fill_batch import is_plain_fill
from .layers import has_effects
from .scene import Group, Image, Pattern, Shape

# A part costs a fork, the copy-on-write faults of the objects the child walks, and the
# transfer of its arrays (memfd mapping, then the final build's copy); flattening costs about
# 20 us an element. Measured on 2 CPUs (serial -> 2 parts): 10,000 polygons 195 -> 147 ms,
# 2,000 polylines 56 -> 52 ms, 1,500 curved paths with 4.6 M triangles 215 -> 351 ms: below
# a few thousand elements the fixed and per-triangle costs win.
MIN_PARALLEL_ELEMENTS = 4000
# A plain colour fill, drawn in bulk with the plain fills around it (frontend.fill_batch)
# costs a fraction of that: 10,000 polygons flatten in 52-93 ms serially.
PLAIN_FILL_WORK = 0.3
# A filtered group is a pre-pass render and its primitives over the filter region: about a
# millisecond per 10,000 region pixels (a Figma drop shadow of 500 x 500 px: 25 ms), the
# flattening of some 50 elements per 10,000 pixels; its image comes back in the shared file.
FILTER_WORK_PER_PIXEL = 50.0 / 10_000
# A child's wait (patience): HANG_FACTOR times the parent's own run, HANG_GUARD_S at least.
HANG_GUARD_S = 30.0
HANG_FACTOR = 10.0
# A split this lopsided (one run with most of the work) saves too little to pay for a fork.
MAX_RUN_SHARE = 0.75


def _fan_out(root: Group, base):
    """The first group below `root` with more than one child, reached through groups that
    only pass a transform on; with the transform accumulated. None if there is none."""
    node, ctm = root, base
    while True:
        if node.opacity != 1.0 or node.clip is not None or has_effects(node):
            return None
        ctm = ctm @ node.transform
        if len(node.children) != 1 or not isinstance(node.children[0], Group):
            return (node, ctm) if len(node.children) > 1 else None
        node = node.children[0]


def _shape_work(siblings) -> list[float]:
    """What each of these siblings costs: PLAIN_FILL_WORK if it is a plain fill (drawn in a
    batch, frontend.fill_batch, with those before and after it, whatever groups lie
    between), 1.0 if it is another shape, 0.0 otherwise."""
    return [(PLAIN_FILL_WORK if is_plain_fill(c) else 1.0) if isinstance(c, Shape) else 0.0
            for c in siblings]


def _filter_work(g: Group) -> float:
    """A filtered group's work in elements: by its filter region's area in user units
    (frontend.filters.model.Filter.rect; the view scale is not known here)."""
    return sum(f.rect[2] * f.rect[3] for f in g.filters) * FILTER_WORK_PER_PIXEL


def _has_texels(c) -> bool:
    """An image, or a shape painted with a pattern (its tile is an image)."""
    if isinstance(c, Image):
        return True
    return isinstance(c, Shape) and any(
        p is not None and isinstance(p.paint, Pattern) for p in (c.fill, c.stroke))


def _work(children) -> list[float] | None:
    """The flattening work of each of these siblings in elements (shapes; a plain fill
    counts PLAIN_FILL_WORK; a filtered group _filter_work), None if any holds an image
    outside a filtered group, or a shape painted with a pattern (its tile is an image). The
    subtrees are walked, not recursed into: groups nest 20,000 deep."""
    work = []
    for top, w in zip(children, _shape_work(children)):
        if _has_texels(top):
            return None
        if isinstance(top, Shape):
            work.append(w)
            continue
        if top.filters:
            work.append(_filter_work(top))
            continue
        total, stack = 0.0, [top.children]
        while stack:
            level = stack.pop()
            for c, cw in zip(level, _shape_work(level)):
                if _has_texels(c):
                    return None
                total += cw
                if isinstance(c, Group):
                    if c.filters:
                        total += _filter_work(c)
                    else:
                        stack.append(c.children)
        work.append(total)
    return work


def _runs(work: list[float], parts: int) -> list[tuple[int, int]]:
    """Cut the children into `parts` consecutive runs [a, b) of about equal work."""
    cum = np.cumsum(work)
    cuts = np.searchsorted(cum, cum[-1] * np.arange(1, parts) / parts)
    bounds = [0, *sorted(set(int(c) + 1 for c in cuts if 0 <= c < len(work) - 1)), len(work)]
    return list(zip(bounds, bounds[1:]))


def _stack(run: list, ctm) -> list:
    return [(child, ctm, 1.0, None, 0) for child in reversed(run)]


def _child(f, work, w: int, shm: int) -> None:
    """In the forked child: `work()` draws into a fresh builder; the CommandList's arrays go
    into the shared file `shm` (pickle's out-of-band buffers), the rest down the pipe (with
    what `work` returned); exit without cleanup."""
    try:
        seen = len(f.warnings)
        f.b = CommandListBuilder()   # the parent's (empty) builder hands draws on in the parent
        extra = work()
        buffers: list = []
        head = pickle.dumps((f.b.build(), f.warnings[seen:], f.folded_deep, extra), protocol=5,
                            buffer_callback=buffers.append)
        sizes = [b.raw().nbytes for b in buffers]
        os.ftruncate(shm, max(sum(sizes), 1))
        with mmap.mmap(shm, max(sum(sizes), 1)) as m:
            at = 0
            for b, n in zip(buffers, sizes):
                m[at:at + n] = b.raw()
                at += n
        with os.fdopen(w, "wb") as out:
            out.write(pickle.dumps((sizes, head)))
    finally:
        os._exit(0)


def fork_part(f, work):
    """A forked child that runs `work()`, drawing into its copy of the flattener `f` (a fresh
    builder there): (pid, pipe's read end, shared file) for `receive_part`, or None where no
    process or shared file can be had."""
    try:
        shm = os.memfd_create("tilerast-flatten")
    except OSError:   # no memory or descriptors to spare
        return None
    r, w = os.pipe()
    try:
        pid = os.fork()
    except OSError:
        for fd in (r, w, shm):
            os.close(fd)
        return None
    if pid == 0:
        os.close(r)
        _child(f, work, w, shm)
    os.close(w)
    return pid, r, shm


def patience(own_run: float) -> float:
    """How long to wait for a child, whose run is about as long as the parent's own run of
    `own_run` seconds: far longer (a loaded machine may give it a fraction of a core), but
    not for ever (a child forked while another thread held a lock it needs would wait on it
    for ever; the parent then does its run)."""
    return max(HANG_GUARD_S, HANG_FACTOR * own_run)


def receive_part(child, wait: float | None = None):
    """The child's (CommandList, warnings, folded_deep, what its work returned), arrays as
    views of the shared file; None if the child failed, died or sent nothing in `wait`
    seconds (then it is ended)."""
    pid, r, shm = child
    if wait is not None and not select.select([r], [], [], wait)[0]:
        reap([child])
        return None
    with os.fdopen(r, "rb") as f:
        data = f.read()
    os.waitpid(pid, 0)
    try:
        sizes, head = pickle.loads(data)
        m = mmap.mmap(shm, max(sum(sizes), 1))
    except Exception:
        return None
    finally:
        os.close(shm)
    ends = np.cumsum([0] + sizes)
    view = memoryview(m)
    return pickle.loads(head, buffers=[view[a:b] for a, b in zip(ends, ends[1:])])


def join_part(f, got) -> None:
    """A received part's draws and warnings after the flattener's own."""
    cl, warnings, folded, _ = got
    f.b.extend(cl)
    f.warnings.extend(warnings)
    f.folded_deep |= folded


def reap(children: list) -> None:
    """End the children not received (an interrupted flatten leaves none behind)."""
    for pid, r, shm in children:
        os.close(r)
        os.close(shm)
        os.kill(pid, 9)
        os.waitpid(pid, 0)


def flatten_in_parts(f, root: Group, base, workers: int) -> None:
    whole = [(root, base, 1.0, None, 0)]
    fan = _fan_out(root, base) if workers > 1 else None
    if fan is None:
        f.run(whole)
        return
    node, ctm = fan
    work = _work(node.children)
    if work is None or sum(work) < MIN_PARALLEL_ELEMENTS:
        f.run(whole)
        return
    bounds = _runs(work, workers)
    if max(sum(work[a:b]) for a, b in bounds) > MAX_RUN_SHARE * sum(work):
        f.run(whole)
        return
    runs = [node.children[a:b] for a, b in bounds]
    children = []   # (pid, read end, shared file) of the children not yet received
    try:
        for run in runs[1:]:
            child = fork_part(f, lambda run=run: f.run(_stack(run, ctm)))
            if child is None:   # the parent does the rest
                break
            children.append(child)
        t0 = time.perf_counter()
        f.run(_stack(runs[0], ctm))
        wait = patience(time.perf_counter() - t0)
        for run in runs[1:]:
            got = receive_part(children.pop(0), wait) if children else None
            if got is None:   # flatten it here: an error surfaces as in a serial flatten
                f.run(_stack(run, ctm))
                continue
            join_part(f, got)
    finally:
        reap(children)
