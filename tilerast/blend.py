"""Cover and blend: a draw's stencil becomes coverage, its paint is composited source-over.

Input: the tile's `Stencil` after a draw's triangles (winding counts) or hairlines (pixel
coverage) were rasterized, the fill rule and the paint. Output: the tile's `TileState`
updated in place, then the stencil reset.

A tile state stores only what the scene needs:
- `mode[l] == 0`: the whole layer is one colour `const[l]` (an empty tile, or a tile that
  shapes only ever covered whole);
- `mode[l] == 1`: planar colour planes `col[l, c, p]`, one colour per pixel, plus N*N
  samples in `samp` only for pixels whose samples differ (`split[l, p] >= 0` is the block;
  such a pixel's `col` is not read, and blend_run blends it along with its neighbours').
  `split[l, p] <= -2` is a uniform pixel that keeps block -(split + 2) for reuse.
Colours are premultiplied float32 in the blend space. Every sample of a uniform pixel holds
the same value, and blending one value gives one result, so this is exactly what per-sample
supersampling computes. Source-over is `dst = src + dst * (1 - src_a)` everywhere.
"""
from __future__ import annotations

from typing import NamedTuple

import numpy as np

from .commands import PaintKind, Rule
from .jit import njit, njit_inline
from .raster_tri import M_RX0, M_RX1, M_RY0, M_RY1, M_TILE_W, M_TOUCHED
from .gradient import sample_gradient
from .texture import sample_image, sample_image_row

EVENODD = int(Rule.EVENODD)
PAINT_SOLID = int(PaintKind.SOLID)
PAINT_IMAGE = int(PaintKind.IMAGE)


class Paint(NamedTuple):
    """A draw's paint as the cover loops take it (built per draw by tilerast.tile)."""
    kind: int             # PAINT_SOLID, PAINT_IMAGE or a gradient kind (tilerast.gradient)
    color: np.ndarray     # (4,) float32: the colour, premultiplied; an image's opacity in [3]
    tex_data: np.ndarray  # the scene's texel and gradient-stop arena (SetupScene.tex_data)
    tex_info: np.ndarray  # its table of textures (SetupScene.tex_info)
    tex: int              # the image's or gradient's entry in tex_info
    inv: np.ndarray       # the inverse transform, pixel centre to paint space
    filt: int             # the image filter (commands.ImageFilter)
    lod: float            # the mip level of detail
    grad: np.ndarray      # the gradient's geometry and spread


class TileState(NamedTuple):
    mode: np.ndarray    # (L,) int32
    const: np.ndarray   # (L, 4) float32
    col: np.ndarray     # (L, 4, T*T) float32
    split: np.ndarray   # (L, T*T) int32
    nblk: np.ndarray    # (L,) int32
    samp: np.ndarray    # (L, 4, T*T*N*N) float32


def new_tile_state(layers: int, tile_size: int, n: int) -> TileState:
    tt = tile_size * tile_size
    return TileState(np.zeros(layers, np.int32), np.zeros((layers, 4), np.float32),
                     np.zeros((layers, 4, tt), np.float32), np.full((layers, tt), -1, np.int32),
                     np.zeros(layers, np.int32), np.zeros((layers, 4, tt * n * n), np.float32))


@njit_inline
def reset_layer(ts, l, r, g, b, a):
    ts.mode[l] = 0
    ts.const[l, 0] = r
    ts.const[l, 1] = g
    ts.const[l, 2] = b
    ts.const[l, 3] = a


@njit
def materialize(ts, l):
    """Switch layer l from one constant colour to per-pixel planes."""
    if ts.mode[l] == 1:
        return
    for c in range(4):
        ts.col[l, c, :] = ts.const[l, c]
    ts.split[l, :] = -1
    ts.nblk[l] = 0
    ts.mode[l] = 1


@njit_inline
def _over(src, src_a, dst):
    return src + dst * (np.float32(1.0) - src_a)


# The pixel helpers take one layer's arrays (col = ts.col[l], split = ts.split[l],
# samp = ts.samp[l]), hoisted by the caller, and work on a run or a batch of pixels per call:
# each call of a compiled helper that takes arrays costs about 15 ns in reference counting
# (measured: a loop calling a one-pixel blend helper ran at 13-20 ns a pixel, written out at
# 1.7 ns), so per-pixel calls are what the row loops avoid.

@njit_inline
def full_bits(nn):
    """The coverage mask with all N*N sample bits set (N*N <= 64)."""
    return np.uint64(0xFFFFFFFFFFFFFFFF) >> np.uint64(64 - nn)


@njit_inline
def bit_run(first, count):
    """The coverage mask with samples [first, first + count) set (count <= 8: a sample row)."""
    return ((np.uint64(1) << np.uint64(count)) - np.uint64(1)) << np.uint64(first)


@njit
def split_pixel(col, split, samp, nblk, l, p, nn):
    """Give pixel p its own N*N samples (copies of its colour); return the block."""
    s = split[p]
    if s >= 0:
        return s
    if s <= -2:
        b = -(s + 2)
    else:
        b = nblk[l]
        nblk[l] = b + 1
    base = b * nn
    for c in range(4):
        v = col[c, p]
        for k in range(nn):
            samp[c, base + k] = v
    split[p] = b
    return b


@njit
def blend_run(col, split, samp, p0, p1, nn, color):
    """Blend `color` over all N*N samples of whole pixels [p0, p1) of a planar row."""
    # col[c, p], not views col[c]: a view is a reference count taken and dropped. Indices
    # are unsigned: without the negative-index wrap-around the loops vectorize (the same
    # products and sums, lane by lane: the same bits).
    a = color[3]
    ia = np.float32(1.0) - a
    opaque = a == np.float32(1.0)
    # every pixel's colour first, in one vector pass per plane: a split pixel's colour is
    # never read (its samples are), so blending it too is harmless and saves a branch
    for c in range(4):
        v = color[c]
        cu = np.uint64(c)
        for p in range(np.uint64(p0), np.uint64(p1)):
            col[cu, p] = v if opaque else v + col[cu, p] * ia
    # then the split pixels' samples; a run without one (most of a shape's inside) is told
    # by one vector pass over its split entries, not a branch per pixel
    top = np.int32(-1)
    for p in range(np.uint64(p0), np.uint64(p1)):
        top = max(top, split[p])
    if top < 0:
        return
    for p in range(p0, p1):
        s = split[p]
        if s < 0:
            continue
        if opaque:   # covered all over: uniform again; the block is kept for reuse
            split[p] = -(s + 2)
            continue
        k0 = np.uint64(s) * np.uint64(nn)
        for c in range(4):
            v = color[c]
            cu = np.uint64(c)
            for j in range(nn):
                k = k0 + np.uint64(j)
                samp[cu, k] = v + samp[cu, k] * ia


@njit
def blend_pixels(col, split, samp, nblk, l, nn, color, pix, bits, count):
    """Blend `color` over part of pixels pix[:count]: over the samples k of pixel pix[i]
    whose bit (bits[i] >> k) & 1 is set. A uniform pixel gets its own N*N samples, as
    split_pixel gives them, blended as they are written (written out here: a call per pixel
    cost more than the copy)."""
    ia = np.float32(1.0) - color[3]
    one = np.float32(1.0)
    zero = np.float32(0.0)
    for i in range(count):
        p = pix[i]
        m = bits[i]
        s = split[p]
        if s < 0:
            if s <= -2:
                s = -(s + 2)
            else:
                s = nblk[l]
                nblk[l] = s + 1
            # every sample is the pixel's colour: the blended value is one per plane, and
            # each sample is written once, as that or as the colour (one pass, not a copy
            # and then a blend over it: the same arithmetic, so the same bits)
            k0 = np.uint64(s) * np.uint64(nn)
            for c in range(4):
                old = col[c, p]
                new = color[c] + old * ia
                cu = np.uint64(c)
                for j in range(nn):
                    on = (m >> np.uint64(j)) & np.uint64(1)
                    samp[cu, k0 + np.uint64(j)] = new if on else old
            split[p] = s
            continue
        # A sample outside the mask gets 0 + old * 1, which is old (a colour is never -0):
        # arithmetic, not `new if bit else old`, which LLVM makes a masked store (vmaskmovps,
        # slow on this project's benchmark EPYC: 100 ns a pixel so, 58 this way). Unsigned indices,
        # so the loops vectorize (as in blend_run).
        k0 = np.uint64(s) * np.uint64(nn)
        for c in range(4):
            v = color[c]
            cu = np.uint64(c)
            for j in range(nn):
                k = k0 + np.uint64(j)
                on = (m >> np.uint64(j)) & np.uint64(1)
                samp[cu, k] = (v if on else zero) + samp[cu, k] * (ia if on else one)


@njit
def blend_whole_layer(ts, l, tw, th, pitch, nn, color):
    """`color` over every sample of the layer (a shape covering the tile)."""
    a = color[3]
    if ts.mode[l] == 0:
        for c in range(4):
            ts.const[l, c] = _over(color[c], a, ts.const[l, c])
        return
    col = ts.col[l]
    split = ts.split[l]
    samp = ts.samp[l]
    for y in range(th):
        blend_run(col, split, samp, y * pitch, y * pitch + tw, nn, color)


@njit_inline
def covered(w, rule):
    if rule == EVENODD:
        return (w & 1) != 0
    return w != 0


@njit
def _paint_at(paint, px, py, out, shaded):
    """The paint's premultiplied colour at the centre of pixel (px, py), into out (4,).
    shaded=None: the frame's paints are all solid, and the samplers are left out of the
    compile (numba prunes a branch on an argument typed None: tilerast.tile)."""
    kind, color = paint.kind, paint.color
    if shaded is not None and kind == PAINT_IMAGE:
        sample_image(paint.tex_data, paint.tex_info, paint.tex, paint.inv, paint.filt,
                     paint.lod, color[3], px + 0.5, py + 0.5, out)
    elif shaded is not None and kind != PAINT_SOLID:
        sample_gradient(paint.tex_data, paint.tex_info, paint.tex, paint.inv, paint.grad, kind,
                        color[3], px + 0.5, py + 0.5, out)
    else:
        for c in range(4):
            out[c] = color[c]


@njit_inline
def _row_range(row_lo, row_hi, tile_w, y, rx0, rx1):
    """The pixels of row y the cover loop must visit, and the row's extent reset: the touched
    ones, or the whole region when the draw covers the whole tile (rx0 = 0, rx1 = tw then).
    A pixel outside both has no count at all, so it is not covered."""
    lo = row_lo[y]
    hi = row_hi[y]
    row_lo[y] = row_lo.shape[0]
    row_hi[y] = 0
    if tile_w != 0:
        return rx0, rx1
    return lo, max(lo, hi)


@njit_inline
def _split_bits(samp_w, bk, w, rule, nn):
    """The covered samples of a pixel with per-sample counts (block bk), as a bit mask."""
    m = np.uint64(0)
    for k in range(nn):
        if covered(w + samp_w[bk * nn + k], rule):
            m |= np.uint64(1) << np.uint64(k)
    return m


@njit_inline
def _cover_solid(st, ts, l, rule, color, nn, tile_w, rx0, ry0, rx1, ry1, pitch, pix, bits):
    """The region loop for one colour: runs of covered whole pixels are blended by blend_run
    (planar, an opaque colour stored), a row's partly covered pixels by blend_pixels."""
    col = ts.col[l]
    split = ts.split[l]
    samp = ts.samp[l]
    nblk = ts.nblk
    run_w = st.run_w
    pix_w = st.pix_w
    blk_of = st.blk_of
    samp_w = st.samp_w
    row_lo = st.row_lo
    row_hi = st.row_hi
    rp = pitch + 1
    full = full_bits(nn)
    for y in range(ry0, ry1):
        xs, xe = _row_range(row_lo, row_hi, tile_w, y, rx0, rx1)
        run = 0
        q = y * rp
        p0 = y * pitch
        start = -1   # first pixel of the current run of covered whole pixels
        nb = 0       # partly covered pixels of the row, in pix / bits
        for x in range(xs, xe):
            run += run_w[q + x]
            run_w[q + x] = 0
            p = p0 + x
            w = tile_w + pix_w[p] + run
            pix_w[p] = 0
            bk = blk_of[p]
            m = _split_bits(samp_w, bk, w, rule, nn) if bk >= 0 else (
                full if covered(w, rule) else np.uint64(0))
            if m == full:
                if start < 0:
                    start = p
                continue
            if start >= 0:
                blend_run(col, split, samp, start, p, nn, color)
                start = -1
            if m:
                pix[nb] = p
                bits[nb] = m
                nb += 1
        if start >= 0:
            blend_run(col, split, samp, start, p0 + xe, nn, color)
        if nb:   # (each call of a kernel taking arrays costs reference counts)
            blend_pixels(col, split, samp, nblk, l, nn, color, pix, bits, nb)
        run_w[q + xe] = 0   # the end slot of a run that reaches the range's end


@njit_inline
def _cover_image(st, ts, l, rule, paint, nn, tile_w, rect, region, out, pix, bits, shaded):
    """The region loop for an image or gradient paint: shaded once per covered pixel (into
    out (4,)) of region (rx0, ry0, rx1, ry1)."""
    ox, oy, _, _, pitch = rect
    rx0, ry0, rx1, ry1 = region
    rp = pitch + 1
    col = ts.col[l]
    split = ts.split[l]
    samp = ts.samp[l]
    full = full_bits(nn)
    for y in range(ry0, ry1):
        xs, xe = _row_range(st.row_lo, st.row_hi, tile_w, y, rx0, rx1)
        run = 0
        for x in range(xs, xe):
            p = y * pitch + x
            run += st.run_w[y * rp + x]
            st.run_w[y * rp + x] = 0
            w = tile_w + st.pix_w[p] + run
            st.pix_w[p] = 0
            bk = st.blk_of[p]
            if bk < 0 and not covered(w, rule):
                continue
            _paint_at(paint, ox + x, oy + y, out, shaded)
            m = full if bk < 0 else _split_bits(st.samp_w, bk, w, rule, nn)
            if m == full:
                blend_run(col, split, samp, p, p + 1, nn, out)
            else:
                pix[0] = p
                bits[0] = m
                blend_pixels(col, split, samp, ts.nblk, l, nn, out, pix, bits, 1)
        st.run_w[y * rp + xe] = 0


@njit_inline
def _cover_image_tile(ts, l, paint, nn, rect, out):
    """An image over the whole tile: shaded a row at a time (texture.sample_image_row), then
    composited like blend_run, with the planes hoisted as in _cover_solid; out (4,) is
    scratch."""
    ox, oy, tw, th, pitch = rect
    tex_data, tex_info, tex, inv = paint.tex_data, paint.tex_info, paint.tex, paint.inv
    filt, lod, alpha = paint.filt, paint.lod, paint.color[3]
    row = np.empty((4, tw), np.float32)
    col = ts.col[l]
    c0 = col[0]
    c1 = col[1]
    c2 = col[2]
    c3 = col[3]
    split = ts.split[l]
    samp = ts.samp[l]
    for y in range(th):
        sample_image_row(tex_data, tex_info, tex, inv, filt, lod, alpha, ox, oy + y, tw, row)
        p0 = y * pitch
        for x in range(tw):
            p = p0 + x
            if split[p] >= 0:
                for c in range(4):
                    out[c] = row[c, x]
                blend_run(col, split, samp, p, p + 1, nn, out)
                continue
            ia = np.float32(1.0) - row[3, x]
            c0[p] = row[0, x] + c0[p] * ia
            c1[p] = row[1, x] + c1[p] * ia
            c2[p] = row[2, x] + c2[p] * ia
            c3[p] = row[3, x] + c3[p] * ia


@njit
def cover_draw(st, ts, l, rule, paint, n, rect, pix, bits, shaded):
    """Turn the stencil into coverage, blend the paint (a Paint) into layer l, and clear the
    stencil; rect is the tile's (ox, oy, tw, th, pitch) (raster_tri.TileRect). `pix` (T,)
    int32 and `bits` (T,) uint64 are scratch (the tile's: an allocation a call cost more
    than a solid tile's blend). shaded=None: a frame of solid paints (see _paint_at)."""
    ox, oy, tw, th, pitch = rect
    kind, color = paint.kind, paint.color
    nn = n * n
    meta = st.meta
    tile_w = meta[M_TILE_W]
    rx0, ry0, rx1, ry1 = meta[M_RX0], meta[M_RY0], meta[M_RX1], meta[M_RY1]
    if rx0 >= rx1:  # no partial pixels: the tile is covered uniformly
        if tile_w != 0 and covered(tile_w, rule):
            if shaded is not None and kind == PAINT_IMAGE:
                materialize(ts, l)
                _cover_image_tile(ts, l, paint, nn, rect, np.empty(4, np.float32))
            elif shaded is not None and kind != PAINT_SOLID:
                out = np.empty(4, np.float32)
                materialize(ts, l)
                col = ts.col[l]
                split = ts.split[l]
                samp = ts.samp[l]
                for y in range(th):
                    for x in range(tw):
                        _paint_at(paint, ox + x, oy + y, out, shaded)
                        blend_run(col, split, samp, y * pitch + x, y * pitch + x + 1, nn, out)
            else:
                blend_whole_layer(ts, l, tw, th, pitch, nn, color)
    else:
        if tile_w != 0:
            rx0, ry0, rx1, ry1 = 0, 0, tw, th
        materialize(ts, l)
        if shaded is not None and kind != PAINT_SOLID:
            _cover_image(st, ts, l, rule, paint, nn, tile_w, rect, (rx0, ry0, rx1, ry1),
                         np.empty(4, np.float32), pix, bits, shaded)
        else:
            _cover_solid(st, ts, l, rule, color, nn, tile_w, rx0, ry0, rx1, ry1, pitch, pix,
                         bits)
    for i in range(meta[M_TOUCHED]):
        st.blk_of[st.touched[i]] = -1
        st.samp_w[i * nn:(i + 1) * nn] = 0
    meta[M_TOUCHED] = 0
    meta[M_TILE_W] = 0
    meta[M_RX0] = meta[M_RY0] = 1 << 30
    meta[M_RX1] = meta[M_RY1] = 0


@njit
def cover_hairline(st, ts, l, paint, n, rect, shaded):
    """Blend a hairline draw: each pixel it touched gets its paint (a Paint) at the
    accumulated coverage (at most 1) over all its samples; then the coverage is cleared.
    shaded=None: a frame of solid paints (see _paint_at)."""
    ox, oy, _, _, pitch = rect
    nn = n * n
    meta = st.meta
    out = np.empty(4, np.float32)
    one = np.float32(1.0)
    if meta[M_RY0] < meta[M_RY1]:
        materialize(ts, l)
    col = ts.col[l]
    split = ts.split[l]
    samp = ts.samp[l]
    for y in range(meta[M_RY0], meta[M_RY1]):
        # a hairline draw adds no whole-tile winding
        xs, xe = _row_range(st.row_lo, st.row_hi, 0, y, 0, 0)
        for x in range(xs, xe):
            p = y * pitch + x
            a = st.pix_a[p]
            if a == 0:   # between touched pixels of the row
                continue
            st.pix_a[p] = 0
            a = min(a, one)
            _paint_at(paint, ox + x, oy + y, out, shaded)
            for c in range(4):
                out[c] = out[c] * a
            blend_run(col, split, samp, p, p + 1, nn, out)
    meta[M_RX0] = meta[M_RY0] = 1 << 30
    meta[M_RX1] = meta[M_RY1] = 0


@njit
def composite_layer(ts, l, opacity, tw, th, pitch, nn):
    """Pop layer l + 1: composite it with `opacity` over layer l."""
    s = l + 1
    color = np.empty(4, np.float32)
    if ts.mode[s] == 0:
        for c in range(4):
            color[c] = ts.const[s, c] * opacity
        if color[3] != 0 or color[0] != 0 or color[1] != 0 or color[2] != 0:
            blend_whole_layer(ts, l, tw, th, pitch, nn, color)
        return
    materialize(ts, l)
    col = ts.col[l]
    split = ts.split[l]
    samp = ts.samp[l]
    scol = ts.col[s]
    one = np.float32(1.0)
    for y in range(th):
        for x in range(tw):
            p = y * pitch + x
            sb = ts.split[s, p]
            if sb < 0:
                for c in range(4):
                    color[c] = scol[c, p] * opacity
                if color[3] == 0 and color[0] == 0 and color[1] == 0 and color[2] == 0:
                    continue
                if split[p] < 0:   # one colour over one colour: blend_run's arithmetic,
                    a = color[3]   # written out (a call per pixel cost more than the blend)
                    ia = one - a
                    for c in range(4):
                        col[c, p] = color[c] if a == one else color[c] + col[c, p] * ia
                    continue
                blend_run(col, split, samp, p, p + 1, nn, color)
                continue
            db = split_pixel(col, split, samp, ts.nblk, l, p, nn)
            for k in range(nn):
                a = ts.samp[s, 3, sb * nn + k] * opacity
                for c in range(4):
                    v = ts.samp[s, c, sb * nn + k] * opacity
                    samp[c, db * nn + k] = _over(v, a, samp[c, db * nn + k])
