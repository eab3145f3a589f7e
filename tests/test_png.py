"""The streaming PNG writer (tilerast/png.py) against Pillow's reader: every byte comes back."""
from __future__ import annotations

import io

import numpy as np
import pytest
from PIL import Image

from tilerast import png


@pytest.mark.parametrize("h, w", [(1, 1), (3, 5), (png.BAND_ROWS + 7, 33), (2 * png.BAND_ROWS, 2)])
def test_round_trip_through_pillow(h, w):
    rng = np.random.default_rng(h * 100 + w)
    img = rng.integers(0, 256, (h, w, 4), dtype=np.uint8)
    img[: h // 2] = img[0, 0]    # flat rows too, where the Sub filter gives zeros
    buf = io.BytesIO()
    png.write_png(buf, img)
    back = np.asarray(Image.open(io.BytesIO(buf.getvalue())).convert("RGBA"))
    assert back.shape == img.shape
    assert np.array_equal(back, img)


def test_sub_filter_bytes():
    band = np.array([[[10, 20, 30, 40], [5, 25, 30, 255]]], np.uint8)
    assert png.filter_band(band) == bytes([1, 10, 20, 30, 40, 251, 5, 0, 215])


def test_rejects_other_layouts():
    with pytest.raises(ValueError):
        png.write_png(io.BytesIO(), np.zeros((2, 2, 3), np.uint8))
