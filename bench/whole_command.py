"""The whole command against resvg's whole command: process start, parse, render and PNG, as a
user runs them, every round alternated, medians of the per-round ratios.

Why: a user waits for the whole `tilerast render`, not for one stage (bench/interleaved.py
times the render stage alone). On a shared machine whose speed drifts within a minute, each
round times tilerast with 1 worker, with 2 and resvg's CLI seconds apart on the same scene,
and the ratios are taken within a round.

Input: scene names (default: every scene in ../shared/bench-scenes), `--rounds` (default 3),
`--tilerast CMD` (the command that starts tilerast, default this interpreter's
`-m frontend.cli`), `--no-skia` (leave out skia-python's whole process, bench/skia_whole.py,
which is timed where skia-python imports: its PNG encoder, libpng at zlib's level 6 with every
filter tried, takes most of its time at 4096^2), `--baseline CMD` (a second tilerast, such as a checkout of an earlier
commit, timed with 1 and 2 workers in the same rounds, each run beside the same run of
CMD). Each scene is rendered at 4096^2 with 4x4 samples; h_text with the
reference fonts (tests/shared_data.REFERENCE_FONTS) on both sides, the others with defaults.
One untimed run of each command warms the kernel and bytecode caches (tilerast runs without
PYTHONDONTWRITEBYTECODE, as an installed package, whose bytecode pip writes; `--source` keeps
it). Output (stdout): a
markdown table per scene of the median wall times (s) of 1w, 2w, resvg and skia-python, the
medians of the per-round ratios 2w / resvg, 1w / resvg, 1w / 2w and 2w / skia-python, the
median of the 2-worker run's `--timings` split (ms) (the baseline's too), and /proc/loadavg
before every round.

    python bench/whole_command.py [--rounds 3] [--tilerast ".venv/bin/tilerast"]
        [--baseline "env -C ../base python -m frontend.cli"] [scene ...]
"""
from __future__ import annotations

import argparse
import importlib.util
import os
import re
import shlex
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]
SCENES = REPO.parent / "shared" / "bench-scenes"
FONTS = REPO.parent / "shared" / "fonts"
SIZE, SAMPLES = 4096, 4
# tests/shared_data.REFERENCE_FONTS, spelled as each command's flags
GENERICS = {"serif": "Noto Serif", "sans-serif": "Noto Sans", "cursive": "Yellowtail",
            "fantasy": "Sedgwick Ave Display", "monospace": "Noto Mono"}


def tilerast_argv(cmd: list[str], svg: Path, out: Path, workers: int) -> list[str]:
    argv = cmd + ["render", str(svg), "-o", str(out), "--width", str(SIZE), "--height", str(SIZE),
                  "--sample-rate", str(SAMPLES), "--workers", str(workers), "--timings"]
    if svg.stem == "h_text":
        argv += ["--font-dir", str(FONTS), "--no-system-fonts"]
        argv += [a for g, f in GENERICS.items() for a in (f"--{g}-family", f)]
    return argv


def resvg_argv(svg: Path, out: Path) -> list[str]:
    argv = ["resvg", "-w", str(SIZE), "-h", str(SIZE), str(svg), str(out)]
    if svg.stem == "h_text":
        argv += ["--use-fonts-dir", str(FONTS), "--skip-system-fonts"]
        argv += [a for g, f in GENERICS.items() for a in (f"--{g}-family", f)]
    return argv


def skia_argv(svg: Path, out: Path) -> list[str]:
    return [sys.executable, str(REPO / "bench" / "skia_whole.py"), str(svg), str(out), str(SIZE)]


def timed(argv: list[str], env: dict | None = None) -> tuple[float, str]:
    """Wall seconds of the whole process and its stderr (which --timings writes)."""
    t0 = time.perf_counter()
    r = subprocess.run(argv, capture_output=True, text=True, env=env,
                       timeout=900)   # a hang guard
    dt = time.perf_counter() - t0
    if r.returncode != 0:
        sys.exit(f"{shlex.join(argv)} failed: {r.stderr.strip()[-300:]}")
    return dt, r.stderr


def stages(stderr: str) -> dict[str, float]:
    """The `--timings` line's stage=ms pairs."""
    return {k: float(v) for k, v in re.findall(r"(\w+)=([\d.]+)ms", stderr)}


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("scenes", nargs="*")
    ap.add_argument("--rounds", type=int, default=3)
    ap.add_argument("--tilerast", default=f"{shlex.quote(sys.executable)} -m frontend.cli")
    ap.add_argument("--baseline", help="a second tilerast command, timed beside --tilerast")
    ap.add_argument("--source", action="store_true",
                    help="keep PYTHONDONTWRITEBYTECODE for tilerast if set: a checkout's modules "
                         "are then compiled from source at every start")
    ap.add_argument("--no-skia", action="store_true", help="leave out skia-python's column")
    args = ap.parse_args()
    skia = not args.no_skia and importlib.util.find_spec("skia") is not None
    # as installed (pip writes the bytecode at install): a checkout's bytecode is written by
    # the warm-up run and read by the timed ones
    # the kernels as the cache holds them (`tilerast compile` first for the compiled module):
    # no compile in the background while the rounds run
    env = dict(os.environ, TILERAST_BACKGROUND_COMPILE="0")
    if not args.source:
        env.pop("PYTHONDONTWRITEBYTECODE", None)
    cmd = shlex.split(args.tilerast)
    base = shlex.split(args.baseline) if args.baseline else None
    names = args.scenes or sorted(p.stem for p in SCENES.glob("*.svg"))
    extra = " baseline 1w (s) | baseline 2w (s) | baseline 1w / 2w | 2w / baseline 2w |" \
        " baseline 2w split (ms) |" if base else ""
    peer = " skia-python (s) | 2w / skia-python |" if skia else ""
    print("| scene | tilerast 1w (s) | tilerast 2w (s) | resvg CLI (s) | 2w / resvg | "
          f"1w / resvg | 1w / 2w |{peer}{extra} 2w split (ms) | loadavg per round |")
    print("|---" * (9 + 2 * skia + 5 * bool(base)) + "|")
    with tempfile.TemporaryDirectory() as d:
        out = Path(d) / "out.png"
        for name in names:
            svg = SCENES / f"{name}.svg"
            runs = {"1w": tilerast_argv(cmd, svg, out, 1), "2w": tilerast_argv(cmd, svg, out, 2),
                    "resvg": resvg_argv(svg, out)}
            if skia:
                runs["skia"] = skia_argv(svg, out)
            if base:
                runs.update(b1w=tilerast_argv(base, svg, out, 1),
                            b2w=tilerast_argv(base, svg, out, 2))
            for argv in runs.values():
                timed(argv, env)   # warm-up, untimed
            rows, splits, bsplits, loads = [], [], [], []
            for _ in range(args.rounds):
                loads.append(Path("/proc/loadavg").read_text().split()[0])
                b1 = timed(runs["b1w"], env)[0] if base else 0.0
                t1, _ = timed(runs["1w"], env)
                b2, berr = timed(runs["b2w"], env) if base else (0.0, "")
                t2, err = timed(runs["2w"], env)
                tr, _ = timed(runs["resvg"])
                ts = timed(runs["skia"])[0] if skia else 0.0
                rows.append((t1, t2, tr, b1, b2, ts))
                splits.append(stages(err))
                bsplits.append(stages(berr))
            m1, m2, mr, mb1, mb2, ms = (statistics.median(c) for c in zip(*rows))
            split, bsplit = (" ".join(f"{k} {statistics.median(s.get(k, 0.0) for s in ss):.0f}"
                                      for k in ss[0]) for ss in (splits, bsplits))
            cols = f" {mb1:.2f} | {mb2:.2f} | " \
                f"{statistics.median(r[3] / r[4] for r in rows):.2f} | " \
                f"{statistics.median(r[1] / r[4] for r in rows):.2f} | {bsplit} |" if base else ""
            peer = f" {ms:.2f} | {statistics.median(r[1] / r[5] for r in rows):.2f} |" \
                if skia else ""
            print(f"| {name} | {m1:.2f} | {m2:.2f} | {mr:.2f} | "
                  f"{statistics.median(r[1] / r[2] for r in rows):.2f} | "
                  f"{statistics.median(r[0] / r[2] for r in rows):.2f} | "
                  f"{statistics.median(r[0] / r[1] for r in rows):.2f} |{peer}{cols} {split} | "
                  f"{' '.join(loads)} |", flush=True)


if __name__ == "__main__":
    main()
