"""A warm `tilerast render` of a small SVG, whole process (pytest-benchmark, not in the test run).

Input: svg/samples/tilerast-demo.svg (480x320) with default settings, Python's bytecode
cache and the kernels warmed by untimed runs: [jit] numba's cache (TILERAST_AOT=0), [compiled]
the kernels compiled ahead of time (`tilerast compile`, run first if they are not built for
these sources). Output: the wall time of the whole process `python -m frontend.cli render
tilerast-demo.svg -o OUT.png` (the same `main` as the `tilerast` script): interpreter start,
the imports (numba's too on the JIT, with its set-up on the first kernel call and the
loading of the cached kernels), the render, the PNG and the exit. Target: a median under
0.8 s.

    python -m pytest bench/test_bench_cli.py --benchmark-columns=median,min,max
"""
from __future__ import annotations

import os
import subprocess
import sys
import threading
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[1]
DEMO = REPO / "svg/samples/tilerast-demo.svg"
ROUNDS = 9   # one process per round; the median of 9 is steady on a shared, loaded machine


@pytest.mark.parametrize("kernels", ["jit", "compiled"])
def test_warm_cli_render_of_the_demo(benchmark, tmp_path, kernels):
    out = tmp_path / "demo.png"
    env = dict(os.environ, PYTHONPATH=os.pathsep.join(
        [str(REPO)] + [p for p in os.environ.get("PYTHONPATH", "").split(os.pathsep) if p]))
    # warm means the bytecode too, as an installed package has it: an environment that
    # forbids writing it (PYTHONDONTWRITEBYTECODE) had every round compile the project's
    # sources, ~0.1 s; the warm-up run writes it here, away from the source tree
    env.pop("PYTHONDONTWRITEBYTECODE", None)
    env["PYTHONPYCACHEPREFIX"] = str(tmp_path / "pycache")
    env["TILERAST_AOT"] = "0" if kernels == "jit" else "1"
    if kernels == "compiled":
        subprocess.run([sys.executable, "-m", "frontend.cli", "compile"], env=env, check=True,
                       timeout=1800)   # returns at once, not rebuilding, when they are built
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
