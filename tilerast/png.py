"""A streaming PNG writer: an (H, W, 4) uint8 RGBA frame to a PNG file, one band at a time.

Input: `write_png(file, image)`, a binary file object and the straight-alpha RGBA frame.
Output: a valid 8-bit RGBA PNG (IHDR, IDAT chunks, IEND) in the file.

Why: Pillow builds its filtered, compressed image in memory next to the frame; at 16384 x
16384 the frame alone is 1 GiB, and the copies would take the render past its memory budget.
Here every band of BAND_ROWS rows is filtered (PNG filter 1, "Sub": each byte minus the byte
one pixel to its left, which makes flat areas zeros), fed to one zlib stream and written as its
own IDAT chunk, so the extra memory is one band (BAND_ROWS * W * 4 bytes), not one frame.
"""
from __future__ import annotations

import struct
import zlib

import numpy as np

# 64 rows of a 16384-wide frame are 4 MiB per band: small next to the frame, large enough
# that zlib and the chunk headers see big buffers.
BAND_ROWS = 64
# zlib level 3, not zlib's and Pillow's default 6: on 4096^2 frames of the bench scenes it
# encodes 1.9-2.6x faster for files 7-14 % larger (measured with Pillow: d_image8x 1.49 s
# 4.2 MB -> 0.58 s 4.8 MB, f_tigerlike 1.41 s 8.3 MB -> 0.76 s 9.3 MB; level 1 saves another
# 0.1 s for 6 % more). The CLI writes every PNG at this level.
ZLIB_LEVEL = 3
_SIGNATURE = b"\x89PNG\r\n\x1a\n"
_FILTER_SUB = 1


def _chunk(f, kind: bytes, data: bytes) -> None:
    f.write(struct.pack(">I", len(data)))
    f.write(kind)
    f.write(data)
    f.write(struct.pack(">I", zlib.crc32(data, zlib.crc32(kind)) & 0xFFFFFFFF))


def filter_band(band: np.ndarray) -> bytes:
    """Rows of a (h, W, 4) uint8 band, each prefixed by its filter byte, Sub-filtered."""
    h, w = band.shape[:2]
    rows = np.empty((h, 1 + w * 4), np.uint8)
    rows[:, 0] = _FILTER_SUB
    flat = band.reshape(h, w * 4)
    rows[:, 1:5] = flat[:, :4]
    np.subtract(flat[:, 4:], flat[:, :-4], out=rows[:, 5:])   # uint8 arithmetic wraps, as PNG wants
    return rows.tobytes()


def write_png(f, image: np.ndarray) -> None:
    if image.ndim != 3 or image.shape[2] != 4 or image.dtype != np.uint8:
        raise ValueError(f"write_png wants (H, W, 4) uint8, not {image.shape} {image.dtype}")
    h, w = image.shape[:2]
    f.write(_SIGNATURE)
    _chunk(f, b"IHDR", struct.pack(">IIBBBBB", w, h, 8, 6, 0, 0, 0))  # 8-bit RGBA
    z = zlib.compressobj(ZLIB_LEVEL)
    for y in range(0, h, BAND_ROWS):
        data = z.compress(filter_band(image[y:y + BAND_ROWS]))
        if data:
            _chunk(f, b"IDAT", data)
    _chunk(f, b"IDAT", z.flush())
    _chunk(f, b"IEND", b"")
