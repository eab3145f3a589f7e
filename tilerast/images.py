"""Image setup: per image draw, the inverse mapping, the level of detail and the texture arena.

Input: the CommandList, the world -> screen affine, the per-draw op, paint kind and paint
index, the draw boxes (an image under a singular transform gets an empty box) and the colour
space. Output: `ImageSetup` with, per draw, `inv` (screen -> level-0 texel affine, the
inverse transform computed once per command), `tex` (the arena row of the first level the
draw reads, -1 for non-image draws), `lod` (the level of detail it samples at), and the
arena itself: `tex_data` (N, 4) uint16 texels and `tex_info` (rows, 4) int64
`(offset, width, height, level)`.

Level of detail: for an affine image the screen -> texture Jacobian J = [[du/dx, du/dy],
[dv/dx, dv/dy]] is the same everywhere, so the LOD is computed once per draw, as OpenGL does:
lod = log2(max(|J e_x|, |J e_y|)), the log of texels per pixel along the longer screen axis.
TRILINEAR clamps it to levels - 1 and reads level floor(lod) in row `tex` and, when the
fraction is non-zero, the next level in row `tex + 1`; a negative LOD (magnification) is kept
as it is, and that draw reads level 0 only, with the bicubic filter; NEAREST and BILINEAR
read level 0 only (they are the unfiltered baselines).

The arena holds only the levels this frame's draws read (consecutive levels of one image in
consecutive rows), taken from each image's cached mip chain (tilerast.mipmap): a frame never
rebuilds a chain, and a large image drawn small sends only its small levels to the workers.
A level no frame read before is built on up to `threads` threads (setup's thread count).
"""
from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np

from .affine import Affine
from .commands import Op, PaintKind
from .mipmap import mip_chain
from .texture import TRILINEAR

# plain ints: numpy compares an array with an IntEnum member several times slower
_IMAGE, _FILL, _PATH = int(PaintKind.IMAGE), int(Op.FILL), int(Op.PATH)


class ImageSetup(NamedTuple):
    inv: np.ndarray       # (D, 6) float64
    tex: np.ndarray       # (D,) int32
    lod: np.ndarray       # (D,) float32
    tex_data: np.ndarray  # (N, 4) uint16
    tex_info: np.ndarray  # (R, 4) int64


def level_of_detail(inv: Affine) -> float:
    """log2 of texels per screen pixel along the longer axis of the pixel's footprint."""
    rho = max(math.hypot(inv.a, inv.b), math.hypot(inv.c, inv.d))
    return math.log2(rho) if rho > 0 else -math.inf


def _levels_read(filt: int, lod: float, nlevels: int) -> tuple[float, int, int]:
    """(lod as sampled, first level, last level) of one draw."""
    if filt != TRILINEAR:
        return 0.0, 0, 0
    # rounded to the float32 the kernel reads, so that the levels chosen here are its levels
    lod = float(np.float32(min(lod, float(nlevels - 1))))
    if lod < 0.0:   # magnifying: the kernel reads level 0 bicubic (tilerast.texture)
        return lod, 0, 0
    lo = int(math.floor(lod))
    return lod, lo, lo + 1 if lod > lo else lo


def setup_images(cl, m: Affine, op: np.ndarray, kind: np.ndarray, pidx: np.ndarray,
                 draw_bbox: np.ndarray, color_space: str, threads: int = 1) -> ImageSetup:
    nd = len(op)
    inv_all = np.zeros((nd, 6))
    inv_all[:, 0] = inv_all[:, 3] = 1.0
    tex = np.full(nd, -1, np.int32)
    lod_all = np.zeros(nd, np.float32)
    uses = []  # (draw, image, first level, last level)
    span: dict = {}  # image -> (lowest level, highest level) read this frame
    image = kind == _IMAGE
    if not image.any():   # most frames: no image paint, none of the work below
        return ImageSetup(inv_all, tex, lod_all, np.zeros((1, 4), np.uint16),
                          np.zeros((1, 4), np.int64))
    for d in np.flatnonzero(image & ((op == _FILL) | (op == _PATH))):
        p = cl.paints[pidx[d]]
        to_screen = m @ Affine(*p["image_to_world"])
        if not to_screen.is_invertible():
            draw_bbox[d] = 0
            continue
        inv = to_screen.inverse()
        img = int(p["image"])
        chain = mip_chain(cl.images[img], color_space)
        lod, lo, hi = _levels_read(int(p["filter"]), level_of_detail(inv), len(chain))
        inv_all[d] = tuple(inv)
        lod_all[d] = lod
        uses.append((d, img, lo, hi))
        a, b = span.get(img, (lo, hi))
        span[img] = (min(a, lo), max(b, hi))
    rows, info, parts, first_row, offset = 0, [], [], {}, 0
    for img, (a, b) in span.items():
        chain = mip_chain(cl.images[img], color_space)
        first_row[img] = rows - a
        for level in range(a, b + 1):
            lv = chain.level(level, threads)   # built here on first use, in bands
            info.append((offset, lv.shape[1], lv.shape[0], level))
            parts.append(lv.reshape(-1, 4))
            offset += lv.shape[0] * lv.shape[1]
            rows += 1
    for d, img, lo, _ in uses:
        tex[d] = first_row[img] + lo
    if not parts:
        return ImageSetup(inv_all, tex, lod_all, np.zeros((1, 4), np.uint16),
                          np.zeros((1, 4), np.int64))
    return ImageSetup(inv_all, tex, lod_all, np.concatenate(parts), np.array(info, np.int64))
