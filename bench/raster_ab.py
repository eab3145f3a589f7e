"""The raster stage of this checkout against another commit's, in one process, alternated.

Why: on a shared machine two processes timed minutes apart differ by more than a kernel
change does (process CPU time included: the other CPU thread's load slows this one). Here one
process builds each scene's job once (parse, flatten, setup and bin with this checkout's
code), then runs the tile kernel of both backends on it in turn, pair after pair, and takes
process CPU time (time.process_time) for each run.

How: `git archive BASE tilerast` is unpacked into a temporary folder as the package
`tilerast_base`; its kernels compile on numba's JIT on the first run, which is not timed
(this checkout's run on numba too: TILERAST_AOT=0, so both are compiled the same way), both
in a temporary kernel cache, not the user's. The first pair also checks that both frames are byte-identical.

Output (stdout), per scene: the minimum CPU ms of each side, their ratio, and the median of
the per-pair ratios (this checkout / BASE).

    python bench/raster_ab.py --base main [--pairs 5] [scene ...]
"""
from __future__ import annotations

import argparse
import io
import os
import subprocess
import sys
import tarfile
import tempfile
import time
from pathlib import Path

os.environ["TILERAST_AOT"] = "0"   # before tilerast is imported: both sides on numba's JIT
# and in a kernel cache of this run's own: numba's cache entries of tilerast_base's kernels
# name that package, which another process could not import, had they gone to the user's cache
os.environ["NUMBA_CACHE_DIR"] = tempfile.mkdtemp(prefix="raster-ab-cache-")

import numpy as np  # noqa: E402

from frontend.api import output_size  # noqa: E402
from frontend.batch import flatten_for  # noqa: E402
from frontend.svg import load_scene  # noqa: E402
from tilerast import blend, raster_tri, tile  # noqa: E402
from tilerast.render import RenderSettings, prepare  # noqa: E402
from tilerast.viewport import Viewport  # noqa: E402

REPO = Path(__file__).resolve().parents[1]
SCENES = REPO.parent / "shared" / "bench-scenes"
DEFAULT = ("f_tigerlike", "c_strokes2k", "b_tris10k")


def base_backend(rev: str, into: Path):
    """BASE's tilerast package, imported as tilerast_base from `into`."""
    tar = subprocess.run(["git", "-C", str(REPO), "archive", rev, "tilerast"],
                         capture_output=True, check=True).stdout
    with tarfile.open(fileobj=io.BytesIO(tar)) as t:
        t.extractall(into, filter="data")
    (into / "tilerast").rename(into / "tilerast_base")
    sys.path.insert(0, str(into))
    import importlib
    return tuple(importlib.import_module(f"tilerast_base.{m}")
                 for m in ("tile", "raster_tri", "blend"))


def run(backend, job) -> tuple[float, np.ndarray]:
    t, r, b = backend
    st = r.new_stencil(job.tile_size, job.sample_rate)
    ts = b.new_tile_state(job.layers, job.tile_size, job.sample_rate)
    out = np.zeros((job.height, job.width, 4), np.uint8)
    counts = np.zeros((len(job.bins.tri_off) - 1, 5), np.int64)
    t0 = time.process_time()
    t.raster_tiles(job.order, job.scene, job.bins, st, ts, job.sample_rate, job.tile_size,
                   job.width, job.height, job.background, job.lut, out, counts, 0)
    return time.process_time() - t0, out


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("scenes", nargs="*", default=list(DEFAULT))
    ap.add_argument("--base", default="main")
    ap.add_argument("--pairs", type=int, default=5)
    ap.add_argument("--size", type=int, default=4096)
    a = ap.parse_args()
    s = RenderSettings(workers=1, sample_rate=4)
    with tempfile.TemporaryDirectory() as tmp:
        base = base_backend(a.base, Path(tmp))
        this = (tile, raster_tri, blend)
        for name in a.scenes:
            scene = load_scene(SCENES / f"{name}.svg")
            w, h = output_size(scene, a.size, a.size, None)
            vp = Viewport.fit(scene.width, scene.height, w, h)
            job = prepare(flatten_for(scene, vp, s), vp, s, {}, [])
            same = np.array_equal(run(base, job)[1], run(this, job)[1])
            tb, tn = [], []
            for _ in range(a.pairs):
                tb.append(run(base, job)[0])
                tn.append(run(this, job)[0])
            ratios = sorted(n / b for n, b in zip(tn, tb))
            print(f"{name}: {a.base} min {min(tb) * 1e3:.0f} ms, this min {min(tn) * 1e3:.0f} ms "
                  f"CPU; this / {a.base}: of the minima {min(tn) / min(tb):.3f}, median of "
                  f"{a.pairs} pairs {ratios[len(ratios) // 2]:.3f}; frames identical: {same}",
                  flush=True)


if __name__ == "__main__":
    main()
