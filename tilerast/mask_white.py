"""Where a luminance mask is opaque white over a whole tile: a factor of exactly 1 there, so
tilerast.mask_bins leaves the mask out of that tile (a vignette's plateau costs nothing).

Input: the SetupScene (its gradient draws' screen -> unit affines `draw_inv`, parameters
`draw_grad`, ramps in `tex_data` / `tex_info`) and each draw's enclosing layer. Output:
- `white_spans(sc, parent)`: per draw inside a LUMINANCE layer with a gradient paint of
  opacity 1, where its ramp's running count of opaque white entries starts in one array;
- `white_tile(d, tx, ty, ...)` (a kernel): whether draw d's gradient shades every pixel
  centre of tile (tx, ty) from opaque white entries only.
A shade between two entries of TEXEL_ONE is (T (1 - f) + T f) / T in float64: 1 within
1e-15, so exactly 1.0 once stored as the float32 the tile holds; and white's luminance
factor (tilerast.composite.mask_factor) is checked to be exactly 1, not assumed.
"""
from __future__ import annotations

import math

import numpy as np

from .color import encode_lut
from .commands import Composite, Op, PaintKind, Spread
from .composite import mask_factor
from .jit import njit
from .mipmap import TEXEL_ONE

OP_PUSH = int(Op.PUSH_LAYER)
LUMINANCE = int(Composite.LUMINANCE)
LINEAR = int(PaintKind.LINEAR)
RADIAL = int(PaintKind.RADIAL)
PAD = int(Spread.PAD)


def white_spans(sc, parent):
    """For the gradient draws of luminance masks: per draw (start, width) of its ramp in
    `cum` (start -1: none), `cum`, each such ramp's running count of opaque white entries
    (all four channels TEXEL_ONE, one more than its width each), and whether opaque white
    makes a luminance factor of exactly 1 in both colour spaces (checked, not assumed)."""
    nd = len(sc.draw_op)
    span = np.full((nd, 2), -1, np.int64)
    one = np.float32(1.0)
    white_one = all(mask_factor(LUMINANCE, one, one, one, one, encode_lut(cs)) == 1.0
                    for cs in ("srgb", "linear"))
    inside = np.zeros(nd, np.bool_)
    has = parent >= 0
    inside[has] = (sc.draw_op[parent[has]] == OP_PUSH) & (sc.draw_rule[parent[has]] == LUMINANCE)
    cand = np.flatnonzero(inside & np.isin(sc.draw_kind, (LINEAR, RADIAL)) &
                          (sc.draw_color[:, 3] == 1.0))
    if len(cand) == 0 or not white_one:
        return span, np.zeros(1, np.int64), white_one
    parts, at, rows = [], 0, {}
    for d in cand:
        row = int(sc.draw_tex[d])
        if row not in rows:
            off, w = (int(v) for v in sc.tex_info[row, :2])
            white = (sc.tex_data[off:off + w] == TEXEL_ONE).all(axis=1)
            parts.append(np.concatenate([[0], np.cumsum(white)]))
            rows[row] = (at, w)
            at += w + 1
        span[d] = rows[row]
    return span, np.concatenate(parts).astype(np.int64), white_one


@njit
def white_tile(d, tx, ty, tile_size, kind, grad, inv, span, cum):
    """Whether draw d's PAD gradient reads only opaque white ramp entries at every pixel
    centre of tile (tx, ty): its t at the tile's corner centres (t is affine for LINEAR; for
    a RADIAL one with its focus at its centre t = (|p| - r0) / (1 - r0), the root
    tilerast.gradient takes there, grows with the distance from it, so it is largest at a
    corner, and PAD makes it at least 0), widened by 1e-6 of an entry against rounding."""
    r0 = grad[d, 2]
    if span[d, 0] < 0 or grad[d, 3] != PAD or (kind[d] == RADIAL and (
            grad[d, 0] != 0.0 or grad[d, 1] != 0.0 or not 0.0 <= r0 < 1.0)):
        return False
    smin = np.inf
    smax = -np.inf
    w = span[d, 1]
    for cy in range(2):
        for cx in range(2):
            x = tx * tile_size + 0.5 + cx * (tile_size - 1)
            y = ty * tile_size + 0.5 + cy * (tile_size - 1)
            u = inv[d, 0] * x + inv[d, 2] * y + inv[d, 4]
            v = inv[d, 1] * x + inv[d, 3] * y + inv[d, 5]
            t = (math.sqrt(u * u + v * v) - r0) / (1.0 - r0) if kind[d] == RADIAL else u
            if not np.isfinite(t):
                return False
            smin = min(smin, t)
            smax = max(smax, t)
    if kind[d] == RADIAL:
        smin = 0.0
    # the entries i and i + 1 around s = t (w - 1), as gradient.sample_gradient reads them
    i0 = min(max(int(np.floor(min(max(smin, 0.0), 1.0) * (w - 1) - 1e-6)), 0), w - 2)
    i1 = min(max(int(np.floor(min(max(smax, 0.0), 1.0) * (w - 1) + 1e-6)), 0), w - 2)
    a = span[d, 0]
    return cum[a + i1 + 2] - cum[a + i0] == i1 + 2 - i0
