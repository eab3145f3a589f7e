"""The pixel inspector (tilerast.inspect) against the brute-force sample buffer of
tests/naive.py: the N*N samples it reads back from the tile state are exactly the samples a
full-frame per-sample render holds for that pixel, for every kind of pixel (empty tile, tile
of one colour, uniform pixel, edge pixel), layer, hairline and image paint."""
from __future__ import annotations

import numpy as np
import pytest

from tilerast.affine import Affine
from tilerast.commands import CommandListBuilder, ImageFilter, Rule
from tilerast.inspect import inspect_pixel
from tilerast.render import RenderSettings, render_commands
from tilerast.setup import setup_commands
from tilerast.viewport import Viewport

from . import naive

W, H = 37, 29


def _scene(seed: int):
    rng = np.random.default_rng(seed)
    b = CommandListBuilder()
    # a shape covering the top-left 8x8 tile whole, so one tile stays a single colour
    b.fill([[-2, -2], [9, -2], [9, 9], [-2, 9]], [[0, 1, 2], [0, 2, 3]], Rule.NONZERO,
           b.solid_paint((0.1, 0.5, 0.9, 1.0)))
    for i in range(14):
        pts = rng.random((3, 2)) * [W * 1.2, H * 1.2] - [W * 0.1, H * 0.1]
        paint = b.solid_paint((*rng.random(3), 1.0 if i % 3 == 0 else float(rng.random())))
        if i % 5 == 1:
            b.hairline(pts, [[0, 1], [1, 2]], paint)
        elif i % 5 == 2:
            b.push_layer()
            b.fill(pts, [[0, 1, 2]], Rule.NONZERO, paint)
            b.fill(pts[::-1] + 1.5, [[0, 1, 2]], Rule.UNION, b.solid_paint((0.2, 0.9, 0.1, 0.7)))
            b.pop_layer(float(rng.random()))
        elif i % 5 == 3:
            fan = rng.random((6, 2)) * [W, H]
            b.fill(fan, [[0, k, k + 1] for k in range(1, 5)], Rule.EVENODD, paint)
        else:
            b.fill(pts, [[0, 1, 2]], Rule.NONZERO, paint)
    tex = rng.integers(0, 256, (4, 5, 4), dtype=np.uint8)
    to_world = Affine.translate(20.3, 3.1) @ Affine.rotate(15) @ Affine.scale(2.5, 1.7)
    quad = to_world.apply(np.array([[0, 0], [5, 0], [5, 4], [0, 4]], float))
    b.fill(quad, [[0, 1, 2], [0, 2, 3]], Rule.NONZERO,
           b.image_paint(tex, to_world, 0.8, ImageFilter.BILINEAR))
    return b.build()


def _naive_samples(monkeypatch, cl, n, color_space, background):
    """naive_render's full-frame (H*n, W*n, 4) sample buffer, taken before its resolve."""
    monkeypatch.setattr(naive, "resolve", lambda samples, *args: samples)
    sc, _ = setup_commands(cl, Viewport.fit(W, H, W, H).get_matrix(), W, H, color_space)
    return naive.naive_render(sc, W, H, n, color_space, background)


@pytest.mark.parametrize("n", [1, 2, 3, 4])
@pytest.mark.parametrize("tile", [8, 16])
def test_samples_equal_brute_force_buffer(monkeypatch, n, tile):
    cl = _scene(10 * n + tile)
    cs = "srgb" if n % 2 else "linear"
    bg = (1.0, 1.0, 1.0, 0.5) if tile == 8 else (0.0, 0.0, 0.0, 0.0)
    settings = RenderSettings(sample_rate=n, tile_size=tile, workers=1, color_space=cs,
                              background=bg)
    vp = Viewport.fit(W, H, W, H)
    frame = render_commands(cl, vp, settings).image
    buf = _naive_samples(monkeypatch, cl, n, cs, bg)
    edge_pixels = 0
    for y in range(H):
        for x in range(W):
            got = inspect_pixel(cl, vp, settings, x, y) if (x + y) % 3 == 0 else None
            if got is None:
                continue
            want = buf[y * n:(y + 1) * n, x * n:(x + 1) * n]
            assert got.samples.shape == (n, n, 4)
            assert np.array_equal(got.samples, want), (x, y)
            assert np.array_equal(got.pixel, frame[y, x]), (x, y)
            edge_pixels += len(np.unique(want.reshape(-1, 4), axis=0)) > 1
    if n > 1:
        assert edge_pixels > 10  # the scene really has pixels whose samples differ


def test_encoded_samples_are_straight_srgb():
    b = CommandListBuilder()
    # a half-transparent red square whose left edge splits pixel column 4 at N=2
    b.fill([[4.5, 0], [16, 0], [16, 16], [4.5, 16]], [[0, 1, 2], [0, 2, 3]], Rule.NONZERO,
           b.solid_paint((1.0, 0.0, 0.0, 0.5)))
    cl = b.build()
    settings = RenderSettings(sample_rate=2, tile_size=8, workers=1, color_space="srgb")
    got = inspect_pixel(cl, Viewport.fit(16, 16, 16, 16), settings, 4, 3)
    # left column of samples (x = 4.25) is outside, the right one (x = 4.75) inside
    assert (got.encoded[:, 0] == 0).all()
    assert (got.encoded[:, 1] == [255, 0, 0, 128]).all()
    assert got.pixel[3] == 64  # the box average: half the samples at alpha 0.5


def test_pixel_outside_the_frame_is_refused():
    cl = CommandListBuilder().build()
    with pytest.raises(ValueError, match="outside"):
        inspect_pixel(cl, Viewport.fit(8, 8, 8, 8), RenderSettings(sample_rate=2), 8, 0)
