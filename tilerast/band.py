"""Bands: rows of one frame rendered alone, byte for byte the rows a whole-frame render gives.

Input: a `CommandList`, the whole frame's `Viewport` and `RenderSettings`, and a band of rows
[row0, row1) with row0 a multiple of the tile size. Output: the band's (row1 - row0, W, 4)
uint8 straight-alpha RGBA rows.

How a band stays exact: setup runs once for the whole frame (`FrameSetup`), so every vertex
is snapped in the frame's global fixed point, clipped to the frame's guard box and screen,
and every paint's screen -> texel affine is the frame's. A band then only narrows the pixel
boxes of triangles, hairlines and draws (layers included) to its rows and drops what they
leave empty; the binner, given the whole frame's size, numbers the tiles as the frame does
(the same ids, the same origins) and finds entries only in the band's tile rows; the tile
kernel writes the band's tiles into a buffer of the band's rows (tile.raster_tiles). Every
tile of the band thus sees the same entries, in the same order, with the same coordinates
as in the whole frame. The memory a band needs is its rows, its bins and the frame's
geometry: never the frame.
"""
from __future__ import annotations

import math

import numpy as np

from . import color
from .bin import bin_commands, tile_grid
from .blend import new_tile_state
from .commands import CommandList
from .raster_tri import new_stencil
from .frame import RenderSettings
from .setup import SetupScene, layer_depth, max_canvas_check, setup_commands
from .tile import raster_tiles
from .viewport import Viewport


def band_rows(height: int, tile_size: int, rows: int) -> list[tuple[int, int]]:
    """The frame's rows cut into bands of `rows` rows, rounded up to whole tile rows (the
    last band ends with the frame)."""
    step = max(1, math.ceil(rows / tile_size)) * tile_size
    return [(y, min(y + step, height)) for y in range(0, height, step)]


def _narrow(box: np.ndarray, row0: int, row1: int) -> np.ndarray:
    out = box.copy()
    out[:, 1] = np.maximum(out[:, 1], row0)
    out[:, 3] = np.minimum(out[:, 3], row1)
    return out


def _filled(box: np.ndarray) -> np.ndarray:
    return (box[:, 0] < box[:, 2]) & (box[:, 1] < box[:, 3])


def restrict_rows(sc: SetupScene, row0: int, row1: int) -> SetupScene:
    """`sc` as the frame's rows [row0, row1) see it: every pixel box narrowed to those rows,
    the triangles and hairlines whose box is then empty dropped, draws and layers with an
    empty box zeroed (as setup zeroes them). PATH edges stay: the path binner bins a draw's
    edges only within its box's tile rows."""
    tb = _narrow(sc.tri_bbox, row0, row1)
    tk = _filled(tb)
    sb = _narrow(sc.seg_bbox, row0, row1)
    sk = _filled(sb)
    db = _narrow(sc.draw_bbox, row0, row1)
    db[~_filled(db)] = 0
    return sc._replace(tri_xy=np.ascontiguousarray(sc.tri_xy[tk]), tri_sign=sc.tri_sign[tk],
                       tri_draw=sc.tri_draw[tk], tri_bbox=np.ascontiguousarray(tb[tk]),
                       seg_fx=np.ascontiguousarray(sc.seg_fx[sk]), seg_draw=sc.seg_draw[sk],
                       seg_bbox=np.ascontiguousarray(sb[sk]), draw_bbox=db)


class FrameSetup:
    """A frame set up once, to render any of its bands (a worker keeps one for all the bands
    it is given)."""

    def __init__(self, cl: CommandList, viewport: Viewport, settings: RenderSettings) -> None:
        s = settings.validated()
        w, h = viewport.width, viewport.height
        # not empty, no side beyond the fixed-point range; the pixels are the bands' to check
        max_canvas_check(w, h, w * h)
        self.settings = s
        self.width, self.height = w, h
        world_to_canvas, origin = viewport.snap_frame()
        self.scene, stats = setup_commands(cl, world_to_canvas, w, h, s.color_space, 1,
                                           origin=origin)
        self.warnings = []
        if stats.dropped_nonfinite:
            self.warnings.append(f"{stats.dropped_nonfinite} triangles or lines with non-finite "
                                 "coordinates (NaN or infinity) were skipped")
        self.layers = layer_depth(self.scene.draw_op) + 1
        self.background = color.to_blend_space(np.array([s.background]), s.color_space)[0]
        self.lut = color.encode_lut(s.color_space)

    def render_rows(self, row0: int, row1: int) -> np.ndarray:
        """The frame's rows [row0, row1) (row0 a multiple of the tile size)."""
        s, w, t = self.settings, self.width, self.settings.tile_size
        if row0 % t or (row1 % t and row1 != self.height) or not 0 <= row0 < row1 <= self.height:
            raise ValueError(f"band rows {row0}..{row1} are not whole tile rows of the frame")
        max_canvas_check(w, row1 - row0, s.max_pixels)
        sc = restrict_rows(self.scene, row0, row1)
        bins = bin_commands(sc, w, self.height, t, s.sample_rate, 1,
                            clear=not self.background.any())
        tiles_x, tiles_y = tile_grid(w, self.height, t)
        tiles = np.arange(row0 // t * tiles_x, min(tiles_y, -(-row1 // t)) * tiles_x,
                          dtype=np.int32)
        out = np.zeros((row1 - row0, w, 4), np.uint8)
        counts = np.zeros((tiles_x * tiles_y, 5), np.int64)
        raster_tiles(tiles, sc, bins, new_stencil(t, s.sample_rate),
                     new_tile_state(self.layers, t, s.sample_rate), s.sample_rate, t, w,
                     self.height, self.background, self.lut, out, counts, row0)
        return out
