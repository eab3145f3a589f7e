"""Image paint: the colour of a texture at a screen position.

Input: the texture arena (`tex_data` rows of premultiplied float32 RGBA in the blend space,
`tex_info[t] = (offset, width, height)`), the draw's screen -> texel affine, its filter and
opacity, and a screen position. Output: a premultiplied colour (r, g, b, a).

An image paint is shaded once per pixel, at the pixel centre (coverage is still per sample,
so image edges are anti-aliased like every other edge); a fully covered pixel therefore stays
a single stored colour. Texel (i, j) has its centre at (i + 0.5, j + 0.5); lookups clamp to
the edge.
"""
from __future__ import annotations

import math

from .jit import njit

NEAREST = 0


@njit
def _texel(tex_data, off, w, i, j, c):
    return tex_data[off + j * w + i, c]


@njit
def sample_image(tex_data, tex_info, t, inv, filt, lod, opacity, x, y, out):
    """Write the paint colour at screen point (x, y) into out[0:4]. `lod` is the draw's mip
    level of detail (log2 of texels per pixel), constant for an affine image."""
    u = inv[0] * x + inv[2] * y + inv[4]
    v = inv[1] * x + inv[3] * y + inv[5]
    off = tex_info[t, 0]
    w = tex_info[t, 1]
    h = tex_info[t, 2]
    if filt == NEAREST:
        i = min(max(int(math.floor(u)), 0), w - 1)
        j = min(max(int(math.floor(v)), 0), h - 1)
        for c in range(4):
            out[c] = _texel(tex_data, off, w, i, j, c) * opacity
        return
    fu = u - 0.5
    fv = v - 0.5
    i0f = math.floor(fu)
    j0f = math.floor(fv)
    tx = fu - i0f
    ty = fv - j0f
    i0 = min(max(int(i0f), 0), w - 1)
    i1 = min(max(int(i0f) + 1, 0), w - 1)
    j0 = min(max(int(j0f), 0), h - 1)
    j1 = min(max(int(j0f) + 1, 0), h - 1)
    for c in range(4):
        top = _texel(tex_data, off, w, i0, j0, c) * (1.0 - tx) + _texel(tex_data, off, w, i1, j0, c) * tx
        bot = _texel(tex_data, off, w, i0, j1, c) * (1.0 - tx) + _texel(tex_data, off, w, i1, j1, c) * tx
        out[c] = (top * (1.0 - ty) + bot * ty) * opacity
