"""Patterns: the backend's repeating texture lookups (tilerast.texture with REPEAT) against a
naive twin, and pattern paints end to end (frontend.pattern, frontend.svg.pattern)."""
import math

import numpy as np
import pytest

import frontend.pattern as fpattern
import tilerast.render as render_mod
from frontend.api import render_file, render_svg
from tilerast.commands import IMAGE_REPEAT
from tilerast.render import RenderSettings
from tilerast.texture import BILINEAR, NEAREST, REPEAT, TRILINEAR, sample_image, \
    sample_image_row


def _mitchell(d):
    """The Mitchell-Netravali cubic, B = C = 1/3, at distance d (the weights tiny-skia's
    bicubic_near / bicubic_far polynomials evaluate)."""
    d = abs(d)
    if d < 1:
        return (7 * d ** 3 - 12 * d ** 2 + 16 / 3) / 6
    if d < 2:
        return (-7 / 3 * d ** 3 + 12 * d ** 2 - 20 * d + 32 / 3) / 6
    return 0.0


def naive_repeat(tex, filt, u, v):
    """The texel colour at (u, v) of a texture repeating over the plane: texel (i, j) has
    its centre at (i + 0.5, j + 0.5) + (k w, l h) for every k, l."""
    h, w = tex.shape[:2]
    at = lambda i, j: tex[j % h, i % w].astype(np.float64)   # noqa: E731
    if filt == NEAREST:
        return at(math.floor(u), math.floor(v))
    fu, fv = u - 0.5, v - 0.5
    i0, j0 = math.floor(fu), math.floor(fv)
    if filt == BILINEAR:
        tx, ty = fu - i0, fv - j0
        top = at(i0, j0) * (1 - tx) + at(i0 + 1, j0) * tx
        bot = at(i0, j0 + 1) * (1 - tx) + at(i0 + 1, j0 + 1) * tx
        return top * (1 - ty) + bot * ty
    acc = np.zeros(4)
    for j in range(j0 - 1, j0 + 3):
        for i in range(i0 - 1, i0 + 3):
            acc += _mitchell(fu - i) * _mitchell(fv - j) * at(i, j)
    a = min(max(acc[3], 0.0), 65535.0)
    return np.array([min(max(c, 0.0), a) for c in acc[:3]] + [a])


@pytest.mark.parametrize("filt", [NEAREST, BILINEAR, TRILINEAR])
def test_repeat_sampling_matches_naive_twin(filt):
    rng = np.random.default_rng(filt)
    tex = rng.integers(0, 65536, (5, 7, 4)).astype(np.uint16)
    tex[..., :3] = np.minimum(tex[..., :3], tex[..., 3:4])   # premultiplied
    info = np.array([[0, 7, 5, 0]], np.int64)
    inv = np.array([0.37, 0.11, -0.09, 0.41, -13.3, 7.9])   # rotated, scaled, shifted
    out = np.zeros(4, np.float32)
    for _ in range(300):
        x, y = rng.random(2) * 200 - 100   # far outside the texture, both sides
        sample_image(tex.reshape(-1, 4), info, 0, inv, filt | REPEAT, np.float32(-1.0),
                     np.float32(1.0), x, y, out)
        u = inv[0] * x + inv[2] * y + inv[4]
        v = inv[1] * x + inv[3] * y + inv[5]
        expect = naive_repeat(tex, filt, u, v) / 65535.0
        assert np.allclose(out, expect, atol=2e-6), (x, y)


def test_repeat_row_is_the_point_sampler_bit_for_bit():
    rng = np.random.default_rng(7)
    tex = rng.integers(0, 65536, (3, 4, 4)).astype(np.uint16)
    info = np.array([[0, 4, 3, 0]], np.int64)
    inv = np.array([0.5, 0.2, -0.1, 0.5, 3.0, -2.0])
    for filt in (NEAREST, BILINEAR, TRILINEAR):
        row = np.zeros((4, 40), np.float32)
        sample_image_row(tex.reshape(-1, 4), info, 0, inv, filt | REPEAT, np.float32(0.0),
                         np.float32(0.8), -20, 5, 40, row)
        point = np.zeros(4, np.float32)
        for i in range(40):
            sample_image(tex.reshape(-1, 4), info, 0, inv, filt | REPEAT, np.float32(0.0),
                         np.float32(0.8), (i - 20) + 0.5, 5.5, point)
            assert np.array_equal(row[:, i], point)


def test_non_finite_coordinates_stay_inside_the_texture():
    tex = np.full((2, 2, 4), 65535, np.uint16)
    info = np.array([[0, 2, 2, 0]], np.int64)
    out = np.zeros(4, np.float32)
    for inv in ([np.nan] * 6, [np.inf, 0, 0, 1, 0, 0], [1e300, 0, 0, 1e300, 0, 0]):
        sample_image(tex.reshape(-1, 4), info, 0, np.array(inv, float), BILINEAR | REPEAT,
                     np.float32(0.0), np.float32(1.0), 3.0, 4.0, out)
        assert np.all(np.isfinite(out)) or np.all(np.isnan(out))


def test_the_flag_is_the_commands_one():
    assert IMAGE_REPEAT == REPEAT


CHECKER = ('<svg xmlns="http://www.w3.org/2000/svg" width="64" height="32">'
           '<pattern id="p" patternUnits="userSpaceOnUse" width="8" height="8">'
           '<rect width="4" height="4" fill="#f00"/><rect x="4" y="4" width="4" height="4" '
           'fill="#00f"/></pattern>%s</svg>')


def test_pattern_tiles_the_shape():
    img = render_svg((CHECKER % '<rect width="64" height="32" fill="url(#p)"/>').encode(),
                     color_space="srgb")
    red = (img[..., 0] == 255) & (img[..., 3] == 255)
    blue = (img[..., 2] == 255) & (img[..., 3] == 255)
    assert red.sum() == blue.sum() == 64 * 32 // 4
    ys, xs = np.nonzero(red)
    assert set(((xs // 4) % 2).tolist()) == {0} and set(((ys // 4) % 2).tolist()) == {0}
    assert np.array_equal(img[:, :8], img[:, 56:64])   # the same tile all along


def test_a_tile_is_rendered_once_for_many_shapes(monkeypatch):
    calls = []
    real = fpattern.render_nodes_offscreen
    monkeypatch.setattr(fpattern, "render_nodes_offscreen",
                        lambda *a, **k: calls.append(1) or real(*a, **k))
    rects = "".join('<rect x="%d" width="4" height="32" fill="url(#p)"/>' % (8 * i)
                    for i in range(8))
    render_svg((CHECKER % rects).encode(), color_space="srgb")
    assert len(calls) == 1


def test_recursive_patterns_paint_none_and_render():
    doc = ('<svg xmlns="http://www.w3.org/2000/svg" width="40" height="40">'
           '<pattern id="a" patternUnits="userSpaceOnUse" width="10" height="10">'
           '<rect width="10" height="10" fill="url(#b)" stroke="green"/></pattern>'
           '<pattern id="b" patternUnits="userSpaceOnUse" width="10" height="10">'
           '<rect width="10" height="10" fill="url(#a)"/></pattern>'
           '<rect width="40" height="40" fill="url(#a)"/></svg>')
    img = render_svg(doc.encode(), color_space="srgb")
    assert img[..., 1].max() > 0   # the green strokes: b's fill back to a became none


def test_painting_features_are_identical_for_every_worker_count_and_tile_size(monkeypatch):
    monkeypatch.setattr(render_mod, "OWN_POOL_COST", 0.0)   # fork a pool even this small
    doc = (CHECKER % ('<marker id="m" markerWidth="4" markerHeight="4" refX="2" refY="2" '
                      'orient="auto"><path d="M0 0 L4 2 L0 4 Z" fill="#080"/></marker>'
                      '<rect width="64" height="32" fill="url(#p)" transform="rotate(7 32 16)"/>'
                      '<polyline points="2,2 30,20 60,4" fill="none" stroke="#000" '
                      'stroke-width="2" stroke-dasharray="5 3" marker-end="url(#m)"/>')).encode()
    ref = render_svg(doc, width=256, workers=1, tile_size=64)
    for workers, tile in ((2, 64), (2, 16), (1, 32)):
        r = render_file(doc, width=256, settings=RenderSettings(workers=workers, tile_size=tile))
        assert r.result.workers_used == workers
        assert np.array_equal(r.image, ref), (workers, tile)


def test_tile_size_under_a_skew_is_tiny_skias_get_scale():
    """resvg sizes a tile by tiny-skia's Transform::get_scale, (hypot(a, c), hypot(b, d)):
    under skewX(10) at 1.5x a 40 x 25 tile is 61 x 38 pixels (the axes' images would give
    60 x 38, and a page of repeats drifts a pixel a row)."""
    import math

    from frontend.pattern import tile_scale
    from frontend.scene import Group, Pattern
    from tilerast.affine import Affine
    skew = Affine(1.0, 0.0, math.tan(math.radians(10)), 1.0, 0.0, 0.0)
    tw, th, sx, sy = tile_scale(Pattern(Group(), (0.0, 0.0, 40.0, 25.0), skew),
                                Affine.scale(1.5) @ skew)
    assert (tw, th) == (61, 38)
    assert sx == pytest.approx(1.5 * math.hypot(1.0, math.tan(math.radians(10))))
    assert sy == pytest.approx(1.5)
