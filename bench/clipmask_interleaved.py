"""g_clipmask's targets with every round interleaved: a whole `tilerast render` of the scene,
one of the scene with its clips and mask removed, and a whole resvg CLI process, round
after round, at 4096^2 (4x4 samples, 2 workers).

Why: bench/test_bench_clipmask.py times all of one case's rounds, then the next case's; on a
shared machine whose load drifts, a quiet minute lands on one side (resvg's three rounds ran
in 7 s, ours in 11, the run before in 16 and 18). Here each round's ratios are taken between
runs seconds apart, and the medians of the ratios are reported.

Input: `--rounds` (default 3), `--workers` (default 2). Output (stdout): per round the three
wall times (s), clipped / resvg and clipped / unclipped, then the medians.

    python bench/clipmask_interleaved.py [--rounds 3]
"""
from __future__ import annotations

import argparse
import os
import statistics
import sys
import tempfile
from pathlib import Path

from guarded import wall
from staged import BENCH_SCENES
from test_bench_clipmask import SIZE, unclipped

REPO = Path(__file__).resolve().parents[1]


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--rounds", type=int, default=3)
    ap.add_argument("--workers", type=int, default=2)
    args = ap.parse_args()
    with tempfile.TemporaryDirectory() as tmp:
        svg = BENCH_SCENES / "g_clipmask.svg"
        plain = unclipped(svg, Path(tmp) / "g_unclipped.svg")
        env = dict(os.environ, PYTHONPATH=str(REPO))

        def ours(path: Path) -> list[str]:
            return [sys.executable, "-m", "frontend.cli", "render", str(path), "-o",
                    str(Path(tmp) / "a.png"), "--width", str(SIZE), "--sample-rate", "4",
                    "--workers", str(args.workers)]

        resvg = ["resvg", "-w", str(SIZE), "-h", str(SIZE), str(svg), str(Path(tmp) / "b.png")]
        wall(ours(svg), env)   # warms the kernels' cache and the page cache, untimed
        rows = []
        for i in range(args.rounds):
            a, u, b = wall(ours(svg), env), wall(ours(plain), env), wall(resvg)
            rows.append((a, u, b, a / b, a / u))
            print(f"round {i + 1}: tilerast {a:.2f} s, unclipped {u:.2f} s, resvg {b:.2f} s, "
                  f"clipped/resvg {a / b:.2f}, clipped/unclipped {a / u:.2f}", flush=True)
        med = [statistics.median(r[k] for r in rows) for k in range(5)]
        print(f"median: tilerast {med[0]:.2f} s, unclipped {med[1]:.2f} s, resvg {med[2]:.2f} s, "
              f"clipped/resvg {med[3]:.2f}, clipped/unclipped {med[4]:.2f}")


if __name__ == "__main__":
    main()
