"""The painting scene's serial stages, parse and flatten, as process CPU time in one process:
the figures that whole-command wall times on a loaded machine cannot resolve.

Input: `--rounds` (default 3), `--repeats` (default 5), `--against DIR` (optional: another
checkout of the project, whose frontend and tilerast are timed in the same rounds, each
round alternating the two). Each timed process loads the scene of bench/painting_scene.py
once untimed (imports, kernels), then `repeats` times parses it (frontend.svg.load_scene)
and flattens it at 4096^2 (frontend.flatten.flatten_scene, view scale 4), with the cyclic
collector off as the CLI runs them. Output (stdout): per round and checkout the loadavg,
and the min / median CPU ms of each stage over the repeats.

    python bench/painting_stages.py [--rounds 3] [--against /path/to/other/checkout]
"""
from __future__ import annotations

import argparse
import os
import subprocess
import sys
import tempfile
from pathlib import Path

from painting_scene import map_svg

REPO = Path(__file__).resolve().parents[1]

# run in a child whose sys.path starts at the checkout timed
CHILD = """
import gc, sys, time
gc.disable()
from frontend.svg import load_scene
from frontend.flatten import flatten_scene
path, repeats = sys.argv[1], int(sys.argv[2])
flatten_scene(load_scene(path), 4.0)
parse, flat = [], []
for _ in range(repeats):
    t0 = time.process_time(); scene = load_scene(path); parse.append(time.process_time() - t0)
    t0 = time.process_time(); flatten_scene(scene, 4.0); flat.append(time.process_time() - t0)
def ms(ts):
    ts = sorted(ts)
    return "%.0f / %.0f" % (ts[0] * 1e3, ts[len(ts) // 2] * 1e3)
print("%s | %s" % (ms(parse), ms(flat)))
"""


def timed(checkout: Path, svg: Path, repeats: int) -> str:
    env = dict(os.environ, PYTHONPATH=str(checkout))
    r = subprocess.run([sys.executable, "-c", CHILD, str(svg), str(repeats)], cwd=checkout,
                       env=env, capture_output=True, text=True, timeout=900)   # a hang guard
    if r.returncode != 0:
        sys.exit("%s failed: %s" % (checkout, r.stderr.strip()[-300:]))
    return r.stdout.strip()


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--rounds", type=int, default=3)
    ap.add_argument("--repeats", type=int, default=5)
    ap.add_argument("--against", type=Path)
    args = ap.parse_args()
    checkouts = [("this", REPO)] + ([("against", args.against.resolve())]
                                    if args.against else [])
    with tempfile.TemporaryDirectory() as d:
        svg = Path(d) / "map.svg"
        svg.write_text(map_svg())
        print("| round | loadavg | checkout | parse CPU ms | flatten CPU ms |")
        print("|---|---|---|---|---|")
        for i in range(args.rounds):
            for name, path in (checkouts if i % 2 == 0 else checkouts[::-1]):
                load = Path("/proc/loadavg").read_text().split()[0]
                print("| %d | %s | %s | %s |" % (i + 1, load, name,
                                                 timed(path, svg, args.repeats)), flush=True)


if __name__ == "__main__":
    main()
