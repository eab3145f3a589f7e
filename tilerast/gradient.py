"""Gradient paint: colour ramps, the per-draw gradient setup, and the per-pixel shade.

Input: for the builder, a gradient's stops ((offset, (r, g, b, a)) straight sRGB, offsets in
0..1 and non-decreasing) and its geometry in its own space (LINEAR: the points p1, p2;
RADIAL: the focal circle (f, fr) and the end circle (c, r)); for setup, the CommandList's
gradient paints and the world -> screen affine; for the kernel, a screen point. Output:
`gradient_ramp` -> the (1, RAMP_SIZE, 4) uint8 straight sRGB ramp that travels as an image;
`unit_space` -> the affine from the gradient's unit space to its own space and the radial
parameters there; `setup_gradients` -> per draw the screen -> unit-space affine, the ramp's
arena row and the radial parameters; `sample_gradient` -> a premultiplied float32 colour.

Unit space: LINEAR maps p1 to (0, 0) and p2 to (1, 0), so t = x. RADIAL maps the focal point
to (0, 0) and the end radius to 1: the start circle is (0, 0) with radius r0 = fr / r, the
end circle is (cx, cy) with radius 1. t is the largest solution of |p - t c| = r0 + t (1 - r0)
with a radius r0 + t (1 - r0) >= 0 (the two-circle gradient of Canvas and SVG 2); where
there is none (outside the cone of a focal point beyond the end circle) nothing is painted.

Spread: PAD clamps t to 0..1, REPEAT takes t mod 1, REFLECT mirrors every other period.
Colours are interpolated between stops in straight sRGB and premultiplied afterwards (what
resvg / tiny-skia and the browsers do): the ramp holds straight colours, mipmap converts
them to premultiplied blend-space texels, and the kernel interpolates linearly between the
two ramp entries around t. The shade is taken once per pixel, at its centre, as for images.
"""
from __future__ import annotations

import math

import numpy as np

from .affine import Affine
from .commands import Op, PaintKind, Spread
from .jit import njit, njit_inline
from .mipmap import TEXEL_ONE, mip_chain

# Entries of a ramp: entry i is the colour at t = i / (RAMP_SIZE - 1). 1024 keeps an entry
# under a pixel for gradients up to 1024 px long, so a hard stop is at most a pixel soft
# there; smooth ramps are exact up to the (tiny) curvature of premultiplied interpolation.
RAMP_SIZE = 1024
_INV_ONE = 1.0 / TEXEL_ONE
KIND_LINEAR = int(PaintKind.LINEAR)
KIND_RADIAL = int(PaintKind.RADIAL)
SPREAD_PAD = int(Spread.PAD)
SPREAD_REFLECT = int(Spread.REFLECT)
# the painted ops as plain ints: numpy compares an array with an IntEnum member several
# times slower than with an int
_FILL, _PATH, _HAIRLINE, _POINT = int(Op.FILL), int(Op.PATH), int(Op.HAIRLINE), int(Op.POINT)
# |a| below this is the focal point on the end circle: the quadratic becomes linear. Unit
# space keeps every term near 1, so this is far below any meaningful geometry.
_LINEAR_EPS = 1e-12


def gradient_ramp(stops) -> np.ndarray:
    """(1, RAMP_SIZE, 4) uint8: the straight sRGB colours at t = i / (RAMP_SIZE - 1)."""
    offs = np.array([float(o) for o, _ in stops], np.float64)
    cols = np.array([tuple(c) for _, c in stops], np.float64).reshape(-1, 4)
    if len(offs) == 0:
        raise ValueError("a gradient needs at least one stop")
    if not (np.all(np.isfinite(offs)) and np.all(np.diff(offs) >= 0)):
        raise ValueError("gradient stop offsets must be finite and non-decreasing")
    t = np.arange(RAMP_SIZE, dtype=np.float64) / (RAMP_SIZE - 1)
    # the stop at or before t (the last of equal offsets: a hard stop switches at its offset)
    k = np.clip(np.searchsorted(offs, t, side="right") - 1, 0, len(offs) - 1)
    k1 = np.minimum(k + 1, len(offs) - 1)
    span = offs[k1] - offs[k]
    f = np.where(span > 0, (t - offs[k]) / np.where(span > 0, span, 1.0), 0.0)
    f = np.clip(f, 0.0, 1.0)[:, None]
    rgba = cols[k] * (1.0 - f) + cols[k1] * f
    # before the first stop its colour; t = 0 too, where stops at offset 0 coincide (resvg
    # moves every later one to 0 + epsilon, so the pad region keeps the first colour)
    rgba[(t < offs[0]) | (t == 0.0)] = cols[0]
    rgba[(t >= offs[-1]) & (t > 0.0)] = cols[-1]
    return np.floor(np.clip(rgba, 0.0, 1.0) * 255.0 + 0.5).astype(np.uint8)[None]


def unit_space(kind: PaintKind, geometry) -> tuple[Affine, tuple[float, float, float]]:
    """(unit space -> gradient space, radial parameters (cx, cy, r0)) for LINEAR geometry
    (x1, y1, x2, y2) or RADIAL geometry (fx, fy, fr, cx, cy, r). Singular when degenerate
    (p1 == p2, r == 0): setup then skips the draw."""
    if kind == PaintKind.LINEAR:
        x1, y1, x2, y2 = (float(v) for v in geometry)
        dx, dy = x2 - x1, y2 - y1
        return Affine(dx, dy, -dy, dx, x1, y1), (0.0, 0.0, 0.0)
    fx, fy, fr, cx, cy, r = (float(v) for v in geometry)
    if r == 0.0:
        return Affine(0.0, 0.0, 0.0, 0.0, fx, fy), (0.0, 0.0, 0.0)
    return Affine(r, 0.0, 0.0, r, fx, fy), ((cx - fx) / r, (cy - fy) / r, fr / r)


def setup_gradients(cl, m: Affine, op: np.ndarray, kind: np.ndarray, pidx: np.ndarray,
                    draw_bbox: np.ndarray, color_space: str, inv_all: np.ndarray,
                    tex: np.ndarray, tex_data: np.ndarray, tex_info: np.ndarray):
    """Fill the gradient draws' rows of `inv_all` (screen -> unit space) and `tex` (in place)
    and append their ramps to the arena. Returns (draw_grad (D, 4) float64 = (cx, cy, r0,
    spread), tex_data, tex_info). A draw whose paint is singular on screen gets an empty box."""
    grad = np.zeros((len(kind), 4))
    shaded = (kind == KIND_LINEAR) | (kind == KIND_RADIAL)
    if not shaded.any():   # most frames: no gradient paint
        return grad, tex_data, tex_info
    painted = (op == _FILL) | (op == _PATH) | (op == _HAIRLINE) | (op == _POINT)
    draws = np.flatnonzero(painted & shaded)
    if len(draws) == 0:
        return grad, tex_data, tex_info
    rows: dict = {}   # ramp image -> arena row
    parts, info = [tex_data], [tex_info]
    offset, nrows = len(tex_data), len(tex_info)
    for d in draws:
        p = cl.paints[pidx[d]]
        to_screen = m @ Affine(*p["image_to_world"])
        if not to_screen.is_invertible():
            draw_bbox[d] = 0
            continue
        img = int(p["image"])
        if img not in rows:
            level0 = mip_chain(cl.images[img], color_space)[0]
            parts.append(level0.reshape(-1, 4))
            info.append(np.array([[offset, level0.shape[1], 1, 0]], np.int64))
            rows[img] = nrows
            offset += level0.shape[1]
            nrows += 1
        inv_all[d] = tuple(to_screen.inverse())
        tex[d] = rows[img]
        grad[d, :3] = p["radial"]
        grad[d, 3] = p["spread"]
    return grad, np.concatenate(parts), np.concatenate(info)


@njit_inline
def _spread(t, spread):
    if spread == SPREAD_PAD:
        return min(max(t, 0.0), 1.0)
    if spread == SPREAD_REFLECT:
        m = t - 2.0 * np.floor(t * 0.5)
        return 2.0 - m if m > 1.0 else m
    return t - np.floor(t)


@njit_inline
def _radial_t(u, v, cx, cy, r0):
    """The largest t with |(u, v) - t c| = r0 + t (1 - r0) >= 0, or NaN where none is."""
    dr = 1.0 - r0
    a = cx * cx + cy * cy - dr * dr
    b = u * cx + v * cy + r0 * dr
    c = u * u + v * v - r0 * r0
    if abs(a) < _LINEAR_EPS:
        if b == 0.0:
            return np.nan
        t = c / (2.0 * b)
        return t if r0 + t * dr >= 0.0 else np.nan
    disc = b * b - a * c
    if disc < 0.0:
        return np.nan
    # the stable pair of roots: q / a and c / q with q = b + sign(b) sqrt(disc)
    q = b + math.copysign(math.sqrt(disc), b)
    t0 = q / a
    t1 = c / q if q != 0.0 else t0
    hi = max(t0, t1)
    lo = min(t0, t1)
    if r0 + hi * dr >= 0.0:
        return hi
    if r0 + lo * dr >= 0.0:
        return lo
    return np.nan


@njit
def sample_gradient(tex_data, tex_info, row, inv, grad, kind, opacity, x, y, out):
    """Write the gradient's colour at screen point (x, y) into out[0:4]."""
    u = inv[0] * x + inv[2] * y + inv[4]
    v = inv[1] * x + inv[3] * y + inv[5]
    if kind == KIND_RADIAL:
        t = _radial_t(u, v, grad[0], grad[1], grad[2])
    else:
        t = u
    if not np.isfinite(t):
        if kind == KIND_RADIAL or t != t:   # outside the cone, or no t at all
            for c in range(4):
                out[c] = 0.0
            return
    t = _spread(t, int(grad[3]))
    if not np.isfinite(t):   # repeat / reflect of an infinite t
        t = 0.0
    off = tex_info[row, 0]
    w = tex_info[row, 1]
    s = t * (w - 1)
    i = min(max(int(np.floor(s)), 0), w - 2)
    f = s - i
    k = opacity * _INV_ONE
    for c in range(4):
        lo = float(tex_data[off + i, c])
        hi = float(tex_data[off + i + 1, c])
        out[c] = (lo * (1.0 - f) + hi * f) * k
