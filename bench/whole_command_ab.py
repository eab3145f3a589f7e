"""The whole command of this checkout against another checkout's, and resvg's, alternated.

Why: bench/whole_command.py times one tilerast against resvg; two of its runs minutes apart
on a shared machine differ by more than a raster change does. Here every round times BASE's
command, this checkout's and resvg's CLI on the same scene, seconds apart, and the ratios
are taken within the round.

Input: `--base DIR` (a worktree of the base commit; it runs with this interpreter, with
PYTHONPATH=DIR and NUMBA_CACHE_DIR=DIR/.numba_cache, so run `tilerast compile` there first
as for this checkout), `--workers` (default 2), `--rounds` (default 3), scene names. Output
(stdout): a markdown table per scene of the median wall times (s), the medians of the
per-round ratios this / base and this / resvg, the median `--timings` raster stage (ms) of
both, and /proc/loadavg before every round.

    python bench/whole_command_ab.py --base ../wt-base [--rounds 3] [scene ...]
"""
from __future__ import annotations

import argparse
import os
import statistics
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
from whole_command import SCENES, resvg_argv, stages, tilerast_argv, timed  # noqa: E402


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("scenes", nargs="*")
    ap.add_argument("--base", type=Path, required=True)
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--rounds", type=int, default=3)
    a = ap.parse_args()
    env = dict(os.environ, TILERAST_BACKGROUND_COMPILE="0")
    env.pop("PYTHONDONTWRITEBYTECODE", None)   # as installed: bytecode written once
    base_env = dict(env, PYTHONPATH=str(a.base.resolve()),
                    NUMBA_CACHE_DIR=str(a.base.resolve() / ".numba_cache"))
    cmd = [sys.executable, "-m", "frontend.cli"]
    names = a.scenes or sorted(p.stem for p in SCENES.glob("*.svg"))
    print(f"| scene | base {a.workers}w (s) | this {a.workers}w (s) | resvg (s) | this / base | "
          "this / resvg | base / resvg | raster ms base, this | loadavg per round |")
    print("|---|---|---|---|---|---|---|---|---|")
    out = Path(os.environ.get("TMPDIR", "/tmp")) / f"whole_ab_{os.getpid()}.png"
    try:
        for name in names:
            svg = SCENES / f"{name}.svg"
            argv = tilerast_argv(cmd, svg, out, a.workers)
            runs = ((argv, base_env), (argv, env), (resvg_argv(svg, out), None))
            for r, e in runs:
                timed(r, e)   # warm-up, untimed
            rows, rb, rt, loads = [], [], [], []
            for _ in range(a.rounds):
                loads.append(Path("/proc/loadavg").read_text().split()[0])
                tb, eb = timed(*runs[0])
                tt, et = timed(*runs[1])
                tr, _ = timed(*runs[2])
                rows.append((tb, tt, tr))
                rb.append(stages(eb).get("raster", 0.0))
                rt.append(stages(et).get("raster", 0.0))
            mb, mt, mr = (statistics.median(c) for c in zip(*rows))
            print(f"| {name} | {mb:.2f} | {mt:.2f} | {mr:.2f} | "
                  f"{statistics.median(r[1] / r[0] for r in rows):.2f} | "
                  f"{statistics.median(r[1] / r[2] for r in rows):.2f} | "
                  f"{statistics.median(r[0] / r[2] for r in rows):.2f} | "
                  f"{statistics.median(rb):.0f}, {statistics.median(rt):.0f} | "
                  f"{' '.join(loads)} |", flush=True)
    finally:
        out.unlink(missing_ok=True)


if __name__ == "__main__":
    main()
