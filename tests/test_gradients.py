"""Gradient paints: the kernel against its naive twin bit for bit (every kind, spread, focal
case, sample rate and colour space), ramps, identical output over tiles and workers, the SVG
reading (units, href inheritance, stops, fallbacks) and the gradients conformance group."""
from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np
import pytest

from frontend.api import render_for_conformance, render_svg
from frontend.flatten import flatten_scene
from frontend.scene import Color, LinearGradient, PathData, RadialGradient, Spread, Verb
from frontend.svg import load_scene
from frontend.svg.paint import path_bbox
from tilerast import render as render_mod
from tilerast.affine import Affine
from tilerast.commands import CommandListBuilder, PaintKind, Rule
from tilerast.gradient import RAMP_SIZE, gradient_ramp, sample_gradient, unit_space
from tilerast.pool import TilePool
from tilerast.render import RenderSettings, render_commands
from tilerast.setup import setup_commands
from tilerast.viewport import Viewport

from . import conformance
from .naive import gradient_colors
from .shared_data import CONFORMANCE, require
from .test_kernels import _render_both

FLOOR = json.loads((Path(__file__).with_name("conformance_floor.json")).read_text())
STOPS = [(0.0, (1.0, 0.0, 0.0, 1.0)), (0.4, (0.0, 1.0, 0.0, 0.3)), (0.4, (0.1, 0.2, 0.9, 1.0)),
         (1.0, (1.0, 1.0, 0.0, 0.8))]
# (kind, geometry): LINEAR (x1, y1, x2, y2), RADIAL (fx, fy, fr, cx, cy, r)
GEOMETRIES = {
    "linear": (PaintKind.LINEAR, (3.0, 4.0, 17.0, 12.0)),
    "radial-centred": (PaintKind.RADIAL, (12.0, 10.0, 0.0, 12.0, 10.0, 7.0)),
    "radial-focal-inside": (PaintKind.RADIAL, (9.0, 8.0, 1.5, 12.0, 11.0, 8.0)),
    "radial-focal-on-circle": (PaintKind.RADIAL, (6.0, 10.0, 0.0, 12.0, 10.0, 6.0)),
    "radial-focal-outside": (PaintKind.RADIAL, (2.0, 3.0, 0.0, 14.0, 12.0, 5.0)),
    "radial-fr-above-r": (PaintKind.RADIAL, (12.0, 10.0, 9.0, 13.0, 11.0, 4.0)),
}


def _gradient_scene(kind, geom, spread, to_world=Affine(), opacity=0.85):
    b = CommandListBuilder()
    ramp = gradient_ramp(STOPS)
    unit, radial = unit_space(kind, geom)
    p = b.gradient_paint(kind, ramp, to_world @ unit, radial, spread, opacity)
    b.fill([[1, 1], [23, 2], [22, 19], [0.5, 18]], [[0, 1, 2], [0, 2, 3]], Rule.NONZERO, p)
    b.hairline([[0, 19.5], [24, 0.5]], [[0, 1]], p, 0.6)   # a thin stroke with the gradient
    b.fill([[-5, -5], [40, -5], [-5, 40]], [[0, 1, 2]], Rule.NONZERO,
           b.gradient_paint(kind, ramp, to_world @ unit, radial, spread, 0.3))   # whole tiles
    return b.build()


@pytest.mark.parametrize("spread", list(Spread))
@pytest.mark.parametrize("name", list(GEOMETRIES))
def test_gradient_paint_matches_brute_force(name, spread):
    kind, geom = GEOMETRIES[name]
    cl = _gradient_scene(kind, geom, spread, Affine.rotate(11, 12, 10))
    for n, cs in ((1, "srgb"), (4, "linear")):
        fast, slow = _render_both(cl, 24, 20, n, 8, cs)
        assert np.array_equal(fast, slow), (n, cs)
        assert fast[..., 3].any()


def test_gradient_inside_a_layer_matches_brute_force():
    kind, geom = GEOMETRIES["radial-focal-inside"]
    b = CommandListBuilder()
    unit, radial = unit_space(kind, geom)
    b.push_layer()
    b.fill([[0, 0], [24, 0], [24, 20]], [[0, 1, 2]], Rule.NONZERO,
           b.gradient_paint(kind, gradient_ramp(STOPS), unit, radial, Spread.REFLECT, 1.0))
    b.fill([[0, 0], [24, 20], [0, 20]], [[0, 1, 2]], Rule.NONZERO,
           b.solid_paint((0.2, 0.3, 0.4, 0.5)))
    b.pop_layer(0.6)
    fast, slow = _render_both(b.build(), 24, 20, 2, 8)
    assert np.array_equal(fast, slow)


def test_gradient_output_is_identical_for_every_tile_size_and_worker_count(monkeypatch):
    monkeypatch.setattr(render_mod, "IN_PROCESS_COST", 0.0)
    kind, geom = GEOMETRIES["radial-focal-outside"]
    cl = _gradient_scene(kind, geom, Spread.REPEAT, Affine.scale(3.0))
    vp = Viewport.fit(72, 60, 72, 60)
    ref = render_commands(cl, vp, RenderSettings(tile_size=64, workers=1)).image
    for tile in (8, 16, 32):
        img = render_commands(cl, vp, RenderSettings(tile_size=tile, workers=1)).image
        assert np.array_equal(img, ref), tile
    with TilePool(2) as pool:
        img = render_commands(cl, vp, RenderSettings(tile_size=16), pool=pool).image
    assert np.array_equal(img, ref)


def _shade(kind, geom, spread, x, y, opacity=1.0):
    """The kernel's colour at screen point (x, y) of a gradient drawn at scale 1."""
    b = CommandListBuilder()
    unit, radial = unit_space(kind, geom)
    p = b.gradient_paint(kind, gradient_ramp([(0.0, (0, 0, 0, 1)), (1.0, (1, 1, 1, 1))]),
                         unit, radial, spread, opacity)
    b.fill([[0, 0], [64, 0], [0, 64]], [[0, 1, 2]], Rule.NONZERO, p)
    sc, _ = setup_commands(b.build(), Affine(), 64, 64, "srgb")
    out = np.zeros(4, np.float32)
    sample_gradient(sc.tex_data, sc.tex_info, sc.draw_tex[0], sc.draw_inv[0], sc.draw_grad[0],
                    sc.draw_kind[0], sc.draw_color[0, 3], x, y, out)
    return out


def test_linear_t_and_every_spread_method():
    geom = (10.0, 0.0, 20.0, 0.0)
    lin = PaintKind.LINEAR
    assert _shade(lin, geom, Spread.PAD, 15.0, 3.0)[0] == pytest.approx(0.5, abs=1e-3)
    assert _shade(lin, geom, Spread.PAD, 10.0, 7.0)[0] == 0.0     # t = 0 exactly
    assert _shade(lin, geom, Spread.PAD, 2.0, 0.0)[0] == 0.0      # pad before p1
    assert _shade(lin, geom, Spread.PAD, 42.0, 0.0)[0] == 1.0     # pad after p2
    assert _shade(lin, geom, Spread.REPEAT, 22.5, 0.0)[0] == pytest.approx(0.25, abs=1e-3)
    assert _shade(lin, geom, Spread.REFLECT, 22.5, 0.0)[0] == pytest.approx(0.75, abs=1e-3)
    assert _shade(lin, geom, Spread.REFLECT, 7.5, 0.0)[0] == pytest.approx(0.25, abs=1e-3)
    half = _shade(lin, geom, Spread.PAD, 15.0, 0.0, opacity=0.5)
    assert half[3] == pytest.approx(0.5) and half[0] == pytest.approx(0.25, abs=1e-3)


def test_radial_t_focal_and_cone():
    rad = PaintKind.RADIAL
    centred = (20.0, 20.0, 0.0, 20.0, 20.0, 10.0)
    assert _shade(rad, centred, Spread.PAD, 20.0, 20.0)[0] == 0.0
    assert _shade(rad, centred, Spread.PAD, 26.0, 28.0)[0] == pytest.approx(1.0, abs=1e-3)
    assert _shade(rad, centred, Spread.PAD, 23.0, 24.0)[0] == pytest.approx(0.5, abs=1e-3)
    # focal point at (15, 20): t = 1/2 half way from the focal point to the circle, both sides
    focal = (15.0, 20.0, 0.0, 20.0, 20.0, 10.0)
    assert _shade(rad, focal, Spread.PAD, 22.5, 20.0)[0] == pytest.approx(0.5, abs=1e-3)
    assert _shade(rad, focal, Spread.PAD, 12.5, 20.0)[0] == pytest.approx(0.5, abs=1e-3)
    # fr: t = 0 on the focal circle, not at its centre
    assert _shade(rad, (20.0, 20.0, 4.0, 20.0, 20.0, 10.0), Spread.PAD, 27.0, 20.0)[0] == \
        pytest.approx(0.5, abs=1e-3)
    # a focal point outside the end circle paints only inside the cone of tangents
    outside = (0.0, 20.0, 0.0, 30.0, 20.0, 5.0)
    assert _shade(rad, outside, Spread.PAD, 30.0, 20.0)[3] == 1.0
    assert _shade(rad, outside, Spread.PAD, 30.0, 40.0)[3] == 0.0


def test_ramp_entries_and_hard_stops():
    ramp = gradient_ramp([(0.0, (1, 0, 0, 1)), (0.5, (0, 0, 1, 0.5)), (0.5, (0, 1, 0, 1)),
                          (1.0, (0, 0, 0, 0))])[0]
    assert ramp.shape == (RAMP_SIZE, 4)
    assert tuple(ramp[0]) == (255, 0, 0, 255) and tuple(ramp[-1]) == (0, 0, 0, 0)
    mid = int(0.5 * (RAMP_SIZE - 1))            # just before the hard stop at 0.5
    assert tuple(ramp[mid]) == (0, 0, 255, 128)
    assert tuple(ramp[mid + 1]) == (0, 255, 0, 255)
    # equal stops at 0: the pad region keeps the first colour, the ramp runs from the second
    ramp = gradient_ramp([(0.0, (0, 0, 0, 1)), (0.0, (1, 1, 1, 1)), (1.0, (1, 1, 1, 1))])[0]
    assert tuple(ramp[0]) == (0, 0, 0, 255) and tuple(ramp[1]) == (255, 255, 255, 255)
    with pytest.raises(ValueError):
        gradient_ramp([(0.6, (0, 0, 0, 1)), (0.2, (1, 1, 1, 1))])


def test_singular_gradient_draw_is_skipped():
    b = CommandListBuilder()
    unit, radial = unit_space(PaintKind.LINEAR, (5.0, 5.0, 5.0, 5.0))
    p = b.gradient_paint(PaintKind.LINEAR, gradient_ramp(STOPS), unit, radial, Spread.PAD, 1.0)
    b.fill([[0, 0], [8, 0], [0, 8]], [[0, 1, 2]], Rule.NONZERO, p)
    img = render_commands(b.build(), Viewport.fit(8, 8, 8, 8)).image
    assert not img.any()


def test_gradient_colors_twin_reads_every_pixel():
    kind, geom = GEOMETRIES["linear"]
    cl = _gradient_scene(kind, geom, Spread.PAD)
    sc, _ = setup_commands(cl, Affine(), 24, 20, "srgb")
    col = gradient_colors(sc, 0, 24, 20)
    # along the gradient axis the red channel falls and the alpha dips at the 0.4 stop
    assert col.shape == (20, 24, 4) and col[4, 3, 0] > col[4, 9, 0]


# ---------------------------------------------------------------------- SVG reading
def _svg(body: str, w=100, h=100) -> bytes:
    return (f'<svg xmlns="http://www.w3.org/2000/svg" xmlns:xlink="http://www.w3.org/1999/'
            f'xlink" width="{w}" height="{h}">{body}</svg>').encode()


def _paints(body: str, **kw):
    scene = load_scene(_svg(body, **kw))
    out, stack = [], [scene.root]
    while stack:
        n = stack.pop()
        if hasattr(n, "children"):
            stack.extend(reversed(n.children))
        else:
            out.append(n)
    return out, scene


def test_object_bounding_box_maps_through_the_tight_box():
    shapes, _ = _paints('<linearGradient id="g" x1="0.25" x2="75%" gradientTransform='
                        '"rotate(90)"><stop offset="0"/><stop offset="1" stop-color="red"/>'
                        '</linearGradient><rect x="10" y="20" width="40" height="30" '
                        'fill="url(#g)" stroke="url(#g)"/>')
    g = shapes[0].fill.paint
    assert isinstance(g, LinearGradient) and (g.x1, g.x2) == (0.25, 0.75)
    assert g.transform.apply_point(1, 0) == pytest.approx((10, 50))   # bbox @ rotate(90)
    assert shapes[0].stroke.paint == g        # strokes use the fill's box too


def test_user_space_percentages_and_defaults():
    shapes, _ = _paints('<radialGradient id="g" gradientUnits="userSpaceOnUse" cx="20%" '
                        'fy="10" fr="5%"><stop offset="0"/><stop offset="1"/></radialGradient>'
                        '<rect width="50" height="50" fill="url(#g)"/>', w=200, h=100)
    g = shapes[0].fill.paint
    diag = math.sqrt((200 ** 2 + 100 ** 2) / 2)
    assert (g.cx, g.cy, g.fx, g.fy) == pytest.approx((40, 50, 40, 10))
    assert (g.r, g.fr) == pytest.approx((diag / 2, diag * 0.05))
    assert g.transform == Affine()


def test_href_inheritance_rules_and_loops():
    shapes, _ = _paints(
        '<radialGradient id="a" cx="0.3" fx="0.9" spreadMethod="repeat"/>'
        '<linearGradient id="b" xlink:href="#a" x2="0.5"><stop offset="0"/>'
        '<stop offset="1" stop-color="#00f"/></linearGradient>'
        '<radialGradient id="c" xlink:href="#b" r="0.2"/>'
        '<linearGradient id="l1" href="#l2" xlink:href="#a"/><linearGradient id="l2" '
        'href="#l1" y2="1"><stop offset="0.5"/><stop offset="0.2" stop-color="#f00"/>'
        '</linearGradient>'
        '<rect width="10" height="10" fill="url(#c)"/><rect width="10" height="10" '
        'fill="url(#l1)"/>')
    c, l1 = shapes[0].fill.paint, shapes[1].fill.paint
    # c: r from itself; cx, fx not from the radial behind a linear gradient; stops from b;
    # spreadMethod from any gradient on the chain
    assert isinstance(c, RadialGradient) and c.r == 0.2 and c.cx == 0.5 and c.fx == 0.5
    assert c.spread == Spread.REPEAT and c.stops[1][1] == Color(0, 0, 1, 1)
    # l1 -> l2 -> l1 ends; `href` wins over `xlink:href`; offsets are made non-decreasing
    assert l1.y2 == 1.0 and [o for o, _ in l1.stops] == [0.5, 0.5]


def test_degenerate_gradients_and_fallbacks():
    stops = '<stop offset="0" stop-color="#00f"/><stop offset="1" stop-color="#0f0" ' \
            'stop-opacity="0.5"/>'
    shapes, _ = _paints(
        f'<linearGradient id="one"><stop stop-color="#f00" stop-opacity="0.25"/></linearGradient>'
        f'<linearGradient id="none"/><radialGradient id="r0" r="0">{stops}</radialGradient>'
        f'<linearGradient id="same" x2="0">{stops}</linearGradient>'
        f'<linearGradient id="g">{stops}</linearGradient>'
        '<rect width="5" height="5" fill="url(#one)"/>'
        '<rect width="5" height="5" fill="url(#none) #123456" stroke="url(#none)"/>'
        '<rect width="5" height="5" fill="url(#r0)"/><rect width="5" height="5" '
        'fill="url(#same)"/><path d="M0 0 H 9" stroke="url(#g) #0ff"/>'
        '<path d="M0 0 V 9" fill="url(#missing)" stroke="url(#g)"/>')
    assert shapes[0].fill.paint == Color(1, 0, 0, 0.25)
    assert shapes[1].fill.paint == Color(0x12 / 255, 0x34 / 255, 0x56 / 255) \
        and shapes[1].stroke is None
    assert shapes[2].fill.paint == Color(0, 1, 0, 0.5) == shapes[3].fill.paint
    assert shapes[4].stroke.paint == Color(0, 1, 1)     # a zero-height box: the fallback
    assert len(shapes) == 5                              # ... and without one, nothing


def test_stop_colour_inherit_and_current_color():
    shapes, _ = _paints(
        '<g color="#0f0" stop-color="#00f"><linearGradient id="g" stop-color="#f00" '
        'style="stop-opacity: 0.5"><stop offset="-1" stop-color="inherit" stop-opacity='
        '"inherit"/><stop offset="200%" style="stop-color: currentColor"/></linearGradient>'
        '</g><rect width="5" height="5" fill="url(#g)" color="#fff"/>')
    (o0, c0), (o1, c1) = shapes[0].fill.paint.stops
    assert (o0, o1) == (0.0, 1.0)
    assert c0 == Color(1, 0, 0, 0.5)     # the gradient's own declared values
    assert c1 == Color(0, 1, 0, 1)       # color inherited where the gradient stands


def test_opacities_multiply_into_the_gradient_paint():
    scene = load_scene(_svg('<linearGradient id="g"><stop offset="0"/><stop offset="1"/>'
                            '</linearGradient><rect width="50" height="20" fill="url(#g)" '
                            'fill-opacity="0.5" opacity="0.5"/>'))
    cl = flatten_scene(scene)
    assert cl.paints["kind"][0] == PaintKind.LINEAR
    assert cl.paints["color"][0, 3] == pytest.approx(0.25)
    assert cl.paints["image_to_world"][0] == pytest.approx((50, 0, 0, 20, 0, 0))


def test_tight_bbox_of_curves():
    # a cubic bulging to y = -7.5 though its control points reach -10
    path = PathData(np.array([Verb.MOVE, Verb.CUBIC], np.uint8),
                    np.array([[0, 0], [0, -10], [10, -10], [10, 0]], np.float64))
    assert path_bbox(path) == pytest.approx((0, -7.5, 10, 0))
    quad = PathData(np.array([Verb.MOVE, Verb.QUAD], np.uint8),
                    np.array([[0, 0], [5, 10], [10, 0]], np.float64))
    assert path_bbox(quad) == pytest.approx((0, 0, 10, 5))


def test_a_rendered_gradient_runs_from_stop_to_stop():
    img = render_svg(_svg('<linearGradient id="g"><stop offset="0" stop-color="#000"/>'
                          '<stop offset="1" stop-color="#fff"/></linearGradient>'
                          '<rect width="100" height="100" fill="url(#g)"/>'),
                     color_space="srgb")
    row = img[50, :, 0].astype(int)
    assert row[0] <= 2 and row[-1] >= 253 and abs(row[50] - 128) <= 2
    assert (np.diff(row) >= 0).all()


def test_conformance_gradients_group_meets_floor(capsys):
    root = require(CONFORMANCE)
    results = conformance.run(root, render_for_conformance, "gradients")
    passed = sum(r.passed for r in results)
    with capsys.disabled():
        for r in results:
            if not r.passed:
                print(f"  FAIL mad={r.mad:6.2f} bad={r.bad_pct:6.2f}% {r.path} {r.error}")
    assert passed >= FLOOR["gradients"], f"{passed} passed, floor is {FLOOR['gradients']}"
