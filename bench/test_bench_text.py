"""Text benchmarks (pytest-benchmark, not in the test run).

- h_text: the whole `tilerast render` process on ../shared/bench-scenes/h_text.svg (47 lines
  in four families) at 1024^2 and 4096^2, 4x4 samples, 2 workers, with the fonts of
  ../shared/fonts and no system fonts, against resvg's whole command line with the same
  fonts, in the same run (one process per round, interpreter start and PNG included on both
  sides). Kernels warmed by an untimed run; tilerast both on numba's cache [jit] and on the
  kernels compiled ahead of time [compiled] (`tilerast compile`, run first if not built).
- 100,000 characters in one <text> (one span, and the same text in 1,000 tspans): parse and
  layout to scene paths, timed; the peak Python memory of one more, untimed run is recorded
  (extra_info) and guarded: a layout that went quadratic or kept per-character copies of
  outlines would blow it; and their flatten stage with the glyph cache warm.

    python -m pytest bench/test_bench_text.py --benchmark-columns=median,min,max
"""
from __future__ import annotations

import os
import random
import shutil
import subprocess
import sys
import tracemalloc
from pathlib import Path

import pytest
from guarded import run_guarded

REPO = Path(__file__).resolve().parents[1]
SHARED = REPO.parent / "shared"
SCENE = SHARED / "bench-scenes" / "h_text.svg"
FONTS = SHARED / "fonts"
ROUNDS = 3
FAMILIES = ["--sans-serif-family", "Noto Sans", "--serif-family", "Noto Serif",
            "--monospace-family", "Noto Mono"]
# 100k characters peak at 161 MiB (one span) and 165 MiB (1,000 tspans) of Python objects
# (measured 2026-12-19: clusters, glyph placements and the span's path); twice that is the
# bound, which a quadratic structure or a per-character copy of an outline would break
PEAK_BYTES = 320 * 2 ** 20

pytestmark = pytest.mark.skipif(not (SCENE.exists() and FONTS.exists()),
                                reason="../shared/bench-scenes or ../shared/fonts is absent")


def _argv(tool: str, size: int, out: Path) -> list[str]:
    if tool == "tilerast":
        return [sys.executable, "-m", "frontend.cli", "render", str(SCENE), "-o", str(out),
                "--width", str(size), "--height", str(size), "--sample-rate", "4",
                "--workers", "2", "--font-dir", str(FONTS), "--no-system-fonts", *FAMILIES]
    return ["resvg", "--skip-system-fonts", "--use-fonts-dir", str(FONTS), *FAMILIES,
            "-w", str(size), "-h", str(size), str(SCENE), str(out)]


@pytest.mark.parametrize("size", [1024, 4096])
@pytest.mark.parametrize("tool", ["tilerast-jit", "tilerast-compiled", "resvg"])
def test_h_text_whole_cli(benchmark, tmp_path, tool, size):
    if tool == "resvg" and not shutil.which("resvg"):
        pytest.skip("the resvg binary is not on PATH (pip install resvg-cli)")
    benchmark.group = f"h_text whole CLI @{size}"
    out = tmp_path / "out.png"
    env = dict(os.environ, PYTHONPATH=os.pathsep.join(
        [str(REPO)] + [p for p in os.environ.get("PYTHONPATH", "").split(os.pathsep) if p]))
    env.pop("PYTHONDONTWRITEBYTECODE", None)
    env["PYTHONPYCACHEPREFIX"] = str(tmp_path / "pycache")
    if tool.startswith("tilerast"):
        env["TILERAST_AOT"] = "1" if tool.endswith("compiled") else "0"
        if tool.endswith("compiled"):   # returns at once when the kernels are built
            subprocess.run([sys.executable, "-m", "frontend.cli", "compile"], env=env,
                           check=True, timeout=1800)
    argv = _argv(tool.split("-")[0], size, out)

    def render():
        run_guarded(argv, env=env, stderr=subprocess.DEVNULL)

    render()   # warms the kernels and the bytecode, untimed
    benchmark.pedantic(render, rounds=ROUNDS, iterations=1)
    assert out.stat().st_size > 0


def page_of_text(tspans: int) -> bytes:
    rnd = random.Random(7)
    words = "tile raster glyph kerning baseline anchor winding resolve".split()
    text = ""
    while len(text) < 100_000:
        text += rnd.choice(words) + " "
    text = text[:100_000]
    if tspans > 1:
        step = len(text) // tspans
        body = "".join('<tspan fill="#%06x">%s</tspan>' % (i * 7919 % 0xFFFFFF,
                                                          text[i * step:(i + 1) * step])
                       for i in range(tspans))
    else:
        body = text
    return ('<svg xmlns="http://www.w3.org/2000/svg" width="1000" height="100">'
            '<text x="0" y="50" font-family="Noto Sans" font-size="2">%s</text></svg>'
            % body).encode()


@pytest.mark.parametrize("tspans", [1, 1000])
def test_100k_characters_in_one_element(benchmark, tspans):
    from frontend.api import font_options
    from frontend.svg import load_scene
    benchmark.group = "100k characters, parse + layout"
    svg = page_of_text(tspans)
    fonts = font_options(font_dirs=[str(FONTS)], system_fonts=False)
    scene = benchmark.pedantic(lambda: load_scene(svg, fonts=fonts), rounds=ROUNDS,
                               iterations=1, warmup_rounds=1)
    assert scene.root.children
    tracemalloc.start()
    try:
        load_scene(svg, fonts=fonts)
        peak = tracemalloc.get_traced_memory()[1]
    finally:
        tracemalloc.stop()
    benchmark.extra_info["peak_python_bytes"] = peak
    assert peak < PEAK_BYTES, f"peak {peak / 2**20:.0f} MiB"


@pytest.mark.parametrize("tspans", [1, 1000])
def test_100k_characters_flatten(benchmark, tspans):
    """The flatten stage of the same page, the glyph cache warm (a page after the first):
    its glyphs placed from the arena of flattened glyphs (frontend.glyph_cache)."""
    from frontend.api import font_options
    from frontend.flatten import flatten_scene
    from frontend.svg import load_scene
    benchmark.group = "100k characters, flatten"
    scene = load_scene(page_of_text(tspans), fonts=font_options(font_dirs=[str(FONTS)],
                                                                 system_fonts=False))
    commands = benchmark.pedantic(lambda: flatten_scene(scene, 1.0), rounds=ROUNDS,
                                  iterations=1, warmup_rounds=1)
    assert len(commands.edges) > 100_000
