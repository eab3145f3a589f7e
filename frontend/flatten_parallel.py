"""Flattening in parts on forked processes, for scenes large enough to repay a fork.

Input: the scene's root group, the base transform, a `flatten_part(stack)` callback (it
flattens the walk stack it is given and returns (CommandList, warnings, folded_deep)) and a
process count. Output: the parts' results in draw order; their CommandLists concatenated
(tilerast.commands.concat_commands) are the serial flatten's draws in the serial order.

The split is taken where the drawing fans out: below the root, through any chain of
single-child groups without opacity or clip (a document's wrapper <g>), the children are
cut into runs of about equal work (path points, plus a per-element overhead) in draw order.
The parent flattens the first run while each forked child flattens one more and sends its
result back: pickled through a pipe, its arrays through a shared memory file (memfd), which
the parent maps without copying. A child that fails (or dies) has its run flattened
again by the parent, so errors surface as in a serial flatten. Scenes with images stay
serial: an image's texels would travel back through the pipe for nothing.
"""
from __future__ import annotations

import mmap
import os
import pickle

import numpy as np

from .scene import Group, Image, Shape

# Forking a child, and pickling its CommandList back, costs a few ms; flattening costs about
# 1 us per unit of work below (measured: 10,000 three-point polygons are 190,000 units and
# take 190 ms), so below this much work a second process cannot pay for itself.
MIN_PARALLEL_WORK = 30_000
ELEMENT_WORK = 16   # an element's fixed cost (paint, builder, kernel calls) in point units


def _fan_out(root: Group, base):
    """The first group below `root` with more than one child, reached through groups that
    only pass a transform on; with the transform accumulated. None if there is none."""
    node, ctm = root, base
    while True:
        if node.opacity != 1.0 or node.clip is not None:
            return None
        ctm = ctm @ node.transform
        if len(node.children) != 1 or not isinstance(node.children[0], Group):
            return (node, ctm) if len(node.children) > 1 else None
        node = node.children[0]


def _work(node) -> int | None:
    """Flattening work of a subtree, None if it holds an image."""
    total, stack = 0, [node]
    while stack:
        n = stack.pop()
        if isinstance(n, Shape):
            total += ELEMENT_WORK + len(n.path.points)
        elif isinstance(n, Image):
            return None
        else:
            total += 1
            stack.extend(n.children)
    return total


def _runs(children: list, work: list[int], parts: int) -> list[list]:
    """Cut children into `parts` consecutive runs of about equal work."""
    cum = np.cumsum(work)
    cuts = np.searchsorted(cum, cum[-1] * np.arange(1, parts) / parts)
    bounds = [0, *sorted(set(int(c) + 1 for c in cuts if 0 <= c < len(children) - 1)),
              len(children)]
    return [children[a:b] for a, b in zip(bounds, bounds[1:])]


def _stack(run: list, ctm) -> list:
    return [(child, ctm, 1.0, None, 0) for child in reversed(run)]


def _child(run, ctm, flatten_part, w: int, shm: int) -> None:
    """In the forked child: flatten the run; its arrays go into the shared file `shm`
    (pickle's out-of-band buffers, no copy through the pipe), the rest down the pipe; exit
    without cleanup."""
    try:
        buffers: list = []
        head = pickle.dumps(flatten_part(_stack(run, ctm)), protocol=5,
                            buffer_callback=buffers.append)
        sizes = [b.raw().nbytes for b in buffers]
        os.ftruncate(shm, max(sum(sizes), 1))
        with mmap.mmap(shm, max(sum(sizes), 1)) as m:
            at = 0
            for b, n in zip(buffers, sizes):
                m[at:at + n] = b.raw()
                at += n
        with os.fdopen(w, "wb") as f:
            f.write(pickle.dumps((sizes, head)))
    finally:
        os._exit(0)


def _receive(pid: int, r: int, shm: int):
    """The child's result, its arrays left in the shared file (views, not copies)."""
    with os.fdopen(r, "rb") as f:
        data = f.read()
    os.waitpid(pid, 0)
    try:
        sizes, head = pickle.loads(data)
        m = mmap.mmap(shm, max(sum(sizes), 1))
    except Exception:   # the child failed or died: no (complete) result
        return None
    finally:
        os.close(shm)
    ends = np.cumsum([0] + sizes)
    view = memoryview(m)
    return pickle.loads(head, buffers=[view[a:b] for a, b in zip(ends, ends[1:])])


def flatten_in_parts(root: Group, base, flatten_part, workers: int) -> list:
    whole = [(root, base, 1.0, None, 0)]
    fan = _fan_out(root, base)
    if fan is None or workers < 2:
        return [flatten_part(whole)]
    node, ctm = fan
    work = [_work(c) for c in node.children]
    if any(w is None for w in work) or sum(work) < MIN_PARALLEL_WORK:
        return [flatten_part(whole)]
    runs = _runs(node.children, work, workers)
    children = []   # (pid, read end, shared file) of the children not yet received
    try:
        for run in runs[1:]:
            r, w = os.pipe()
            shm = os.memfd_create("tilerast-flatten")
            pid = os.fork()
            if pid == 0:
                os.close(r)
                _child(run, ctm, flatten_part, w, shm)
            os.close(w)
            children.append((pid, r, shm))
        results = [flatten_part(_stack(runs[0], ctm))]
        for run in runs[1:]:
            got = _receive(*children.pop(0))
            results.append(got if got is not None else flatten_part(_stack(run, ctm)))
        return results
    finally:
        for pid, r, shm in children:   # interrupted: leave no child behind
            os.close(r)
            os.close(shm)
            os.kill(pid, 9)
            os.waitpid(pid, 0)
