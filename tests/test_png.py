"""The PNG writer (tilerast/png.py) against Pillow's reader: every byte comes back, and the
file is the same whatever the number of threads."""
from __future__ import annotations

import io
import zlib

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from PIL import Image

from tilerast import png


def _encoded(img: np.ndarray, threads: int) -> bytes:
    buf = io.BytesIO()
    png.write_png(buf, img, threads)
    return buf.getvalue()


def _decoded(data: bytes) -> np.ndarray:
    return np.asarray(Image.open(io.BytesIO(data)).convert("RGBA"))


def _rows_a_band(w: int) -> int:
    return max(1, png.BAND_BYTES // (w * 4))


@pytest.mark.parametrize("h, w", [(1, 1), (3, 5), (_rows_a_band(1000) + 7, 1000),
                                  (3 * _rows_a_band(700), 700), (40, png.BAND_BYTES // 4 + 3)])
def test_round_trip_through_pillow(h, w):
    rng = np.random.default_rng(h * 100 + w)
    img = rng.integers(0, 256, (h, w, 4), dtype=np.uint8)
    img[: h // 2] = img[0, 0]    # flat rows too, where the Sub filter gives zeros
    one = _encoded(img, 1)
    assert np.array_equal(_decoded(one), img)
    assert _encoded(img, 3) == one   # bands compressed in threads, joined in order


def test_many_bands_make_one_valid_zlib_stream():
    # zlib itself checks the header, the joins and the Adler-32 trailer (Pillow's reader is
    # more lenient about the trailer)
    img = np.random.default_rng(5).integers(0, 4, (9 * _rows_a_band(512), 512, 4), np.uint8)
    data = _encoded(img, 2)
    idat, pos = b"", 8
    while pos < len(data):
        n = int.from_bytes(data[pos:pos + 4], "big")
        if data[pos + 4:pos + 8] == b"IDAT":
            idat += data[pos + 8:pos + 8 + n]
        pos += 12 + n
    d = zlib.decompressobj()
    raw = d.decompress(idat)
    assert d.eof and d.unused_data == b""
    assert raw == png.filter_band(img).tobytes()


@settings(max_examples=200, deadline=None)
@given(st.binary(max_size=300), st.binary(max_size=300), st.integers(0, 3))
def test_adler32_combine_is_the_adler32_of_the_joined_buffers(a, b, repeat):
    b = b * (1 + repeat * 300)   # lengths past 65521, the modulus
    combined = png.adler32_combine(zlib.adler32(a), zlib.adler32(b), len(b))
    assert combined == zlib.adler32(a + b)


def test_sub_filter_bytes():
    band = np.array([[[10, 20, 30, 40], [5, 25, 30, 255]]], np.uint8)
    assert png.filter_band(band).tobytes() == bytes([1, 10, 20, 30, 40, 251, 5, 0, 215])


@pytest.mark.parametrize("shape, dtype", [((2, 2, 3), np.uint8), ((2, 2, 4), np.float32),
                                          ((0, 5, 4), np.uint8)])
def test_rejects_other_layouts(shape, dtype):
    with pytest.raises(ValueError):
        png.write_png(io.BytesIO(), np.zeros(shape, dtype))
