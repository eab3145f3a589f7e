"""Mip chains: an image's texels in the blend space and its 2x2 box pyramid, built once.

Input: an (h, w, 4) uint8 straight sRGB image (one of `CommandList.images`) and the colour
space. Output: `mip_chain(pixels, color_space)` -> a `MipChain`, the sequence of (h_l, w_l, 4)
uint16 levels, level 0 the image itself, each next level half the size (odd sizes rounded
up), down to 1x1. Each level is made when it is first read (see MipChain), in bands of rows
on up to `threads` threads where `MipChain.level(l, threads)` asks for it.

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

import functools
import weakref
from collections.abc import Sequence

import numpy as np

from . import color
from .jit import njit
from .threads import run_all

TEXEL_ONE = 65535
# The alpha channel: a/255 in 16 bits is a * 257 exactly (65535 = 255 * 257).
_ALPHA_STEP = TEXEL_ONE // 255

# A band below this many texels costs more in its thread (~0.1 ms to start and join) than
# it saves: a level's texel takes some 5-10 ns, so 2**16 of them are about 0.5 ms.
_MIN_BAND_TEXELS = 1 << 16

_cache: dict = {}


@functools.lru_cache(maxsize=None)
def texel_table(color_space: str) -> np.ndarray:
    """(256, 256) uint16: table[code, alpha] = premultiplied blend-space value of a straight
    sRGB colour code under an 8-bit alpha, in units of 1 / TEXEL_ONE; made once per colour
    space (a frame of 500 filtered shapes has 500 images), never written."""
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


@njit
def _to_texels_down(pixels, table, out):
    """out = the 2x2 box of the texels of `pixels` (level 1 straight from the image): the
    same sums as _to_texels then _box_down, without writing level 0."""
    h, w = pixels.shape[0], pixels.shape[1]
    for j in range(out.shape[0]):
        j0 = 2 * j
        j1 = min(j0 + 1, h - 1)
        for i in range(out.shape[1]):
            i0 = 2 * i
            i1 = min(i0 + 1, w - 1)
            a00 = pixels[j0, i0, 3]
            a10 = pixels[j0, i1, 3]
            a01 = pixels[j1, i0, 3]
            a11 = pixels[j1, i1, 3]
            for c in range(3):
                s = (np.int32(table[pixels[j0, i0, c], a00])
                     + np.int32(table[pixels[j0, i1, c], a10])
                     + np.int32(table[pixels[j1, i0, c], a01])
                     + np.int32(table[pixels[j1, i1, c], a11]))
                out[j, i, c] = np.uint16((s + 2) >> 2)
            s = (np.int32(a00) + np.int32(a10) + np.int32(a01) + np.int32(a11)) * _ALPHA_STEP
            out[j, i, 3] = np.uint16((s + 2) >> 2)


class MipChain(Sequence):
    """The levels of one image, level 0 first, each built when a draw first reads it and
    then kept: level 0 is the full-size texels (8 bytes a pixel: 128 MB for a 4096^2
    image), level 1 is filtered straight from the pixels, each next one from the one
    before. An image drawn at its size (a filter's result, drawn 1:1 with nearest
    sampling) builds only level 0; one drawn smaller never pays for level 0."""

    def __init__(self, pixels: np.ndarray, table: np.ndarray, sizes: list):
        # the caller's array, not a contiguous view of it: a view made for the build is
        # gone when the build returns (images a forked flatten sent back are such views)
        self._pixels = weakref.ref(pixels)   # the cache must not keep its image alive
        self._table = table
        self._sizes = sizes
        self._levels: list = [None] * len(sizes)

    def __len__(self) -> int:
        return len(self._levels)

    def __getitem__(self, level):
        if isinstance(level, slice):
            return [self[i] for i in range(*level.indices(len(self)))]
        return self.level(level)

    def level(self, level: int, threads: int = 1) -> np.ndarray:
        """Level `level`, built (on up to `threads` threads, the same texels for any count)
        if no draw read it before."""
        level = range(len(self._levels))[level]
        lv = self._levels[level]
        if lv is None:
            if level >= 2:
                below = self.level(level - 1, threads)
            else:
                pixels = self._pixels()
                if pixels is None:
                    raise ValueError("the image of this mip chain is gone")
                below = np.ascontiguousarray(pixels, dtype=np.uint8)
            w, h = self._sizes[level]
            lv = np.empty((h, w, 4), np.uint16)
            _build_level(level, below, self._table, lv, threads)
            lv.flags.writeable = False  # shared by every frame that draws this image
            self._levels[level] = lv
        return lv


def _build_level(level: int, below: np.ndarray, table: np.ndarray, lv: np.ndarray,
                 threads: int) -> None:
    """Fill `lv` from the level below (the image's pixels for levels 0 and 1) in bands of
    whole output rows, one per thread. A band of output rows [a, b) reads rows [a, b) of
    the pixels (level 0) or [2a, 2b) of the level below: a band that ends before the last
    row has both rows of its last box, and the last band ends where the whole level ends,
    so its edge clamp is the whole level's; the bands' texels are the one-band texels."""
    h = lv.shape[0]
    k = max(1, min(int(threads), lv.shape[0] * lv.shape[1] // _MIN_BAND_TEXELS))
    cuts = [h * i // k for i in range(k + 1)]

    def band(a, b):
        if level == 0:
            return lambda: _to_texels(below[a:b], table, lv[a:b])
        src = below[2 * a:min(2 * b, below.shape[0])]
        if level == 1:
            return lambda: _to_texels_down(src, table, lv[a:b])
        return lambda: _box_down(src, lv[a:b])

    run_all([band(a, b) for a, b in zip(cuts, cuts[1:]) if b > a])


def level_sizes(width: int, height: int) -> list[tuple[int, int]]:
    """(w, h) of every level, from the image down to 1x1."""
    sizes = [(width, height)]
    while sizes[-1] != (1, 1):
        w, h = sizes[-1]
        sizes.append(((w + 1) // 2, (h + 1) // 2))
    return sizes


def build_mip_chain(pixels: np.ndarray, color_space: str) -> MipChain:
    """The chain of an image, its levels built on first use, without the cache."""
    color.check_color_space(color_space)
    arr = np.ascontiguousarray(pixels, dtype=np.uint8)
    if arr.ndim != 3 or arr.shape[2] != 4 or arr.shape[0] == 0 or arr.shape[1] == 0:
        raise ValueError(f"an image must be (h, w, 4) uint8 with h, w > 0, not {arr.shape}")
    h, w = arr.shape[:2]
    return MipChain(pixels, texel_table(color_space), level_sizes(w, h))


def _forget(key, ref) -> None:
    entry = _cache.get(key)
    if entry is not None and entry[0] is ref:
        del _cache[key]


def mip_chain(pixels: np.ndarray, color_space: str) -> MipChain:
    """The image's chain, built on first use and reused while `pixels` is alive."""
    key = (id(pixels), color_space)
    entry = _cache.get(key)
    if entry is not None and entry[0]() is pixels:
        return entry[1]
    chain = build_mip_chain(pixels, color_space)
    ref = weakref.ref(pixels, lambda r, key=key: _forget(key, r))
    _cache[key] = (ref, chain)
    return chain
