"""Static painting speed: 5,000 dashed polylines with arrow and dot markers and a <style>
sheet (bench/painting_scene.py), whole `tilerast render` at 4096^2, 4x4 samples, 2 workers,
against resvg's whole command-line process in the same run (pytest-benchmark, not a test).

Input: the scene written by painting_scene.map_svg() to a temporary file. Output: medians of
- `resvg_cli`: `resvg -w 4096 -h 4096 in.svg out.png`, wall clock of the process;
- `tilerast_cli`: `python -m frontend.cli render in.svg -o out.png --width 4096 --height
  4096 --sample-rate 4 --workers 2`, wall clock of the process (interpreter start, imports,
  parse, CSS, markers, dashes, flatten, raster, PNG), after an untimed run that warms the
  kernel cache;
- `tilerast_stages`: one in-process `render_file` at the same settings, whose per-stage
  timings go to `extra_info` (parse, flatten, setup, bin, raster).
The ratio (tilerast / resvg) is in `extra_info` and printed; compare only within one run.

    cat /proc/loadavg; python -m pytest bench/test_bench_painting.py --benchmark-columns=median,min,max
"""
from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import pytest

from frontend.api import render_file
from tilerast.render import RenderSettings

sys.path.insert(0, str(Path(__file__).parent))
from painting_scene import map_svg   # noqa: E402

REPO = Path(__file__).resolve().parents[1]
SIZE = 4096
ROUNDS = 3   # each round is seconds of two CPUs; three keep a shared machine usable
_medians: dict = {}


@pytest.fixture(scope="module")
def scene(tmp_path_factory):
    path = tmp_path_factory.mktemp("painting") / "map.svg"
    path.write_text(map_svg())
    return path


def _record(benchmark, name):
    _medians[name] = benchmark.stats.stats.median
    if name != "resvg_cli" and "resvg_cli" in _medians:
        ratio = _medians[name] / _medians["resvg_cli"]
        benchmark.extra_info["ratio_to_resvg_cli"] = ratio
        print(f"\n{name}: {_medians[name]:.2f} s, {ratio:.2f} x resvg CLI "
              f"({_medians['resvg_cli']:.2f} s)")


def _run(argv, env=None):
    subprocess.run(argv, check=True, env=env, timeout=600, stdout=subprocess.DEVNULL)


def test_resvg_cli(benchmark, scene, tmp_path):
    cmd = ["resvg", "-w", str(SIZE), "-h", str(SIZE), str(scene), str(tmp_path / "r.png")]
    benchmark.pedantic(lambda: _run(cmd), rounds=ROUNDS, warmup_rounds=1)
    _record(benchmark, "resvg_cli")


def test_tilerast_cli(benchmark, scene, tmp_path):
    env = dict(os.environ, PYTHONPATH=str(REPO))
    argv = [sys.executable, "-m", "frontend.cli", "render", str(scene), "-o",
            str(tmp_path / "t.png"), "--width", str(SIZE), "--height", str(SIZE),
            "--sample-rate", "4", "--workers", "2"]
    benchmark.pedantic(lambda: _run(argv, env), rounds=ROUNDS, warmup_rounds=1)
    _record(benchmark, "tilerast_cli")


def test_tilerast_stages(benchmark, scene):
    settings = RenderSettings(sample_rate=4, workers=2)
    r = benchmark.pedantic(lambda: render_file(scene, width=SIZE, height=SIZE,
                                               settings=settings), rounds=1, iterations=1)
    benchmark.extra_info.update({k: round(v, 3) for k, v in r.timings.items()})
    print("\nstages:", {k: round(v, 2) for k, v in r.timings.items()})
