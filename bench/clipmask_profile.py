"""What each effect of g_clipmask costs: the scene and its variants without the mask, without
the star clip, without the circles' clips, and with none of them, each rendered in-process
(one worker, so the CPU time is the whole render's) at 4096^2 with 4x4 samples.

Input: ../shared/bench-scenes/g_clipmask.svg (or the path given with --scene). Output: one
line per variant: the stage timings (wall ms), the process CPU time, the tiles drawn, the sum
of the tiles' cycle counters (their wall time: on a loaded machine read the CPU time) and an
image digest (a change that should not change the output must not change it).

    python bench/clipmask_profile.py [--size 4096] [variant ...]
"""
from __future__ import annotations

import argparse
import hashlib
import re
import time
from pathlib import Path

from frontend.api import render_file
from tilerast.render import RenderSettings

SCENE = Path(__file__).resolve().parents[2] / "shared" / "bench-scenes" / "g_clipmask.svg"


def variants(text: str) -> dict:
    return {
        "full": text,
        "nomask": text.replace(' mask="url(#vignette)"', ""),
        "nostar": text.replace(' clip-path="url(#star)"', ""),
        "nocircleclip": re.sub(r' clip-path="url\(#c\d+\)"', "", text),
        "unclipped": re.sub(r'\s(?:clip-path|mask)="[^"]*"', "", text),
    }


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("names", nargs="*", help="variants (default: all)")
    ap.add_argument("--size", type=int, default=4096)
    ap.add_argument("--scene", type=Path, default=SCENE)
    args = ap.parse_args()
    table = variants(args.scene.read_text())
    for name in args.names or list(table):
        c0 = time.process_time()
        r = render_file(table[name].encode(), width=args.size,
                        settings=RenderSettings(sample_rate=4, workers=1))
        cpu = time.process_time() - c0
        counts = r.result.tile_counts
        stages = " ".join(f"{k} {v * 1000:.0f}" for k, v in r.timings.items())
        print(f"{name:13s} {stages} | cpu {cpu:.2f} s, tiles {int((counts[:, 0] > 0).sum())}, "
              f"cycles {counts[:, 4].sum() / 1e9:.2f} G, "
              f"image {hashlib.md5(r.image.tobytes()).hexdigest()[:8]}", flush=True)


if __name__ == "__main__":
    main()
