"""Speed against error: each scene at each sample rate, and each installed peer, timed and
compared with a high-quality reference. Writes a Markdown table (stdout, or appended to
bench/RESULTS.md with --results) and a log-log plot bench/speed_vs_error.png.

Input: ../shared/bench-scenes and a seed illustration. Output: per scene and renderer the
median render time (flatten + setup + bin + raster, one worker; a peer: its render without
encoding, resvg's CLI its own "Rendering" time, bench/peers.py) and the error against the
reference:
- reference: independent of this renderer and free of conflation artefacts: resvg rendered
  aliased (one sample at each pixel centre) at 8x the size and box-filtered 8 x 8 in
  premultiplied space (tests.conformance.resvg_supersampled); resvg's own anti-aliased
  render and the other peers, each with its own anti-aliasing, are measured against it too,
  on the scenes they can draw;
- error: the conformance metric's mad (mean absolute difference of premultiplied RGBA,
  0..255) and bad% (pixels off by more than 64).

    pip install '.[test,peers,bench]' && python bench/speed_vs_error.py --results
"""
from __future__ import annotations

import argparse
import datetime
import os
import platform
import statistics
import sys
from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE))
sys.path.insert(0, str(HERE.parent))

from peers import PEERS  # noqa: E402
from staged import BENCH_SCENES, SEED_SVG  # noqa: E402

from frontend.api import render_scene  # noqa: E402
from frontend.svg import load_scene  # noqa: E402
from tests.conformance import compare, resvg_supersampled  # noqa: E402
from tilerast.render import RenderSettings  # noqa: E402

SIZE = 1024
RATES = (1, 2, 4, 8)
ROUNDS = 3
SCENES = [BENCH_SCENES / f"{n}.svg" for n in ("b_tris10k", "c_strokes2k", "e_xform",
                                              "f_tigerlike")]
SCENES.append(SEED_SVG / "cmu462/illustration/05_lion.svg")
PEER_AA = {"pillow-imagedraw": "no AA"}
# each peer's marker in the plot, drawn unfilled in its scene's colour
PEER_MARKERS = {"resvg-cli": "s", "skia-python": "^", "cairosvg": "D", "blend2d-py": "v",
                "pillow-imagedraw": "X"}


def _render(scene, w, h, n):
    t = {}
    r = render_scene(scene, w, h, RenderSettings(sample_rate=n, workers=1, color_space="srgb"),
                     timings=t)
    return r.image, t["flatten"] + t["setup"] + t["bin"] + t["raster"]


K = 8   # the reference's samples per pixel side


def reference(svg: Path, scene, w, h) -> np.ndarray:
    """resvg aliased at K x the size, box-filtered K x K in premultiplied space."""
    return resvg_supersampled(svg, w / scene.width, w, h, K)


def measure() -> list[dict]:
    rows = []
    for svg in SCENES:
        if not svg.exists():
            print(f"skip {svg}: absent", file=sys.stderr)
            continue
        scene = load_scene(svg)
        w = SIZE if scene.width >= scene.height else round(SIZE * scene.width / scene.height)
        h = round(w * scene.height / scene.width)
        ref = reference(svg, scene, w, h)
        for n in RATES:
            _render(scene, w, h, n)  # warm
            times, img = [], None
            for _ in range(ROUNDS):
                img, dt = _render(scene, w, h, n)
                times.append(dt)
            mad, bad = compare(ref, img)
            rows.append(dict(scene=svg.stem, renderer=f"tilerast {n}x{n}",
                             ms=statistics.median(times) * 1e3, mad=mad, bad=bad))
        for name in sorted(PEERS):
            try:
                runs = [PEERS[name](svg, w, h) for _ in range(ROUNDS)]
            except Exception as e:   # e.g. resvg refuses a root without the SVG namespace
                print(f"{name} failed on {svg.stem}: {str(e).splitlines()[0][:120]}",
                      file=sys.stderr)
                continue
            if runs[0] is None:
                continue
            mad, bad = compare(ref, runs[-1].image())
            rows.append(dict(scene=svg.stem, renderer=f"{name} ({PEER_AA.get(name, 'its own AA')})",
                             ms=statistics.median(r.seconds for r in runs) * 1e3, mad=mad,
                             bad=bad))
        print(f"done {svg.stem}", file=sys.stderr)
    return rows


def table(rows: list[dict]) -> str:
    head = ("| scene | renderer | render ms | mad vs reference | bad% vs reference |\n"
            "|---|---|---|---|---|\n")
    return head + "".join(f"| {r['scene']} | {r['renderer']} | {r['ms']:.0f} | {r['mad']:.3f} "
                          f"| {r['bad']:.3f} |\n" for r in rows)


def plot(rows: list[dict], path: Path) -> None:
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    fig, ax = plt.subplots(figsize=(8, 5.5))
    for i, scene in enumerate(dict.fromkeys(r["scene"] for r in rows)):
        ours = [r for r in rows if r["scene"] == scene and r["renderer"].startswith("tilerast")]
        line, = ax.plot([r["ms"] for r in ours], [max(r["mad"], 1e-3) for r in ours], "o-",
                        label=scene)
        for r in ours:
            ax.annotate(r["renderer"].split()[1], (r["ms"], max(r["mad"], 1e-3)), fontsize=7,
                        xytext=(3, 3), textcoords="offset points")
        for r in rows:
            if r["scene"] == scene and not r["renderer"].startswith("tilerast"):
                ax.plot([r["ms"]], [max(r["mad"], 1e-3)], PEER_MARKERS[r["renderer"].split()[0]],
                        color=line.get_color(), markerfacecolor="none", markersize=9)
    for name, marker in PEER_MARKERS.items():
        ax.plot([], [], marker, color="black", markerfacecolor="none", label=name)
    ax.set_xscale("log")
    ax.set_yscale("log")
    ax.set_xlabel("render time, ms (one worker; unfilled markers: the peers)")
    ax.set_ylabel("mad against resvg aliased at 8x, box-filtered (premultiplied, 0..255)")
    ax.set_title(f"Speed against error at {SIZE} px (lower left is better)")
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(path, dpi=110)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--results", action="store_true", help="append to bench/RESULTS.md")
    a = ap.parse_args()
    load = open("/proc/loadavg").read().split()[:3] if os.path.exists("/proc/loadavg") else []
    rows = measure()
    plot(rows, HERE / "speed_vs_error.png")
    text = (f"\n## Speed against error, {datetime.date.today()}, {platform.machine()} "
            f"{os.cpu_count()} CPUs, loadavg before {' '.join(load)}\n\n"
            f"`python bench/speed_vs_error.py`: {SIZE} px, sRGB blending, one worker; the "
            f"reference is resvg rendered aliased at {K}x and box-filtered (independent of "
            "this renderer), against which resvg's own anti-aliased render and every "
            "installed peer are measured too. Plot: "
            "![speed against error](speed_vs_error.png)\n\n" + table(rows))
    print(text)
    if a.results:
        with open(HERE / "RESULTS.md", "a") as f:
            f.write(text)


if __name__ == "__main__":
    main()
