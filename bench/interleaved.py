"""The target ratios with every round interleaved: tilerast with 1 worker, with 2, and resvg's
command-line renderer, one after another, round after round, on the same scene.

Why: on a shared machine whose speed drifts by tens of per cent within a minute, the
pytest-benchmark runs (bench/test_bench_scenes.py) time each configuration's rounds together,
so a slow minute lands on one side of a ratio. Here each round's ratios are taken between
runs seconds apart, and the medians of those per-round ratios are reported.

Input: scene names (default: the four target scenes), `--rounds` (default 7) and `--also`,
more peers (bench/peers.py) timed in every round, at 4096^2, 4x4 samples, 64 px tiles, as
the targets are set. Output (stdout): per scene, the medians of the render times (ms;
render = flatten + setup + bin + raster, resvg's "Rendering" line) and of the per-round
ratios 2w / resvg and 1w / 2w, then for each `--also` peer that draws the scene its time
and the median of 2w / that peer.

    python bench/interleaved.py [--rounds 7] [--also blend2d-py] [scene ...]
"""
from __future__ import annotations

import argparse
import statistics

from peers import PEERS, peer_draws
from staged import BENCH_SCENES, staged_render
from tilerast.pool import TilePool

TARGETS = ["a_rect", "b_tris10k", "c_strokes2k", "f_tigerlike"]
SIZE, SAMPLES, TILE = 4096, 4, 64


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("scenes", nargs="*", default=TARGETS)
    ap.add_argument("--rounds", type=int, default=7)
    ap.add_argument("--also", action="append", default=[], choices=sorted(PEERS),
                    help="a further peer to time in every round (repeatable)")
    args = ap.parse_args()
    resvg = PEERS["resvg-cli"]
    extra = "".join(f" {p} | 2w / {p} |" for p in args.also)
    print("| scene | resvg | 1w | 2w | 2w / resvg | 2w speed-up |" + extra)
    print("|---|---|---|---|---|---|" + "---|---|" * len(args.also))
    with TilePool(2).start() as pool:
        for name in args.scenes:
            svg = BENCH_SCENES / f"{name}.svg"
            for p in (None, pool):   # warm: kernels loaded, the pool's arena sized
                staged_render(svg, SIZE, SAMPLES, TILE, p, encode=False)
            also = [p for p in args.also if peer_draws(p, svg)]
            rows = []
            for _ in range(args.rounds):
                one = staged_render(svg, SIZE, SAMPLES, TILE, None, encode=False)[1]["render"]
                two = staged_render(svg, SIZE, SAMPLES, TILE, pool, encode=False)[1]["render"]
                rows.append((resvg(svg, SIZE).seconds, one, two)
                            + tuple(PEERS[p](svg, SIZE).seconds for p in also))
            med = [statistics.median(col) * 1e3 for col in zip(*rows)]
            vs = statistics.median(r[2] / r[0] for r in rows)
            up = statistics.median(r[1] / r[2] for r in rows)
            cells = {p: (med[3 + i], statistics.median(r[2] / r[3 + i] for r in rows))
                     for i, p in enumerate(also)}
            tail = "".join(f" {cells[p][0]:.0f} | {cells[p][1]:.2f} |" if p in cells
                           else " - | - |" for p in args.also)
            print(f"| {name} | {med[0]:.0f} | {med[1]:.0f} | {med[2]:.0f} | {vs:.2f} | "
                  f"{up:.2f} |" + tail)


if __name__ == "__main__":
    main()
