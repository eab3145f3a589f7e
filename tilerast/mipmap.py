"""Mip chains: an image's texels in the blend space and its 2x2 box pyramid, built once.

Input: an (h, w, 4) uint8 straight sRGB image (one of `CommandList.images`) and the colour
space. Output: `mip_chain(pixels, color_space)` -> a tuple of (h_l, w_l, 4) uint16 levels,
level 0 the image itself, each next level half the size (odd sizes rounded up), down to 1x1.

Texel format: premultiplied RGBA in the blend space (linear light or sRGB-encoded) as uint16,
`TEXEL_ONE` = 1.0. Eight bytes a texel instead of sixteen for float32: a 4096^2 image and its
mips take 179 MB instead of 358 MB, and the frame's texture arena travels to the workers half
as fast. 16 bits are what the resolve keeps anyway (its encoding table has 2**16 entries), so
the narrower texel costs no output code: a straight 8-bit texel survives linear light exactly.

Level l + 1 is the 2x2 box average of level l, in premultiplied values (so transparent texels
carry no colour into their neighbours), rounded to nearest. Where a level has an odd width or
height the last box reads its edge texel twice: that is clamp-to-edge, the same rule the
sampler uses, so texel i of level l covers exactly level-0 texels [i * 2**l, (i + 1) * 2**l)
and level-l coordinates are level-0 coordinates times 2**-l.

The chain is built once per (image, colour space) and kept while the image array lives (a
weak reference drops it with the image): a viewer that zooms, or any repeated frame of the
same scene, never converts or filters an image again.
"""
from __future__ import annotations

import weakref

import numpy as np

from . import color
from .jit import njit

TEXEL_ONE = 65535
# The alpha channel: a/255 in 16 bits is a * 257 exactly (65535 = 255 * 257).
_ALPHA_STEP = TEXEL_ONE // 255

_cache: dict = {}


def texel_table(color_space: str) -> np.ndarray:
    """(256, 256) uint16: table[code, alpha] = premultiplied blend-space value of a straight
    sRGB colour code under an 8-bit alpha, in units of 1 / TEXEL_ONE."""
    v = np.arange(256, dtype=np.float64) / 255.0
    if color_space == "linear":
        v = color.srgb_to_linear(v)
    a = np.arange(256, dtype=np.float64) / 255.0
    return np.floor(v[:, None] * a[None, :] * TEXEL_ONE + 0.5).astype(np.uint16)


@njit
def _to_texels(pixels, table, out):
    h, w = pixels.shape[0], pixels.shape[1]
    for j in range(h):
        for i in range(w):
            a = pixels[j, i, 3]
            for c in range(3):
                out[j, i, c] = table[pixels[j, i, c], a]
            out[j, i, 3] = np.uint16(a * _ALPHA_STEP)


@njit
def _box_down(src, out):
    """out = 2x2 box average of src, edge texels read twice where the size is odd."""
    h, w = src.shape[0], src.shape[1]
    for j in range(out.shape[0]):
        j0 = 2 * j
        j1 = min(j0 + 1, h - 1)
        for i in range(out.shape[1]):
            i0 = 2 * i
            i1 = min(i0 + 1, w - 1)
            for c in range(4):
                s = (np.int32(src[j0, i0, c]) + np.int32(src[j0, i1, c])
                     + np.int32(src[j1, i0, c]) + np.int32(src[j1, i1, c]))
                out[j, i, c] = np.uint16((s + 2) >> 2)   # +2: round half up


def level_sizes(width: int, height: int) -> list[tuple[int, int]]:
    """(w, h) of every level, from the image down to 1x1."""
    sizes = [(width, height)]
    while sizes[-1] != (1, 1):
        w, h = sizes[-1]
        sizes.append(((w + 1) // 2, (h + 1) // 2))
    return sizes


def build_mip_chain(pixels: np.ndarray, color_space: str) -> tuple[np.ndarray, ...]:
    """Convert the image to texels and filter every level (no cache)."""
    color.check_color_space(color_space)
    pixels = np.ascontiguousarray(pixels, dtype=np.uint8)
    if pixels.ndim != 3 or pixels.shape[2] != 4 or pixels.shape[0] == 0 or pixels.shape[1] == 0:
        raise ValueError(f"an image must be (h, w, 4) uint8 with h, w > 0, not {pixels.shape}")
    h, w = pixels.shape[:2]
    base = np.empty((h, w, 4), np.uint16)
    _to_texels(pixels, texel_table(color_space), base)
    levels = [base]
    for lw, lh in level_sizes(w, h)[1:]:
        nxt = np.empty((lh, lw, 4), np.uint16)
        _box_down(levels[-1], nxt)
        levels.append(nxt)
    for lv in levels:
        lv.flags.writeable = False  # shared by every frame that draws this image
    return tuple(levels)


def _forget(key, ref) -> None:
    entry = _cache.get(key)
    if entry is not None and entry[0] is ref:
        del _cache[key]


def mip_chain(pixels: np.ndarray, color_space: str) -> tuple[np.ndarray, ...]:
    """The image's chain, built on first use and reused while `pixels` is alive."""
    key = (id(pixels), color_space)
    entry = _cache.get(key)
    if entry is not None and entry[0]() is pixels:
        return entry[1]
    chain = build_mip_chain(pixels, color_space)
    ref = weakref.ref(pixels, lambda r, key=key: _forget(key, r))
    _cache[key] = (ref, chain)
    return chain
