"""The painting scene's whole command against resvg's, every round alternated: the figure of
issue 21's speed target (bench/painting_scene.py: 5,000 dashed polylines with arrow and dot
markers; 4096^2, 4x4 samples, 2 workers).

Input: `--rounds` (default 3), `--tilerast CMD` (default this interpreter's -m frontend.cli).
Output (stdout): one markdown row per round (loadavg before it, tilerast 2w and resvg wall
seconds, their ratio, the 2-worker run's --timings split in ms), then the medians. One
untimed run of each command first warms the kernel and bytecode caches. The helpers are
bench/whole_command.py's (the same commands and timing), on a scene written to a temp file.

    python bench/painting_whole.py [--rounds 3]
"""
from __future__ import annotations

import argparse
import shlex
import statistics
import sys
import tempfile
from pathlib import Path

from painting_scene import map_svg
from whole_command import resvg_argv, stages, tilerast_argv, timed


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--rounds", type=int, default=3)
    ap.add_argument("--tilerast", default=f"{shlex.quote(sys.executable)} -m frontend.cli")
    args = ap.parse_args()
    with tempfile.TemporaryDirectory() as d:
        svg, out = Path(d) / "map.svg", Path(d) / "out.png"
        svg.write_text(map_svg())
        ours = tilerast_argv(shlex.split(args.tilerast), svg, out, 2)
        theirs = resvg_argv(svg, out)
        timed(ours)     # warm-up, untimed
        timed(theirs)
        print("| round | loadavg | tilerast 2w (s) | resvg CLI (s) | ratio | 2w split (ms) |")
        print("|---|---|---|---|---|---|")
        rows = []
        for i in range(args.rounds):
            load = Path("/proc/loadavg").read_text().split()[0]
            t, err = timed(ours)
            r, _ = timed(theirs)
            rows.append((t, r))
            split = " ".join(f"{k} {v:.0f}" for k, v in stages(err).items())
            print(f"| {i + 1} | {load} | {t:.2f} | {r:.2f} | {t / r:.2f} | {split} |",
                  flush=True)
        print(f"| median | | {statistics.median(t for t, _ in rows):.2f} | "
              f"{statistics.median(r for _, r in rows):.2f} | "
              f"{statistics.median(t / r for t, r in rows):.2f} | |")


if __name__ == "__main__":
    main()
