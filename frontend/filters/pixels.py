"""The buffers filter primitives work on, and their colour spaces.

Input: (h, w, 4) uint8 straight RGBA from a pre-pass (`planes_from_rgba8`).
Output: `Img`, a planar (4, h, w) float32 premultiplied buffer over the filter region, the
part of it that holds data (`sub`, for feTile) and its colour space (linear or sRGB);
`to_space` converts between the two as resvg does (unpremultiply, transfer function,
premultiply); `to_rgba8` gives the straight uint8 RGBA the frame draws.

Planes vectorise in numpy and numba; every primitive reads and writes whole planes. The
conversions are numba kernels (their twins: tests/test_filters_kernels.py).
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from tilerast.jit import njit, njit_inline


@dataclass
class Img:
    data: np.ndarray      # (4, h, w) float32, premultiplied, 0..1
    linear: bool          # the colour space of `data`
    sub: tuple            # (x0, y0, x1, y1): the part that holds data, in buffer pixels


@njit
def _from_rgba8(rgba, out):
    """(h, w, 4) uint8 straight -> (4, h, w) float32 premultiplied."""
    h, w, _ = rgba.shape
    for y in range(h):
        for x in range(w):
            a = rgba[y, x, 3] / 255.0
            for c in range(3):
                out[c, y, x] = rgba[y, x, c] / 255.0 * a
            out[3, y, x] = a


def planes_from_rgba8(rgba: np.ndarray) -> np.ndarray:
    out = np.empty((4,) + rgba.shape[:2], np.float32)
    _from_rgba8(np.ascontiguousarray(rgba), out)
    return out


@njit
def straight(data, c, y, x, a):
    """Channel c of the premultiplied planes at (y, x), unpremultiplied by its alpha a > 0
    and clamped to 0..1."""
    return min(max(data[c, y, x] / a, 0.0), 1.0)


@njit_inline
def _srgb_to_linear(c):
    return c / 12.92 if c <= 0.04045 else ((c + 0.055) / 1.055) ** 2.4


@njit_inline
def _linear_to_srgb(c):
    return c * 12.92 if c <= 0.0031308 else 1.055 * c ** (1.0 / 2.4) - 0.055


@njit
def _convert(data, out, to_linear):
    """Unpremultiply, clamp to 0..1, change the transfer function, premultiply."""
    _, h, w = data.shape
    for y in range(h):
        for x in range(w):
            a = data[3, y, x]
            out[3, y, x] = a
            for c in range(3):
                v = 0.0
                if a > 0:
                    v = straight(data, c, y, x, a)
                    v = _srgb_to_linear(v) if to_linear else _linear_to_srgb(v)
                out[c, y, x] = v * a


def to_space(img: Img, linear: bool) -> Img:
    if img.linear == linear:
        return img
    out = np.empty_like(img.data)
    _convert(img.data, out, linear)
    return Img(out, linear, img.sub)


@njit
def _to_rgba8(data, out):
    """(4, h, w) premultiplied -> (h, w, 4) uint8 straight, rounded; zeros where a = 0."""
    _, h, w = data.shape
    for y in range(h):
        for x in range(w):
            a = min(max(data[3, y, x], 0.0), 1.0)
            a8 = np.floor(a * 255.0 + 0.5)
            if a8 == 0:
                for c in range(4):
                    out[y, x, c] = 0
                continue
            for c in range(3):
                v = straight(data, c, y, x, a)
                out[y, x, c] = np.uint8(np.floor(v * 255.0 + 0.5))
            out[y, x, 3] = np.uint8(a8)


def to_rgba8(img: Img) -> np.ndarray:
    """An Img as (h, w, 4) uint8 straight sRGB RGBA."""
    img = to_space(img, False)
    out = np.empty(img.data.shape[1:] + (4,), np.uint8)
    _to_rgba8(np.ascontiguousarray(img.data), out)
    return out


def unpremultiply(data: np.ndarray) -> np.ndarray:
    """(4, h, w) premultiplied -> straight colour planes (3, h, w), clamped to 0..1; 0 where
    alpha is 0."""
    a = data[3]
    with np.errstate(divide="ignore", invalid="ignore"):
        rgb = np.where(a > 0, data[:3] / np.where(a > 0, a, 1.0), 0.0)
    return np.clip(rgb, 0.0, 1.0).astype(np.float32)
