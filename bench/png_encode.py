"""PNG encode of 4096^2 frames: tilerast.png on 1 and 2 threads against Pillow at the same zlib
level, the encoder the CLI used before (bench only).

Input: scene names (default: the bench scenes) and `--rounds` (default 5). Each scene is
rendered once (4x4 samples, one worker); then every round encodes its frame with each of the
three one after another, so a slow minute of the shared machine lands on all of them.
Output (stdout): per scene the median times (ms), the medians of the per-round ratios
Pillow / tilerast-1 and tilerast-1 / tilerast-2, and the file sizes (MB).

    python bench/png_encode.py [--rounds 5] [scene ...]
"""
from __future__ import annotations

import argparse
import io
import statistics
import time

from PIL import Image

from staged import BENCH_SCENES, staged_render
from tilerast.png import ZLIB_LEVEL, write_png

SCENES = ["a_rect", "b_tris10k", "c_strokes2k", "d_image8x", "e_xform", "f_tigerlike"]


def _pillow(image, out) -> None:
    Image.fromarray(image, "RGBA").save(out, format="PNG", compress_level=ZLIB_LEVEL)


def _timed(encode, image) -> tuple[float, int]:
    out = io.BytesIO()
    t = time.perf_counter()
    encode(image, out)
    return time.perf_counter() - t, len(out.getvalue())


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("scenes", nargs="*", default=SCENES)
    ap.add_argument("--rounds", type=int, default=5)
    args = ap.parse_args()
    encoders = {"pillow": _pillow,
                "1 thread": lambda image, out: write_png(out, image, 1),
                "2 threads": lambda image, out: write_png(out, image, 2)}
    print("| scene | Pillow ms | 1 thread ms | 2 threads ms | Pillow / 1 thread | "
          "1 / 2 threads | Pillow MB | tilerast MB |")
    print("|---|---|---|---|---|---|---|---|")
    for name in args.scenes:
        image = staged_render(BENCH_SCENES / f"{name}.svg", 4096, encode=False)[0].image
        rounds = [{k: _timed(e, image) for k, e in encoders.items()} for _ in range(args.rounds)]
        med = {k: statistics.median(r[k][0] for r in rounds) * 1e3 for k in encoders}
        vs = statistics.median(r["pillow"][0] / r["1 thread"][0] for r in rounds)
        up = statistics.median(r["1 thread"][0] / r["2 threads"][0] for r in rounds)
        size = {k: rounds[0][k][1] / 1e6 for k in encoders}
        print(f"| {name} | {med['pillow']:.0f} | {med['1 thread']:.0f} | {med['2 threads']:.0f} "
              f"| {vs:.2f} | {up:.2f} | {size['pillow']:.2f} | {size['1 thread']:.2f} |")


if __name__ == "__main__":
    main()
