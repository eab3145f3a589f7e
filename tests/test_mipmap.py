"""Mip chains (tilerast/mipmap.py) against plain numpy twins, exactly; and the cache that
builds a chain once per image and colour space."""
from __future__ import annotations

import gc

import numpy as np
import pytest

from tilerast import color, mipmap
from tilerast.affine import Affine
from tilerast.commands import CommandListBuilder, ImageFilter, Rule
from tilerast.render import RenderSettings, render_commands
from tilerast.viewport import Viewport


def naive_texels(pixels: np.ndarray, color_space: str) -> np.ndarray:
    """Straight 8-bit sRGB -> premultiplied blend space in units of 1/65535, per texel."""
    v = pixels[..., :3].astype(np.float64) / 255.0
    if color_space == "linear":
        v = color.srgb_to_linear(v)
    a = pixels[..., 3:4].astype(np.float64) / 255.0
    rgb = np.floor(v * a * 65535 + 0.5)
    return np.concatenate([rgb, pixels[..., 3:4] * 257.0], axis=-1).astype(np.uint16)


def naive_box(level: np.ndarray) -> np.ndarray:
    """2x2 box with the edge row / column repeated where the size is odd, rounded half up."""
    h, w = level.shape[:2]
    p = np.pad(level.astype(np.int64), ((0, h % 2), (0, w % 2), (0, 0)), mode="edge")
    s = p[0::2, 0::2] + p[1::2, 0::2] + p[0::2, 1::2] + p[1::2, 1::2]
    return ((s + 2) // 4).astype(np.uint16)


@pytest.mark.parametrize("cs", ["linear", "srgb"])
@pytest.mark.parametrize("shape", [(1, 1), (1, 7), (5, 3), (8, 8), (13, 6)])
def test_chain_matches_naive_twin(cs, shape):
    rng = np.random.default_rng(shape[0] * 31 + shape[1])
    px = rng.integers(0, 256, (*shape, 4), dtype=np.uint8)
    chain = mipmap.build_mip_chain(px, cs)
    expect = naive_texels(px, cs)
    assert [lv.shape[:2] for lv in chain] == [(h, w) for w, h in
                                              mipmap.level_sizes(shape[1], shape[0])]
    assert chain[-1].shape[:2] == (1, 1)
    for lv in chain:
        assert lv.dtype == np.uint16 and np.array_equal(lv, expect)
        expect = naive_box(expect) if lv.shape[:2] != (1, 1) else None


def test_level_0_is_converted_only_when_read_and_once(monkeypatch):
    """An image drawn smaller than its size never pays for its full-size texels."""
    calls = []
    real = mipmap._to_texels
    monkeypatch.setattr(mipmap, "_to_texels", lambda *a: calls.append(1) or real(*a))
    px = np.random.default_rng(4).integers(0, 256, (9, 14, 4), dtype=np.uint8)
    chain = mipmap.build_mip_chain(px, "linear")
    assert [lv.shape[:2] for lv in chain[1:]] == [(5, 7), (3, 4), (2, 2), (1, 1)] and not calls
    assert np.array_equal(chain[0], naive_texels(px, "linear")) and calls == [1]
    assert chain[0] is chain[0] and calls == [1] and not chain[0].flags.writeable


def test_odd_sizes_round_up_and_clamp():
    assert mipmap.level_sizes(5, 3) == [(5, 3), (3, 2), (2, 1), (1, 1)]
    # a 3-wide row [a, b, c] -> [(a+b)/2, (c+c)/2]: the last box reads its edge texel twice
    px = np.zeros((1, 3, 4), np.uint8)
    px[0, :, 3] = 255
    px[0, :, 0] = [0, 255, 255]
    lv1 = mipmap.build_mip_chain(px, "srgb")[1]
    assert lv1[0, :, 0].tolist() == [(0 + 65535 + 1) // 2, 65535]


def test_premultiplied_box_keeps_transparent_texels_colourless():
    px = np.zeros((2, 2, 4), np.uint8)
    px[0, 0] = (255, 0, 0, 255)
    px[1, 1] = (0, 255, 0, 0)     # transparent green must not tint the average
    top = mipmap.build_mip_chain(px, "linear")[1][0, 0]
    assert top.tolist() == [(65535 + 2) // 4, 0, 0, (65535 + 2) // 4]


def test_straight_8bit_texel_survives_linear_light():
    """Opaque codes go to 16-bit linear and back through the resolve's table unchanged."""
    codes = np.arange(256, dtype=np.uint8)
    px = np.stack([codes, codes, codes, np.full(256, 255, np.uint8)], axis=1)[None]
    lv0 = mipmap.build_mip_chain(px, "linear")[0][0, :, 0]
    lut = color.encode_lut("linear")
    assert np.array_equal(lut[lv0.astype(np.int64)], codes)


def test_bad_image_shape_is_refused():
    with pytest.raises(ValueError, match="h, w, 4"):
        mipmap.build_mip_chain(np.zeros((0, 3, 4), np.uint8), "srgb")


def test_cache_builds_once_per_image_and_colour_space(monkeypatch):
    builds = []
    real = mipmap.build_mip_chain
    monkeypatch.setattr(mipmap, "build_mip_chain",
                        lambda p, cs: builds.append(cs) or real(p, cs))
    px = np.full((6, 9, 4), 200, np.uint8)
    a = mipmap.mip_chain(px, "linear")
    assert mipmap.mip_chain(px, "linear") is a
    assert mipmap.mip_chain(px, "srgb") is not a
    assert builds == ["linear", "srgb"]
    other = px.copy()   # equal pixels, another image: its own chain
    mipmap.mip_chain(other, "linear")
    assert len(builds) == 3
    keys = [k for k in mipmap._cache if k[0] == id(px)]
    del px, a
    gc.collect()
    assert not any(k in mipmap._cache for k in keys)   # the chain went with its image


def test_zoom_and_repeated_frames_never_rebuild(monkeypatch):
    """A viewer that zooms renders the same CommandList through new viewports."""
    builds = []
    real = mipmap.build_mip_chain
    monkeypatch.setattr(mipmap, "build_mip_chain",
                        lambda p, cs: builds.append(1) or real(p, cs))
    b = CommandListBuilder()
    tex = np.random.default_rng(1).integers(0, 256, (64, 64, 4), dtype=np.uint8)
    p = b.image_paint(tex, Affine(), 1.0, ImageFilter.TRILINEAR)
    b.fill([[0, 0], [64, 0], [64, 64], [0, 64]], [[0, 1, 2], [0, 2, 3]], Rule.NONZERO, p)
    cl = b.build()
    vp = Viewport.fit(64, 64, 32, 32)
    for step in range(4):
        render_commands(cl, vp, RenderSettings(sample_rate=2, workers=1))
        vp = vp.zoom(1.7, 16, 16)
    assert builds == [1]


@pytest.mark.parametrize("cs", ["linear", "srgb"])
@pytest.mark.parametrize("shape", [(1, 1), (2, 5), (7, 3), (9, 8), (17, 6)])
def test_levels_built_in_bands_on_threads_are_the_one_band_levels(cs, shape, monkeypatch):
    """Every band split (as short as one row: _MIN_BAND_TEXELS = 1) gives the naive twin's
    levels, odd heights (the last band's clamp) included."""
    monkeypatch.setattr(mipmap, "_MIN_BAND_TEXELS", 1)
    px = np.random.default_rng(shape[0] * 7 + shape[1]).integers(0, 256, (*shape, 4), np.uint8)
    for threads in (2, 3, 4, 16):
        for first in (0, 1):   # level 1 straight from the pixels, or through level 0
            chain = mipmap.build_mip_chain(px, cs)
            expect = naive_texels(px, cs)
            levels = [chain.level(i, threads) for i in range(first, len(chain))]
            if first:
                expect = naive_box(expect)
            for lv in levels:
                assert np.array_equal(lv, expect), (threads, first)
                expect = naive_box(expect) if lv.shape[:2] != (1, 1) else None
