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


def _every_band_compressed(img: np.ndarray) -> bytes:
    """The file as the writer made it before it reused repeated bands: each band compressed."""
    h, w = img.shape[:2]
    rows = _rows_a_band(w)
    buf = io.BytesIO()
    buf.write(png._SIGNATURE)
    png._chunk(buf, b"IHDR", png.struct.pack(">IIBBBBB", w, h, 8, 6, 0, 0, 0))
    adler, prefix, starts = 1, png._ZLIB_HEADER, range(0, h, rows)
    for y in starts:
        data, band_adler, n = png._band(img, y, min(y + rows, h))
        adler = png.adler32_combine(adler, band_adler, n)
        suffix = png.struct.pack(">I", adler) if y == starts[-1] else b""
        png._chunk(buf, b"IDAT", prefix + data + suffix)
        prefix = b""
    png._chunk(buf, b"IEND", b"")
    return buf.getvalue()


@pytest.mark.parametrize("threads", [1, 2])
def test_repeated_bands_reuse_their_bytes_and_give_the_same_file(threads):
    """Flat bands, a band that repeats a far earlier one, one that differs only past its first
    row, and a last band equal to the others: the same file as every band compressed."""
    w, rows = 300, _rows_a_band(300)
    img = np.zeros((7 * rows + 5, w, 4), np.uint8)
    img[:] = (51, 102, 204, 255)
    rng = np.random.default_rng(3)
    img[rows:2 * rows] = rng.integers(0, 256, (rows, w, 4), np.uint8)
    img[4 * rows:5 * rows] = img[rows:2 * rows]          # repeats band 1
    img[5 * rows + 3, 7] = (0, 0, 0, 0)                   # band 5: first row as band 0's
    bands = [(img, y, min(y + rows, len(img))) for y in range(0, len(img), rows)]
    assert png._repeats(img, bands) == [None, None, 0, 0, 1, None, 0, None]
    data = _encoded(img, threads)
    assert data == _every_band_compressed(img)
    assert np.array_equal(_decoded(data), img)
    flat = np.full((3 * rows, w, 4), 9, np.uint8)   # a_rect: one colour
    assert _encoded(flat, threads) == _every_band_compressed(flat)


@pytest.mark.parametrize("h, w", [(1, 1), (64, 64), (37, 91), (_rows_a_band(300), 300),
                                  (_rows_a_band(300) + 1, 300)])
def test_small_frame_in_one_call_is_the_band_writers_file(h, w, tmp_path):
    rng = np.random.default_rng(h * 7 + w)
    img = rng.integers(0, 256, (h, w, 4), dtype=np.uint8)
    img[h // 3:] = img[0, 0]   # flat rows as well as noisy ones
    assert png.is_small(img) == (h <= _rows_a_band(w))
    if png.is_small(img):
        assert png.small_png(img) == _encoded(img, 1)
    png.write_png_atomic(img, tmp_path / "a.png", 2)
    assert (tmp_path / "a.png").read_bytes() == _encoded(img, 1)
    assert [p.name for p in tmp_path.iterdir()] == ["a.png"]   # no temporary left


def test_atomic_write_leaves_the_old_file_when_it_fails(tmp_path, monkeypatch):
    from tilerast import atomic
    dst = tmp_path / "a.png"
    dst.write_bytes(b"old")

    def full_disk(fd, data):
        raise OSError(28, "No space left on device")
    monkeypatch.setattr(atomic.os, "write", full_disk)
    with pytest.raises(OSError):
        png.write_png_atomic(np.zeros((4, 4, 4), np.uint8), dst)
    assert dst.read_bytes() == b"old" and [p.name for p in tmp_path.iterdir()] == ["a.png"]
