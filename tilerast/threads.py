"""Setup's and binning's heavy kernels on several threads, over runs of whole draws.

Input: per-element draw ids (sorted), a thread count, and callables. Output: `draw_parts`
gives the cut points of runs of whole draws with about equal numbers of elements;
`run_all` runs callables at once (the last on the calling thread) and returns their
results in order.

The kernels release the GIL (tilerast.jit), so threads run them in parallel without copying
their inputs. A kernel that treats each draw on its own (setup's edge pass, binning's path
pass) gives over a run of whole draws exactly the rows the whole-scene call gives for
those draws, so the runs' outputs put end to end are the serial output. The threads end
before the call returns: none is alive when the tile pool forks.
"""
from __future__ import annotations

import threading

import numpy as np

# Below this many elements a run costs more in its thread's start and in putting the runs'
# outputs together (about 0.1 ms) than it saves: f_tigerlike's 2.8 M PATH edges take 75 ms
# through setup's edge pass, about 27 ns each, so 20,000 edges are about 0.5 ms.
MIN_PART = 20_000


def draw_parts(elem_draw: np.ndarray, threads: int) -> np.ndarray:
    """Cut points [0, ..., len] of at most `threads` runs of `elem_draw` (sorted draw ids of
    the elements), about MIN_PART long at least and about as long as each other, cut only
    where the draw changes. One run ([0, len]) when that leaves nothing to share."""
    n = len(elem_draw)
    k = max(1, min(int(threads), n // max(1, MIN_PART)))
    if k == 1:
        return np.array([0, n], np.int64)
    cuts = [0]
    for i in range(1, k):
        c = int(np.searchsorted(elem_draw, elem_draw[n * i // k], side="left"))
        if c > cuts[-1]:
            cuts.append(c)
    cuts.append(n)
    return np.unique(np.array(cuts, np.int64))


def run_all(calls: list) -> list:
    """Run the zero-argument callables at once, the last on this thread; their results in
    order. An exception in any is raised here after all have ended."""
    results: list = [None] * len(calls)
    errors: list = [None] * len(calls)

    def run(i):
        try:
            results[i] = calls[i]()
        except BaseException as e:   # handed to the caller, never lost with its thread
            errors[i] = e

    threads = [threading.Thread(target=run, args=(i,), daemon=True)
               for i in range(len(calls) - 1)]
    for t in threads:
        t.start()
    if calls:
        run(len(calls) - 1)
    for t in threads:
        t.join()
    for e in errors:
        if e is not None:
            raise e
    return results
