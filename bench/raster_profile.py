"""The raster stage alone, in this process, on one worker: CPU time per scene and where it goes.

Why: the whole command's raster stage (raster and resolve) is timed on the pool, where the
CPUs are shared with the other stages and with whatever else runs; this takes the stage alone.
Each scene is parsed, flattened, set up and binned once, then `raster_in_process` (every
tile, one after the other, as one worker draws them) runs `--rounds` times, and the process
CPU time of each run is taken (time.process_time: on a shared machine wall time measures the
share this process got). The first run is not counted (it pays the kernels' load).

Output (stdout), per scene: the CPU ms of the raster stage (median and min of the rounds),
the tiles drawn, and the per-tile counters summed (draws, partial and full entries,
segments). With `--check PNG_DIR` each frame's bytes are compared with PNG_DIR/<scene>.npy
(written there by `--save PNG_DIR`), so a faster kernel can be checked for the same output.

A per-kernel breakdown needs the compiled module (`tilerast compile`): run this under
`perf record -g` and `perf report --sort symbol`; its symbols name the kernels.

    python bench/raster_profile.py [--rounds 5] [--size 4096] [--n 4] [scene ...]
"""
from __future__ import annotations

import argparse
import statistics
import time
from pathlib import Path

import numpy as np

from frontend.api import output_size
from frontend.batch import flatten_for
from frontend.svg import load_scene
from tilerast.render import RenderSettings, prepare, raster_in_process
from tilerast.viewport import Viewport

SCENES = Path(__file__).resolve().parents[2] / "shared" / "bench-scenes"
DEFAULT = ("b_tris10k", "c_strokes2k", "f_tigerlike")


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("scenes", nargs="*", default=list(DEFAULT))
    ap.add_argument("--rounds", type=int, default=5)
    ap.add_argument("--size", type=int, default=4096)
    ap.add_argument("--n", type=int, default=4)
    ap.add_argument("--save", type=Path)
    ap.add_argument("--check", type=Path)
    a = ap.parse_args()
    s = RenderSettings(workers=1, sample_rate=a.n)
    for name in a.scenes:
        scene = load_scene(SCENES / f"{name}.svg")
        w, h = output_size(scene, a.size, a.size, None)
        vp = Viewport.fit(scene.width, scene.height, w, h)
        job = prepare(flatten_for(scene, vp, s), vp, s, {}, [])
        ms = []
        for r in range(a.rounds + 1):
            image = np.zeros((h, w, 4), np.uint8)
            counts = np.zeros((len(job.bins.tri_off) - 1, 5), np.int64)
            t0 = time.process_time()
            raster_in_process(job, image, counts)
            if r:
                ms.append((time.process_time() - t0) * 1e3)
        c = counts[:, :4].sum(axis=0)
        print(f"{name}: raster {statistics.median(ms):.1f} ms CPU (min {min(ms):.1f}, "
              f"{a.rounds} rounds), {len(job.order)} tiles drawn, draws {c[0]}, "
              f"partial {c[1]}, full {c[2]}, segments {c[3]}")
        if a.save:
            a.save.mkdir(parents=True, exist_ok=True)
            np.save(a.save / f"{name}.npy", image)
        if a.check:
            same = np.array_equal(np.load(a.check / f"{name}.npy"), image)
            print(f"  same bytes as {a.check / name}.npy: {same}")


if __name__ == "__main__":
    main()
