"""The buffers filter primitives work on, and their colour spaces.

Input: (h, w, 4) float32 premultiplied RGBA from `frontend.offscreen.premultiplied_float`.
Output: `Img`, a planar (4, h, w) float32 premultiplied buffer over the filter region, the
part of it that holds data (`sub`, for feTile) and its colour space (linear or sRGB);
`to_space` converts between the two as resvg does (unpremultiply, transfer function,
premultiply); `to_rgba8` gives the straight uint8 RGBA the frame draws.

Planes vectorise in numpy and numba; every primitive reads and writes whole planes.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np


@dataclass
class Img:
    data: np.ndarray      # (4, h, w) float32, premultiplied, 0..1
    linear: bool          # the colour space of `data`
    sub: tuple            # (x0, y0, x1, y1): the part that holds data, in buffer pixels

    @property
    def shape(self) -> tuple[int, int]:
        return self.data.shape[1], self.data.shape[2]


def planar(rgba: np.ndarray) -> np.ndarray:
    """(h, w, 4) -> (4, h, w) float32, contiguous."""
    return np.ascontiguousarray(np.moveaxis(rgba.astype(np.float32, copy=False), 2, 0))


def srgb_to_linear(c: np.ndarray) -> np.ndarray:
    return np.where(c <= 0.04045, c / 12.92, ((c + 0.055) / 1.055) ** 2.4).astype(np.float32)


def linear_to_srgb(c: np.ndarray) -> np.ndarray:
    c = np.maximum(c, 0.0)
    return np.where(c <= 0.0031308, c * 12.92,
                    1.055 * c ** (1.0 / 2.4) - 0.055).astype(np.float32)


def unpremultiply(data: np.ndarray) -> np.ndarray:
    """(4, h, w) premultiplied -> straight colour planes (3, h, w); 0 where alpha is 0."""
    a = data[3]
    with np.errstate(divide="ignore", invalid="ignore"):
        rgb = np.where(a > 0, data[:3] / np.where(a > 0, a, 1.0), 0.0)
    return np.clip(rgb, 0.0, 1.0).astype(np.float32)


def to_space(img: Img, linear: bool) -> Img:
    if img.linear == linear:
        return img
    rgb = unpremultiply(img.data)
    rgb = srgb_to_linear(rgb) if linear else linear_to_srgb(rgb)
    out = np.empty_like(img.data)
    out[:3] = rgb * img.data[3]
    out[3] = img.data[3]
    return Img(out, linear, img.sub)


def to_rgba8(img: Img) -> np.ndarray:
    """An sRGB Img as (h, w, 4) uint8 straight RGBA."""
    img = to_space(img, False)
    a = np.clip(img.data[3], 0.0, 1.0)
    rgb = unpremultiply(img.data)
    out = np.empty(img.data.shape[1:] + (4,), np.uint8)
    out[..., :3] = np.moveaxis(np.rint(rgb * 255.0), 0, 2)
    out[..., 3] = np.rint(a * 255.0)
    out[out[..., 3] == 0] = 0
    return out


def blank(h: int, w: int, linear: bool = False) -> Img:
    return Img(np.zeros((4, h, w), np.float32), linear, (0, 0, w, h))
