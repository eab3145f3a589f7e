"""The PNG decoder (frontend/svg/png_decode.py, png_unfilter.py): the unfiltering kernel against
a per-byte twin for every filter type and any split of the stream into pieces; whole files
against Pillow's pixels; and every file it does not take, or that is broken, left to Pillow
with Pillow's pixels or message."""
from __future__ import annotations

import base64
import io
import struct
import threading
import zlib

import numpy as np
import pytest
from PIL import Image

from frontend.svg import image_source, png_decode
from frontend.svg.png_unfilter import UnfilterState


def predictor(f: int, a: int, b: int, c: int) -> int:
    """What filter type f predicts a byte from: a (left), b (above), c (above left)."""
    p = a + b - c
    pa, pb, pc = abs(p - a), abs(p - b), abs(p - c)
    return [0, a, b, (a + b) // 2, a if pa <= pb and pa <= pc else b if pb <= pc else c][f]


def naive_unfilter(stream: bytes, w: int, h: int, bpp: int) -> np.ndarray:
    """PNG's reconstruction (ISO 15948, 9.2), one byte at a time, as (h, w, 4) RGBA."""
    n = w * bpp
    rows = []
    prev = [0] * n
    for j in range(h):
        f, raw = stream[j * (n + 1)], stream[j * (n + 1) + 1:(j + 1) * (n + 1)]
        cur = [0] * n
        for k in range(n):
            a = cur[k - bpp] if k >= bpp else 0
            b = prev[k]
            c = prev[k - bpp] if k >= bpp else 0
            pred = predictor(f, a, b, c)
            cur[k] = (raw[k] + pred) % 256
        rows.append(cur)
        prev = cur
    px = np.array(rows, np.uint8).reshape(h, w, bpp)
    if bpp == 3:
        px = np.concatenate([px, np.full((h, w, 1), 255, np.uint8)], axis=2)
    return px


def filtered_stream(px: np.ndarray, filters: list[int]) -> bytes:
    """The rows of px (h, w, bpp) each filtered with filters[j % len(filters)], per byte."""
    h, w, bpp = px.shape
    n = w * bpp
    out = bytearray()
    prev = [0] * n
    for j in range(h):
        f = filters[j % len(filters)]
        cur = [int(v) for v in px[j].reshape(-1)]
        out.append(f)
        for k in range(n):
            a = cur[k - bpp] if k >= bpp else 0
            b = prev[k]
            c = prev[k - bpp] if k >= bpp else 0
            pred = predictor(f, a, b, c)
            out.append((cur[k] - pred) % 256)
        prev = cur
    return bytes(out)


def chunk(ctype: bytes, data: bytes) -> bytes:
    return struct.pack(">I", len(data)) + ctype + data + struct.pack(">I", zlib.crc32(ctype + data))


def make_png(w: int, h: int, ctype: int, stream: bytes, depth: int = 8, interlace: int = 0,
             extra: bytes = b"", idat_size: int = 1 << 30) -> bytes:
    z = zlib.compress(stream)
    idats = b"".join(chunk(b"IDAT", z[i:i + idat_size]) for i in range(0, len(z), idat_size))
    return (png_decode.SIGNATURE + chunk(b"IHDR", struct.pack(">IIBBBBB", w, h, depth, ctype,
                                                              0, 0, interlace))
            + extra + idats + chunk(b"IEND", b""))


def pillow_rgba(data: bytes) -> np.ndarray:
    with Image.open(io.BytesIO(data)) as im:
        return np.array(im.convert("RGBA"))


@pytest.mark.parametrize("bpp", [3, 4])
@pytest.mark.parametrize("w,h", [(1, 1), (1, 6), (5, 1), (7, 9), (16, 4)])
def test_unfilter_matches_its_twin_for_every_filter_and_split(bpp, w, h):
    rng = np.random.default_rng(w * 10 + h + bpp)
    # smooth rows and noisy rows: Paeth's three branches and the wrap-around of each sum
    px = np.clip(rng.normal(128, 90, (h, w, bpp)), 0, 255).astype(np.uint8)
    for filters in ([0], [1], [2], [3], [4], [4, 3, 2, 1, 0], [2, 4, 1, 3]):
        stream = filtered_stream(px, filters)
        expect = naive_unfilter(stream, w, h, bpp)
        for piece in (len(stream), 1, 2, 3, 5, w * bpp, w * bpp + 1, 17):
            st = UnfilterState(w, h, bpp)
            for i in range(0, len(stream), piece):
                assert st.feed(stream[i:i + piece])
            assert st.rows_done == h and np.array_equal(st.out, expect), (filters, piece)
            if bpp == 3:
                assert np.array_equal(st.out[..., :3], px)
            else:
                assert np.array_equal(st.out, px)


def test_unfilter_refuses_an_unknown_filter_type():
    st = UnfilterState(2, 2, 3)
    assert not st.feed(bytes([1, 0, 0, 0, 0, 0, 0, 5, 0, 0, 0, 0, 0, 0]))


@pytest.mark.parametrize("mode", ["RGB", "RGBA"])
@pytest.mark.parametrize("size", [(1, 1), (37, 23), (300, 200)])
def test_pillows_own_pngs_decode_to_pillows_pixels(mode, size):
    rng = np.random.default_rng(size[0])
    arr = rng.integers(0, 256, (size[1], size[0], 4), np.uint8)
    arr[size[1] // 2:] = arr[size[1] // 2:, :1]   # smooth rows, where Pillow picks filters
    for kw in ({}, {"optimize": True}, {"compress_level": 1}):
        buf = io.BytesIO()
        Image.fromarray(arr, "RGBA").convert(mode).save(buf, format="PNG", **kw)
        raw = buf.getvalue()
        header = png_decode.read_header(raw)
        assert header is not None and header.bpp == len(mode)
        px = png_decode.decode_pixels(raw, header)
        assert np.array_equal(px, pillow_rgba(raw)) and not px.flags.writeable


def test_many_idat_chunks_and_ancillary_chunks_before_them():
    rng = np.random.default_rng(3)
    px = rng.integers(0, 256, (40, 30, 3), np.uint8)
    raw = make_png(30, 40, 2, filtered_stream(px, [4, 1, 2]), idat_size=7,
                   extra=chunk(b"gAMA", struct.pack(">I", 45455)) + chunk(b"tEXt", b"k\0v"))
    header = png_decode.read_header(raw)
    assert header is not None and len(header.idat) > 100
    got = png_decode.decode_pixels(raw, header)
    assert np.array_equal(got, pillow_rgba(raw)) and np.array_equal(got[..., :3], px)


def test_no_decode_thread_outlives_the_call():
    before = threading.active_count()
    raw = make_png(64, 64, 6, filtered_stream(np.zeros((64, 64, 4), np.uint8), [0]))
    for data in (raw, raw[:len(raw) // 2]):
        image_source.decode_image(data)
        assert threading.active_count() == before


def _left_to_pillow() -> dict:
    rng = np.random.default_rng(5)
    rgb = rng.integers(0, 256, (6, 5, 3), np.uint8)
    stream = filtered_stream(rgb, [1])
    plain = make_png(5, 6, 2, stream)
    im = Image.fromarray(rgb, "RGB")
    saved = {}
    saved["interlaced"] = make_png(5, 6, 2, stream, interlace=1)   # Pillow writes none
    for name, mode in {"paletted": "P", "gray": "L", "gray-alpha": "LA", "16-bit": "I;16"}.items():
        buf = io.BytesIO()
        im.convert(mode).save(buf, format="PNG")
        saved[name] = buf.getvalue()
    saved["tRNS"] = make_png(5, 6, 2, stream, extra=chunk(b"tRNS", bytes(rgb[0, 0].repeat(2))))
    text = chunk(b"tEXt", b"k\0v")
    # after the signature (8 bytes) and IHDR (25): a text chunk whose CRC is one bit off
    saved["bad CRC before the pixels"] = plain[:33] + text[:-1] + bytes([text[-1] ^ 1]) \
        + plain[33:]
    saved["truncated"] = plain[:len(plain) - 20]
    z = bytearray(plain)
    z[50] ^= 0xFF   # inside the zlib stream
    saved["corrupt stream"] = bytes(z)
    saved["short stream"] = make_png(5, 6, 2, stream[:-3])
    saved["long stream"] = make_png(5, 6, 2, stream + stream[:16], idat_size=9)
    saved["unknown filter type"] = make_png(5, 6, 2, b"\x07" + stream[1:])
    return saved


@pytest.mark.parametrize("name", list(_left_to_pillow()))
def test_what_this_decoder_does_not_take_gives_pillows_pixels_or_message(name, monkeypatch):
    raw = _left_to_pillow()[name]
    header = png_decode.read_header(raw)
    assert header is None or png_decode.decode_pixels(raw, header) is None
    href = "data:image/png;base64," + base64.b64encode(raw).decode()
    px, msg = image_source.load_image(href, None)
    monkeypatch.setattr(png_decode, "read_header", lambda data: None)   # Pillow alone
    expect = image_source.load_image(href, None)
    if expect[0] is None:
        assert px is None and msg == expect[1] and msg.startswith("image:")
    else:
        assert msg is None and np.array_equal(px, expect[0])
