"""Filter effects at scale: 500 shapes with Figma-style drop shadows at 4096², whole process
against resvg's whole command line, in the same run (pytest-benchmark, not in the test run).

Input: the scene of bench/filter_scene.py (500 shapes, a drop-shadow filter each, blur σ
4..24) written to a temporary file. Output: the wall time of a whole `python -m
frontend.cli render SCENE -o OUT.png --sample-rate 4 --workers 2` process (numba's cache
warmed by an untimed run) and of a whole `resvg -w 4096 -h 4096 SCENE OUT.png` process.
Target (issue 23): tilerast's median at most resvg's.

    python -m pytest bench/test_bench_filters.py --benchmark-columns=median,min,max
"""
from __future__ import annotations

import os
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

from filter_scene import drop_shadow_svg

REPO = Path(__file__).resolve().parents[1]
ROUNDS = 3   # a round is ten seconds or more; three medians steady enough for a ratio
SIZE = 4096


@pytest.fixture(scope="module")
def scene(tmp_path_factory) -> Path:
    path = tmp_path_factory.mktemp("filters") / "drop_shadows.svg"
    path.write_text(drop_shadow_svg(500, SIZE))
    return path


def _env(tmp: Path) -> dict:
    env = dict(os.environ, PYTHONPATH=os.pathsep.join(
        [str(REPO)] + [p for p in os.environ.get("PYTHONPATH", "").split(os.pathsep) if p]))
    env.pop("PYTHONDONTWRITEBYTECODE", None)
    env["PYTHONPYCACHEPREFIX"] = str(tmp / "pycache")
    return env


def test_tilerast_render_drop_shadows(benchmark, scene, tmp_path):
    benchmark.group = "500 drop shadows @4096, whole process"
    out = tmp_path / "out.png"
    argv = [sys.executable, "-m", "frontend.cli", "render", str(scene), "-o", str(out),
            "--sample-rate", "4", "--workers", "2"]
    env = _env(tmp_path)

    def render():
        subprocess.run(argv, env=env, check=True, timeout=900)

    render()   # warms the kernel cache, untimed
    benchmark.pedantic(render, rounds=ROUNDS, iterations=1)
    assert out.stat().st_size > 0


@pytest.mark.skipif(shutil.which("resvg") is None, reason="resvg is not on PATH "
                    "(pip install resvg-cli)")
def test_resvg_cli_drop_shadows(benchmark, scene, tmp_path):
    benchmark.group = "500 drop shadows @4096, whole process"
    out = tmp_path / "out.png"
    argv = ["resvg", "-w", str(SIZE), "-h", str(SIZE), str(scene), str(out)]

    def render():
        subprocess.run(argv, check=True, timeout=900)

    benchmark.pedantic(render, rounds=ROUNDS, iterations=1)
    assert out.stat().st_size > 0
