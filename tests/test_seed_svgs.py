"""Every seed SVG of the original assignment against an independent reference, under the
conformance metric (tests/conformance.py: PASS when bad% <= 0.5 and mad <= 1.0).

The reference is conflation-free: resvg (resvg-py) renders aliased (shape-rendering
crisp_edges: one sample at each pixel centre) at 8x the size, and a box filter in
premultiplied space takes it down, as ../shared/conformance/compare.py's render_resvg_ssaa
does; so it counts coverage per sample, as this renderer does, with no per-edge coverage
blending of its own. Both render in sRGB blending on a transparent canvas.

The canvas: about 200 px on the longer side, chosen so that the other side is a whole number
of pixels (resvg's zoomed canvas and this renderer's fitted one then agree to the pixel). At
one sample per pixel each file must still render (and draw something where a browser does);
the 1x1 rate's coverage is tested against the naive twin elsewhere.
"""
from __future__ import annotations

import functools
from pathlib import Path

import numpy as np
import pytest

from frontend.api import render_scene
from frontend.svg import load_scene
from tilerast.render import RenderSettings

from .conformance import MAX_BAD_PCT, MAX_MAD, compare, resvg_supersampled
from .shared_data import SEED_SVG, require, seed_files

FILES = seed_files()
SIDE = 200   # the canvas's longer side at most: 1600^2 for the reference at 8x
K = 8        # reference samples per pixel side

# basic/test1 places its points (0..1) above its viewBox (y from 94): a browser shows nothing
BLANK_IN_A_BROWSER = {"cmu462/basic/test1.svg", "stanford-cs248/basic/test1.svg"}

# Where this renderer and the reference differ beyond the metric today (measured at 4x4
# samples, 2026-12-19; the causes measured 2026-12-20): strict expected failures, so a fix
# shows up as an unexpected pass. "resvg AA" is resvg's own anti-aliased render at the same
# zoom, under the same metric against the same reference.
_IMAGE = "a minified embedded image: resvg resamples it at 8x with its own filter, this " \
         "renderer mip-maps it (trilinear); the image filters differ, not coverage"
# A stroke under one device pixel is a hairline here, as in resvg's anti-aliased render
# (tiny-skia's treat_as_hairline): a pixel column along the major axis gets the stroke's
# width as ink, cos(angle) of the polygon's area; the aliased reference strokes a polygon.
_HAIRLINE = "strokes thinner than a pixel drawn as hairlines, as resvg's anti-aliased render " \
            "draws them; the aliased reference strokes polygons"
# At 8x8 samples these pass (mad below 1.0): the 4x4 rate's sampling error on thin or
# degenerate geometry, not a coverage rule.
_SAMPLING = "4x4 sampling error on degenerate or thin geometry (at 8x8 samples"
_ASPECT = "the 150x75 canvas is not the file's 465x233 aspect, so the two renderers' " \
          "bottom and right edges lie 0.16 px apart; every difference is on those edges"
_SPHERE = "mad 1.17, bad 0.02 %, mean alpha +0.34 against the reference, the same at 8x8 " \
          "samples (not sampling error); 0.31 px half-opaque strokes; not yet explained"
DIFFERS: dict[str, str] = {}
for _set in ("cmu462", "stanford-cs248"):
    DIFFERS.update({
        f"{_set}/alpha/05_sphere.svg": _SPHERE,
        f"{_set}/hardcore/01_degenerate_square1.svg":
            f"mad 1.31, bad 0.03 %: {_SAMPLING}: mad 0.09)",
        f"{_set}/hardcore/02_degenerate_square2.svg":
            f"mad 3.84, bad 2.26 %: {_SAMPLING}: mad 0.51)",
        f"{_set}/illustration/02_hexes.svg": f"mad 1.09, bad 0.00 %: {_ASPECT}",
        f"{_set}/illustration/04_sun.svg": f"mad 1.23, bad 0.00 %: {_SAMPLING}: mad 0.06)",
        f"{_set}/illustration/06_sphere.svg": _SPHERE,
        f"{_set}/basic/test2.svg":
            f"mad 1.47, bad 0.00 %: {_HAIRLINE} (resvg AA: mad 1.59; ours against resvg AA 0.44)",
        f"{_set}/illustration/07_lines.svg":
            f"mad 1.36, bad 0.00 %: {_HAIRLINE} (resvg AA: mad 1.49; ours against resvg AA 0.24)",
        f"{_set}/illustration/08_monkeytree.svg":
            f"mad 1.01, bad 0.04 %: {_HAIRLINE} (resvg AA: mad 0.96; ours against resvg AA 0.45)",
    })
DIFFERS.update({
    "cmu462/alpha/04_scotty.svg": f"mad 5.48, bad 0.63 %: {_IMAGE}",
    "stanford-cs248/alpha/04_tree.svg": f"mad 7.89, bad 0.01 %: {_IMAGE}",
    "stanford-cs248/basic/test3.svg":
        f"mad 1.64, bad 0.00 %: {_HAIRLINE} (resvg AA: mad 2.12; ours against resvg AA 0.93)",
    "stanford-cs248/image/02_alphanumeric.svg": f"mad 10.27, bad 2.06 %: {_IMAGE}",
    "stanford-cs248/image/03_tile.svg": f"mad 2.80, bad 0.00 %: {_IMAGE}",
})


def _id(p):
    return p and p.relative_to(SEED_SVG).as_posix()


def canvas(w0: float, h0: float) -> tuple[int, int]:
    """(width, height), the longer side from 3/4 SIDE to SIDE, the shorter nearest a whole
    number of pixels."""
    best = None
    for long in range(SIDE * 3 // 4, SIDE + 1):
        short = long * min(w0, h0) / max(w0, h0)
        cand = (abs(short - round(short)), long, max(1, round(short)))
        if best is None or cand[0] < best[0] - 1e-9:
            best = cand
    _, long, short = best
    return (long, short) if w0 >= h0 else (short, long)


@functools.lru_cache(maxsize=None)
def _scene(path: Path):
    return load_scene(path)


def _render(path: Path, n: int) -> np.ndarray:
    scene = _scene(path)
    w, h = canvas(scene.width, scene.height)
    settings = RenderSettings(sample_rate=n, workers=1, color_space="srgb")
    return render_scene(scene, w, h, settings).image


def _cases():
    return [pytest.param(p, marks=pytest.mark.xfail(strict=True, reason=DIFFERS[_id(p)]))
            if _id(p) in DIFFERS else p for p in FILES] or [None]


@pytest.mark.parametrize("path", _cases(), ids=_id)
def test_seed_svg_matches_the_reference(path):
    require(SEED_SVG)
    img = _render(path, 4)
    h, w = img.shape[:2]
    mad, bad = compare(resvg_supersampled(path, w / _scene(path).width, w, h, K), img)
    assert bad <= MAX_BAD_PCT and mad <= MAX_MAD, f"mad {mad:.2f}, bad {bad:.2f} %"


@pytest.mark.parametrize("path", FILES or [None], ids=_id)
def test_seed_svg_renders_at_one_sample(path):
    require(SEED_SVG)
    img = _render(path, 1)
    assert img.dtype == np.uint8 and img.shape[2] == 4
    assert bool(img[..., 3].any()) == (_id(path) not in BLANK_IN_A_BROWSER)


def test_all_89_seed_files_are_found():
    require(SEED_SVG)
    assert len(FILES) == 89
