"""The parse stage (`frontend.svg.load_scene`: XML, styles, geometry) of this checkout against
another checkout's, in process CPU time, alternated round by round.

Why: on a shared machine wall times drift within a minute; each round here runs one process
per side seconds apart, and each process times one load with `time.process_time`, its caches
cold as in a command (a tiny document first loads the modules). Output (stdout): per round
each scene's ms for the base and for this checkout, then per scene the medians and the
median of the per-round ratios new / base, and /proc/loadavg before and after.

    python bench/parse_ab.py --base /path/to/other/checkout [--rounds 6] [scene ...]
"""
from __future__ import annotations

import argparse
import statistics
import subprocess
import sys
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]
SCENES = REPO.parent / "shared" / "bench-scenes"
_ONE = """
import sys, time
sys.path.insert(0, '.')
from frontend.svg import load_scene
load_scene(b'<svg xmlns="http://www.w3.org/2000/svg" width="9" height="9"><rect width="5" '
           b'height="5" transform="rotate(3)"/><polygon points="1 1 2 2 3 1"/></svg>')
for path in sys.argv[1:]:
    t0 = time.process_time()
    load_scene(path)
    print((time.process_time() - t0) * 1e3)
"""


def loads(tree: Path, paths: list[str]) -> list[float]:
    out = subprocess.run([sys.executable, "-c", _ONE, *paths], cwd=tree, capture_output=True,
                         text=True, check=True, timeout=600)   # a hang guard
    return [float(v) for v in out.stdout.split()]


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("scenes", nargs="*", default=["b_tris10k", "e_xform", "f_tigerlike"])
    ap.add_argument("--base", required=True, type=Path)
    ap.add_argument("--rounds", type=int, default=6)
    args = ap.parse_args()
    paths = [str(SCENES / f"{s}.svg") for s in args.scenes]
    print("loadavg", Path("/proc/loadavg").read_text().strip())
    rounds = []
    for i in range(args.rounds):
        base, new = loads(args.base, paths), loads(REPO, paths)
        rounds.append((base, new))
        print("round %d  base %s | new %s" % (i + 1, " ".join("%.1f" % v for v in base),
                                             " ".join("%.1f" % v for v in new)), flush=True)
    print("| scene | base median (ms) | new median (ms) | new / base (median of rounds) |")
    print("|---|---|---|---|")
    for k, name in enumerate(args.scenes):
        b = [r[0][k] for r in rounds]
        n = [r[1][k] for r in rounds]
        ratio = statistics.median(r[1][k] / r[0][k] for r in rounds)
        print(f"| {name} | {statistics.median(b):.0f} | {statistics.median(n):.0f} | "
              f"{ratio:.2f} |")
    print("loadavg", Path("/proc/loadavg").read_text().strip())


if __name__ == "__main__":
    main()
