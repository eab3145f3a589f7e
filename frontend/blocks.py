"""A canvas larger than one frame: rendered as blocks, each its own frame.

Input: a CommandList, the canvas's Viewport (any size within --max-pixels), RenderSettings,
an optional TilePool. Output: the RenderResult of the whole canvas, as render_commands gives.

Why: the backend snaps a frame's geometry to fixed point inside a guard box of +-GUARD_PX
(2^17) pixels, so one frame may be at most MAX_CANVAS_SIDE (2^16) pixels a side. A larger
canvas is cut into blocks of BLOCK = MAX_CANVAS_SIDE pixels a side, at fixed multiples of
BLOCK whatever the tile size or worker count. Each block's geometry is the canvas's own:
setup maps it through the canvas's world -> screen affine, snaps it to the canvas's fixed
point (int64: any canvas within --max-pixels fits) and moves it by the block's whole-pixel
origin in integers (BlockViewport.snap_frame, tilerast.setup.setup_commands), where it
lies within the block's guard box. Each block's pixels are therefore the pixels of the same
canvas drawn in one frame, whatever the blocks' size, and blocks meet with no seam, since
each covers its own pixels only. (Gradients and images are looked up through the canvas's
screen -> texel affine moved by the origin in float64, within an ulp of the canvas's.)

Per-tile counters (--debug-tiles) go into the canvas's tile grid: a block's tile is the
canvas's tile where its top-left pixel lies. Where the tile size divides BLOCK (every power
of two up to 512, the default 64 included) the grids are the same tiles; otherwise a canvas
tile across a block edge adds up the counters of the two block tiles it overlaps.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from tilerast.affine import Affine
from tilerast.bin import tile_grid
from tilerast.commands import CommandList
from tilerast.limits import MAX_CANVAS_SIDE
from tilerast.pool import TilePool
from tilerast.render import RenderResult, RenderSettings, render_commands
from tilerast.viewport import Viewport

BLOCK = MAX_CANVAS_SIDE


@dataclass(frozen=True)
class BlockViewport(Viewport):
    """A block of a larger canvas: its width x height pixels from (x0, y0) on."""
    x0: int = 0
    y0: int = 0
    canvas: Affine = Affine()

    def get_matrix(self) -> Affine:
        return Affine.translate(-float(self.x0), -float(self.y0)) @ self.canvas

    def snap_frame(self) -> tuple[Affine, tuple[int, int]]:
        return self.canvas, (self.x0, self.y0)


def needs_blocks(width: int, height: int) -> bool:
    return max(width, height) > BLOCK


def render_blocks(cl: CommandList, viewport: Viewport, settings: RenderSettings,
                  pool: TilePool | None = None, timings: dict | None = None) -> RenderResult:
    timings = {} if timings is None else timings
    w, h, t = viewport.width, viewport.height, settings.tile_size
    m = viewport.get_matrix()
    image = np.zeros((h, w, 4), np.uint8)
    tiles_x, tiles_y = tile_grid(w, h, t)
    counts = np.zeros((tiles_x * tiles_y, 5), np.int64)
    worker = np.zeros(tiles_x * tiles_y, np.int16)
    warnings: list = []
    used = 1
    own = pool is None and settings.worker_count > 1
    pool = TilePool(settings.worker_count) if own else pool   # one pool for every block
    try:
        for y0 in range(0, h, BLOCK):
            for x0 in range(0, w, BLOCK):
                bw, bh = min(BLOCK, w - x0), min(BLOCK, h - y0)
                block = BlockViewport(viewport.cx, viewport.cy, viewport.span, bw, bh, x0, y0, m)
                part: dict = {}
                r = render_commands(cl, block, settings, pool, part)
                image[y0:y0 + bh, x0:x0 + bw] = r.image
                for k, v in part.items():
                    timings[k] = timings.get(k, 0.0) + v
                warnings += [x for x in r.warnings if x not in warnings]
                used = max(used, r.workers_used)
                grid = ((np.arange(r.tiles_y)[:, None] * t + y0) // t * tiles_x
                        + (np.arange(r.tiles_x)[None, :] * t + x0) // t).ravel()
                np.add.at(counts, grid, r.tile_counts)
                np.maximum.at(worker, grid, r.tile_worker)
    finally:
        if own:
            pool.close()
    return RenderResult(image, dict(timings), t, tiles_x, tiles_y, counts, worker, used,
                        warnings)
