"""Clip paths, masks, blend modes and isolation: exact per sample, layer kernels against
their naive twins, per-tile culling, and the SVG cases (rotation, 1e6 zoom, 200,000-vertex
clip, 1,000 nested clips, a mask of an image, invalid references, warnings)."""
from __future__ import annotations

import base64
import io
import math

import numpy as np
import pytest
from PIL import Image

from frontend.api import render_svg
from tilerast.bin import bin_commands
from tilerast.commands import CommandListBuilder, Composite, Rule
from tilerast.render import RenderSettings, render_commands
from tilerast.setup import setup_commands
from tilerast.viewport import Viewport

from .naive import _over, edge_winding, naive_render, resolve, sample_lattice


def _ring(points) -> tuple[np.ndarray, np.ndarray]:
    pts = np.asarray(points, np.float64)
    k = len(pts)
    return pts, np.stack([np.arange(k), (np.arange(k) + 1) % k], axis=1)


def _star(cx, cy, r0, r1, k=5, turn=0.0):
    a = np.arange(2 * k) * math.pi / k + turn
    r = np.where(np.arange(2 * k) % 2 == 0, r1, r0)
    return np.stack([cx + r * np.cos(a), cy + r * np.sin(a)], axis=1)


def _render(cl, w, h, n=4, tile=64, cs="srgb"):
    vp = Viewport.fit(w, h, w, h)
    return render_commands(cl, vp, RenderSettings(sample_rate=n, tile_size=tile,
                                                  color_space=cs)).image


def _clipped(shape, clip, rgba=(0.2, 0.6, 0.9, 0.8), clip_rule=Rule.NONZERO):
    b = CommandListBuilder()
    b.path(*_ring(_rect(0, 0, 40, 40)), Rule.NONZERO, b.solid_paint((1, 1, 1, 1)))
    b.push_layer()
    b.path(*_ring(shape), Rule.NONZERO, b.solid_paint(rgba))
    b.push_layer(Composite.CLIP)
    b.path(*_ring(clip), clip_rule, b.solid_paint((0, 0, 0, 1)))
    b.pop_layer(1.0)
    b.pop_layer(1.0)
    return b.build()


def _rect(x, y, w, h):
    return [(x, y), (x + w, y), (x + w, y + h), (x, y + h)]


@pytest.mark.parametrize("clip", ["rect", "star"])
@pytest.mark.parametrize("n", [1, 3, 4])
def test_a_clipped_shape_is_the_shape_drawn_inside_the_clip_bit_for_bit(clip, n):
    """The brute-force renderer draws the shape only at the samples inside both the shape
    and the clip, in one layer: the tile renderer (clip layer, culling) gives the same bytes,
    here where the shape's edge runs along the clip's edge too."""
    w = h = 40
    shape = _star(20, 20, 7.3, 19.1, turn=0.3)
    region = _rect(5.25, 3.5, 24.0, 30.125) if clip == "rect" else _star(21, 19, 6.1, 17.7)
    region = np.vstack([region, shape[:2]]) if clip == "star" else region   # a shared edge
    cl = _clipped(shape, region)
    vp = Viewport.fit(w, h, w, h)
    sc, _ = setup_commands(cl, vp.get_matrix(), w, h, "srgb")
    px, py = sample_lattice(w, h, n)
    inside = [edge_winding(sc.edge_fx[sc.edge_draw == d], n, px, py) != 0 for d in (0, 2, 4)]
    frame = np.zeros((h * n, w * n, 4), np.float32)
    for cov, d in ((inside[0], 0), (inside[1] & inside[2], 2)):
        frame[cov] = _over(np.broadcast_to(sc.draw_color[d], frame.shape)[cov], frame[cov])
    expected = resolve(frame, w, h, n, "srgb")
    for tile in (8, 16, 64):
        got = _render(cl, w, h, n, tile)
        assert np.array_equal(got, expected), f"tile {tile}"
    assert np.array_equal(naive_render(sc, w, h, n, "srgb"), expected)


def _random_layers(rng, mode, w, h):
    """Translucent stars, then a layer of stars composited by `mode`; a mask layer (which
    must come last in the layer it masks) masks a layer of stars and a translucent rect."""
    b = CommandListBuilder()
    masking = mode >= Composite.CLIP
    if masking:
        b.push_layer()
    for _ in range(3):
        b.path(*_ring(_star(*(rng.random(2) * [w, h]), 3, 14, turn=rng.random())),
               Rule.NONZERO, b.solid_paint((*rng.random(3), 0.3 + 0.7 * rng.random())))
    if masking:
        b.push_layer()
        b.path(*_ring(_rect(0, 0, w, h)), Rule.NONZERO, b.solid_paint((0.1, 0.9, 0.4, 0.7)))
        b.pop_layer(0.8)
    b.push_layer(mode)
    for _ in range(3):
        b.path(*_ring(_star(*(rng.random(2) * [w, h]), 4, 16, turn=rng.random())),
               Rule.EVENODD, b.solid_paint((*rng.random(3), 0.2 + 0.8 * rng.random())))
    b.pop_layer(float(0.4 + 0.6 * rng.random()))
    if masking:
        b.pop_layer(1.0)
    return b.build()


def test_a_mask_layer_must_come_last_in_its_layer():
    b = CommandListBuilder()
    b.push_layer()
    b.push_layer(Composite.CLIP)
    b.path(*_ring(_rect(0, 0, 5, 5)), Rule.NONZERO, b.solid_paint((0, 0, 0, 1)))
    b.pop_layer(1.0)
    b.path(*_ring(_rect(0, 0, 9, 9)), Rule.NONZERO, b.solid_paint((1, 0, 0, 1)))
    b.pop_layer(1.0)
    with pytest.raises(ValueError, match="mask layer"):
        setup_commands(b.build(), Viewport.fit(9, 9, 9, 9).get_matrix(), 9, 9, "srgb")


@pytest.mark.parametrize("cs", ["srgb", "linear"])
@pytest.mark.parametrize("mode", list(Composite))
def test_every_composite_matches_its_naive_twin(mode, cs):
    """Each of the 16 blend modes and both masks, over translucent random shapes, equals the
    per-sample brute-force composite (tests/naive.py) bit for bit, at every tile size."""
    rng = np.random.default_rng(int(mode) + 100)
    w, h, n = 37, 29, 2
    cl = _random_layers(rng, mode, w, h)
    vp = Viewport.fit(w, h, w, h)
    sc, _ = setup_commands(cl, vp.get_matrix(), w, h, cs)
    expected = naive_render(sc, w, h, n, cs)
    for tile in (8, 16, 64):
        assert np.array_equal(_render(cl, w, h, n, tile, cs), expected), f"tile {tile}"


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


def _svg(body: str, size=100, extra="") -> bytes:
    return (f'<svg xmlns="http://www.w3.org/2000/svg" xmlns:xlink="http://www.w3.org/1999/'
            f'xlink" width="{size}" height="{size}" {extra}>{body}</svg>').encode()


def test_cull_drops_what_the_clip_hides_and_what_it_covers_whole():
    """Per tile: the content outside the clip's box is not binned at all, a tile the clip
    misses (inside its box) loses the group, a tile it covers whole loses the clip layer."""
    w = h = 256
    b = CommandListBuilder()
    b.push_layer()
    b.path(*_ring(_rect(0, 0, 256, 256)), Rule.NONZERO, b.solid_paint((1, 0, 0, 1)))
    b.push_layer(Composite.CLIP)
    # an annulus: its hole misses the middle tile, its ring covers tiles whole
    b.path(*_ring(_rect(16, 16, 160, 160)), Rule.EVENODD, b.solid_paint((0, 0, 0, 1)))
    b.path(*_ring(_rect(80, 80, 32, 32)), Rule.NONZERO, b.solid_paint((0, 0, 0, 0.5)))
    b.pop_layer(1.0)
    b.pop_layer(1.0)
    cl = b.build()
    sc, _ = setup_commands(cl, Viewport.fit(w, h, w, h).get_matrix(), w, h, "srgb")
    bins = bin_commands(sc, w, h, 32, 4)
    per_tile = np.diff(bins.path_off)
    tiles_x = 8
    # outside the clip's box [16, 176): nothing at all
    assert per_tile[7 * tiles_x + 7] == 0 and np.diff(bins.layer_off)[7 * tiles_x + 7] == 0
    # tile (1, 1) = [32, 64)^2 lies inside the ring whole: content only, no clip layer
    t = 1 * tiles_x + 1
    assert per_tile[t] == 1 and np.diff(bins.layer_off)[t] == 2
    # tile (0, 0) meets the ring's edge: content, clip draw and both layers
    assert per_tile[0] == 2 and np.diff(bins.layer_off)[0] == 4
    img = _render(cl, w, h, 4, 32)
    assert (img[40, 40] == [255, 0, 0, 255]).all() and img[200, 200, 3] == 0
    assert img[8, 8, 3] == 0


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
    for attr in ('clip-path="url(#nothing)"', 'mask="url(#r)"', 'clip-path="url(#r)"'):
        img = render_svg(_svg(f'<rect id="r" width="10" height="10"/>'
                              f'<rect width="100" height="100" fill="#f00" {attr}/>'))
        assert img[50, 50, 3] == 0, attr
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
