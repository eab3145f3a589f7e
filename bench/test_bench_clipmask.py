"""g_clipmask at 4096^2: the whole `tilerast render` process against resvg's whole CLI, and
against the same scene with its clips and mask removed (pytest-benchmark, not in the test run).

Input: ../shared/bench-scenes/g_clipmask.svg (f_tigerlike under a star clipPath and a
radial-gradient luminance mask, plus 200 circles each clipped by its own rotated rect) and
its copy without any clip-path or mask attribute, made in a temporary folder. Output: the
wall time of each whole process, medians of 3 after an untimed warm-up (the kernels'
cache), in one run: `tilerast render --width 4096 --workers 2` (4x4 samples) and
`resvg -w 4096 -h 4096`. Targets (issue 20): clipped at most resvg's time, and at most 1.3x
the unclipped scene.

    python -m pytest bench/test_bench_clipmask.py --benchmark-columns=median,min,max
"""
from __future__ import annotations

import re
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

from guarded import run_guarded
from staged import BENCH_SCENES

ROUNDS = 3   # medians of 3: each round is a whole process of several seconds
SIZE = 4096


def unclipped(svg: Path, out: Path) -> Path:
    """The scene with every clip-path and mask attribute removed."""
    text = re.sub(r'\s(?:clip-path|mask)="[^"]*"', "", svg.read_text())
    out.write_text(text)
    return out


@pytest.mark.parametrize("case", ["tilerast", "tilerast-unclipped", "resvg-cli"])
def test_g_clipmask_whole_process(benchmark, bench_scene, tmp_path, case):
    benchmark.group = f"g_clipmask@{SIZE}, whole process"
    svg = bench_scene / "g_clipmask.svg"
    out = tmp_path / "out.png"
    if case == "resvg-cli":
        if shutil.which("resvg") is None:
            pytest.skip("the resvg binary is not on PATH (pip install resvg-cli)")
        argv = ["resvg", "-w", str(SIZE), "-h", str(SIZE), str(svg), str(out)]
    else:
        if case == "tilerast-unclipped":
            svg = unclipped(svg, tmp_path / "g_unclipped.svg")
        argv = [sys.executable, "-m", "frontend.cli", "render", str(svg), "-o", str(out),
                "--width", str(SIZE), "--workers", "2", "--sample-rate", "4"]
    benchmark.pedantic(lambda: run_guarded(argv, stdout=subprocess.DEVNULL), rounds=ROUNDS, iterations=1, warmup_rounds=1)
    assert out.stat().st_size > 0


@pytest.fixture
def bench_scene():
    return BENCH_SCENES
