"""Obviously correct twins of the kernels, in plain numpy and Python loops.

Input: a `SetupScene` (the snapped screen-space contract) and the render settings.
Output: what the fast kernels must produce, bit for bit:
- `inside_samples`: per-sample point-in-triangle with the top-left rule, from first
  principles (orientation, edge functions, the (+eps, +eps^2) nudge);
- `edge_winding`: per-sample winding numbers of PATH edges, by counting each edge's
  crossing of the sample's row at or left of it (rows half-open [top, bottom));
- `hairline_coverage`: a hairline's pixels from the exact line, column by column;
- `naive_bins`: every (tile, triangle) pair tested sample by sample;
- `naive_render`: a full-frame W*N x H*N sample buffer, every draw blended per sample, layers
  composited per sample (source-over, the blend modes, clip and luminance masks);
- `gradient_colors`: a gradient paint at pixel centres, solved per pixel in plain numpy;
- `plain_base64`: base64 text read six bits a character, or None where it is not plain;
- `place_glyphs`: cached glyphs' contours placed instance by instance, each as its ring of
  edges, an instance dropped when its placed box lies beyond a side of the keep box;
- `screen_segments`: hairline segments clipped (Liang-Barsky), snapped and boxed in whole
  numpy arrays, a step at a time;
- `union_bbox`: each draw's box grown by its rows' boxes, by numpy's reduceat over runs.
"""
from __future__ import annotations

import math
from fractions import Fraction

import numpy as np

from tilerast import color
from tilerast.bin import tile_grid
from tilerast.commands import Composite, Op, PaintKind, Rule
from tilerast.limits import FIXED_ONE


def sample_lattice(width: int, height: int, n: int):
    """Lattice coordinates (1/(FIXED_ONE*n) px) of every sample, shape (H*n, W*n)."""
    gx = np.arange(width * n, dtype=np.int64)
    gy = np.arange(height * n, dtype=np.int64)
    px = (gx // n) * FIXED_ONE * n + (gx % n) * FIXED_ONE + FIXED_ONE // 2
    py = (gy // n) * FIXED_ONE * n + (gy % n) * FIXED_ONE + FIXED_ONE // 2
    return np.meshgrid(px, py)


def inside_samples(xy: np.ndarray, n: int, px: np.ndarray, py: np.ndarray) -> np.ndarray:
    """Boolean mask of lattice points inside triangle xy (fixed point, 1/FIXED_ONE px)."""
    v = [(int(xy[2 * i]) * n, int(xy[2 * i + 1]) * n) for i in range(3)]
    area = (v[1][0] - v[0][0]) * (v[2][1] - v[0][1]) - (v[2][0] - v[0][0]) * (v[1][1] - v[0][1])
    if area == 0:
        return np.zeros(px.shape, bool)
    if area < 0:
        v = [v[0], v[2], v[1]]  # make the triangle counter-clockwise in the E > 0 sense
    mask = np.ones(px.shape, bool)
    for i in range(3):
        (ax, ay), (bx, by) = v[i], v[(i + 1) % 3]
        e = (bx - ax) * (py - ay) - (by - ay) * (px - ax)
        # inward normal of E: (dE/dx, dE/dy) = (-(by - ay), bx - ax)
        nx, ny = -(by - ay), bx - ax
        owns_edge = nx > 0 or (nx == 0 and ny > 0)
        mask &= (e > 0) | ((e == 0) if owns_edge else False)
    return mask


def inside_pixel_centres(xy: np.ndarray, n: int, width: int, height: int) -> np.ndarray:
    """ALIASED coverage: the pixel-centre test, repeated over the pixel's N*N samples."""
    px, py = sample_lattice(width, height, 1)  # pixel centres in 1/FIXED_ONE px
    centre = inside_samples(xy, n, px * n, py * n)
    return np.repeat(np.repeat(centre, n, axis=0), n, axis=1)


def edge_winding(edge_fx: np.ndarray, n: int, px: np.ndarray, py: np.ndarray) -> np.ndarray:
    """Winding number at every lattice point from directed edges (x0, y0, x1, y1), fixed
    point: an edge counts +1 (downwards) or -1 (upwards) where the point's row lies in
    [top, bottom) of the edge and the edge crosses that row at or left of the point. Exact
    integers: x_cross <= x  <=>  x0*dy + (y - y0)*dx <= x*dy with dy > 0."""
    wind = np.zeros(px.shape, np.int64)
    for x0, y0, x1, y1 in (np.asarray(edge_fx, np.int64) * n).tolist():
        sign = 1
        if y0 > y1:
            x0, y0, x1, y1, sign = x1, y1, x0, y0, -1
        if y0 == y1:
            continue
        rows = (py >= y0) & (py < y1)
        dx, dy = x1 - x0, y1 - y0
        left = x0 * dy + (py - y0) * dx <= px * dy
        wind += np.where(rows & left, sign, 0)
    return wind


def hairline_coverage(seg, aliased: bool) -> list[tuple[int, int, float]]:
    """The pixels one hairline segment (fixed point) covers, column by column from the exact
    line: (x, y, coverage). Anti-aliased: the column's overlap with the segment split between
    the two rows whose centres bracket the line at the column centre (Wu's box filter);
    aliased: coverage 1 for the row the line crosses at each column centre inside [u0, u1)."""
    x0, y0, x1, y1 = (int(v) for v in seg)
    x_major = abs(x1 - x0) >= abs(y1 - y0)
    u0, v0, u1, v1 = (x0, y0, x1, y1) if x_major else (y0, x0, y1, x1)
    if u1 < u0:
        u0, v0, u1, v1 = u1, v1, u0, v0
    f1 = FIXED_ONE
    out = []

    def put(u, v, a):
        out.append((u, v, a) if x_major else (v, u, a))

    for i in range(u0 // f1 - 1, u1 // f1 + 2):   # every column near the segment
        centre = Fraction(2 * i + 1, 2) * f1
        v = v0 + Fraction(v1 - v0, u1 - u0) * (centre - u0)
        if aliased:
            if u0 <= centre < u1:
                put(i, math.floor(v / f1), 1.0)
            continue
        h = max(0, min(u1, (i + 1) * f1) - max(u0, i * f1)) / f1
        if h == 0:
            continue
        t = float(v / f1 - Fraction(1, 2))   # one rounding, as the kernel's division
        j = math.floor(t)
        put(i, j, h * (1.0 - (t - j)))
        put(i, j + 1, h * (t - j))
    return out


def naive_bins(sc, width: int, height: int, tile_size: int, n: int) -> list[list[int]]:
    """Per tile, the sorted entries tri*2 + full, from per-sample tests over the tile."""
    tiles_x, tiles_y = tile_grid(width, height, tile_size)
    px, py = sample_lattice(width, height, n)
    bins: list[list[int]] = [[] for _ in range(tiles_x * tiles_y)]
    for t, xy in enumerate(sc.tri_xy):
        inside = inside_samples(xy, n, px, py)
        for ty in range(tiles_y):
            for tx in range(tiles_x):
                m = inside[ty * tile_size * n:(ty + 1) * tile_size * n,
                           tx * tile_size * n:(tx + 1) * tile_size * n]
                if m.any():
                    bins[ty * tiles_x + tx].append(t * 2 + int(m.all()))
    return bins


def _texture_level(sc, row: int) -> tuple[np.ndarray, int]:
    off, w, h, level = (int(v) for v in sc.tex_info[row])
    return sc.tex_data[off:off + w * h].reshape(h, w, 4).astype(np.float64), level


def _bilinear_level(tex: np.ndarray, u: np.ndarray, v: np.ndarray) -> np.ndarray:
    """The four texels around (u, v), horizontal then vertical, clamped to the edge."""
    h, w = tex.shape[:2]
    fu, fv = u - 0.5, v - 0.5
    i0f, j0f = np.floor(fu), np.floor(fv)
    tx, ty = (fu - i0f)[..., None], (fv - j0f)[..., None]
    ib = np.clip(i0f, -1, w).astype(np.int64)
    jb = np.clip(j0f, -1, h).astype(np.int64)
    i0, i1 = np.clip(ib, 0, w - 1), np.clip(ib + 1, 0, w - 1)
    j0, j1 = np.clip(jb, 0, h - 1), np.clip(jb + 1, 0, h - 1)
    top = tex[j0, i0] * (1.0 - tx) + tex[j0, i1] * tx
    bot = tex[j1, i0] * (1.0 - tx) + tex[j1, i1] * tx
    return top * (1.0 - ty) + bot * ty


def _mitchell_weights(t: np.ndarray) -> list[np.ndarray]:
    """Mitchell-Netravali (B = C = 1/3) weights of the taps at distances 1 + t, t, 1 - t,
    2 - t from a sample t past its left texel centre: the cubic's two pieces, written out
    as tiny-skia writes them (near: (1 + 9s + 27s^2 - 21s^3) / 18, far: s^2 (7s - 6) / 18)."""
    def near(s):
        return ((-21.0 / 18.0 * s + 27.0 / 18.0) * s + 9.0 / 18.0) * s + 1.0 / 18.0

    def far(s):
        return (s * s) * (7.0 / 18.0 * s - 6.0 / 18.0)
    return [far(1.0 - t), near(1.0 - t), near(t), far(t)]


def _bicubic_level(tex: np.ndarray, u: np.ndarray, v: np.ndarray) -> np.ndarray:
    """The 4x4 texels around (u, v), each row weighted along x, then the rows along y,
    clamped to the edge; the result clamped to 0 <= colour <= alpha <= 65535."""
    h, w = tex.shape[:2]
    fu, fv = u - 0.5, v - 0.5
    i0f, j0f = np.floor(fu), np.floor(fv)
    wx = [c[..., None] for c in _mitchell_weights(fu - i0f)]
    wy = [c[..., None] for c in _mitchell_weights(fv - j0f)]
    ib = np.clip(i0f, -1, w).astype(np.int64) - 1
    jb = np.clip(j0f, -1, h).astype(np.int64) - 1
    acc = np.zeros(u.shape + (4,))
    for j in range(4):
        jj = np.clip(jb + j, 0, h - 1)
        row = np.zeros(u.shape + (4,))
        for i in range(4):
            row = row + wx[i] * tex[jj, np.clip(ib + i, 0, w - 1)]
        acc = acc + wy[j] * row
    a = np.clip(acc[..., 3:4], 0.0, 65535.0)
    return np.concatenate([np.minimum(np.maximum(acc[..., :3], 0.0), a), a], axis=-1)


def _image_paint(sc, d: int, width: int, height: int, n: int) -> np.ndarray:
    """Per-pixel image colour at pixel centres, repeated to samples: (H*n, W*n, 4) float32.
    Nearest, bilinear on level 0, or trilinear between level floor(lod) (row t) and the
    next (row t + 1), level l read at (u, v) * 2**-l, and bicubic on level 0 where trilinear
    magnifies (lod < 0); uint16 texels, 1.0 = 65535."""
    inv = sc.draw_inv[d]
    t = int(sc.draw_tex[d])
    x, y = np.meshgrid(np.arange(width) + 0.5, np.arange(height) + 0.5)
    u = inv[0] * x + inv[2] * y + inv[4]
    v = inv[1] * x + inv[3] * y + inv[5]
    k = np.float64(sc.draw_color[d, 3]) * (1.0 / 65535)
    tex, level = _texture_level(sc, t)
    filt = sc.draw_filter[d]
    if filt == 0:
        h, w = tex.shape[:2]
        i = np.clip(np.clip(np.floor(u), -1, w).astype(np.int64), 0, w - 1)
        j = np.clip(np.clip(np.floor(v), -1, h).astype(np.int64), 0, h - 1)
        col = tex[j, i]
    elif filt == 2 and sc.draw_lod[d] < 0:
        col = _bicubic_level(tex, u, v)
    else:
        s = 1.0 / 2 ** level
        col = _bilinear_level(tex, u * s, v * s)
        f = np.float64(sc.draw_lod[d]) - level
        if filt == 2 and f > 0:
            tex1, level1 = _texture_level(sc, t + 1)
            s1 = 1.0 / 2 ** level1
            col = col * (1.0 - f) + _bilinear_level(tex1, u * s1, v * s1) * f
    col = (col * k).astype(np.float32)
    return np.repeat(np.repeat(col, n, axis=0), n, axis=1)


def _radial_t(u, v, cx, cy, r0):
    """Per point, the largest t with |(u, v) - t c| = r0 + t (1 - r0) >= 0 (NaN: none),
    from the two roots of a t^2 - 2 b t + c = 0 (or the one of 2 b t = c when a is 0)."""
    dr = 1.0 - r0
    a = cx * cx + cy * cy - dr * dr
    b = u * cx + v * cy + r0 * dr
    c = u * u + v * v - r0 * r0
    def ok(t):   # NaN fails the test, as in the kernel
        with np.errstate(invalid="ignore"):
            return r0 + t * dr >= 0.0
    if abs(a) < 1e-12:
        with np.errstate(divide="ignore", invalid="ignore"):
            t = np.where(b != 0.0, c / (2.0 * np.where(b != 0.0, b, 1.0)), np.nan)
        return np.where(ok(t), t, np.nan)
    disc = b * b - a * c
    root = np.sqrt(np.maximum(disc, 0.0))
    q = b + np.copysign(root, b)
    t0 = q / a
    with np.errstate(divide="ignore", invalid="ignore"):
        t1 = np.where(q != 0.0, c / np.where(q != 0.0, q, 1.0), t0)
    hi, lo = np.maximum(t0, t1), np.minimum(t0, t1)
    t = np.where(ok(hi), hi, np.where(ok(lo), lo, np.nan))
    return np.where(disc < 0.0, np.nan, t)


def gradient_colors(sc, d: int, width: int, height: int) -> np.ndarray:
    """A LINEAR / RADIAL draw's premultiplied colour at every pixel centre, (H, W, 4) float32:
    screen -> unit space, t (x, or the two-circle root), spread, then linear interpolation
    between the two ramp texels around t (uint16 texels, 1.0 = 65535) times the opacity."""
    inv = sc.draw_inv[d]
    cx, cy, r0, spread = sc.draw_grad[d]
    x, y = np.meshgrid(np.arange(width) + 0.5, np.arange(height) + 0.5)
    u = inv[0] * x + inv[2] * y + inv[4]
    v = inv[1] * x + inv[3] * y + inv[5]
    t = _radial_t(u, v, cx, cy, r0) if sc.draw_kind[d] == PaintKind.RADIAL else u
    none = np.isnan(t) | ((sc.draw_kind[d] == PaintKind.RADIAL) & ~np.isfinite(t))
    with np.errstate(invalid="ignore"):
        if spread == 0:      # pad
            t = np.clip(t, 0.0, 1.0)
        elif spread == 1:    # reflect
            m = t - 2.0 * np.floor(t * 0.5)
            t = np.where(m > 1.0, 2.0 - m, m)
        else:                # repeat
            t = t - np.floor(t)
    t = np.where(np.isfinite(t), t, 0.0)
    off, w = int(sc.tex_info[sc.draw_tex[d], 0]), int(sc.tex_info[sc.draw_tex[d], 1])
    ramp = sc.tex_data[off:off + w].astype(np.float64)
    s = t * (w - 1)
    i = np.clip(np.floor(s).astype(np.int64), 0, w - 2)
    f = (s - i)[..., None]
    col = (ramp[i] * (1.0 - f) + ramp[i + 1] * f) * (np.float64(sc.draw_color[d, 3])
                                                      * (1.0 / 65535))
    col[none] = 0.0
    return col.astype(np.float32)


def _over(src: np.ndarray, dst: np.ndarray) -> np.ndarray:
    one = np.float32(1.0)
    return (src + dst * (one - src[..., 3:4])).astype(np.float32)


def _paint_samples(sc, d: int, width: int, height: int, n: int) -> np.ndarray:
    """Draw d's paint at every sample (shaded at the pixel centre, as the kernels do)."""
    if sc.draw_kind[d] == PaintKind.IMAGE and sc.draw_tex[d] >= 0:
        return _image_paint(sc, d, width, height, n)
    if sc.draw_kind[d] in (PaintKind.LINEAR, PaintKind.RADIAL) and sc.draw_tex[d] >= 0:
        return np.repeat(np.repeat(gradient_colors(sc, d, width, height), n, axis=0), n, axis=1)
    return np.broadcast_to(sc.draw_color[d], (height * n, width * n, 4))


def naive_render(sc, width: int, height: int, n: int, color_space: str,
                 background=(0.0, 0.0, 0.0, 0.0)) -> np.ndarray:
    px, py = sample_lattice(width, height, n)
    bg = color.to_blend_space(np.array([background]), color_space)[0]
    layers = [np.broadcast_to(bg, (height * n, width * n, 4)).astype(np.float32)]
    for d, op in enumerate(sc.draw_op):
        if op == Op.PUSH_LAYER:
            layers.append(np.zeros((height * n, width * n, 4), np.float32))
            continue
        if op == Op.POP_LAYER:
            mode = int(sc.draw_rule[d])
            if mode >= Composite.CLIP:
                f = mask_factor(layers.pop(), mode, color.encode_lut(color_space))
                layers[-1] = (layers[-1] * f[..., None]).astype(np.float32)
                continue
            src = (layers.pop() * sc.draw_opacity[d]).astype(np.float32)
            layers[-1] = _over(src, layers[-1]) if mode == 0 else blend(mode, src, layers[-1])
            continue
        paint = _paint_samples(sc, d, width, height, n)
        top = layers[-1]
        if op == Op.HAIRLINE:
            cov = np.zeros((height, width), np.float32)
            for s in np.flatnonzero(sc.seg_draw == d):
                for x, y, a in hairline_coverage(sc.seg_fx[s], bool(sc.draw_flags[d] & 1)):
                    if a > 0 and 0 <= x < width and 0 <= y < height:
                        cov[y, x] = np.float32(cov[y, x] + np.float32(a))
            alpha = np.repeat(np.repeat(np.minimum(cov, np.float32(1.0)), n, axis=0), n, axis=1)
            hit = alpha > 0
            top[hit] = _over((paint * alpha[..., None])[hit], top[hit])
            continue
        wind = np.zeros((height * n, width * n), np.int64)
        if op == Op.PATH:
            edges = sc.edge_fx[sc.edge_draw == d]
            if sc.draw_flags[d] & 1:   # aliased: the pixel centre decides for all samples
                cx, cy = sample_lattice(width, height, 1)
                centre = edge_winding(edges, 1, cx, cy)
                wind = np.repeat(np.repeat(centre, n, axis=0), n, axis=1)
            else:
                wind = edge_winding(edges, n, px, py)
        for t in np.flatnonzero(sc.tri_draw == d):
            if sc.draw_flags[d] & 1:
                inside = inside_pixel_centres(sc.tri_xy[t], n, width, height)
            else:
                inside = inside_samples(sc.tri_xy[t], n, px, py)
            wind += inside * int(sc.tri_sign[t])
        cov = (wind & 1) != 0 if sc.draw_rule[d] == Rule.EVENODD else wind != 0
        top[cov] = _over(paint[cov], top[cov])
    return resolve(layers[0], width, height, n, color_space)


def mask_factor(mask: np.ndarray, mode: int, lut: np.ndarray) -> np.ndarray:
    """Per sample, what a mask layer multiplies by: its alpha (CLIP), or the luminance of
    its straight colour's 8-bit sRGB codes (coefficients 0.2125, 0.7154, 0.0721) times it."""
    a = mask[..., 3].astype(np.float64)
    if mode == Composite.CLIP:
        return mask[..., 3]
    top = len(lut) - 1
    with np.errstate(divide="ignore", invalid="ignore"):
        inv = np.where(a > 0, 1.0 / a, 0.0)
    codes = [lut[np.minimum(top, (mask[..., c].astype(np.float64) * inv * top + 0.5)
                            .astype(np.int64))].astype(np.float64) for c in range(3)]
    luma = (0.2125 * codes[0] + 0.7154 * codes[1] + 0.0721 * codes[2]) / 255.0
    return np.where(a > 0, (np.minimum(1.0, luma) * a).astype(np.float32), mask[..., 3])


def _separable(mode: int, cb: np.ndarray, cs: np.ndarray) -> np.ndarray:
    """CSS compositing's B(Cb, Cs) for the separable modes, elementwise."""
    m = Composite(mode)
    with np.errstate(divide="ignore", invalid="ignore"):
        if m == Composite.MULTIPLY:
            return cb * cs
        if m == Composite.SCREEN:
            return cb + cs - cb * cs
        if m in (Composite.HARD_LIGHT, Composite.OVERLAY):
            a, b = (cb, cs) if m == Composite.HARD_LIGHT else (cs, cb)   # b decides
            t = 2.0 * b - 1.0
            return np.where(b <= 0.5, a * 2.0 * b, a + t - a * t)
        if m == Composite.DARKEN:
            return np.minimum(cb, cs)
        if m == Composite.LIGHTEN:
            return np.maximum(cb, cs)
        if m == Composite.COLOR_DODGE:
            return np.where(cb == 0.0, 0.0, np.where(cs >= 1.0, 1.0,
                                                     np.minimum(1.0, cb / (1.0 - cs))))
        if m == Composite.COLOR_BURN:
            return np.where(cb >= 1.0, 1.0, np.where(cs <= 0.0, 0.0,
                                                     1.0 - np.minimum(1.0, (1.0 - cb) / cs)))
        if m == Composite.SOFT_LIGHT:
            d = np.where(cb <= 0.25, ((16.0 * cb - 12.0) * cb + 4.0) * cb, np.sqrt(cb))
            return np.where(cs <= 0.5, cb - (1.0 - 2.0 * cs) * cb * (1.0 - cb),
                            cb + (2.0 * cs - 1.0) * (d - cb))
        if m == Composite.DIFFERENCE:
            return np.abs(cb - cs)
        return cb + cs - 2.0 * cb * cs


def _lum(c):
    return 0.3 * c[..., 0] + 0.59 * c[..., 1] + 0.11 * c[..., 2]


def _set_lum(c, lum):
    """SetLum with ClipColor (its min and max taken once, before either step)."""
    c = c + (lum - _lum(c))[..., None]
    lo, hi, l = c.min(axis=-1), c.max(axis=-1), _lum(c)
    with np.errstate(divide="ignore", invalid="ignore"):
        s = np.where(l != lo, l / (l - lo), 0.0)
        c = np.where((lo < 0.0)[..., None], l[..., None] + (c - l[..., None]) * s[..., None], c)
        s = np.where(hi != l, (1.0 - l) / (hi - l), 0.0)
        return np.where((hi > 1.0)[..., None], l[..., None] + (c - l[..., None]) * s[..., None],
                        c)


def _set_sat(c, sat):
    lo, hi = c.min(axis=-1)[..., None], c.max(axis=-1)[..., None]
    with np.errstate(divide="ignore", invalid="ignore"):
        return np.where(hi <= lo, 0.0, (c - lo) * sat[..., None] / (hi - lo))


def blend(mode: int, src: np.ndarray, dst: np.ndarray) -> np.ndarray:
    """Premultiplied src blended onto dst by a CSS blend mode, per sample."""
    sa = src[..., 3:4].astype(np.float64)
    da = dst[..., 3:4].astype(np.float64)
    with np.errstate(divide="ignore", invalid="ignore"):
        cs = np.where(sa > 0, src[..., :3] / sa, 0.0)
        cb = np.where(da > 0, dst[..., :3] / da, 0.0)
    m = Composite(mode)
    if m <= Composite.EXCLUSION:
        b = _separable(mode, cb, cs)
    elif m in (Composite.HUE, Composite.SATURATION):
        hs, ls = (cs, cb) if m == Composite.HUE else (cb, cs)
        b = _set_lum(_set_sat(hs, ls.max(axis=-1) - ls.min(axis=-1)), _lum(cb))
    elif m == Composite.COLOR:
        b = _set_lum(cs, _lum(cb))
    else:
        b = _set_lum(cb, _lum(cs))
    rgb = (1.0 - da) * src[..., :3] + (1.0 - sa) * dst[..., :3] + sa * da * b
    out = np.concatenate([rgb, sa + da - sa * da], axis=-1).astype(np.float32)
    return np.where(sa > 0, out, dst).astype(np.float32)


def resolve(samples: np.ndarray, width: int, height: int, n: int, color_space: str) -> np.ndarray:
    acc = np.zeros((height, width, 4), np.float64)
    for sy in range(n):
        for sx in range(n):
            acc += samples[sy::n, sx::n].astype(np.float64)
    mean = acc / (n * n)
    lut = color.encode_lut(color_space)
    out = np.zeros((height, width, 4), np.uint8)
    a = mean[..., 3]
    ok = a > 0
    inv = np.zeros_like(a)
    inv[ok] = 1.0 / a[ok]
    s = np.clip(mean[..., :3] * inv[..., None], 0.0, 1.0)
    rgb = lut[(s * (len(lut) - 1) + 0.5).astype(np.int64)]
    out[..., :3] = np.where(ok[..., None], rgb, 0)
    out[..., 3] = np.where(ok, (np.minimum(a, 1.0) * 255.0 + 0.5).astype(np.int64), 0)
    return out


def plain_base64(text: bytes) -> bytes | None:
    """The bits of the alphabet characters, whitespace skipped, then whole bytes; None for any
    other character, '=' before the end, or a length or padding that base64 does not allow."""
    alphabet = b"ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/"
    body = bytes(c for c in text if c not in b" \t\n\r\f\v")
    data = body.rstrip(b"=")
    pads = len(body) - len(data)
    if any(c not in alphabet for c in data) or len(data) % 4 == 1:
        return None
    if pads > {0: 0, 2: 2, 3: 1}[len(data) % 4]:
        return None
    bits = "".join(format(alphabet.index(c), "06b") for c in data)
    return bytes(int(bits[i:i + 8], 2) for i in range(0, len(bits) - 7, 8))


def place_glyphs(points, starts, first, box, glyph, xf, sstart, keep):
    """frontend.glyph_place.place_glyphs, one instance and one contour at a time."""
    counts, out, edges = [], [], []
    for s in range(len(sstart) - 1):
        n = 0
        for i in range(sstart[s], sstart[s + 1]):
            g = glyph[i]
            a, b, c, d, e, f = xf[i]
            x0, y0, x1, y1 = box[g]
            corners = [(a * x + c * y + e, b * x + d * y + f) for x in (x0, x1) for y in (y0, y1)]
            cx = [p[0] for p in corners]
            cy = [p[1] for p in corners]
            if max(cx) < keep[0] or max(cy) < keep[1] or min(cx) > keep[2] or min(cy) > keep[3]:
                continue
            for k in range(first[g], first[g + 1]):
                ring = points[starts[k]:starts[k + 1]]
                m = len(ring)
                out += [(a * x + c * y + e, b * x + d * y + f) for x, y in ring]
                edges += [(n + j, n + (j + 1) % m) for j in range(m)]
                n += m
        counts.append(n)
    return (np.array(counts, np.int64), np.array(out, np.float64).reshape(-1, 2),
            np.array(edges, np.int64).reshape(-1, 2))


def screen_segments(pts, segs, draw, ox: int, oy: int, width: int, height: int):
    """tilerast.setup_edges.segment_pass's (seg_fx, seg_draw, seg_bbox, dropped), by array
    operations: the non-finite dropped, every segment clipped against the four sides at
    once, snapped with numpy's rint and cast, the still ones dropped, the boxes clipped."""
    p = pts[segs].reshape(-1, 4)
    finite = np.isfinite(p).all(axis=1)
    dropped = int((~finite).sum())
    p, draw = p[finite], draw[finite]
    x0, y0, x1, y1 = p[:, 0], p[:, 1], p[:, 2], p[:, 3]
    t0, t1 = np.zeros(len(p)), np.ones(len(p))
    keep = np.ones(len(p), bool)
    with np.errstate(divide="ignore", invalid="ignore", over="ignore"):
        dx, dy = x1 - x0, y1 - y0
        for q, r in ((-dx, x0 - ox), (dx, (ox + width) - x0), (-dy, y0 - oy),
                     (dy, (oy + height) - y0)):
            parallel = q == 0
            keep &= ~(parallel & (r < 0))
            t = r / q
            t0 = np.where(~parallel & (q < 0), np.maximum(t0, t), t0)
            t1 = np.where(~parallel & (q > 0), np.minimum(t1, t), t1)
        keep &= t0 <= t1
        out = np.stack([x0 + t0 * dx, y0 + t0 * dy, x0 + t1 * dx, y0 + t1 * dy], axis=1)
        p, draw = out[keep], draw[keep]
        fx = np.rint(p * FIXED_ONE).astype(np.int64) - np.tile([ox, oy], 2) * FIXED_ONE
    moving = (fx[:, 0] != fx[:, 2]) | (fx[:, 1] != fx[:, 3])
    seg, draw = fx[moving], draw[moving]
    box = np.stack([np.minimum(seg[:, 0], seg[:, 2]) // FIXED_ONE - 1,
                    np.minimum(seg[:, 1], seg[:, 3]) // FIXED_ONE - 1,
                    np.maximum(seg[:, 0], seg[:, 2]) // FIXED_ONE + 2,
                    np.maximum(seg[:, 1], seg[:, 3]) // FIXED_ONE + 2], axis=1)
    box = np.clip(box, 0, [width, height, width, height]).astype(np.int32)
    return seg, draw.astype(np.int32), box, dropped


def union_bbox(bbox, owner, out) -> None:
    """tilerast.setup.union_bbox: out[d] |= the union of the bbox rows whose owner is d
    (`owner` sorted), in place, each run of one owner reduced by numpy."""
    if len(owner) == 0:
        return
    starts = np.flatnonzero(np.r_[True, owner[1:] != owner[:-1]])
    d = owner[starts]
    out[d, 0] = np.minimum(out[d, 0], np.minimum.reduceat(bbox[:, 0], starts))
    out[d, 1] = np.minimum(out[d, 1], np.minimum.reduceat(bbox[:, 1], starts))
    out[d, 2] = np.maximum(out[d, 2], np.maximum.reduceat(bbox[:, 2], starts))
    out[d, 3] = np.maximum(out[d, 3], np.maximum.reduceat(bbox[:, 3], starts))
