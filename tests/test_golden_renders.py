"""The bench scenes render to the same bytes as before the kernels were regrouped and their
compile cut down (commit 4e38761): a change to how kernels are compiled, typed or called must
not change a pixel.

The hashes are sha256 (first 16 hex digits) of the (512, 512, 4) RGBA8 arrays that
frontend.api.render_svg gave for each scene of ../shared/bench-scenes on 4e38761, on this
machine; h_text with the reference fonts (tests/shared_data.REFERENCE_FONTS), so installed
system fonts do not enter. Every worker count and tile size giving the same bytes is
tests/test_determinism's; these renders run in-process (one worker)."""
from __future__ import annotations

import hashlib

import pytest

from frontend.api import render_svg

from .shared_data import BENCH_SCENES, REFERENCE_FONTS, require

CONFIGS = {
    "n1": dict(sample_rate=1),
    "srgb2": dict(sample_rate=2, tile_size=32, color_space="srgb"),
}
HASHES = {
    ("a_rect", "n1"): "5623b3c140490466", ("a_rect", "srgb2"): "5623b3c140490466",
    ("b_tris10k", "n1"): "0a092b7d3a31a807", ("b_tris10k", "srgb2"): "83074f70a960f97d",
    ("c_strokes2k", "n1"): "c08ed0cccc1da7d1", ("c_strokes2k", "srgb2"): "bdf96c68212e4516",
    ("d_image8x", "n1"): "0912f961498db9a6", ("d_image8x", "srgb2"): "5d202f92f8c67680",
    ("e_xform", "n1"): "0c8702f27e0a1350", ("e_xform", "srgb2"): "c5eb177ccc384b1b",
    ("f_tigerlike", "n1"): "5547a9b5e1c1dd53", ("f_tigerlike", "srgb2"): "0a7777af75af3e09",
    ("g_clipmask", "n1"): "b97f9f5659bebf9a", ("g_clipmask", "srgb2"): "98b1b63a9538f843",
    ("h_text", "n1"): "8637b0155e1278fd", ("h_text", "srgb2"): "8dae8a42c1cb6be4",
}


@pytest.mark.parametrize("scene,config", sorted(HASHES), ids=lambda v: str(v))
def test_bench_scene_renders_as_before(scene, config):
    svg = require(BENCH_SCENES / f"{scene}.svg")
    fonts = REFERENCE_FONTS if scene == "h_text" else {}
    image = render_svg(svg, 512, 512, workers=1, **CONFIGS[config], **fonts)
    assert image.shape == (512, 512, 4)
    assert hashlib.sha256(image.tobytes()).hexdigest()[:16] == HASHES[scene, config]
