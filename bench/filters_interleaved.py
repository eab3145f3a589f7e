"""The drop-shadow target with every round interleaved: a whole `tilerast render` process,
then a whole resvg CLI process, round after round, on a scene of bench/filter_scene.py.

Why: bench/test_bench_filters.py times all of one side's rounds, then the other's; on a
shared machine whose load drifts, a slow minute lands on one side. Here each round's
ratio is taken between runs seconds apart, and the median of the ratios is reported.

Input: `--rounds` (default 5), `--workers` (default 2), `--scene` (drop-shadows, the
default, or big). Output (stdout): per round the two
wall times (s) and their ratio, then the medians.

    python bench/filters_interleaved.py [--rounds 5]
"""
from __future__ import annotations

import argparse
import os
import statistics
import sys
import tempfile
import time
from pathlib import Path

from filter_scene import SCENES
from guarded import wall

REPO = Path(__file__).resolve().parents[1]


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--rounds", type=int, default=5)
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--scene", choices=sorted(SCENES), default="drop-shadows")
    args = ap.parse_args()
    with tempfile.TemporaryDirectory() as tmp:
        svg = Path(tmp) / "scene.svg"
        svg.write_text(SCENES[args.scene]())
        env = dict(os.environ, PYTHONPATH=str(REPO))
        ours = [sys.executable, "-m", "frontend.cli", "render", str(svg), "-o",
                str(Path(tmp) / "a.png"), "--sample-rate", "4", "--workers", str(args.workers)]
        resvg = ["resvg", "-w", "4096", "-h", "4096", str(svg), str(Path(tmp) / "b.png")]
        wall(ours, env)   # warms numba's cache and the page cache, untimed
        print(f"{args.scene}, loadavg {open('/proc/loadavg').read().strip()}, "
              f"{time.strftime('%Y-%m-%d %H:%M UTC', time.gmtime())}", flush=True)
        rows = []
        for i in range(args.rounds):
            a, b = wall(ours, env), wall(resvg)
            rows.append((a, b, a / b))
            print(f"round {i + 1}: tilerast {a:.2f} s, resvg {b:.2f} s, ratio {a / b:.2f}",
                  flush=True)
        med = [statistics.median(r[k] for r in rows) for k in range(3)]
        print(f"median: tilerast {med[0]:.2f} s, resvg {med[1]:.2f} s, "
              f"ratio of rounds {med[2]:.2f}")


if __name__ == "__main__":
    main()
