"""The per-tile debug overlay: how the frame was cut up and where the work went.

Input: a rendered image and its `RenderResult` (tile size, per-tile counters, worker ids).
Output: a new (H, W, 4) uint8 opaque image: the frame composited over white, tinted per
tile by a heat map of draws per tile (blue = few, red = many, no draw = untinted), the tile
grid, and in each tile large enough to hold text a square in the colour of the worker that
drew it with its number, the draw count and the tile's time in microseconds.

It is cheap enough for the viewer to draw every frame: integer compositing, and text blitted
from glyphs rendered once.
"""
from __future__ import annotations

import functools

import numpy as np
from PIL import Image, ImageDraw, ImageFont

from .clock import seconds_per_cycle

_HEAT_ALPHA = 115  # of 255: strong enough to read, weak enough to still see the drawing
_GRID = 40
_WORKER_COLORS = np.array([(230, 25, 75), (60, 180, 75), (0, 130, 200), (245, 130, 48),
                           (145, 30, 180), (70, 240, 240), (240, 50, 230), (210, 245, 60)],
                          np.uint16)
_CHARS = "0123456789wdus."
_LINE = 10  # text line height in pixels (the default bitmap font is 11 px tall)


@functools.lru_cache(maxsize=1)
def _glyphs() -> dict:
    """Ink masks (h, w) bool of the default font's glyphs, rendered once."""
    font = ImageFont.load_default()
    out = {}
    for ch in _CHARS:
        im = Image.new("L", (12, 14), 0)
        ImageDraw.Draw(im).text((0, 0), ch, fill=255, font=font)
        a = np.asarray(im) > 127
        cols = np.flatnonzero(a.any(axis=0))
        out[ch] = a[:, : (cols[-1] + 2 if len(cols) else 4)]
    return out


def _text(rgb: np.ndarray, x: int, y: int, s: str) -> None:
    g = _glyphs()
    h, w = rgb.shape[:2]
    for ch in s:
        m = g[ch]
        mh, mw = min(m.shape[0], h - y), min(m.shape[1], w - x)
        if mh <= 0 or mw <= 0:
            return
        rgb[y:y + mh, x:x + mw][m[:mh, :mw]] = 0
        x += m.shape[1]


def _heat(v: np.ndarray) -> np.ndarray:
    """0..1 -> blue .. red through green and yellow, uint16 RGB."""
    stops = np.array([[0, 0, 255], [0, 200, 0], [255, 220, 0], [255, 0, 0]], np.float64)
    x = np.clip(v, 0, 1) * (len(stops) - 1)
    i = np.minimum(x.astype(int), len(stops) - 2)
    f = (x - i)[..., None]
    return (stops[i] * (1 - f) + stops[i + 1] * f + 0.5).astype(np.uint16)


def tile_overlay(image: np.ndarray, result) -> np.ndarray:
    h, w = image.shape[:2]
    t = result.tile_size
    counts = result.tile_counts
    draws = counts[:, 0].reshape(result.tiles_y, result.tiles_x)
    level = np.log1p(draws) / max(np.log1p(draws.max()), 1e-9)
    a = image[..., 3:4].astype(np.uint16)
    rgb = (image[..., :3].astype(np.uint16) * a + 255 * (255 - a) + 127) // 255
    tint = np.repeat(np.repeat(_heat(level), t, axis=0), t, axis=1)[:h, :w]
    busy = np.repeat(np.repeat(draws > 0, t, axis=0), t, axis=1)[:h, :w]
    tinted = (rgb * (255 - _HEAT_ALPHA) + tint * _HEAT_ALPHA + 127) // 255
    rgb = np.where(busy[..., None], tinted, rgb)
    rgb[:, ::t] = _GRID
    rgb[::t, :] = _GRID
    rgb = rgb.astype(np.uint8)
    if t >= 32:
        us = counts[:, 4] * seconds_per_cycle() * 1e6
        for tile in np.flatnonzero(counts[:, 0]):
            x0, y0 = (tile % result.tiles_x) * t + 2, (tile // result.tiles_x) * t + 2
            wk = int(result.tile_worker[tile])
            rgb[y0 + 1:y0 + 7, x0:x0 + 6] = _WORKER_COLORS[wk % len(_WORKER_COLORS)]
            _text(rgb, x0 + 8, y0, f"w{wk}")
            _text(rgb, x0, y0 + _LINE, f"{int(counts[tile, 0])}d")
            _text(rgb, x0, y0 + 2 * _LINE, f"{us[tile]:.0f}us")
    return np.concatenate([rgb, np.full((h, w, 1), 255, np.uint8)], axis=-1)
