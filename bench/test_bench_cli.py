"""A warm `tilerast render` of a small SVG, whole process (pytest-benchmark, not in the test run).

Input: svg/samples/tilerast-demo.svg (480x320) with default settings, the numba cache and
Python's bytecode cache warmed by an untimed first run. Output: the wall time of the whole
process `python -m frontend.cli render tilerast-demo.svg -o OUT.png` (the same `main` as the
`tilerast` script): interpreter start, the numpy and numba imports, numba's set-up on the
first kernel call, loading the cached kernels, the render, the PNG and the exit. Target: a
median under 0.8 s.

    python -m pytest bench/test_bench_cli.py --benchmark-columns=median,min,max
"""
from __future__ import annotations

import os
import subprocess
import sys
import threading
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]
DEMO = REPO / "svg/samples/tilerast-demo.svg"
ROUNDS = 9   # one process per round; the median of 9 is steady on a shared, loaded machine


def test_warm_cli_render_of_the_demo(benchmark, tmp_path):
    out = tmp_path / "demo.png"
    env = dict(os.environ, PYTHONPATH=os.pathsep.join(
        [str(REPO)] + [p for p in os.environ.get("PYTHONPATH", "").split(os.pathsep) if p]))
    # warm means the bytecode too, as an installed package has it: an environment that
    # forbids writing it (PYTHONDONTWRITEBYTECODE) had every round compile the project's
    # sources, ~0.1 s; the warm-up run writes it here, away from the source tree
    env.pop("PYTHONDONTWRITEBYTECODE", None)
    env["PYTHONPYCACHEPREFIX"] = str(tmp_path / "pycache")
    argv = [sys.executable, "-m", "frontend.cli", "render", str(DEMO), "-o", str(out)]

    def render():
        # wait() without a timeout blocks in waitpid; with one, subprocess polls with sleeps
        # growing to 50 ms, which added up to 50 ms to every round; a timer kills a hang
        p = subprocess.Popen(argv, env=env)
        watchdog = threading.Timer(600, p.kill)
        watchdog.start()
        try:
            assert p.wait() == 0
        finally:
            watchdog.cancel()

    render()   # warms the kernel cache, untimed
    benchmark.pedantic(render, rounds=ROUNDS, iterations=1)
    assert out.stat().st_size > 0
