"""A tiled, compressed BigTIFF written band by band, for frames too big to hold at once.

Input: the frame's size and its bands of rows in order, top to bottom (each a whole number of
TIFF_TILE rows but the last), as `compress_band` turns them into compressed tiles. Output: a
BigTIFF file of 8-bit straight-alpha RGBA (photometric RGB with an unassociated alpha sample),
tiled TIFF_TILE x TIFF_TILE, each tile deflate-compressed (TIFF compression 8, zlib streams).

Why this split: compressing is most of the writer's work and needs only one band, so it runs
where the band was rendered (a worker, or a thread); the writer (tifffile) only lays the
compressed tiles out in order and writes the directory, holding one band's bytes at a time.
The file is written beside its destination and renamed into place when whole, so a failed
or interrupted render leaves no truncated file.
"""
from __future__ import annotations

from pathlib import Path
from typing import Iterable

import numpy as np
from zlib_ng import zlib_ng as zlib

from .atomic import atomic_file

# 256 x 256 x 4 bytes = 256 KiB a tile: big enough for zlib's window to pay, small enough for
# a viewer to read a region without decoding much beside it (GDAL and libvips default to 256).
TIFF_TILE = 256
# zlib-ng level 2, as for PNG output (tilerast.png.ZLIB_LEVEL): on 256^2 tiles of four bench
# scenes' 4096^2 frames 2.3x faster than zlib's level 3, the level used before, for files
# 0-16 % larger (h_text's the most)
ZLIB_LEVEL = 2


def compress_band(band: np.ndarray, tile: int = TIFF_TILE, level: int = ZLIB_LEVEL) -> list:
    """The band's tiles, left to right in each row of tiles, top to bottom, as zlib streams;
    a tile that runs past the band's right side or bottom is zero-padded (as TIFF wants)."""
    h, w = band.shape[:2]
    rows, cols = -(-h // tile), -(-w // tile)
    padded = band
    if rows * tile != h or cols * tile != w:
        padded = np.zeros((rows * tile, cols * tile, 4), np.uint8)
        padded[:h, :w] = band
    out = []
    for r in range(rows):
        for c in range(cols):
            part = padded[r * tile:(r + 1) * tile, c * tile:(c + 1) * tile]
            out.append(zlib.compress(np.ascontiguousarray(part).tobytes(), level))
    return out


def write_tiff(path: Path, width: int, height: int, bands: Iterable[list],
               tile: int = TIFF_TILE) -> None:
    """Write the compressed bands (compress_band's lists, in order) as a BigTIFF at `path`."""
    import tifffile
    path = Path(path)
    with atomic_file(path) as tmp:
        tiles = (t for band in bands for t in band)
        tifffile.imwrite(tmp, data=tiles, shape=(height, width, 4), dtype=np.uint8,
                         tile=(tile, tile), compression="zlib", photometric="rgb",
                         extrasamples=["unassalpha"], bigtiff=True)
