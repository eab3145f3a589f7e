"""The parse and setup of an embedded-image scene, step by step: what each step of getting a
data: URI's PNG to the texture arena costs, in process CPU time and wall time.

Input: an SVG whose first huge `data:` attribute is a PNG (default
../shared/bench-scenes/d_image8x.svg), `--rounds` (default 3) and `--threads` (default 2,
the mip level's bands). Each round runs every step once, in pipeline order; the medians over
rounds are printed (ms) with /proc/loadavg and the date. The steps:

  read          the file's bytes
  xml           frontend.svg.parse.parse_document (the huge value lifted out of expat's way)
  href          the attribute's dict key (the scene keys images by href) and the data: match
  encode        the str payload to bytes (latin-1)
  base64        frontend.svg.b64decode.decode_plain
  inflate zlib / inflate zlib-ng   the IDAT stream alone, serial, whole
  unfilter      frontend.svg.png_unfilter on the whole stream, serial
  png_decode    frontend.svg.png_decode: the inflate and the unfilter on two threads (wall
                < CPU where they overlap)
  pillow        what the decode was before: Pillow's open + load (inflate, unfilter, RGBX)
  pillow rgba   and its RGBA view (image_source's mode handling)
  mip 1 thread / mip N threads   the level the scene's draw reads (level 1 at 4096^2)
  arena         the frame's texture arena (a concatenate of the level)

    python bench/image_decode_profile.py [--rounds 3] [--threads 2] [SVG]
"""
from __future__ import annotations

import argparse
import io
import statistics
import time
import zlib
from collections import defaultdict
from pathlib import Path

import numpy as np

from frontend.svg import image_source, png_decode
from frontend.svg.b64decode import decode_plain
from frontend.svg.parse import parse_document
from frontend.svg.png_unfilter import UnfilterState
from tilerast.mipmap import build_mip_chain

SCENE = Path(__file__).resolve().parents[2] / "shared" / "bench-scenes" / "d_image8x.svg"


class Steps:
    def __init__(self):
        self.cpu = defaultdict(list)
        self.wall = defaultdict(list)

    def time(self, name, fn):
        c, w = time.process_time(), time.perf_counter()
        out = fn()
        self.cpu[name].append((time.process_time() - c) * 1e3)
        self.wall[name].append((time.perf_counter() - w) * 1e3)
        return out


def _href(root) -> str:
    for el in root.iter():
        for v in el.attrib.values():
            if v.startswith("data:") and len(v) > 1 << 16:
                return v
    raise SystemExit("no huge data: attribute in this SVG")


def one_round(steps: Steps, path: Path, threads: int) -> None:
    data = steps.time("read", path.read_bytes)
    root, _ = steps.time("xml", lambda: parse_document(data))
    href = _href(root)
    m = steps.time("href", lambda: ({}.get(href), image_source._DATA.match(href))[1])
    text = steps.time("encode", lambda: href.encode("latin-1", "replace"))
    raw = steps.time("base64", lambda: decode_plain(memoryview(text)[m.end():]))
    header = png_decode.read_header(raw)
    if header is None:
        raise SystemExit("the image is not a PNG that frontend.svg.png_decode takes")
    buf = memoryview(raw)
    stream = b"".join(buf[a:b] for a, b in header.idat)
    steps.time("inflate zlib", lambda: zlib.decompress(stream))
    if png_decode.INFLATE_LIB is not zlib:
        inflated = steps.time("inflate zlib-ng", lambda: png_decode.INFLATE_LIB.decompress(stream))
    else:
        inflated = zlib.decompress(stream)
    st = UnfilterState(header.width, header.height, header.bpp)
    steps.time("unfilter", lambda: st.feed(inflated))
    px = steps.time("png_decode", lambda: png_decode.decode_pixels(raw, header))
    try:
        from PIL import Image
        from frontend.svg.pillow_pixels import one_block

        def pillow_load():
            im = Image.open(io.BytesIO(raw))
            with one_block():
                im.load()
            return im
        im = steps.time("pillow", pillow_load)
        ref = steps.time("pillow rgba", lambda: image_source._rgba(im, *im.size))
        assert np.array_equal(ref, px), "png_decode and Pillow disagree"
    except ImportError:
        pass
    lv = steps.time("mip 1 thread", lambda: build_mip_chain(px, "linear").level(1, 1))
    steps.time(f"mip {threads} threads",
               lambda: build_mip_chain(px, "linear").level(1, threads))
    steps.time("arena", lambda: np.concatenate([lv.reshape(-1, 4)]))


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("svg", nargs="?", default=str(SCENE))
    ap.add_argument("--rounds", type=int, default=3)
    ap.add_argument("--threads", type=int, default=2)
    args = ap.parse_args()
    steps = Steps()
    one_round(Steps(), Path(args.svg), args.threads)   # compiles or loads the kernels
    loads = []
    for _ in range(args.rounds):
        loads.append(Path("/proc/loadavg").read_text().split()[0])
        one_round(steps, Path(args.svg), args.threads)
    print(f"{time.strftime('%Y-%m-%d %H:%M UTC', time.gmtime())}, loadavg {' '.join(loads)}, "
          f"medians of {args.rounds} rounds (ms)")
    print("| step | CPU | wall |\n|---|---|---|")
    for name in steps.cpu:
        print(f"| {name} | {statistics.median(steps.cpu[name]):.0f} | "
              f"{statistics.median(steps.wall[name]):.0f} |")


if __name__ == "__main__":
    main()
