"""Gradient paint speed: the same scene filled with a solid colour, a linear gradient and a
focal radial gradient, and resvg's command-line renderer on the gradient scenes, in one run
(pytest-benchmark, not a test).

Input: a scene made here: 64 overlapping 280x280 rects in an 8x8 grid over a 1024^2 canvas
(about 5 canvases of pixels painted, most of them whole pixels), all with one paint.
Output: medians of
- `tilerast_<paint>`: parse, flatten, setup and raster in-process with one worker (4x4
  samples) through `frontend.api.render_file`: the shading cost without pool noise;
- `resvg_<paint>`: `resvg -w 1024 -h 1024 in.svg out.png`, the whole process (parse,
  render, PNG encode), wall clock: an upper bound of its render time.
The ratios gradient / solid (ours) and ours / resvg are in `extra_info` and printed; compare
only within one run.

    cat /proc/loadavg; python -m pytest bench/test_bench_gradients.py --benchmark-columns=median,min,max
"""
from __future__ import annotations

import shutil
import subprocess
from pathlib import Path

import pytest

from frontend.api import render_file
from tilerast.render import RenderSettings

SIZE = 1024
ROUNDS = 5
PAINTS = {
    "solid": "",
    "linear": '<linearGradient id="p" x1="0.1" y1="0" x2="0.9" y2="0.3" spreadMethod='
              '"reflect"><stop offset="0" stop-color="#08f"/><stop offset="0.5" stop-color='
              '"#fe0" stop-opacity="0.6"/><stop offset="1" stop-color="#f04"/></linearGradient>',
    "radial": '<radialGradient id="p" fx="0.3" fy="0.35" fr="0.05" r="0.6"><stop offset="0" '
              'stop-color="#08f"/><stop offset="0.5" stop-color="#fe0" stop-opacity="0.6"/>'
              '<stop offset="1" stop-color="#f04"/></radialGradient>',
}
_medians: dict = {}


def _scene(tmp: Path, paint: str) -> Path:
    fill = "#3a7" if paint == "solid" else "url(#p)"
    rects = "".join(f'<rect x="{18 + 106 * i}" y="{18 + 106 * j}" width="280" height="280" '
                    f'fill="{fill}" fill-opacity="0.9"/>' for j in range(8) for i in range(8))
    svg = (f'<svg xmlns="http://www.w3.org/2000/svg" width="{SIZE}" height="{SIZE}">'
           f'{PAINTS[paint]}{rects}</svg>')
    path = tmp / f"gradient-bench-{paint}.svg"
    path.write_text(svg)
    return path


def _report(benchmark, name):
    _medians[name] = benchmark.stats.stats.median
    base = _medians.get("tilerast_solid")
    if name.startswith("tilerast_") and base:
        benchmark.extra_info["ratio_to_solid"] = _medians[name] / base
        print(f"\n{name}: {_medians[name]:.3f} s = {_medians[name] / base:.2f} x solid")
    peer = _medians.get("resvg_" + name.split("_")[1])
    if name.startswith("tilerast_") and peer:
        benchmark.extra_info["ratio_to_resvg"] = _medians[name] / peer
        print(f"{name}: {_medians[name] / peer:.2f} x resvg ({peer:.3f} s)")


@pytest.mark.parametrize("paint", list(PAINTS))
def test_resvg(benchmark, tmp_path, paint):
    if not shutil.which("resvg"):
        pytest.skip("the resvg binary is not on PATH (pip install resvg-cli)")
    svg = _scene(tmp_path, paint)
    cmd = ["resvg", "-w", str(SIZE), "-h", str(SIZE), str(svg), str(tmp_path / "out.png")]
    benchmark.pedantic(lambda: subprocess.run(cmd, check=True), rounds=ROUNDS, warmup_rounds=1)
    _report(benchmark, f"resvg_{paint}")


@pytest.mark.parametrize("paint", list(PAINTS))
def test_tilerast(benchmark, tmp_path, paint):
    svg = _scene(tmp_path, paint)
    settings = RenderSettings(workers=1)
    r = benchmark.pedantic(lambda: render_file(svg, width=SIZE, height=SIZE, settings=settings),
                           rounds=ROUNDS, warmup_rounds=1)
    benchmark.extra_info.update({k: round(v, 4) for k, v in r.timings.items()})
    _report(benchmark, f"tilerast_{paint}")
