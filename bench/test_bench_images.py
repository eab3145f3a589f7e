"""Image scene speed: d_image8x.svg (a 4096^2 PNG drawn into 512 of 1024 units) at 4096^2,
against resvg's command-line renderer in the same run (pytest-benchmark, not a test).

Input: ../shared/bench-scenes/d_image8x.svg. Output: medians of
- `tilerast_total`: parse, base64 and PNG decode, texel conversion and mips, setup, raster
  with the default settings (4x4 samples, trilinear, one worker per CPU), through
  `frontend.api.render_file`; PNG encoding left out. This frame's estimated work (about
  56,000 units, 0.15 s) is below what repays forking a pool for it (render.OWN_POOL_COST),
  so it rasterizes in the calling process (`workers_used` in `extra_info`);
- `tilerast_png`: the same plus writing the PNG, as the `tilerast render` command does;
- `mips_only`: the mip chain of the decoded image as a minifying frame gets it (level 1
  straight from the pixels, then the smaller levels; level 0, the full-size texels, is
  converted only when a draw reads it, which this scene never does);
- `resvg_cli`: `resvg -w 4096 -h 4096 in.svg out.png`, the whole process (decode, render,
  PNG encode), wall clock.
The ratios (ours / resvg) are in `extra_info` and printed; compare only within one run.

    cat /proc/loadavg; python -m pytest bench/test_bench_images.py --benchmark-columns=median,min,max
"""
from __future__ import annotations

import subprocess
import tempfile
from pathlib import Path

import pytest

from frontend.api import render_file
from tilerast.png import write_png_atomic
from frontend.svg import load_scene
from tests.shared_data import BENCH_SCENES, require
from tilerast.mipmap import build_mip_chain

SCENE = BENCH_SCENES / "d_image8x.svg"
SIZE = 4096
ROUNDS = 5
_medians: dict = {}


def _record(benchmark, name):
    _medians[name] = benchmark.stats.stats.median
    if "resvg_cli" in _medians:
        benchmark.extra_info["ratio_to_resvg_cli"] = _medians[name] / _medians["resvg_cli"]
        print(f"\n{name}: {_medians[name]:.3f} s, {_medians[name] / _medians['resvg_cli']:.2f}"
              f" x resvg CLI ({_medians['resvg_cli']:.3f} s)")


def test_resvg_cli(benchmark):
    require(SCENE)
    with tempfile.TemporaryDirectory() as d:
        out = str(Path(d) / "out.png")
        cmd = ["resvg", "-w", str(SIZE), "-h", str(SIZE), str(SCENE), out]
        benchmark.pedantic(lambda: subprocess.run(cmd, check=True), rounds=ROUNDS,
                           warmup_rounds=1)
    _record(benchmark, "resvg_cli")


def test_tilerast_total(benchmark):
    require(SCENE)
    r = benchmark.pedantic(lambda: render_file(SCENE, width=SIZE, height=SIZE), rounds=ROUNDS,
                           warmup_rounds=1)
    benchmark.extra_info.update({k: round(v, 4) for k, v in r.timings.items()})
    benchmark.extra_info["workers_used"] = r.result.workers_used
    _record(benchmark, "tilerast_total")


def test_tilerast_png(benchmark):
    require(SCENE)
    with tempfile.TemporaryDirectory() as d:
        out = Path(d) / "out.png"
        benchmark.pedantic(lambda: write_png_atomic(render_file(SCENE, width=SIZE,
                                                                height=SIZE).image, out),
                           rounds=ROUNDS, warmup_rounds=1)
    _record(benchmark, "tilerast_png")


@pytest.mark.parametrize("cs", ["linear"])
def test_mips_only(benchmark, cs):
    require(SCENE)
    scene = load_scene(SCENE)
    px = next(n.pixels for n in scene.root.children if hasattr(n, "pixels"))
    benchmark.pedantic(lambda: build_mip_chain(px, cs), rounds=ROUNDS, warmup_rounds=1)
    _record(benchmark, "mips_only")
