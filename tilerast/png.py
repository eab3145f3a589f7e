"""A PNG writer that filters and compresses bands of rows in parallel threads.

Input: `write_png(file, image, threads)`, a binary file object, the straight-alpha (H, W, 4)
uint8 RGBA frame and how many threads may compress; or `write_png_atomic(image, path,
threads)`, which writes beside `path` and renames into place. Output: a valid 8-bit RGBA PNG (IHDR, IDAT
chunks, IEND) in the file; its bytes do not depend on `threads`.

How: every band of rows (about BAND_BYTES of pixels) is filtered (PNG filter 1, "Sub": each
byte minus the byte one pixel to its left, which makes flat areas zeros) and compressed on its
own as raw deflate, ended by a sync flush (the last band by the final block), so the bands
joined in order are one deflate stream, as pigz builds one. The zlib header goes before the
first band and the stream's Adler-32, combined from the bands' own, after the last. The
deflate is zlib-ng's (the `zlib-ng` package: zlib's format and API, SIMD match finding),
which compresses outside Python's lock, so threads scale; a band starts with an empty window, which
costs well under 1 % of size at a MiB a band. Since a band's compressed bytes depend on its
rows alone, a band whose rows repeat an earlier band's (the flat background of a mostly empty
canvas; a_rect, one flat colour, is 64 such bands at 4096^2) reuses that band's bytes instead
of compressing them again: the same file, for the cost of a comparison. A frame of one band
(an icon) is built in memory by one compress call (small_png: the same bytes) and
written in one write.

Why not Pillow: its encoder tries filters per row, which is slower for files of about the
same size (bench/RESULTS.md), and it builds the compressed image in memory beside the frame,
where this writer holds only the bands in flight (2 a thread): a 16384^2 frame is 1 GiB
alone.
"""
from __future__ import annotations

import io
import struct
from collections import deque
from pathlib import Path

import numpy as np
from zlib_ng import zlib_ng as zlib

from .atomic import atomic_file, write_atomic

# A MiB of pixels a band: big buffers for zlib, few bands lost to an empty window, little
# memory in flight (a 16384-wide frame gives 16-row bands).
BAND_BYTES = 1 << 20
# zlib-ng level 2: on seven bench scenes' 4096^2 frames (b..h) the whole writer takes 2.0-2.9x
# less CPU than with zlib's level 3, the level used before, for files 6 % smaller in all
# (smaller on six, 4 % larger on d_image8x's photograph); level 1 is 30 % faster again but 37 % larger, and the
# run-length strategy fast but twice the size on text (bench/RESULTS.md, "PNG encode with
# zlib-ng"). The CLI writes every PNG at it.
ZLIB_LEVEL = 2
_SIGNATURE = b"\x89PNG\r\n\x1a\n"
_FILTER_SUB = 1
_ZLIB_HEADER = b"\x78\x5e"   # deflate, 32 KiB window, "fast" level class (2-5); a multiple of 31
_ADLER_BASE = 65521


def _chunk(f, kind: bytes, data: bytes) -> None:
    f.write(struct.pack(">I", len(data)))
    f.write(kind)
    f.write(data)
    f.write(struct.pack(">I", zlib.crc32(data, zlib.crc32(kind)) & 0xFFFFFFFF))


def _start(f, w: int, h: int) -> None:
    """The signature and the header of an 8-bit RGBA image, w x h."""
    f.write(_SIGNATURE)
    _chunk(f, b"IHDR", struct.pack(">IIBBBBB", w, h, 8, 6, 0, 0, 0))


def _band_rows(w: int) -> int:
    """Rows a band of a w-wide frame holds: BAND_BYTES of pixels, at least one row."""
    return max(1, BAND_BYTES // (w * 4))


def filter_band(band: np.ndarray) -> np.ndarray:
    """Rows of a (h, W, 4) uint8 band, each prefixed by its filter byte, Sub-filtered."""
    h, w = band.shape[:2]
    rows = np.empty((h, 1 + w * 4), np.uint8)
    rows[:, 0] = _FILTER_SUB
    flat = band.reshape(h, w * 4)
    rows[:, 1:5] = flat[:, :4]
    np.subtract(flat[:, 4:], flat[:, :-4], out=rows[:, 5:])   # uint8 arithmetic wraps, as PNG wants
    return rows


def adler32_combine(a: int, b: int, b_length: int) -> int:
    """The Adler-32 of two buffers joined, from each one's and the second one's length
    (zlib's adler32_combine): the first buffer's byte sum enters each of the second's
    running sums once more, so the second sum gains it times the second's length."""
    rem = b_length % _ADLER_BASE
    s1 = ((a & 0xFFFF) + (b & 0xFFFF) + _ADLER_BASE - 1) % _ADLER_BASE
    s2 = (rem * (a & 0xFFFF) + (a >> 16) + (b >> 16) + _ADLER_BASE - rem) % _ADLER_BASE
    return (s2 << 16) | s1


def _band(image: np.ndarray, y0: int, y1: int) -> tuple[bytes, int, int]:
    rows = filter_band(image[y0:y1])
    z = zlib.compressobj(ZLIB_LEVEL, zlib.DEFLATED, -15)   # raw deflate: no header, no check
    last = y1 == image.shape[0]
    data = z.compress(rows) + z.flush(zlib.Z_FINISH if last else zlib.Z_SYNC_FLUSH)
    return data, zlib.adler32(rows), rows.size


def _repeats(image: np.ndarray, bands: list) -> list:
    """For each band, the index of an earlier band with the same rows, else None (the last
    band never: it ends the stream, compressed with Z_FINISH). Bands are matched by their
    height and first row, then compared whole: a drawing's bands differ in their first row,
    so they cost a hash of one row each."""
    first: dict = {}
    out: list = []
    for i, (_, y0, y1) in enumerate(bands):
        match = None
        if i < len(bands) - 1:
            key = (y1 - y0, image[y0].tobytes())
            j = first.setdefault(key, i)
            if j != i and np.array_equal(image[y0:y1], image[bands[j][1]:bands[j][2]]):
                match = j
        out.append(match)
    return out


def _in_order(fn, args: list, threads: int):
    """fn(*a) for every a, in order, at most 2 per thread computed ahead of the one yielded."""
    if threads <= 1 or len(args) <= 1:
        yield from (fn(*a) for a in args)
        return
    from concurrent.futures import ThreadPoolExecutor   # not on a small frame's start-up path
    with ThreadPoolExecutor(threads) as ex:
        ahead: deque = deque()
        for a in args:
            ahead.append(ex.submit(fn, *a))
            if len(ahead) >= 2 * threads:
                yield ahead.popleft().result()
        while ahead:
            yield ahead.popleft().result()


def write_png(f, image: np.ndarray, threads: int = 1) -> None:
    if image.ndim != 3 or image.shape[2] != 4 or image.dtype != np.uint8:
        raise ValueError(f"write_png wants (H, W, 4) uint8, not {image.shape} {image.dtype}")
    h, w = image.shape[:2]
    if h == 0 or w == 0:
        raise ValueError(f"write_png wants at least one pixel, not {w} x {h}")
    _start(f, w, h)
    rows = _band_rows(w)
    bands = [(image, y, min(y + rows, h)) for y in range(0, h, rows)]
    repeats = _repeats(image, bands)
    fresh = _in_order(_band, [b for b, r in zip(bands, repeats) if r is None], threads)
    kept: dict = {j: None for j in repeats if j is not None}   # the bands repeated later
    adler, prefix = 1, _ZLIB_HEADER
    for i, r in enumerate(repeats):
        band = next(fresh) if r is None else kept[r]
        if i in kept:
            kept[i] = band
        data, band_adler, length = band
        adler = adler32_combine(adler, band_adler, length)
        suffix = struct.pack(">I", adler) if i == len(bands) - 1 else b""
        _chunk(f, b"IDAT", prefix + data + suffix)
        prefix = b""
    _chunk(f, b"IEND", b"")


def small_png(image: np.ndarray) -> bytes:
    """The PNG write_png writes for a frame of one band, built in memory: its rows
    compressed by one compress call, which gives the same bytes as the band path (the
    same header for level 2, one raw deflate stream ended by Z_FINISH, its Adler-32), for a
    fraction of the calls (a 64 px icon's whole PNG takes about 50 us)."""
    h, w = image.shape[:2]
    buf = io.BytesIO()
    _start(buf, w, h)
    _chunk(buf, b"IDAT", zlib.compress(filter_band(image), ZLIB_LEVEL))
    _chunk(buf, b"IEND", b"")
    return buf.getvalue()


def is_small(image: np.ndarray) -> bool:
    """A valid frame that write_png writes as one band."""
    return (image.ndim == 3 and image.shape[2] == 4 and image.dtype == np.uint8
            and image.shape[0] * image.shape[1] > 0
            and image.shape[0] <= _band_rows(image.shape[1]))


def write_png_atomic(image, path: Path, threads: int = 1) -> None:
    """The frame to `path` as a PNG, written beside it and renamed over it when whole, so a
    failed or interrupted write leaves no half file; `threads` compress bands in parallel."""
    if is_small(image):   # one band: the file in memory, one write
        write_atomic(path, small_png(image))
        return
    with atomic_file(path) as tmp, open(tmp, "wb") as f:
        write_png(f, image, threads)
