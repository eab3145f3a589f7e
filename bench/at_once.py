"""Processes started at the same moment, for the machine probes (bench/compute_scaling.py,
bench/write_bandwidth.py).

Input: a function and one argument tuple per process. Output: `at_once` returns what each
process's call returned, in the order they finished.
"""
from __future__ import annotations

import multiprocessing as mp


def _call(fn, args, start, results) -> None:
    start.wait()
    results.put(fn(*args))


def at_once(fn, arg_tuples: list) -> list:
    """Fork a process per argument tuple, release them together, and collect fn's results."""
    ctx = mp.get_context("fork")
    results, start = ctx.Queue(), ctx.Event()
    procs = [ctx.Process(target=_call, args=(fn, args, start, results)) for args in arg_tuples]
    for p in procs:
        p.start()
    start.set()
    got = [results.get() for _ in procs]
    for p in procs:
        p.join()
    return got
