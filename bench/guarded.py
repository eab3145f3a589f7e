"""Running a peer's or this project's command inside a benchmark.

Input: an argv and Popen keywords. Output: `run_guarded` returns when the command has
exited 0 (it asserts so), and kills it after 600 s: a hang guard, not a timing; `wall`
times one such run as a user waits for it (the interleaved whole-command scripts).
"""
from __future__ import annotations

import subprocess
import threading
import time

HANG_GUARD_S = 600   # far above any scene's whole-process time here (under 30 s)


def run_guarded(argv: list[str], **popen) -> None:
    p = subprocess.Popen(argv, **popen)
    watchdog = threading.Timer(HANG_GUARD_S, p.kill)
    watchdog.start()
    try:
        assert p.wait() == 0
    finally:
        watchdog.cancel()


def wall(argv: list[str], env=None) -> float:
    """The wall seconds of one whole run of `argv` (its stdout dropped), under the guard."""
    t0 = time.perf_counter()
    run_guarded(argv, env=env, stdout=subprocess.DEVNULL)
    return time.perf_counter() - t0
