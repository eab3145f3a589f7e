"""Peer renderers, timed on the same SVG, size and machine as tilerast (bench only).

Input: an SVG path and an output size, width and height (height defaults to the width).
Output: `PEERS`, name -> callable returning a
`PeerRun` (the render time in seconds without PNG encoding, and the frame on demand), or None
where the peer cannot draw that scene; `MISSING` says why the other peers are not timed. Each
peer uses its own anti-aliasing. resvg's command-line renderer reports its own split
(`--perf`): its "Rendering" line is the render time; the process start and parse are left
out, as our parse is.

Pillow's ImageDraw (no AA) and blend2d-py have no SVG reader: they draw scenes made only of
plain-colour fills of straight-edged paths (`polygon_fills`), read by tilerast's own parser
outside the timing, the way a program would hand them its shapes.
"""
from __future__ import annotations

import functools
import io
import re
import shutil
import subprocess
import tempfile
import time
from pathlib import Path
from typing import Callable, NamedTuple

import numpy as np
from PIL import Image as PILImage

PEERS: dict = {}
MISSING: dict = {}


class PeerRun(NamedTuple):
    seconds: float                     # the render, without PNG encoding
    image: Callable[[], np.ndarray]    # the frame, (height, width, 4) uint8 straight RGBA


def _png_pixels(png: bytes) -> np.ndarray:
    return np.asarray(PILImage.open(io.BytesIO(png)).convert("RGBA"))


def straight_rgba(premul: np.ndarray) -> np.ndarray:
    """Premultiplied RGBA as floats on 0..255 (alpha too) -> straight RGBA bytes; a pixel
    without alpha becomes zeros."""
    a = premul[..., 3:4]
    rgb = np.where(a > 0, premul[..., :3] * 255.0 / np.maximum(a, 1e-9), 0.0)
    return np.clip(np.round(np.concatenate([rgb, a], axis=-1)), 0, 255).astype(np.uint8)


def peer_draws(name: str, svg: Path) -> bool:
    """Whether peer `name` can draw `svg` at all, from a 64 px trial (the polygon peers
    hand back None for scenes they cannot draw)."""
    return PEERS[name](svg, 64) is not None


def _resvg_cli(svg: Path, width: int, height: int | None = None) -> PeerRun:
    with tempfile.TemporaryDirectory() as d:
        out = Path(d) / "out.png"
        r = subprocess.run(["resvg", "--perf", "-w", str(width), "-h", str(height or width), str(svg),
                            str(out)], capture_output=True, text=True, check=True)
        png = out.read_bytes()
    m = re.search(r"Rendering:\s*([\d.]+)ms", r.stdout + r.stderr)
    return PeerRun(float(m.group(1)) / 1000.0, lambda: _png_pixels(png))


if shutil.which("resvg"):
    PEERS["resvg-cli"] = _resvg_cli
else:
    MISSING["resvg-cli"] = "the resvg binary is not on PATH (pip install resvg-cli)"

try:
    import skia

    def _skia(svg: Path, width: int, height: int | None = None) -> PeerRun:
        height = height or width
        stream = skia.Stream.MakeFromFile(str(svg))
        dom = skia.SVGDOM.MakeFromStream(stream)
        t0 = time.perf_counter()
        surface = skia.Surface(width, height)
        canvas = surface.getCanvas()
        box = dom.containerSize()
        canvas.scale(width / (box.width() or width), height / (box.height() or height))
        dom.render(canvas)
        surface.flushAndSubmit()
        snapshot = surface.makeImageSnapshot()
        seconds = time.perf_counter() - t0
        return PeerRun(seconds, lambda: snapshot.toarray(
            colorType=skia.ColorType.kRGBA_8888_ColorType))

    PEERS["skia-python"] = _skia
except Exception as e:  # ImportError, or a wheel without the SVG module
    MISSING["skia-python"] = f"{type(e).__name__}: {e}"

try:
    import cairosvg.parser
    import cairosvg.surface

    def _cairosvg(svg: Path, width: int, height: int | None = None) -> PeerRun:
        tree = cairosvg.parser.Tree(url=str(svg))
        t0 = time.perf_counter()
        s = cairosvg.surface.PNGSurface(tree, None, 96, output_width=width,
                                        output_height=height or width)
        s.cairo.flush()   # the constructor draws; PNG bytes come only from write_to_png
        seconds = time.perf_counter() - t0

        def image() -> np.ndarray:
            buf = io.BytesIO()
            s.cairo.write_to_png(buf)
            return _png_pixels(buf.getvalue())
        return PeerRun(seconds, image)

    PEERS["cairosvg"] = _cairosvg
except Exception as e:  # OSError when Debian's libcairo2 is absent
    MISSING["cairosvg"] = f"{type(e).__name__}: {str(e).splitlines()[0][:80]}"


@functools.lru_cache(maxsize=4)   # a peer draws the same scene round after round
def polygon_fills(svg: Path, width: int, height: int) -> list | None:
    """The scene at width x height as [(subpaths, (r, g, b, a) 0..255)], each subpath an (n, 2)
    array of screen points, in draw order; None unless every element is a straight-edged
    path filled with one colour under the nonzero rule, without stroke, in groups with no
    opacity or clip (what a polygon filler can draw)."""
    from frontend.scene import Color, FillRule, Group, Shape, Verb
    from frontend.svg import load_scene
    from tilerast.affine import Affine

    scene = load_scene(svg)
    screen = Affine.scale(width / scene.width, height / scene.height)
    shapes = []
    stack = [(scene.root, screen)]
    while stack:
        node, ctm = stack.pop()
        if isinstance(node, Group):
            if node.opacity != 1.0 or node.clip is not None:
                return None
            ctm = ctm @ node.transform
            stack.extend((child, ctm) for child in reversed(node.children))
            continue
        if not isinstance(node, Shape) or node.stroke is not None:
            return None
        fill = node.fill
        if fill is None:
            continue
        if not isinstance(fill.paint, Color) or fill.rule != FillRule.NONZERO:
            return None
        verbs = node.path.verbs
        if np.isin(verbs, (Verb.QUAD, Verb.CUBIC)).any():
            return None
        points = (ctm @ node.transform).apply(node.path.points)
        moves = np.flatnonzero(verbs[verbs != Verb.CLOSE] == Verb.MOVE)
        subpaths = [p for p in np.split(points, moves[1:]) if len(p) >= 3]
        c = fill.paint
        rgba = tuple(int(v * 255 + 0.5) for v in (c.r, c.g, c.b, c.a * fill.opacity))
        shapes.append((subpaths, rgba))
    return shapes


def _is_backdrop(shape, width: int, height: int) -> bool:
    """An opaque rectangle whose corners are the canvas's."""
    subpaths, rgba = shape
    corners = {(0.0, 0.0), (width, 0.0), (width, height), (0.0, height)}
    return (rgba[3] == 255 and len(subpaths) == 1 and len(subpaths[0]) == 4
            and {tuple(p) for p in subpaths[0].tolist()} == corners)


try:
    from PIL import ImageDraw

    def _pillow(svg: Path, width: int, height: int | None = None) -> PeerRun | None:
        """Each subpath as one polygon (no AA), where no shape has more than one and the
        first is an opaque backdrop over the whole canvas: drawn into an RGB image, since
        Pillow blends RGBA ink into an RGBA image's alpha as well, which is not source-over."""
        height = height or width
        shapes = polygon_fills(svg, width, height)
        if (shapes is None or any(len(subpaths) > 1 for subpaths, _ in shapes)
                or not _is_backdrop(shapes[0], width, height)):
            return None
        polygons = [([tuple(p) for p in subpaths[0]], rgba) for subpaths, rgba in shapes
                    if subpaths]
        t0 = time.perf_counter()
        im = PILImage.new("RGB", (width, height))
        draw = ImageDraw.Draw(im, "RGBA")
        for pts, rgba in polygons:
            draw.polygon(pts, fill=rgba)
        return PeerRun(time.perf_counter() - t0, lambda: np.asarray(im.convert("RGBA")))

    PEERS["pillow-imagedraw"] = _pillow
except Exception as e:
    MISSING["pillow-imagedraw"] = f"{type(e).__name__}: {e}"

try:
    import blend2d

    def _blend2d(svg: Path, width: int, height: int | None = None) -> PeerRun | None:
        """Blend2D's analytic-coverage fill of each shape's path, composited source-over in
        premultiplied sRGB on one thread (the binding's synchronous context)."""
        height = height or width
        shapes = polygon_fills(svg, width, height)
        if shapes is None:
            return None
        paths = []
        for subpaths, rgba in shapes:
            path = blend2d.Path()
            for sub in subpaths:
                path.move_to(*sub[0])
                for x, y in sub[1:]:
                    path.line_to(x, y)
                path.close()
            paths.append((path, rgba))
        t0 = time.perf_counter()
        img = blend2d.Image(width, height)
        ctx = blend2d.Context(img)
        ctx.set_comp_op(blend2d.CompOp.SRC_COPY)   # a new Image's pixels are not cleared
        ctx.set_fill_style_rgba(0, 0, 0, 0)
        ctx.fill_all()
        ctx.set_comp_op(blend2d.CompOp.SRC_OVER)
        for path, rgba in paths:
            ctx.set_fill_style_rgba(*rgba)
            ctx.fill_path(path)
        ctx.end()
        seconds = time.perf_counter() - t0
        # PRGB32: premultiplied B, G, R, A bytes
        return PeerRun(seconds, lambda: straight_rgba(
            img.asarray()[..., [2, 1, 0, 3]].astype(np.float64)))

    PEERS["blend2d-py"] = _blend2d
except Exception as e:
    MISSING["blend2d-py"] = f"{type(e).__name__}: {e}"
