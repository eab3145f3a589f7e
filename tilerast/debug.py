"""The per-tile debug overlay: how the frame was cut up and where the work went.

Input: a rendered image and its `RenderResult` (tile size, per-tile counters, worker ids).
Output: a new (H, W, 4) uint8 image: the frame composited over white,
tinted per tile by a heat map of draws per tile (blue = few, red = many, none = untinted),
the tile grid, and in each tile large enough to hold text the worker that drew it, the draw
count and the tile's time in microseconds.
"""
from __future__ import annotations

import numpy as np
from PIL import Image, ImageDraw

from .clock import seconds_per_cycle

_HEAT_ALPHA = 0.45  # strong enough to read, weak enough to still see the drawing
_WORKER_COLORS = [(230, 25, 75), (60, 180, 75), (0, 130, 200), (245, 130, 48), (145, 30, 180),
                  (70, 240, 240), (240, 50, 230), (210, 245, 60)]


def _heat(v: np.ndarray) -> np.ndarray:
    """0..1 -> blue .. red through green and yellow."""
    stops = np.array([[0, 0, 255], [0, 200, 0], [255, 220, 0], [255, 0, 0]], np.float64)
    x = np.clip(v, 0, 1) * (len(stops) - 1)
    i = np.minimum(x.astype(int), len(stops) - 2)
    f = (x - i)[..., None]
    return stops[i] * (1 - f) + stops[i + 1] * f


def tile_overlay(image: np.ndarray, result) -> np.ndarray:
    h, w = image.shape[:2]
    t = result.tile_size
    counts = result.tile_counts
    draws = counts[:, 0].astype(np.float64).reshape(result.tiles_y, result.tiles_x)
    heat_level = np.log1p(draws) / max(np.log1p(draws.max()), 1e-9)
    tint = _heat(heat_level)
    a = image[..., 3:4].astype(np.float64) / 255.0
    base = image[..., :3].astype(np.float64) * a + 255.0 * (1.0 - a)
    tile_tint = np.repeat(np.repeat(tint, t, axis=0), t, axis=1)[:h, :w]
    busy = np.repeat(np.repeat(draws > 0, t, axis=0), t, axis=1)[:h, :w, None]
    out = np.where(busy, base * (1 - _HEAT_ALPHA) + tile_tint * _HEAT_ALPHA, base)
    out = np.concatenate([out, np.full((h, w, 1), 255.0)], axis=-1)
    im = Image.fromarray(np.clip(out + 0.5, 0, 255).astype(np.uint8), "RGBA")
    d = ImageDraw.Draw(im)
    for x in range(0, w, t):
        d.line([(x, 0), (x, h - 1)], fill=(40, 40, 40, 255))
    for y in range(0, h, t):
        d.line([(0, y), (w - 1, y)], fill=(40, 40, 40, 255))
    if t >= 32:
        us = counts[:, 4] * seconds_per_cycle() * 1e6
        for tile in range(result.tiles_x * result.tiles_y):
            if counts[tile, 0] == 0:
                continue
            x0, y0 = (tile % result.tiles_x) * t + 2, (tile // result.tiles_x) * t + 1
            wk = int(result.tile_worker[tile])
            d.rectangle([x0, y0 + 2, x0 + 5, y0 + 7], fill=_WORKER_COLORS[wk % 8] + (255,))
            d.text((x0 + 8, y0), f"w{wk}", fill=(0, 0, 0, 255))
            d.text((x0, y0 + 11), f"{int(counts[tile, 0])}d", fill=(0, 0, 0, 255))
            d.text((x0, y0 + 21), f"{us[tile]:.0f}us", fill=(0, 0, 0, 255))
    return np.asarray(im)
