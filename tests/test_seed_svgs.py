"""Every seed SVG of the original assignment renders, at 1x1 and at 4x4 samples."""
from __future__ import annotations

import numpy as np
import pytest

from frontend.api import render_file
from tilerast.render import RenderSettings

from .shared_data import SEED_SVG, require, seed_files

FILES = seed_files()

# basic/test1 places its points (0..1) above its viewBox (y from 94): a browser shows nothing
BLANK_IN_A_BROWSER = {"cmu462/basic/test1.svg", "stanford-cs248/basic/test1.svg"}


@pytest.mark.parametrize("n", [1, 4])
@pytest.mark.parametrize("path", FILES or [None], ids=lambda p: p and str(p.relative_to(SEED_SVG)))
def test_seed_svg_renders(path, n):
    require(SEED_SVG)
    # the point-cloud files declare a 1x1 px canvas; give everything at least ~200 px
    r = render_file(path, settings=RenderSettings(sample_rate=n, workers=1))
    h, w = r.image.shape[:2]
    if max(w, h) < 200:
        r = render_file(path, width=400, settings=RenderSettings(sample_rate=n, workers=1))
    assert r.image.dtype == np.uint8 and r.image.shape[2] == 4
    drew = bool(r.image[..., 3].any())
    assert drew == (path.relative_to(SEED_SVG).as_posix() not in BLANK_IN_A_BROWSER)


def test_all_89_seed_files_are_found():
    require(SEED_SVG)
    assert len(FILES) == 89
