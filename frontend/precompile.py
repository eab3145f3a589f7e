"""What `tilerast compile` compiles: a corpus of small SVG scenes that takes every path the
pipeline has, rendered every way the pipeline can render it while tilerast.aot records the
argument types of each kernel call.

Input: `build(force)` from the command line. Output: tilerast.aot's compiled module in the
kernel cache, and an exit status (0, or 1 with one line on stderr). `python -m
frontend.precompile` is the recording process tilerast.aot.build starts: the kernels must be
recording from the first import, so the harvest runs in a process of its own.

The corpus: batched and lone fills and strokes, hairlines, layers, clips, gradients, images
under each filter, more PATH edges than a setup chunk, every sample rate, both colour spaces,
one and two workers, the viewer's pixel inspector, and the glyph cache's placement.
"""
from __future__ import annotations

import base64
import io
import sys

import numpy as np

from tilerast import aot
from tilerast.png import write_png


def _png(pixels: np.ndarray) -> str:
    """An RGBA8 image as a PNG data URI."""
    f = io.BytesIO()
    write_png(f, np.ascontiguousarray(pixels))
    return "data:image/png;base64," + base64.b64encode(f.getvalue()).decode()


def corpus() -> list[str]:
    rng = np.random.default_rng(7)
    tris = "".join(
        f'<polygon points="{" ".join(f"{x:.2f},{y:.2f}" for x, y in rng.uniform(0, 96, (3, 2)))}"'
        f' fill="#{rng.integers(0, 1 << 24):06x}" fill-opacity="{rng.uniform(0.3, 1):.2f}"/>'
        for _ in range(40))
    strokes = "".join(
        f'<path d="M{rng.uniform(0, 96):.1f} {rng.uniform(0, 96):.1f} '
        f'Q{rng.uniform(0, 96):.1f} {rng.uniform(0, 96):.1f} {rng.uniform(0, 96):.1f} '
        f'{rng.uniform(0, 96):.1f} L{rng.uniform(0, 96):.1f} {rng.uniform(0, 96):.1f}'
        f'{" z" if i % 3 == 0 else ""}" stroke="#{rng.integers(0, 1 << 24):06x}" '
        f'stroke-width="{1 + i % 4}" fill="{"#fa0" if i % 2 else "none"}" '
        f'stroke-linejoin="{("miter", "round", "bevel")[i % 3]}" '
        f'stroke-linecap="{("butt", "round", "square")[i % 3]}"/>' for i in range(40))
    grid = (np.indices((8, 8)).sum(axis=0) % 2 * 255).astype(np.uint8)
    small = np.dstack([grid, 255 - grid, grid, np.full_like(grid, 200)])
    big = np.repeat(np.repeat(small, 16, axis=0), 16, axis=1)
    head = '<svg xmlns="http://www.w3.org/2000/svg" xmlns:xlink="http://www.w3.org/1999/xlink"' \
           ' width="96" height="96" viewBox="0 0 96 96">'
    gradients = (
        '<defs><linearGradient id="l" x1="0" y1="0" x2="1" y2="1" spreadMethod="reflect">'
        '<stop offset="0" stop-color="red"/><stop offset="1" stop-color="blue" '
        'stop-opacity="0.5"/></linearGradient>'
        '<radialGradient id="r" cx="0.5" cy="0.5" r="0.3" fx="0.4" fy="0.4" '
        'spreadMethod="repeat" gradientTransform="rotate(20)"><stop offset="0" '
        'stop-color="#fff"/><stop offset="1" stop-color="#080"/></radialGradient>'
        '<clipPath id="c"><circle cx="48" cy="48" r="30"/></clipPath></defs>')
    # more PATH edges than tilerast.commands.PATH_CHUNK: with two workers they go to the
    # setup thread in parts, whose tile lists are merged
    walk = 48 + np.cumsum(rng.normal(0, 1.5, (3, 70_000, 2)), axis=1) % 60
    many_edges = "".join(f'<polygon points="{" ".join(f"{x:.1f},{y:.1f}" for x, y in part)}"'
                         ' fill="#4a4" fill-opacity="0.5"/>' for part in walk)
    scenes = [
        head + '<rect width="96" height="96" fill="#36c"/></svg>',
        head + many_edges + '</svg>',
        head + '<rect width="96" height="96" fill="white"/>' + tris + '</svg>',
        head + strokes + '</svg>',
        head + gradients +
        '<rect x="4" y="4" width="88" height="40" fill="url(#l)" stroke="url(#r)" '
        'stroke-width="3"/><circle cx="48" cy="66" r="26" fill="url(#r)" fill-opacity="0.8"/>'
        '<ellipse cx="30" cy="30" rx="20" ry="9" fill="none" stroke="#000" '
        'stroke-width="0.4"/><line x1="0" y1="95" x2="95" y2="3" stroke="#c0c" '
        'stroke-width="0.7" shape-rendering="crispEdges"/>'
        '<path d="M10 80 A 20 12 30 1 1 60 80 C 70 90 80 60 90 90 Z" fill="#0a8" '
        'fill-rule="evenodd" stroke="#222" stroke-width="1.5" stroke-dasharray="4 2"/>'
        '<polygon points="5,5 40,5 20,40" fill="#f00"/>'
        '<polygon points="50,50 90,50 50,90 90,90" fill="#00f" shape-rendering="crispEdges"/>'
        '<path d="M70 20 L70 20" stroke="#000" stroke-width="6" stroke-linecap="round"/>'
        '</svg>',
        head + gradients +
        '<g opacity="0.6"><rect x="10" y="10" width="50" height="50" fill="#f80"/>'
        '<g opacity="0.5" transform="rotate(15 48 48) skewX(10)"><circle cx="50" cy="50" r="25"'
        ' fill="#08f"/><rect x="40" y="40" width="30" height="30" fill="#0f8" stroke="#000"'
        ' stroke-width="2"/></g></g>'
        '<g clip-path="url(#c)"><rect x="0" y="0" width="96" height="96" fill="url(#l)"/>'
        '<path d="M0 0 L96 96 M96 0 L0 96" stroke="#fff" stroke-width="5"/>'
        '<path d="M0 48 L96 48" stroke="#000" stroke-width="0.3"/>'
        f'<image x="0" y="0" width="96" height="96" xlink:href="{_png(small)}"/></g>'
        '<svg x="60" y="60" width="30" height="30" viewBox="0 0 10 10">'
        '<circle cx="5" cy="5" r="7" fill="#f0f" stroke="#000" stroke-width="1"/>'
        '<path d="M0 5 L10 5" stroke="#000" stroke-width="0.1"/></svg>'
        f'<image x="2" y="60" width="30" height="30" xlink:href="{_png(big)}"/>'
        f'<image x="34" y="60" width="60" height="30" xlink:href="{_png(small)}" '
        'style="image-rendering:pixelated"/>'
        '</svg>',
    ]
    # the richest scene first: a process warming up on numba (tests/conftest.py) draws it
    # with the full tile kernel and then the rest with it too (tilerast.tile.tile_variant),
    # rather than compiling the smaller variants first
    return scenes[::-1]


def harvest() -> None:
    """Render the corpus every way the pipeline can take it (kernels note their calls)."""
    # here, not at the top: `tilerast compile` imports this module only to start the
    # recording process, and should not load the kernels itself
    from frontend.api import render_svg
    from frontend.flatten import flatten_scene
    from frontend.svg import load_scene
    from tilerast.clock import seconds_per_cycle
    from tilerast.commands import ImageFilter
    from tilerast.inspect import inspect_pixel
    from tilerast.render import RenderSettings
    from tilerast.viewport import Viewport
    seconds_per_cycle()   # the per-tile times of --debug-tiles
    for svg in corpus():
        data = svg.encode()
        scene = load_scene(data)
        view = Viewport.fit(scene.width, scene.height, 96, 96)
        for n in (1, 4):   # the viewer's pixel inspector
            inspect_pixel(flatten_scene(scene, view.scale), view, RenderSettings(sample_rate=n),
                          40, 50)
        for n in (1, 2, 3, 4, 8):
            for space in ("linear", "srgb"):
                render_svg(data, 96, 96, sample_rate=n, color_space=space, workers=1)
        for workers in (1, 2):
            for f in ImageFilter:
                render_svg(data, 200, 130, sample_rate=4, workers=workers, image_filter=f)
                render_svg(data, 40, 40, sample_rate=4, workers=workers, image_filter=f)
    _place_glyph_square()


def _place_glyph_square() -> None:
    """The glyph cache's placement kernel, as frontend.glyph_cache calls it (the corpus
    has no fonts, so no text): one square glyph, two instances, one of them off the box."""
    from frontend.glyph_place import place_glyphs
    square = np.array([[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]])
    place_glyphs(square, np.array([0, 4], np.int64), np.array([0, 1], np.int64),
                 np.array([[0.0, 0.0, 1.0, 1.0]]), np.zeros(2, np.int64),
                 np.array([[9.0, 0, 0, -9, 5, 20], [9.0, 0, 0, -9, 500, 20]]),
                 np.array([0, 2], np.int64), np.array([0.0, 0.0, 96.0, 96.0]))


HARVEST_MODULE = "frontend.precompile"


def build(force: bool = False) -> int:
    """`tilerast compile`: the compiled module for these sources, unless it is there already."""
    return aot.build(HARVEST_MODULE, force)


if __name__ == "__main__":
    try:
        sys.exit(aot.record_and_compile(harvest))
    except KeyboardInterrupt:   # the command line that started this one says so
        sys.exit(130)
