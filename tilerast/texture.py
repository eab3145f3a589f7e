"""Image paint: the colour of a texture at a screen position: nearest, bilinear, trilinear, bicubic.

Input: the frame's texture arena (`tex_data` rows of premultiplied uint16 RGBA in the blend
space, see tilerast.mipmap; `tex_info[t] = (offset, width, height, level)` for one mip level
of one image), the draw's screen -> level-0 texel affine, its filter, its level of detail and
opacity, and a screen position. Output: a premultiplied float32 colour (r, g, b, a)
(`sample_image`), or the colours of a row of pixel centres (`sample_image_row`, for a tile
the image covers whole: the same values, the filter chosen once per row).

The assignment's inverse mapping: each shaded point goes through the inverse transform,
computed once per image command in setup, to (u, v) in level-0 texels. Texel (i, j) has its
centre at (i + 0.5, j + 0.5); lookups clamp to the edge, except with the REPEAT flag on the
filter (a pattern tile): level 0 only, texel indices taken modulo the size so that the tile
repeats over the plane without a seam, with NEAREST, BILINEAR, or (for TRILINEAR) the
bicubic filter below at every scale, as tiny-skia samples a repeating pattern.
- NEAREST: the texel under (u, v).
- BILINEAR: the four texels around (u, v) on level 0, horizontal then vertical.
- TRILINEAR: bilinear on level floor(lod) and on the next level, mixed by the fraction of
  lod. Level l is read at (u, v) * 2**-l (mipmap.py keeps that exact for odd sizes). The LOD
  (log2 of texels per pixel, from the screen -> texture Jacobian) is constant for an affine
  image, so setup computes it once per draw, clamps it to the chain, and puts level floor(lod)
  in row t and, when the fraction is non-zero, the next level in row t + 1.
- TRILINEAR magnifying (lod < 0, where no mip level helps): bicubic on level 0, the 4x4
  texels around (u, v) weighted by the Mitchell-Netravali cubic with B = C = 1/3, rows first
  then columns, on premultiplied values, then clamped (the filter has negative lobes) to
  0 <= colour <= alpha <= 1. That is resvg's (tiny-skia's) high-quality image filter, with
  its weight polynomials; a bilinear magnification is visibly softer and blockier than it.

Where the shade is taken: once per pixel, at the pixel centre, shared by every sample of the
pixel. Coverage stays per sample (image edges are anti-aliased like every other edge), and a
pixel the image covers whole stays one stored colour: this is what keeps image scenes at
pixel rate. It is also what browsers do for nearest (one lookup per output pixel).
"""
from __future__ import annotations

import numpy as np

from .commands import IMAGE_REPEAT, ImageFilter
from .jit import njit, njit_inline
from .mipmap import TEXEL_ONE

NEAREST = int(ImageFilter.NEAREST)
BILINEAR = int(ImageFilter.BILINEAR)
TRILINEAR = int(ImageFilter.TRILINEAR)
REPEAT = IMAGE_REPEAT
_INV_ONE = 1.0 / TEXEL_ONE


@njit_inline
def _index(f, n):
    """A floored coordinate as an index in -1..n, clamped as a float first so that a far
    coordinate never overflows the integer conversion."""
    return int(min(max(f, -1.0), float(n)))


@njit_inline
def _cell(u, v):
    """The texel cell whose centre is at or before (u, v), floored, and the offset into it:
    (i0f, j0f, tx, ty), what the bilinear and bicubic filters read their taps from."""
    fu = u - 0.5
    fv = v - 0.5
    i0f = np.floor(fu)
    j0f = np.floor(fv)
    return i0f, j0f, fu - i0f, fv - j0f


@njit_inline
def _texel(tex_data, k):
    return (float(tex_data[k, 0]), float(tex_data[k, 1]), float(tex_data[k, 2]),
            float(tex_data[k, 3]))


@njit
def _nearest(tex_data, off, w, h, u, v):
    i = min(max(_index(np.floor(u), w), 0), w - 1)
    j = min(max(_index(np.floor(v), h), 0), h - 1)
    return _texel(tex_data, off + j * w + i)


@njit_inline
def _wrap(f, n):
    """A floored coordinate modulo n as an index in 0..n-1 (0 for NaN or infinity)."""
    m = f - float(n) * np.floor(f / float(n))
    if not (m >= 0.0 and m < float(n)):   # rounding to n, or not finite
        m = 0.0
    return int(m)


@njit
def _nearest_wrap(tex_data, off, w, h, u, v):
    return _texel(tex_data, off + _wrap(np.floor(v), h) * w + _wrap(np.floor(u), w))


@njit
def _bicubic_wrap(tex_data, off, w, h, u, v):
    """_bicubic with the texel grid repeating in both directions."""
    i0f, j0f, tx, ty = _cell(u, v)
    # + 2n - 1: the first tap's index, kept non-negative so that % n is a remainder
    cols = _wrapped4(_wrap(i0f, w) + 2 * w - 1, w)
    rows = _wrapped4(_wrap(j0f, h) + 2 * h - 1, h)
    return _mitchell(tex_data, off, w, cols, rows, tx, ty)


@njit
def _sample_wrap(tex_data, off, w, h, f, u, v):
    if f == NEAREST:
        return _nearest_wrap(tex_data, off, w, h, u, v)
    if f == BILINEAR:
        return _bilinear_wrap(tex_data, off, w, h, u, v)
    return _bicubic_wrap(tex_data, off, w, h, u, v)


@njit
def _bilinear_wrap(tex_data, off, w, h, u, v):
    """_bilinear with the texel grid repeating in both directions."""
    i0f, j0f, tx, ty = _cell(u, v)
    i0 = _wrap(i0f, w)
    j0 = _wrap(j0f, h)
    i1 = i0 + 1 if i0 + 1 < w else 0
    j1 = j0 + 1 if j0 + 1 < h else 0
    r0 = off + j0 * w
    r1 = off + j1 * w
    return _lerp4(tex_data, r0 + i0, r0 + i1, r1 + i0, r1 + i1, tx, ty)


@njit
def _lerp4(tex_data, k00, k10, k01, k11, tx, ty):
    """The four channels of texels k00, k10 (the row above), k01, k11 mixed by (tx, ty)."""
    return (_lerp2(tex_data, k00, k10, k01, k11, 0, tx, ty),
            _lerp2(tex_data, k00, k10, k01, k11, 1, tx, ty),
            _lerp2(tex_data, k00, k10, k01, k11, 2, tx, ty),
            _lerp2(tex_data, k00, k10, k01, k11, 3, tx, ty))


@njit
def _lerp2(tex_data, k00, k10, k01, k11, c, tx, ty):
    top = float(tex_data[k00, c]) * (1.0 - tx) + float(tex_data[k10, c]) * tx
    bot = float(tex_data[k01, c]) * (1.0 - tx) + float(tex_data[k11, c]) * tx
    return top * (1.0 - ty) + bot * ty


@njit
def _bilinear(tex_data, off, w, h, u, v):
    """The four texels around (u, v), horizontal then vertical, in raw texel units."""
    i0f, j0f, tx, ty = _cell(u, v)
    ib = _index(i0f, w)
    jb = _index(j0f, h)
    i0 = min(max(ib, 0), w - 1)
    i1 = min(max(ib + 1, 0), w - 1)
    j0 = min(max(jb, 0), h - 1)
    j1 = min(max(jb + 1, 0), h - 1)
    r0 = off + j0 * w
    if tx == 0.0 and ty == 0.0:
        # on a texel centre (an image drawn 1:1 or 2**-l:1 on the pixel grid): the lerps
        # below give this texel, bit for bit (t * 1.0 + t' * 0.0 is t), in a third the time
        return _texel(tex_data, r0 + i0)
    r1 = off + j1 * w
    return _lerp4(tex_data, r0 + i0, r0 + i1, r1 + i0, r1 + i1, tx, ty)


@njit_inline
def _cubic_near(t):
    """Mitchell weight of a tap at distance 1 - t from the sample (t in [0, 1]); the
    polynomial of tiny-skia's bicubic_near, (1 + 9t + 27t^2 - 21t^3) / 18."""
    return ((-21.0 / 18.0 * t + 27.0 / 18.0) * t + 9.0 / 18.0) * t + 1.0 / 18.0


@njit_inline
def _cubic_far(t):
    """Mitchell weight of a tap at distance 2 - t (tiny-skia's bicubic_far): t^2 (7t - 6) / 18."""
    return (t * t) * (7.0 / 18.0 * t - 6.0 / 18.0)


@njit_inline
def _clamped4(b, n):
    """The indices b, b + 1, b + 2, b + 3, each clamped to 0..n-1."""
    return (min(max(b, 0), n - 1), min(max(b + 1, 0), n - 1), min(max(b + 2, 0), n - 1),
            min(max(b + 3, 0), n - 1))


@njit_inline
def _wrapped4(b, n):
    """The indices b, b + 1, b + 2, b + 3 modulo n (b >= 0)."""
    return (b % n, (b + 1) % n, (b + 2) % n, (b + 3) % n)


@njit
def _mitchell(tex_data, off, w, cols, rows, tx, ty):
    """The 4x4 texels at columns `cols` of rows `rows` under the Mitchell filter, (tx, ty)
    being the sample's offset from the second tap; clamped to 0 <= colour <= alpha."""
    wx = (_cubic_far(1.0 - tx), _cubic_near(1.0 - tx), _cubic_near(tx), _cubic_far(tx))
    wy = (_cubic_far(1.0 - ty), _cubic_near(1.0 - ty), _cubic_near(ty), _cubic_far(ty))
    s0 = s1 = s2 = s3 = 0.0
    for j in range(4):
        r = off + rows[j] * w
        q0 = q1 = q2 = q3 = 0.0
        for i in range(4):
            k = r + cols[i]
            q0 += wx[i] * float(tex_data[k, 0])
            q1 += wx[i] * float(tex_data[k, 1])
            q2 += wx[i] * float(tex_data[k, 2])
            q3 += wx[i] * float(tex_data[k, 3])
        s0 += wy[j] * q0
        s1 += wy[j] * q1
        s2 += wy[j] * q2
        s3 += wy[j] * q3
    a = min(max(s3, 0.0), float(TEXEL_ONE))
    return (min(max(s0, 0.0), a), min(max(s1, 0.0), a), min(max(s2, 0.0), a), a)


@njit
def _bicubic(tex_data, off, w, h, u, v):
    """The 4x4 texels around (u, v) under the Mitchell filter, clamped; raw texel units."""
    i0f, j0f, tx, ty = _cell(u, v)
    cols = _clamped4(_index(i0f, w) - 1, w)
    rows = _clamped4(_index(j0f, h) - 1, h)
    return _mitchell(tex_data, off, w, cols, rows, tx, ty)


@njit
def _level(tex_data, tex_info, t, u, v):
    """Bilinear on the level in row t, at level-0 coordinates (u, v)."""
    s = 1.0 / float(1 << tex_info[t, 3])   # exact: a power of two
    return _bilinear(tex_data, tex_info[t, 0], tex_info[t, 1], tex_info[t, 2], u * s, v * s)


@njit
def _trilinear(tex_data, tex_info, t, lod, u, v):
    """Bilinear on level floor(lod) in row t, mixed with the next level by the fraction."""
    c = _level(tex_data, tex_info, t, u, v)
    f = lod - tex_info[t, 3]
    if f > 0.0:
        d = _level(tex_data, tex_info, t + 1, u, v)
        c = (c[0] * (1.0 - f) + d[0] * f, c[1] * (1.0 - f) + d[1] * f,
             c[2] * (1.0 - f) + d[2] * f, c[3] * (1.0 - f) + d[3] * f)
    return c


@njit
def sample_image(tex_data, tex_info, t, inv, filt, lod, opacity, x, y, out):
    """Write the paint colour at screen point (x, y) into out[0:4]."""
    u = inv[0] * x + inv[2] * y + inv[4]
    v = inv[1] * x + inv[3] * y + inv[5]
    k = opacity * _INV_ONE
    if filt >= REPEAT:
        c = _sample_wrap(tex_data, tex_info[t, 0], tex_info[t, 1], tex_info[t, 2],
                         filt - REPEAT, u, v)
    elif filt == NEAREST:
        c = _nearest(tex_data, tex_info[t, 0], tex_info[t, 1], tex_info[t, 2], u, v)
    elif filt == BILINEAR:
        c = _level(tex_data, tex_info, t, u, v)
    elif lod < 0.0:   # magnifying: row t is level 0
        c = _bicubic(tex_data, tex_info[t, 0], tex_info[t, 1], tex_info[t, 2], u, v)
    else:
        c = _trilinear(tex_data, tex_info, t, lod, u, v)
    out[0] = c[0] * k
    out[1] = c[1] * k
    out[2] = c[2] * k
    out[3] = c[3] * k


@njit
def sample_image_row(tex_data, tex_info, t, inv, filt, lod, opacity, x0, y, n, out):
    """out[:, i] = the paint colour at the centre of pixel (x0 + i, y), for i < n: what
    sample_image gives at (x0 + i + 0.5, y + 0.5), bit for bit. The filter is chosen once for
    the row, and each row loop is its own function calling one sampler, which the compiler
    then inlines: a loop that can reach two samplers ran 1.5-2x slower (measured: 37 and 48
    against 24 ns a pixel for bilinear)."""
    k = opacity * _INV_ONE
    yc = y + 0.5
    if filt >= REPEAT:
        _row_wrap(tex_data, tex_info, t, inv, filt - REPEAT, k, x0, yc, n, out)
    elif filt == NEAREST:
        _row_nearest(tex_data, tex_info, t, inv, k, x0, yc, n, out)
    elif filt == BILINEAR:
        _row_level(tex_data, tex_info, t, inv, k, x0, yc, n, out)
    elif lod < 0.0:
        _row_bicubic(tex_data, tex_info, t, inv, k, x0, yc, n, out)
    elif lod - tex_info[t, 3] > 0.0:
        _row_trilinear(tex_data, tex_info, t, inv, lod, k, x0, yc, n, out)
    else:   # an exact level: _trilinear reads that level alone
        _row_level(tex_data, tex_info, t, inv, k, x0, yc, n, out)


@njit
def _store(out, i, c, k):
    out[0, i] = c[0] * k
    out[1, i] = c[1] * k
    out[2, i] = c[2] * k
    out[3, i] = c[3] * k


# The row loops: (u, v) computed as in sample_image, term by term in the same order. One
# loop per filter on purpose: each inlines its own sampler (24 ns a pixel, against 52 ns
# for one loop that branches to the filter, measured on d_image8x's tiles).
@njit
def _row_nearest(tex_data, tex_info, t, inv, k, x0, yc, n, out):
    uy = inv[2] * yc
    vy = inv[3] * yc
    off, w, h = tex_info[t, 0], tex_info[t, 1], tex_info[t, 2]
    for i in range(n):
        xc = (x0 + i) + 0.5
        _store(out, i, _nearest(tex_data, off, w, h, inv[0] * xc + uy + inv[4],
                                inv[1] * xc + vy + inv[5]), k)


@njit
def _row_level(tex_data, tex_info, t, inv, k, x0, yc, n, out):
    uy = inv[2] * yc
    vy = inv[3] * yc
    for i in range(n):
        xc = (x0 + i) + 0.5
        _store(out, i, _level(tex_data, tex_info, t, inv[0] * xc + uy + inv[4],
                              inv[1] * xc + vy + inv[5]), k)


@njit
def _row_bicubic(tex_data, tex_info, t, inv, k, x0, yc, n, out):
    uy = inv[2] * yc
    vy = inv[3] * yc
    off, w, h = tex_info[t, 0], tex_info[t, 1], tex_info[t, 2]
    for i in range(n):
        xc = (x0 + i) + 0.5
        _store(out, i, _bicubic(tex_data, off, w, h, inv[0] * xc + uy + inv[4],
                                inv[1] * xc + vy + inv[5]), k)


@njit
def _row_trilinear(tex_data, tex_info, t, inv, lod, k, x0, yc, n, out):
    uy = inv[2] * yc
    vy = inv[3] * yc
    for i in range(n):
        xc = (x0 + i) + 0.5
        _store(out, i, _trilinear(tex_data, tex_info, t, lod, inv[0] * xc + uy + inv[4],
                                  inv[1] * xc + vy + inv[5]), k)


@njit
def _row_wrap(tex_data, tex_info, t, inv, f, k, x0, yc, n, out):
    """A repeating pattern's row (one loop for its three filters: patterns are rare)."""
    uy = inv[2] * yc
    vy = inv[3] * yc
    off, w, h = tex_info[t, 0], tex_info[t, 1], tex_info[t, 2]
    for i in range(n):
        xc = (x0 + i) + 0.5
        _store(out, i, _sample_wrap(tex_data, off, w, h, f, inv[0] * xc + uy + inv[4],
                                    inv[1] * xc + vy + inv[5]), k)
