"""Text's flatten stage with the glyph cache against the same text flattened in place, in one
process, the two alternated round after round, process CPU time per call, medians.

Why: frontend.glyph_cache flattens each distinct glyph once per font, size class and
tolerance, and then only places it; the path it replaces placed every glyph's outline in
user space and flattened the whole span again. Here "in place" is that path exactly: the
same scene with every glyph path replaced by its placed outlines (GlyphPath.verbs/points,
made before the clock starts), flattened by flatten_scene as any path. "cached" is
flatten_scene on the glyph paths with the arena warm (a page after the first); "first" is
one flatten with the arena emptied just before (every distinct glyph flattened anew).
The placement of the outlines in user space, which the in-place path also pays (at resolve
before; on first use now), is timed alone as "placing outlines".

Input: `--rounds` (default 9). Scenes: ../shared/bench-scenes/h_text.svg at 1024^2 and
4096^2 (view scales 1 and 4) and bench/test_bench_text.py's page of 100,000 characters
(one span; 1,000 tspans), with the reference fonts. Output (stdout): a markdown table of
the medians (ms) and the median per-round ratio cached / in place, and /proc/loadavg.

    python bench/text_flatten_interleaved.py [--rounds 9]
"""
from __future__ import annotations

import argparse
import resource
import statistics
import sys
from dataclasses import replace
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(REPO))

from frontend.api import font_options  # noqa: E402
from frontend.flatten import flatten_scene  # noqa: E402
from frontend.glyph_cache import ARENA, GlyphPath  # noqa: E402
from frontend.scene import Group, PathData, Shape  # noqa: E402
from frontend.svg import load_scene  # noqa: E402
from tests.shared_data import BENCH_SCENES, REFERENCE_FONTS  # noqa: E402

sys.path.insert(0, str(REPO / "bench"))
from test_bench_text import page_of_text  # noqa: E402


def _cpu() -> float:
    r = resource.getrusage(resource.RUSAGE_SELF)
    return r.ru_utime + r.ru_stime


def _glyph_shapes(group: Group):
    """(children list, index) of every shape with a glyph path."""
    todo = [group]
    while todo:
        g = todo.pop()
        for i, c in enumerate(g.children):
            if isinstance(c, Group):
                todo.append(c)
            elif isinstance(c, Shape) and type(c.path) is GlyphPath:
                yield g.children, i


def _in_place(svg: bytes, fonts):
    """The scene with its glyph paths as plain paths (the placed outlines), and the CPU
    seconds the placing took."""
    scene = load_scene(svg, fonts=fonts)
    spent = 0.0
    for children, i in list(_glyph_shapes(scene.root)):
        p = children[i].path
        t = _cpu()
        plain = PathData(p.verbs, p.points)
        spent += _cpu() - t
        children[i] = replace(children[i], path=plain)
    return scene, spent


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--rounds", type=int, default=9)
    args = ap.parse_args()
    fonts = font_options(**REFERENCE_FONTS)
    cases = [("h_text 1024^2", (BENCH_SCENES / "h_text.svg").read_bytes(), 1.0),
             ("h_text 4096^2", (BENCH_SCENES / "h_text.svg").read_bytes(), 4.0),
             ("100k characters, one span", page_of_text(1), 1.0),
             ("100k characters, 1,000 tspans", page_of_text(1000), 1.0)]
    print("| case | in place ms | cached ms | cached / in place | first (arena empty) ms "
          "| placing outlines ms | glyph instances | arena points |")
    print("|---|---|---|---|---|---|---|---|")
    for name, svg, scale in cases:
        print(f"<!-- loadavg {open('/proc/loadavg').read().strip()} -->", flush=True)
        cached = load_scene(svg, fonts=fonts)
        plain, placing = _in_place(svg, fonts)
        for s in (cached, plain):   # kernels loaded, arena warm
            flatten_scene(s, scale)
        ARENA.clear()
        t = _cpu()
        flatten_scene(cached, scale)
        first = _cpu() - t
        before, after, ratio = [], [], []
        for _ in range(args.rounds):
            t = _cpu()
            flatten_scene(plain, scale)
            b = _cpu() - t
            t = _cpu()
            flatten_scene(cached, scale)
            a = _cpu() - t
            before.append(b)
            after.append(a)
            ratio.append(a / b)
        n = sum(len(c[i].path.gids) for c, i in _glyph_shapes(cached.root))
        print(f"| {name} | {statistics.median(before) * 1e3:.1f} | "
              f"{statistics.median(after) * 1e3:.1f} | {statistics.median(ratio):.2f} | "
              f"{first * 1e3:.1f} | {placing * 1e3:.1f} | {n} | {ARENA.n_points} |", flush=True)
    print(f"<!-- loadavg {open('/proc/loadavg').read().strip()} -->")


if __name__ == "__main__":
    main()
