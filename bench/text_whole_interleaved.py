"""Whole text renders, command against command, every round alternated: tilerast checkouts
(`--tilerast NAME=DIR`: that checkout's `python -m frontend.cli`, its own kernel cache
`DIR/.numba_cache`) and resvg's CLI, with the reference fonts on every side.

Why: the glyph cache moves work from the resolve step (placing every glyph's outline) to
the flatten step (placing cached polylines), so its worth is the whole command's; on a
shared machine whose speed drifts within a minute, the commands are timed seconds apart
in each round and compared by the medians of the per-round ratios.

Cases: ../shared/bench-scenes/h_text.svg at 1024^2 and 4096^2 (4x4 samples, 2 workers,
as issue 22 times it) and bench/test_bench_text.py's page of 100,000 characters (one span,
1000x100). Input: `--rounds` (default 5), `--tilerast NAME=DIR` (repeatable; the first is
the base of the ratios), `--case TEXT` (repeatable: only the cases whose label has TEXT,
e.g. `--case h_text`: resvg takes some 30 s a round on the 100,000 characters). Output (stdout): per case two markdown rows, of wall times and of
CPU times (user + system of the command and the children it waited for: on a loaded
machine the wall time is mostly waiting for a CPU), each the medians (s) per command and
the median per-round ratios of each to the first and to resvg; /proc/loadavg before each
case.

    python bench/text_whole_interleaved.py --tilerast before=/path/to/main --tilerast after=.
"""
from __future__ import annotations

import argparse
import os
import resource
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(REPO / "bench"))
from test_bench_text import FAMILIES, FONTS, SCENE, page_of_text  # noqa: E402


def _argv(repo: Path | None, svg: Path, size: tuple, out: Path) -> list[str]:
    w, h = size
    if repo is None:
        return ["resvg", "--skip-system-fonts", "--use-fonts-dir", str(FONTS), *FAMILIES,
                "-w", str(w), "-h", str(h), str(svg), str(out)]
    return [sys.executable, "-m", "frontend.cli", "render", str(svg), "-o", str(out),
            "--width", str(w), "--height", str(h), "--sample-rate", "4", "--workers", "2",
            "--font-dir", str(FONTS), "--no-system-fonts", *FAMILIES]


def _children_cpu() -> float:
    r = resource.getrusage(resource.RUSAGE_CHILDREN)
    return r.ru_utime + r.ru_stime


def _env(repo: Path) -> dict:
    env = dict(os.environ, PYTHONPATH=str(repo), NUMBA_CACHE_DIR=str(repo / ".numba_cache"),
               TILERAST_BACKGROUND_COMPILE="0")
    env.pop("PYTHONDONTWRITEBYTECODE", None)   # as an installed package: bytecode cached
    return env


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--rounds", type=int, default=5)
    ap.add_argument("--tilerast", action="append", required=True, metavar="NAME=DIR")
    ap.add_argument("--case", action="append", default=[], metavar="TEXT",
                    help="only the cases whose label contains TEXT (repeatable; default all)")
    args = ap.parse_args()
    sides = [(name, Path(d).resolve()) for name, d in (t.split("=", 1) for t in args.tilerast)]
    sides.append(("resvg", None))
    with tempfile.TemporaryDirectory() as tmp:
        page = Path(tmp) / "page100k.svg"
        page.write_bytes(page_of_text(1))
        cases = [("h_text 1024^2", SCENE, (1024, 1024)), ("h_text 4096^2", SCENE, (4096, 4096)),
                 ("100k characters 1000x100", page, (1000, 100))]
        if args.case:
            cases = [c for c in cases if any(t in c[0] for t in args.case)]
        names = [n for n, _ in sides]
        print("| case | " + " | ".join(f"{n} s" for n in names) + " | " +
              " | ".join(f"{n} / {names[0]}" for n in names[1:-1]) + " | " +
              " | ".join(f"{n} / resvg" for n in names[:-1]) + " |")
        print("|---" * (3 * len(names) - 2) + "|")   # case, times, ratios to the first, to resvg
        for label, svg, size in cases:
            print(f"<!-- loadavg {open('/proc/loadavg').read().strip()} -->", flush=True)
            out = Path(tmp) / "out.png"
            runs = {n: [] for n in names}
            cpus = {n: [] for n in names}
            for n, repo in sides:   # warm: kernels loaded, bytecode written
                subprocess.run(_argv(repo, svg, size, out), env=_env(repo) if repo else None,
                               cwd=repo, check=True, capture_output=True, timeout=900)
            for _ in range(args.rounds):
                for n, repo in sides:
                    c = _children_cpu()
                    t = time.perf_counter()
                    subprocess.run(_argv(repo, svg, size, out), env=_env(repo) if repo else None,
                                   cwd=repo, check=True, capture_output=True, timeout=900)
                    runs[n].append(time.perf_counter() - t)
                    cpus[n].append(_children_cpu() - c)
            for kind, got in (("wall", runs), ("CPU", cpus)):
                med = [statistics.median(got[n]) for n in names]

                def ratio(a, b):
                    return statistics.median(x / y for x, y in zip(got[a], got[b]))
                print(f"| {label}, {kind} | " + " | ".join(f"{m:.2f}" for m in med) + " | " +
                      " | ".join(f"{ratio(n, names[0]):.2f}" for n in names[1:-1]) + " | " +
                      " | ".join(f"{ratio(n, 'resvg'):.2f}" for n in names[:-1]) + " |",
                      flush=True)
        print(f"<!-- loadavg {open('/proc/loadavg').read().strip()} -->")


if __name__ == "__main__":
    main()
