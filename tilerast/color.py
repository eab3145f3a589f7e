"""Colour spaces: the paint values the kernels blend, and the 8-bit encoding at the end.

Inputs: straight sRGB colours in 0..1 (paints) and a colour space name.
Outputs: premultiplied float32 colours in the blend space, and the lookup table that turns a
straight blend-space value in 0..1 into an 8-bit sRGB code.

`linear`: blend and average in linear light (the assignment's rule), encode to sRGB once.
`srgb`:   blend the sRGB-encoded values directly, as browsers do.
"""
from __future__ import annotations

import numpy as np

COLOR_SPACES = ("linear", "srgb")

# The encoding table has 2**16 entries over 0..1: fine enough that the steep start of the sRGB
# curve (slope 12.92) moves no code by more than a rounding step.
ENCODE_LUT_SIZE = 1 << 16


def srgb_to_linear(c: np.ndarray) -> np.ndarray:
    c = np.asarray(c, dtype=np.float64)
    return np.where(c <= 0.04045, c / 12.92, ((c + 0.055) / 1.055) ** 2.4)


def linear_to_srgb(c: np.ndarray) -> np.ndarray:
    c = np.clip(np.asarray(c, dtype=np.float64), 0.0, 1.0)
    return np.where(c <= 0.0031308, c * 12.92, 1.055 * c ** (1.0 / 2.4) - 0.055)


def check_color_space(name: str) -> str:
    if name not in COLOR_SPACES:
        raise ValueError(f"unknown colour space {name!r} (use linear or srgb)")
    return name


def to_blend_space(rgba: np.ndarray, color_space: str) -> np.ndarray:
    """(n, 4) straight sRGB floats -> (n, 4) premultiplied float32 in the blend space."""
    rgba = np.asarray(rgba, dtype=np.float64).reshape(-1, 4)
    rgb = np.clip(rgba[:, :3], 0.0, 1.0)
    a = np.clip(rgba[:, 3:4], 0.0, 1.0)
    if color_space == "linear":
        rgb = srgb_to_linear(rgb)
    return np.concatenate([rgb * a, a], axis=1).astype(np.float32)


# One table per colour space, made once a process: it takes 1.1 ms, a tenth of what a 64 px
# icon's whole render takes (parse to PNG), and a batch renders thousands. Nothing writes it.
_luts: dict = {}


def encode_lut(color_space: str) -> np.ndarray:
    """uint8 table indexed by round(v * (ENCODE_LUT_SIZE - 1)) for a straight value v."""
    lut = _luts.get(color_space)
    if lut is None:
        v = np.arange(ENCODE_LUT_SIZE, dtype=np.float64) / (ENCODE_LUT_SIZE - 1)
        if color_space == "linear":
            v = linear_to_srgb(v)
        lut = _luts[color_space] = np.floor(v * 255.0 + 0.5).astype(np.uint8)
    return lut
