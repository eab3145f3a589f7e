"""Running a peer's or this project's command inside a benchmark.

Input: an argv and Popen keywords. Output: `run_guarded` returns when the command has
exited 0 (it asserts so), and kills it after 600 s: a hang guard, not a timing.
"""
from __future__ import annotations

import subprocess
import threading

HANG_GUARD_S = 600   # far above any scene's whole-process time here (under 30 s)


def run_guarded(argv: list[str], **popen) -> None:
    p = subprocess.Popen(argv, **popen)
    watchdog = threading.Timer(HANG_GUARD_S, p.kill)
    watchdog.start()
    try:
        assert p.wait() == 0
    finally:
        watchdog.cancel()
