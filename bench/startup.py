"""Start-up of `tilerast render` on a one-pixel SVG: the whole command's wall time, and where
its imports spend it (`python -X importtime`), for one or more checkouts, alternated.

Why: a small file's render is all start-up (interpreter, numpy, the modules of the pipeline,
the kernels' loading). `-X importtime` prints each module's own time and its imports'; this
sums the own times into parts (the interpreter's own modules, numpy, numba, the kernel
loader tilerast.jit, the rest of the backend, the SVG reader, the other frontend modules,
other standard library) so that two checkouts can be compared part by part.

Input: checkouts (folders holding frontend/ and tilerast/; default: this one), `--runs N`
(default 5). Every run runs each checkout in turn (alternated), in a fresh interpreter with
the checkout first on sys.path, once plain (wall and CPU time of the whole command: on a
busy machine the CPU time is the steadier figure) and once under -X importtime; and each
round `python -c pass` and `python -c "import numpy"`, the floor. PYTHONDONTWRITEBYTECODE is
dropped from the children's environment (an installed package has its bytecode written at
install, by pip, and so has a checkout after the untimed first run; `--source` keeps it),
and no background compile starts. The kernel cache is NUMBA_CACHE_DIR as set. Output
(stdout): a markdown table of the medians (ms) per part and checkout, the module count, and
/proc/loadavg.

    python bench/startup.py [--runs 5] [CHECKOUT ...]
"""
from __future__ import annotations

import argparse
import os
import re
import resource
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]
SVG = '<svg xmlns="http://www.w3.org/2000/svg" width="1" height="1">' \
      '<rect width="1" height="1" fill="#369"/></svg>'
# the command line as the `tilerast` script runs it (frontend.cli.main with sys.argv)
CHILD = "import sys; from frontend.cli import main; sys.exit(main())"
PARTS = (("numpy", r"numpy(\.|$)"), ("numba, llvmlite", r"(numba|llvmlite)(\.|$)"),
         ("tilerast.jit (kernel loader)", r"tilerast\.jit$"),
         ("tilerast (other)", r"tilerast(\.|$)"), ("frontend.svg", r"frontend\.svg(\.|$)"),
         ("frontend (other)", r"frontend(\.|$)"),
         ("multiprocessing, concurrent", r"(_?multiprocessing|concurrent)(\.|$)"),
         ("site, encodings (interpreter)", r"(site|encodings|_distutils_hack|__editable__.*)"
                                            r"(\.|$)"),
         ("PIL, defusedxml, other packages", r"(PIL|defusedxml|xml)(\.|$)"))


def part_of(module: str) -> str:
    for name, pattern in PARTS:
        if re.match(pattern, module):
            return name
    return "standard library (other)"


def import_parts(stderr: str) -> tuple[dict[str, float], int]:
    """The own times (ms) of -X importtime's lines summed per part, and the module count."""
    parts: dict[str, float] = {}
    count = 0
    for own, module in re.findall(r"^import time:\s+(\d+) \|\s+\d+ \| +(\S+)", stderr, re.M):
        p = part_of(module)
        parts[p] = parts.get(p, 0.0) + int(own) / 1000
        count += 1
    return parts, count


def _cpu() -> float:
    r = resource.getrusage(resource.RUSAGE_CHILDREN)
    return r.ru_utime + r.ru_stime


def run(checkout: Path, svg: Path, out: Path, importtime: bool,
        source: bool = False, code: str | None = None) -> tuple[float, float, str]:
    """Wall seconds, CPU seconds (user + system) and stderr of one command (the render, or
    `code` in its place); source: with PYTHONDONTWRITEBYTECODE as the environment has it,
    else without (bytecode cached)."""
    env = dict(os.environ, PYTHONPATH=str(checkout), TILERAST_BACKGROUND_COMPILE="0")
    if not source:
        env.pop("PYTHONDONTWRITEBYTECODE", None)
    argv = [sys.executable] + (["-X", "importtime"] if importtime else []) + \
        (["-c", code] if code is not None else
         ["-c", CHILD, "render", str(svg), "-o", str(out)])
    t0, c0 = time.perf_counter(), _cpu()
    r = subprocess.run(argv, env=env, cwd=checkout, capture_output=True, text=True,
                       timeout=600)   # a hang guard: a cold kernel cache compiles for minutes
    dt, cpu = time.perf_counter() - t0, _cpu() - c0
    if r.returncode != 0:
        sys.exit(f"{checkout}: exit {r.returncode}: {r.stderr.strip()[-300:]}")
    return dt, cpu, r.stderr


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("checkouts", nargs="*", type=Path, default=[REPO])
    ap.add_argument("--runs", type=int, default=5)
    ap.add_argument("--source", action="store_true",
                    help="keep PYTHONDONTWRITEBYTECODE if set (modules compiled from source "
                         "when no bytecode is cached)")
    args = ap.parse_args()
    names = [str(c) for c in args.checkouts]
    walls: dict[str, list] = {n: [] for n in names}
    cpus: dict[str, list] = {n: [] for n in names}
    parts: dict[str, dict[str, list]] = {n: {} for n in names}
    counts: dict[str, list] = {n: [] for n in names}
    loads = []
    floors: dict[str, list] = {"python -c pass": [], "python -c 'import numpy'": []}
    with tempfile.TemporaryDirectory() as tmp:
        svg, out = Path(tmp) / "one.svg", Path(tmp) / "one.png"
        svg.write_text(SVG)
        for c in args.checkouts:   # untimed: bytecode and kernel caches warm
            run(c.resolve(), svg, out, False, args.source)
        for _ in range(args.runs):
            loads.append(Path("/proc/loadavg").read_text().split()[0])
            for name, code in zip(floors, ("pass", "import numpy")):   # the floor, each round
                floors[name].append(run(REPO, svg, out, False, args.source, code)[:2])
            for c, n in zip(args.checkouts, names):
                wall, cpu, _ = run(c.resolve(), svg, out, False, args.source)
                walls[n].append(wall * 1000)
                cpus[n].append(cpu * 1000)
                p, k = import_parts(run(c.resolve(), svg, out, True, args.source)[2])
                counts[n].append(k)
                for key, v in p.items():
                    parts[n].setdefault(key, []).append(v)
    keys = [k for k, _ in PARTS] + ["standard library (other)"]
    med = statistics.median
    print("| part (ms, median of %d) | " % args.runs + " | ".join(names) + " |")
    print("|---|" + "---:|" * len(names))
    for k in keys:
        cells = [f"{med(parts[n][k] + [0.0] * (args.runs - len(parts[n][k]))):.1f}"
                 if k in parts[n] else "-" for n in names]
        print(f"| {k} | " + " | ".join(cells) + " |")
    print("| imports, all (own times summed) | " + " | ".join(
        f"{med([sum(v[i] for v in parts[n].values() if i < len(v)) for i in range(args.runs)]):.1f}"
        for n in names) + " |")
    print("| modules imported | " + " | ".join(f"{med(counts[n]):.0f}" for n in names) + " |")
    print("| **whole command, wall (no -X importtime)** | " + " | ".join(
        f"**{med(walls[n]):.0f}**" for n in names) + " |")
    print("| whole command, CPU (user + system) | " + " | ".join(
        f"{med(cpus[n]):.0f}" for n in names) + " |")
    for name, v in floors.items():
        print(f"| {name}: wall, CPU (the floor) | " + " | ".join(
            [f"{med(w for w, _ in v) * 1000:.0f}, {med(c for _, c in v) * 1000:.0f}"]
            * len(names)) + " |")
    print(f"\nload (1 min) before each run: {' '.join(loads)}")


if __name__ == "__main__":
    main()
