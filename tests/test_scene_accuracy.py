"""The tiger-like bench scene (../shared/bench-scenes/f_tigerlike.svg: 1,500 translucent
cubic paths, 620 of their strokes thinner than a pixel) matches resvg's rendering of it within
the conformance metric (tests/conformance.py: mad <= 1.0 and bad% <= 0.5), at its own
1024^2 size, 4x4 samples, blending in sRGB as resvg does. resvg renders the reference in the
test itself (resvg-py, from the test extra)."""
from __future__ import annotations

import io

import numpy as np
import pytest
from PIL import Image

from frontend.api import render_svg

from .conformance import MAX_BAD_PCT, MAX_MAD, compare
from .shared_data import BENCH_SCENES, require


def test_tigerlike_matches_resvg():
    resvg_py = pytest.importorskip("resvg_py")
    svg = require(BENCH_SCENES / "f_tigerlike.svg").read_text()
    ref = np.asarray(Image.open(io.BytesIO(bytes(resvg_py.svg_to_bytes(
        svg_string=svg, width=1024, height=1024)))).convert("RGBA"))
    ours = render_svg(svg.encode(), 1024, 1024, sample_rate=4, color_space="srgb")
    mad, bad = compare(ref, ours)
    assert mad <= MAX_MAD and bad <= MAX_BAD_PCT, (mad, bad)   # measured: 0.93, 0.03 %
