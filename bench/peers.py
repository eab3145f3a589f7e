"""Peer renderers, timed on the same SVG, size and machine as tilerast (bench only).

Input: an SVG path and an output size. Output: `PEERS`, name -> callable returning the render
time in seconds without PNG encoding, for each peer that is installed; `MISSING` says why
the others are not. Each peer uses its own anti-aliasing. resvg's command-line renderer
reports its own split (`--perf`): its "Rendering" line is the render time; the process start
and parse are left out, as our parse is. Pillow's ImageDraw only fills polygons (no AA), so
it is timed on polygon scenes only.
"""
from __future__ import annotations

import re
import shutil
import subprocess
import tempfile
import time
from pathlib import Path

PEERS: dict = {}
MISSING: dict = {}


def _resvg_cli(svg: Path, size: int) -> float:
    with tempfile.TemporaryDirectory() as d:
        r = subprocess.run(["resvg", "--perf", "-w", str(size), "-h", str(size), str(svg),
                            str(Path(d) / "out.png")], capture_output=True, text=True, check=True)
    m = re.search(r"Rendering:\s*([\d.]+)ms", r.stdout + r.stderr)
    return float(m.group(1)) / 1000.0


if shutil.which("resvg"):
    PEERS["resvg-cli"] = _resvg_cli
else:
    MISSING["resvg-cli"] = "the resvg binary is not on PATH (pip install resvg-cli)"

try:
    import skia

    def _skia(svg: Path, size: int) -> float:
        stream = skia.Stream.MakeFromFile(str(svg))
        dom = skia.SVGDOM.MakeFromStream(stream)
        t0 = time.perf_counter()
        surface = skia.Surface(size, size)
        canvas = surface.getCanvas()
        w = dom.containerSize().width() or size
        canvas.scale(size / w, size / w)
        dom.render(canvas)
        surface.flushAndSubmit()
        surface.makeImageSnapshot()
        return time.perf_counter() - t0

    PEERS["skia-python"] = _skia
except Exception as e:  # ImportError, or a wheel without the SVG module
    MISSING["skia-python"] = f"{type(e).__name__}: {e}"

try:
    import cairosvg.parser
    import cairosvg.surface

    def _cairosvg(svg: Path, size: int) -> float:
        tree = cairosvg.parser.Tree(url=str(svg))
        t0 = time.perf_counter()
        s = cairosvg.surface.PNGSurface(tree, None, 96, output_width=size, output_height=size)
        s.finish()  # draws; the PNG bytes are written only on an explicit write_to_png
        return time.perf_counter() - t0

    PEERS["cairosvg"] = _cairosvg
except Exception as e:  # OSError when Debian's libcairo2 is absent
    MISSING["cairosvg"] = f"{type(e).__name__}: {str(e).splitlines()[0][:80]}"

try:
    from PIL import Image, ImageDraw

    from frontend.svg import load_scene

    def _pillow(svg: Path, size: int) -> float:
        """Polygons only: each shape's path points as one polygon, fill colour, no AA."""
        scene = load_scene(svg)
        k = size / scene.width
        shapes = []
        stack = [scene.root]
        while stack:
            n = stack.pop()
            if hasattr(n, "children"):
                stack.extend(reversed(n.children))
            elif getattr(n, "fill", None) is not None:
                c = n.fill.paint
                rgba = tuple(int(v * 255 + 0.5) for v in (c.r, c.g, c.b, c.a * n.fill.opacity))
                shapes.append(([tuple(p) for p in n.path.points * k], rgba))
        t0 = time.perf_counter()
        im = Image.new("RGBA", (size, size))
        draw = ImageDraw.Draw(im, "RGBA")
        for pts, rgba in shapes:
            if len(pts) >= 3:
                draw.polygon(pts, fill=rgba)
        return time.perf_counter() - t0

    PEERS["pillow-imagedraw"] = _pillow
except Exception as e:
    MISSING["pillow-imagedraw"] = f"{type(e).__name__}: {e}"

# blend2d-py installs, but has no SVG reader: drawing the scenes through it would mean a second
# SVG front end written for the benchmark, so it is reported, not timed.
MISSING["blend2d-py"] = "installed, but it has no SVG reader; not timed"
PILLOW_SCENES = {"b_tris10k"}   # scenes that are only polygons with fills
