"""Clip paths, masks, blend modes and isolation from SVG: every kind of clipped element, units,
rotation, 1e6 zoom, a 200,000-vertex clip, 1,000 nested clips, a mask of an image,
luminance and alpha, invalid and looping references, isolation, the CSS values of the blend
modes, shared layers, and the warnings for what is not supported."""
from __future__ import annotations

import base64
import io
import math

import numpy as np
import pytest
from PIL import Image

from frontend.api import render_svg

from .test_clipmask import _svg


def test_blend_modes_give_the_css_values():
    """A few values worked by hand from CSS compositing's formulas (sRGB, opaque)."""
    def over_yellow(mode, rgb):
        return render_svg(
            f'<svg xmlns="http://www.w3.org/2000/svg" width="4" height="4"><rect width="4" '
            f'height="4" fill="rgb(255,255,0)"/><rect width="4" height="4" fill="rgb{rgb}" '
            f'style="mix-blend-mode:{mode}"/></svg>'.encode(), color_space="srgb")[1, 1, :3]
    assert list(over_yellow("multiply", (255, 0, 0))) == [255, 0, 0]
    assert list(over_yellow("screen", (0, 0, 255))) == [255, 255, 255]
    assert list(over_yellow("difference", (255, 255, 255))) == [0, 0, 255]
    assert list(over_yellow("darken", (128, 128, 128))) == [128, 128, 0]
    assert list(over_yellow("luminosity", (0, 0, 0))) == [0, 0, 0]


def test_clips_under_rotation_and_at_a_million_times_zoom():
    body = ('<clipPath id="c"><rect x="20" y="20" width="60" height="60" '
            'transform="rotate(45 50 50)"/></clipPath>'
            '<rect width="100" height="100" fill="#00f" clip-path="url(#c)"/>')
    img = render_svg(_svg(body), color_space="srgb")
    # the rotated square's corners reach 50 +- 42.4: its tip is in, the square's corner out
    assert img[50, 10, 2] == 255 and img[50, 90, 2] == 255 and img[15, 15, 3] == 0
    # a million times: 1e-4 user units across 100 px, the clip's edge x = 50 in the middle
    zoom = _svg('<clipPath id="c"><rect x="0" y="0" width="50" height="100"/></clipPath>'
                '<rect width="100" height="100" fill="#0f0" clip-path="url(#c)"/>',
                extra='viewBox="49.99995 49.99995 0.0001 0.0001"')
    img = render_svg(zoom, color_space="srgb")
    assert (img[:, :50, 3] == 255).all() and (img[:, 50:, 3] == 0).all()


def test_a_clip_path_of_200000_vertices():
    """Clipping by a path is exact per sample: an opaque rect clipped by a 200,000-vertex
    circle gives the bytes of the circle filled with the rect's colour."""
    k = 200_000
    a = np.arange(k) * 2 * math.pi / k
    d = "M" + " L".join(f"{50 + 40 * math.cos(t):.5f},{50 + 40 * math.sin(t):.5f}" for t in a)
    img = render_svg(_svg(f'<clipPath id="c"><path d="{d}Z"/></clipPath>'
                          '<rect width="100" height="100" fill="#f00" clip-path="url(#c)"/>'),
                     color_space="srgb")
    plain = render_svg(_svg(f'<path d="{d}Z" fill="#f00"/>'), color_space="srgb")
    assert np.array_equal(img, plain)
    assert abs(img[..., 3].sum() / 255.0 - math.pi * 40 * 40) < 5   # about its area


def test_a_thousand_nested_clips():
    """Each clip 0.04 smaller on every side: what shows is the innermost's square, the
    same bytes as that square drawn alone."""
    k = 1000
    defs = "".join(f'<clipPath id="c{i}"><rect x="{0.04 * i:.2f}" y="{0.04 * i:.2f}" '
                   f'width="{100 - 0.08 * i:.2f}" height="{100 - 0.08 * i:.2f}"/></clipPath>'
                   for i in range(k))
    body = "".join(f'<g clip-path="url(#c{i})">' for i in range(k)) \
        + '<rect width="100" height="100" fill="#f00"/>' + "</g>" * k
    img = render_svg(_svg(defs + body), color_space="srgb")
    i = k - 1
    plain = render_svg(_svg(f'<rect x="{0.04 * i:.2f}" y="{0.04 * i:.2f}" '
                            f'width="{100 - 0.08 * i:.2f}" height="{100 - 0.08 * i:.2f}" '
                            'fill="#f00"/>'), color_space="srgb")
    assert np.array_equal(img, plain)
    assert img[50, 50, 3] == 255 and img[38, 50, 3] == 0


def _png_uri(rgba: np.ndarray) -> str:
    buf = io.BytesIO()
    Image.fromarray(rgba).save(buf, "PNG")
    return "data:image/png;base64," + base64.b64encode(buf.getvalue()).decode()


def test_a_mask_whose_content_is_an_image():
    """Left half white, right half black: luminance shows the left half, hides the right."""
    px = np.zeros((10, 10, 4), np.uint8)
    px[..., 3] = 255
    px[:, :5, :3] = 255
    body = (f'<mask id="m" maskUnits="userSpaceOnUse" x="0" y="0" width="100" height="100">'
            f'<image width="100" height="100" xlink:href="{_png_uri(px)}"/></mask>'
            '<rect width="100" height="100" fill="#00f" mask="url(#m)"/>')
    img = render_svg(_svg(body), color_space="srgb")
    assert (img[10:90, 5:35, 3] == 255).all() and (img[10:90, 65:95, 3] == 0).all()


def test_mask_luminance_and_alpha_and_its_region():
    gray = ('<mask id="m" x="0.25" y="0" width="0.5" height="1" {t}>'
            '<rect width="100" height="100" fill="rgb(128,128,128)" fill-opacity="0.5"/>'
            '</mask><rect width="100" height="100" fill="#000" mask="url(#m)"/>')
    lum = render_svg(_svg(gray.format(t="")), color_space="srgb")
    alpha = render_svg(_svg(gray.format(t='mask-type="alpha"')), color_space="srgb")
    # luminance 128/255 times alpha 0.5; alpha 0.5; nothing outside the region x 25..75
    assert abs(int(lum[50, 50, 3]) - 64) <= 1 and abs(int(alpha[50, 50, 3]) - 128) <= 1
    assert lum[50, 10, 3] == 0 and alpha[50, 90, 3] == 0


def test_invalid_references_are_not_rendered_and_loops_end(capsys):
    for attr in ('mask="url(#r)"', 'clip-path="url(#r)"'):   # not a mask, not a clipPath
        img = render_svg(_svg(f'<rect id="r" width="10" height="10"/>'
                              f'<rect width="100" height="100" fill="#f00" {attr}/>'))
        assert img[50, 50, 3] == 0, attr
    for attr in ('mask="url(#nothing)"', 'clip-path="url(#nothing)"'):   # no element: no link
        img = render_svg(_svg(f'<rect width="100" height="100" fill="#f00" {attr}/>'))
        assert img[50, 50, 3] == 255, attr
    loop = ('<clipPath id="a" clip-path="url(#b)"><rect width="60" height="100"/></clipPath>'
            '<clipPath id="b" clip-path="url(#a)"><rect width="100" height="60"/></clipPath>'
            '<rect width="100" height="100" fill="#f00" clip-path="url(#a)"/>')
    img = render_svg(_svg(loop))
    assert img[30, 30, 3] == 255 and img[80, 30, 3] == 0 and img[30, 80, 3] == 0


def test_isolation_keeps_a_blend_inside_its_group():
    body = ('<rect width="100" height="100" fill="#ff0"/><g style="isolation:{iso}">'
            '<rect width="100" height="100" fill="#f00" style="mix-blend-mode:difference"/></g>')
    blended = render_svg(_svg(body.format(iso="auto")), color_space="srgb")
    isolated = render_svg(_svg(body.format(iso="isolate")), color_space="srgb")
    assert list(blended[50, 50, :3]) == [0, 255, 0]
    assert list(isolated[50, 50, :3]) == [255, 0, 0]


def test_every_unsupported_thing_warns_once_in_one_line_with_the_file_name(tmp_path, capsys):
    from frontend.cli import main
    from frontend.svg import unsupported
    svg = tmp_path / "odd.svg"
    svg.write_bytes(_svg('<foreignObject width="9" height="9"/><foreignObject/>'
                         '<rect width="9" height="9" clip="auto"/>'
                         '<svg width="50" height="50" clip="rect(1px,2px,3px,4px)"/>'
                         '<svg width="50" height="50" style="clip: rect(1px,2px,3px,4px)"/>'
                         '<rect width="9" height="9" clip-path="circle()"/>'))
    assert main(["render", str(svg), "-o", str(tmp_path / "o.png"), "--workers", "1"]) == 0
    lines = capsys.readouterr().err.strip().splitlines()
    expected = [unsupported.ELEMENTS["foreignObject"], unsupported.PROPERTIES["clip"],
                unsupported.VALUES["clip-path-shape"]]
    assert sorted(lines) == sorted(f"tilerast: warning: odd.svg: {m}" for m in expected)


def test_an_unsupported_property_set_from_a_stylesheet_warns(tmp_path, capsys):
    """`clip` set by a <style> rule warns as the attribute does; a rule setting it to auto,
    or a rule for other elements, does not."""
    from frontend.cli import main
    from frontend.svg import unsupported
    warned = f"tilerast: warning: s.svg: {unsupported.PROPERTIES['clip']}"
    for sheet, expected in ((".c { clip: rect(1px, 2px, 3px, 4px) }", [warned]),
                            (".c { clip: auto }", []), ("#other { clip: rect(1px) }", [])):
        svg = tmp_path / "s.svg"
        svg.write_bytes(_svg(f'<style>{sheet}</style><svg class="c" width="50" height="50"/>'))
        assert main(["render", str(svg), "-o", str(tmp_path / "o.png"), "--workers", "1"]) == 0
        assert capsys.readouterr().err.strip().splitlines() == expected, sheet


def test_an_opacity_inside_a_clipped_group_rides_on_its_layer():
    """<g clip-path><g opacity> (and <g clip-path opacity>) use one content layer, with the
    bytes of the opacity layer around the clipped group."""
    from frontend.flatten import flatten_scene
    from frontend.svg import load_scene
    from tilerast.commands import Op
    defs = '<clipPath id="c"><circle cx="50" cy="50" r="40"/></clipPath>'
    rects = '<rect width="70" height="70" fill="#f00"/><rect x="30" y="30" width="70" ' \
        'height="70" fill="#00f"/>'
    folded = [_svg(defs + f'<g clip-path="url(#c)"><g opacity="0.5">{rects}</g></g>'),
              _svg(defs + f'<g clip-path="url(#c)" opacity="0.5">{rects}</g>')]
    around = _svg(defs + f'<g opacity="0.5"><g clip-path="url(#c)">{rects}</g></g>')
    ref = render_svg(around, color_space="srgb")
    for svg in folded:
        assert np.array_equal(render_svg(svg, color_space="srgb"), ref)
        pushes = (flatten_scene(load_scene(svg)).draws["op"] == Op.PUSH_LAYER).sum()
        assert pushes == 2   # the content layer and its clip
    assert (flatten_scene(load_scene(around)).draws["op"] == Op.PUSH_LAYER).sum() == 3


@pytest.mark.parametrize("element", [
    '<rect width="100" height="100" fill="#0f0" clip-path="url(#c)"/>',
    '<g clip-path="url(#c)"><rect width="100" height="100" fill="#0f0"/></g>',
    '<use xlink:href="#r" clip-path="url(#c)"/>',
    '<svg width="100" height="100" clip-path="url(#c)"><rect width="100" height="100" '
    'fill="#0f0"/></svg>',
    '<image width="100" height="100" xlink:href="{green}" clip-path="url(#c)"/>',
])
def test_clip_path_on_every_kind_of_element(element):
    """The left half of a 100 px square in every case: shape, group, use, nested svg, image;
    userSpaceOnUse and objectBoundingBox units agree."""
    green = np.zeros((4, 4, 4), np.uint8)
    green[..., 1] = green[..., 3] = 255
    defs = ('<defs><rect id="r" width="100" height="100" fill="#0f0"/></defs>'
            '<clipPath id="c" {units}><rect width="{w}" height="{h}"/></clipPath>')
    for units, w, h in (("", 50, 100), ('clipPathUnits="objectBoundingBox"', 0.5, 1)):
        body = defs.format(units=units, w=w, h=h) + element.format(green=_png_uri(green))
        img = render_svg(_svg(body), color_space="srgb")
        assert (img[:, :50, 1] == 255).all() and (img[:, 50:, 3] == 0).all(), units


def test_reference_chains_and_deep_documents_end_in_a_warning_not_a_traceback():
    """1,000 clipPaths each clipped by the next, 1,000 masks each masked by the next, and a
    clipPath 5,000 groups deep: no recursion error; links past MAX_REF_DEPTH are dropped
    with one warning."""
    from frontend.api import render_file
    from frontend.svg.effects import DEEP
    k = 1000
    clips = "".join(f'<clipPath id="c{i}" clip-path="url(#c{i + 1})"><rect width="100" '
                    f'height="100"/></clipPath>' for i in range(k))
    masks = "".join(f'<mask id="m{i}" mask="url(#m{i + 1})"><rect width="100" height="100" '
                    f'fill="#fff"/></mask>' for i in range(k))
    for body in (clips + '<rect width="100" height="100" clip-path="url(#c0)"/>',
                 masks + '<rect width="100" height="100" mask="url(#m0)"/>'):
        r = render_file(_svg(body))
        assert r.image[50, 50, 3] == 255 and DEEP in r.warnings
    deep = "<g>" * 5000 + '<clipPath id="d"><rect width="50" height="100"/></clipPath>' \
        + "</g>" * 5000 + '<rect width="100" height="100" clip-path="url(#d)"/>'
    img = render_file(_svg(deep)).image
    assert img[50, 20, 3] == 255 and img[50, 80, 3] == 0


def test_thousands_of_clipped_siblings_in_one_tile():
    """2,000 translucent circles, each clipped by a rect holding it whole, on one 64 px
    tile: the bytes of the circles unclipped (one shape in a layer composites to itself)."""
    rng = np.random.default_rng(3)
    xy = rng.uniform(8, 56, (2000, 2))
    r = rng.uniform(1, 6, 2000)
    col = rng.integers(0, 1 << 24, 2000)
    defs = "".join(f'<clipPath id="k{i}"><rect x="{x - q - 1:.2f}" y="{y - q - 1:.2f}" '
                   f'width="{2 * q + 2:.2f}" height="{2 * q + 2:.2f}"/></clipPath>'
                   for i, ((x, y), q) in enumerate(zip(xy, r)))
    circles = [f'<circle cx="{x:.2f}" cy="{y:.2f}" r="{q:.2f}" fill="#{c:06x}" '
               f'fill-opacity="0.7"{{clip}}/>' for (x, y), q, c in zip(xy, r, col)]
    clipped = "".join(c.format(clip=f' clip-path="url(#k{i})"') for i, c in enumerate(circles))
    plain = "".join(c.format(clip="") for c in circles)
    a = render_svg(_svg(defs + clipped, 64), color_space="srgb")
    b = render_svg(_svg(plain, 64), color_space="srgb")
    assert np.array_equal(a, b)
