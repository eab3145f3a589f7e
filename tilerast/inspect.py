"""Inspect one pixel: the N*N samples the renderer stored for it, before the box resolve.

Input: a `CommandList`, a `Viewport`, `RenderSettings` and a screen pixel (x, y).
Output: a `PixelSamples` with the pixel's samples as (N, N, 4) premultiplied float32 in the
blend space (row sy, column sx is the sample at (x + (sx + 0.5)/N, y + (sy + 0.5)/N)), each
sample encoded on its own to straight RGBA8, and the resolved pixel as the frame shows it.

The frame is set up and binned as for a render, then only the tile holding the pixel is
rasterized, in-process, with the same kernel the pool runs (`tile.raster_tiles`). Its
`TileState` then holds what the tile resolved from: a layer-0 constant (`mode == 0`), a
pixel's own sample block (`split >= 0`: `samp[0, c, b*nn:(b+1)*nn]`), or one colour for all
its samples (`col[0, c, p]`). So the samples shown are exactly those the frame averaged.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .bin import tile_grid
from .blend import new_tile_state
from .commands import CommandList
from .raster_tri import new_stencil
from .render import RenderSettings, prepare
from .resolve import encode_pixel
from .tile import raster_tiles
from .viewport import Viewport


@dataclass(frozen=True)
class PixelSamples:
    x: int
    y: int
    samples: np.ndarray   # (N, N, 4) float32, premultiplied, blend space
    encoded: np.ndarray   # (N, N, 4) uint8, each sample as a straight sRGB pixel
    pixel: np.ndarray     # (4,) uint8, the resolved pixel
    color_space: str

    @property
    def sample_rate(self) -> int:
        return self.samples.shape[0]


def _encode(rgba: np.ndarray, lut: np.ndarray) -> np.ndarray:
    out = np.zeros((1, 1, 4), np.uint8)
    encode_pixel(float(rgba[0]), float(rgba[1]), float(rgba[2]), float(rgba[3]), lut, out, 0, 0)
    return out[0, 0]


def inspect_pixel(cl: CommandList, viewport: Viewport, settings: RenderSettings,
                  x: int, y: int) -> PixelSamples:
    """The samples of screen pixel (x, y) of `cl` rendered through `viewport`."""
    if not (0 <= x < viewport.width and 0 <= y < viewport.height):
        raise ValueError(f"pixel ({x}, {y}) is outside the {viewport.width}x{viewport.height} "
                         f"frame")
    job = prepare(cl, viewport, settings, {})
    n, t = job.sample_rate, job.tile_size
    tiles_x, tiles_y = tile_grid(job.width, job.height, t)
    tile = (y // t) * tiles_x + x // t
    st = new_stencil(t, n)
    ts = new_tile_state(job.layers, t, n)
    frame = np.zeros((job.height, job.width, 4), np.uint8)
    counts = np.zeros((tiles_x * tiles_y, 5), np.int64)
    raster_tiles(np.array([tile], np.int32), job.scene, job.bins, st, ts, n, t, job.width,
                 job.height, job.background, job.lut, frame, counts, 0)
    nn = n * n
    p = (y % t) * t + x % t   # the tile's planes have a row pitch of tile_size
    if ts.mode[0] == 0:
        flat = np.repeat(ts.const[0][:, None], nn, axis=1)
    elif ts.split[0, p] >= 0:
        b = int(ts.split[0, p])
        flat = ts.samp[0, :, b * nn:(b + 1) * nn]
    else:
        flat = np.repeat(ts.col[0, :, p][:, None], nn, axis=1)
    samples = np.ascontiguousarray(flat.T.reshape(n, n, 4), dtype=np.float32)
    encoded = np.array([[_encode(samples[sy, sx], job.lut) for sx in range(n)]
                        for sy in range(n)], np.uint8)
    return PixelSamples(x, y, samples, encoded, frame[y, x].copy(), settings.color_space)
