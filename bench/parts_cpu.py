"""The parse and flatten stages resolved whole against in parts, by process CPU time.

Why: the parts (frontend.resolve_parallel) pay off only where a second core is free, which
on a shared machine it often is not, so wall time there says little. Process CPU time does
not depend on the load: the parent's (parse, cut, fork, its own run, the join, the build)
is the stage's critical path on an idle machine as long as the child's is no longer, so
both are reported, with the page faults each took (copy-on-write after the fork).

Input: scene names (default b_tris10k c_strokes2k e_xform f_tigerlike) or SVG paths,
`--rounds` (default 5), `--scale` (default 4: 4096^2 for a 1024-unit scene). Output
(stdout): a markdown table of medians over the rounds, whole and in parts alternated: the
serial load_scene + flatten_scene CPU (ms), the parent's and the child's in parts, their
page faults, parent / serial, and /proc/loadavg.

    python bench/parts_cpu.py [--rounds 5] [scene-or-path ...]
"""
from __future__ import annotations

import argparse
import resource
import statistics
import sys
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(REPO))

from frontend.flatten import flatten_scene  # noqa: E402
from frontend.svg import load_scene  # noqa: E402

SCENES = REPO.parent / "shared" / "bench-scenes"


def _usage(who=resource.RUSAGE_SELF) -> tuple[float, int]:
    r = resource.getrusage(who)
    return (r.ru_utime + r.ru_stime) * 1e3, r.ru_minflt


def _parts(path: str, scale: float) -> tuple[float, int, float, int]:
    """(parent ms, parent faults, children's ms, children's faults) of one run in parts."""
    c0, f0 = _usage()
    k0, g0 = _usage(resource.RUSAGE_CHILDREN)
    flatten_scene(load_scene(path, parts=2), scale, workers=2)
    c1, f1 = _usage()
    k1, g1 = _usage(resource.RUSAGE_CHILDREN)
    return c1 - c0, f1 - f0, k1 - k0, g1 - g0


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("scenes", nargs="*",
                    default=["b_tris10k", "c_strokes2k", "e_xform", "f_tigerlike"])
    ap.add_argument("--rounds", type=int, default=5)
    ap.add_argument("--scale", type=float, default=4.0)
    a = ap.parse_args()
    print("| scene | whole (ms CPU) | parts: parent (ms CPU) | parts: child (ms CPU) | "
          "faults parent / child | parent / whole | loadavg |")
    print("|---" * 7 + "|")
    for name in a.scenes:
        path = name if name.endswith(".svg") else str(SCENES / f"{name}.svg")
        flatten_scene(load_scene(path), a.scale)   # warm: kernels, caches
        _parts(path, a.scale)
        load = Path("/proc/loadavg").read_text().split()[0]
        whole, parts = [], []
        for _ in range(a.rounds):
            c0, _ = _usage()
            flatten_scene(load_scene(path), a.scale)
            whole.append(_usage()[0] - c0)
            parts.append(_parts(path, a.scale))
        w = statistics.median(whole)
        p, pf, c, cf = (statistics.median(col) for col in zip(*parts))
        print(f"| {Path(path).stem} | {w:.0f} | {p:.0f} | {c:.0f} | {pf:.0f} / {cf:.0f} | "
              f"{p / w:.2f} | {load} |", flush=True)


if __name__ == "__main__":
    main()
