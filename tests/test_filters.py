"""Filter effects through the whole pipeline (frontend/filters, frontend/svg/filter_*.py).

What is checked: a blur of σ = 0 and a zero offset give back the unfiltered pixels
exactly (the pre-pass and the nearest-sampled image are 1:1 with the frame); a filter
region under rotation and skew is the device bounding box of the rotated region, as in
resvg; σ = 1e6 finishes and spreads to almost nothing; a chain of 100 primitives; invalid
references and regions (the element is not drawn, with a warning); a filter on an empty
group; a region far outside the canvas costs only the canvas plus the halo; the output
is byte-identical for every worker count and tile size.
"""
from __future__ import annotations

import numpy as np
import pytest

from frontend.api import render_file, render_svg
from frontend.filters.apply import Frame, layer_rect
from frontend.svg import load_scene
from tilerast.affine import Affine
from tilerast.render import RenderSettings

HEAD = '<svg xmlns="http://www.w3.org/2000/svg" width="%d" height="%d">'


def svg(body: str, w: int = 100, h: int = 100) -> bytes:
    return ((HEAD % (w, h)) + body + "</svg>").encode()


SHAPES = ('<rect x="10.3" y="12.7" width="50" height="40" fill="#3a7" opacity="0.8"/>'
          '<circle cx="60" cy="60" r="25.5" fill="#c42" stroke="#224" stroke-width="3"/>')


@pytest.mark.parametrize("color_space", ["srgb", "linear"])
@pytest.mark.parametrize("primitive", ['<feGaussianBlur stdDeviation="0"/>',
                                       '<feOffset dx="0" dy="0"/>'])
def test_identity_filter_gives_back_the_unfiltered_pixels(color_space, primitive):
    """Over a transparent frame, exactly; over a backdrop, the filtered group is a layer
    resolved to 8 bits before it is composited (as in resvg), so its edge pixels may
    differ by one step from shapes blended per sample."""
    flt = '<filter id="f">%s</filter>' % primitive
    for backdrop, tolerance in (("", 0), ('<rect width="100" height="100" fill="#eee"/>', 1)):
        plain = render_svg(svg(backdrop + '<g>%s</g>' % SHAPES), color_space=color_space)
        filtered = render_svg(svg(flt + backdrop + '<g filter="url(#f)">%s</g>' % SHAPES),
                              color_space=color_space)
        assert np.abs(filtered.astype(int) - plain.astype(int)).max() <= tolerance


@pytest.mark.parametrize("transform", ["rotate(30 50 50)", "skewX(25)", "rotate(-60 40 60)"])
def test_region_under_rotation_and_skew_is_its_device_box(transform):
    doc = svg('<filter id="f" filterUnits="userSpaceOnUse" x="30" y="30" width="40" '
              'height="40"><feFlood flood-color="#00f"/></filter>'
              '<g transform="%s"><rect filter="url(#f)" x="40" y="40" width="1" height="1"/>'
              '</g>' % transform)
    out = render_svg(doc, color_space="srgb")
    t = Affine()
    for part in transform.replace(")", ") ").split(") "):
        if part.startswith("rotate"):
            a, *c = (float(v) for v in part[7:].split())
            t = t @ Affine.rotate(a, *c)
        elif part.startswith("skewX"):
            t = t @ Affine.skew_x(float(part[6:]))
    pts = t.apply(np.array([[30, 30], [70, 30], [30, 70], [70, 70]], float))
    x0, y0 = np.floor(pts.min(axis=0)).astype(int)
    w, h = np.ceil(pts.max(axis=0) - pts.min(axis=0)).astype(int)
    inside = np.zeros((100, 100), bool)
    inside[max(y0, 0):y0 + h, max(x0, 0):x0 + w] = True
    assert (out[inside] == [0, 0, 255, 255]).all()
    assert (out[~inside][:, 3] == 0).all()


def test_huge_sigma_finishes_and_spreads_to_almost_nothing():
    doc = svg('<filter id="f"><feGaussianBlur stdDeviation="1e6"/></filter>'
              '<rect filter="url(#f)" x="20" y="20" width="60" height="60" fill="#000"/>')
    out = render_svg(doc)
    assert out[..., 3].max() <= 2


def test_a_chain_of_100_primitives():
    offsets = '<feOffset dx="1"/>' * 100
    doc = svg('<filter id="f" filterUnits="userSpaceOnUse" x="0" y="0" width="300" '
              'height="100">%s</filter><rect filter="url(#f)" x="10" y="20" width="30" '
              'height="40" fill="#f80"/>' % offsets, 300, 100)
    moved = svg('<rect x="110" y="20" width="30" height="40" fill="#f80"/>', 300, 100)
    np.testing.assert_array_equal(render_svg(doc), render_svg(moved))


def test_invalid_reference_and_region_draw_nothing_and_warn():
    doc = svg('<filter id="bad" width="-1"><feFlood/></filter>'
              '<rect filter="url(#missing)" width="50" height="50"/>'
              '<rect filter="url(#bad)" x="50" y="50" width="50" height="50"/>')
    got = render_file(doc)
    assert got.image[..., 3].max() == 0
    assert any("missing" in w for w in got.warnings)
    assert any("invalid region" in w for w in got.warnings)


def test_filter_on_an_empty_group_draws_its_flood():
    doc = svg('<filter id="f" filterUnits="userSpaceOnUse" x="20" y="20" width="40" '
              'height="30"><feFlood flood-color="#0f0"/></filter><g filter="url(#f)"/>')
    out = render_svg(doc, color_space="srgb")
    assert (out[20:50, 20:60] == [0, 255, 0, 255]).all()
    assert out[..., 3].sum() == 40 * 30 * 255


def test_a_region_far_outside_costs_the_canvas_and_its_halo():
    doc = svg('<filter id="f" filterUnits="userSpaceOnUse" x="-100000" y="-100000" '
              'width="300000" height="300000"><feGaussianBlur stdDeviation="2"/></filter>'
              '<rect filter="url(#f)" x="10" y="10" width="80" height="80"/>')
    group = load_scene(doc).root.children[0]
    x0, y0, w, h = layer_rect(group, Affine(), Frame(Affine(), 100, 100))
    assert -20 <= x0 < 0 and -20 <= y0 < 0 and w <= 140 and h <= 140
    assert render_svg(doc)[50, 50, 3] == 255


def test_output_is_the_same_for_every_worker_count_and_tile_size():
    doc = svg('<filter id="f"><feGaussianBlur stdDeviation="3"/><feOffset dx="4" dy="2"/>'
              '</filter><g filter="url(#f)">%s</g>' % SHAPES, 180, 140)
    ref = None
    for workers, tile in ((1, 64), (2, 16), (2, 32)):
        s = RenderSettings(workers=workers, tile_size=tile)
        img = render_file(doc, settings=s).image
        ref = img if ref is None else ref
        np.testing.assert_array_equal(img, ref)


def test_css_functions_and_lists():
    base = '<rect x="20" y="20" width="60" height="60" fill="#48c" filter="%s"/>'
    plain = render_svg(svg(base % "none"), color_space="srgb")
    gray = render_svg(svg(base % "grayscale(1)"), color_space="srgb")
    r, g, b = gray[50, 50, :3].astype(int)
    assert abs(r - g) <= 1 and abs(g - b) <= 1 and (plain[50, 50] != gray[50, 50]).any()
    bad = render_file(svg(base % "grayscale(1) frobnicate(2)"),
                      settings=RenderSettings(color_space="srgb"))
    np.testing.assert_array_equal(bad.image, plain)   # a list that does not parse: ignored
    assert any("does not parse" in w for w in bad.warnings)
    twice = render_svg(svg(base % "invert(1) invert(1)"), color_space="srgb")
    assert np.abs(twice.astype(int) - plain.astype(int)).max() <= 2
