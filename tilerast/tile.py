"""The tile kernel: each tile's bin, in draw order, rasterized, blended and resolved.

Input: tile ids, the `SetupScene`, the `Bins`, this worker's scratch (`Stencil`,
`TileState`) and the output frame. Output: the tiles' pixels in the frame and their counters
(`counts[t] = draws touched, partial triangles, full triangles, segments, CPU cycles`).

The tile walks four sorted lists of its bin at once: triangle entries, segment entries, path
entries and layer entries, always taking the lowest draw id next, so everything is drawn in
the CommandList's order. A FILL draw first accumulates its winding in the stencil (a PATH
draw its edges' winding, tilerast.raster_path), then `cover_draw` blends it; a HAIRLINE
draw accumulates pixel coverage, then `cover_hairline` blends it; PUSH_LAYER / POP_LAYER
open and composite layers (source-over, a blend mode or a mask: tilerast.composite).

`raster_tiles` runs the kernel's variant that has what the frame holds (VARIANTS): on an
empty kernel cache a first render compiles only that part of the call tree.
"""
from __future__ import annotations

import os

import numpy as np

from . import jit
from .blend import PAINT_SOLID, Paint, composite_layer, cover_draw, cover_hairline, reset_layer
from .clock import cycles
from .commands import ALIASED, Op
from .composite import CLIP, apply_mask, blend_layer
from .direct import draw_triangle_direct
from .jit import njit, njit_inline
from .raster_line import raster_segment
from .raster_path import raster_path
from .raster_tri import M_TILE_W, TileRect, raster_triangle
from .resolve import frame_words, resolve_tile

OP_PUSH = int(Op.PUSH_LAYER)
FLAG_ALIASED = ALIASED
BIG = np.iinfo(np.int32).max

# The tile kernel's variants. numba compiles every callee a kernel can reach, taken or not,
# and the whole tree took 24-46 s of a first render on an empty cache, whatever the frame
# drew (bench/RESULTS.md). A feature argument typed None is a compile-time constant: numba
# prunes the branches that test it (`x is not None`) before typing them, so their callees are
# never compiled. The features, in the kernel's argument order: triangle entries, hairline
# segments, image or gradient paints, layers (groups, clips, masks, blend modes).
FEATURES = ("tris", "hairlines", "shaded", "layers")
# What a frame holds rounds up to the first of these that has it all, cheapest first (none
# has all of a later one's features): six compiled variants at most, not one per combination
# (sixteen), and the last has every feature, the kernel `tilerast compile` builds and the
# compiled module serves. Hairlines (raster_line, cover_hairline: 3-4 s of a first render's
# compile) are a variant's only when the frame draws them: images and thick strokes are
# triangles and paths.
VARIANTS = ((False, False, False, False),   # solid fills of paths (a_rect, e_xform, text)
            (True, False, False, False),    # + triangles (b_tris10k)
            (True, True, False, False),     # + triangles and hairlines (f_tigerlike)
            (True, False, True, False),     # + triangles, images and gradients (d_image8x)
            (True, True, True, False),      # + all three
            (True, True, True, True))       # + layers: the full kernel
FULL = VARIANTS[-1]
_called: set = set()   # the variants this process called (and so compiled or loaded)
# A file in numba's cache folder for these sources, written once the full variant is in it:
# from then on every frame takes it (a load, not one more variant's compile).
FULL_MARK = "tile_kernel_full"


@njit_inline
def _lone_partial(sc, bins, ti, te, d):
    """The draw's only entry in this tile is entry ti, and it covers the tile in part."""
    if bins.tri_ids[ti] & 1:
        return False
    return ti + 1 >= te or sc.tri_draw[bins.tri_ids[ti + 1] >> 1] != d


@njit_inline
def _paint(sc, d):
    """Draw d's paint, as the cover loops take it. The texture row as int64, the type of the
    next level's row (t + 1) and of a row passed from Python: the samplers are compiled for
    one type, not for both."""
    return Paint(sc.draw_kind[d], sc.draw_color[d], sc.tex_data, sc.tex_info,
                 np.int64(sc.draw_tex[d]), sc.draw_inv[d], sc.draw_filter[d], sc.draw_lod[d],
                 sc.draw_grad[d])


@njit_inline
def tile_scratch(tile_size, n, out):
    """A tile's scratch arrays, made once per run of tiles (allocations per tile cost a
    microsecond a tile): edge functions, a row's partly covered pixels and their coverage
    bits (blend_pixels), a sample row's and a pixel's winding numbers, a row's colours and
    codes, and the frame `out` as words (resolve_tile)."""
    return (np.empty((3, 3), np.int64), np.empty(tile_size, np.int32),
            np.empty(tile_size, np.uint64), np.empty(n, np.int64), np.empty(n * n, np.int64),
            np.empty((4, tile_size), np.float64), np.empty((4, tile_size), np.int32),
            frame_words(out))


@njit
def raster_tiles_kernel(tiles, sc, bins, st, ts, n, tile_size, width, height, background, lut,
                        out, counts, row0, tris, hairlines, shaded, layers):
    """Tiles `tiles` of the width x height frame, one after the other; their pixels go to
    out's rows from frame row row0 on (0: `out` is the frame; a band's first row: `out` holds
    that band, tilerast.band). The one tile kernel, for in-process runs, pool workers, bands
    and the pixel inspector: numba compiles and optimizes a kernel's whole call tree with it,
    so each entry of its own would be that tree once more. `tris`, `hairlines`, `shaded`,
    `layers`: True, or None where the frame has no such entries (see raster_tiles)."""
    edges, pix, bits, wrow, wvals, rgba, codes, words = tile_scratch(tile_size, n, out)
    tiles_x = (width + tile_size - 1) // tile_size
    pitch = tile_size
    nn = n * n
    for i in range(tiles.shape[0]):
        t = tiles[i]
        start = cycles()
        ox = (t % tiles_x) * tile_size
        oy = (t // tiles_x) * tile_size
        tw = min(tile_size, width - ox)
        th = min(tile_size, height - oy)
        rect = TileRect(ox, oy, tw, th, pitch)
        # typed int64 from the start: numba compiles a callee once per argument type it
        # sees while typing, and a depth first typed Literal[int](0) compiled every layer
        # kernel twice
        depth = np.int64(0)
        reset_layer(ts, depth, background[0], background[1], background[2], background[3])
        ti = bins.tri_off[t]
        te = bins.tri_off[t + 1]
        si = bins.seg_off[t]
        se = bins.seg_off[t + 1]
        li = bins.layer_off[t]
        le = bins.layer_off[t + 1]
        pi = bins.path_off[t]
        pe = bins.path_off[t + 1]
        ndraws = 0
        npartial = 0
        nfull = 0
        while True:
            dt = sc.tri_draw[bins.tri_ids[ti] >> 1] if tris is not None and ti < te else BIG
            # a feature left out of the kernel (None) has no entries to take: the bins are
            # the frame's, and raster_tiles picks a variant with every feature they hold
            ds = sc.seg_draw[bins.seg_ids[si]] if hairlines is not None and si < se else BIG
            dl = bins.layer_ids[li] if layers is not None and li < le else BIG
            dp = bins.ent_draw[bins.path_ent[pi]] if pi < pe else BIG
            d = min(min(dt, dp), min(ds, dl))
            if d == BIG:
                break
            ndraws += 1
            if layers is not None and d == dl:
                li += 1
                if sc.draw_op[d] == OP_PUSH:
                    depth += 1
                    zero = np.float32(0.0)   # the background's type: one reset_layer
                    reset_layer(ts, depth, zero, zero, zero, zero)
                else:
                    depth -= 1
                    mode = sc.draw_rule[d]
                    if mode == 0:
                        composite_layer(ts, depth, sc.draw_opacity[d], tw, th, pitch, nn)
                    elif mode >= CLIP:
                        apply_mask(ts, depth, mode, tw, th, pitch, nn, lut)
                    else:
                        blend_layer(ts, depth, mode, sc.draw_opacity[d], tw, th, pitch, nn)
                continue
            aliased = (sc.draw_flags[d] & FLAG_ALIASED) != 0
            if hairlines is not None and d == ds:   # a hairline draw: coverage, not winding
                while si < se and sc.seg_draw[bins.seg_ids[si]] == d:
                    raster_segment(sc.seg_fx[bins.seg_ids[si]], aliased, ox, oy, tw, th, pitch, st)
                    si += 1
                cover_hairline(st, ts, depth, _paint(sc, d), n, rect, shaded)
                continue
            if tris is not None and d == dt and sc.draw_kind[d] == PAINT_SOLID and \
                    _lone_partial(sc, bins, ti, te, d):
                # one triangle cannot overlap itself: blend it directly, without the stencil
                tri = bins.tri_ids[ti] >> 1
                draw_triangle_direct(sc.tri_xy[tri], sc.tri_bbox[tri], aliased, n, ox, oy, tw, th,
                                     pitch, edges, ts, depth, sc.draw_color[d], pix, bits)
                npartial += 1
                ti += 1
                continue
            if d == dp:
                k = bins.path_ent[pi]
                pi += 1
                e0 = bins.ent_eoff[k]
                e1 = bins.ent_eoff[k + 1]
                if e0 == e1:   # no edge in the tile: inside all over
                    st.meta[M_TILE_W] += bins.ent_backdrop[k]
                    nfull += 1
                else:
                    # a solid paint is blended as the scanlines are walked; others need cover_draw
                    solid = sc.draw_kind[d] == PAINT_SOLID
                    raster_path(sc.edge_fx, bins.ent_edges, e0, e1, bins.ent_backdrop[k], aliased,
                                n, rect, st, (wrow, wvals, pix, bits), solid,
                                (ts, depth, sc.draw_rule[d], sc.draw_color[d]))
                    npartial += 1
                    if solid:
                        continue
            while tris is not None and ti < te:
                e = bins.tri_ids[ti]
                tri = e >> 1
                if sc.tri_draw[tri] != d:
                    break
                if e & 1:
                    st.meta[M_TILE_W] += sc.tri_sign[tri]
                    nfull += 1
                else:
                    raster_triangle(sc.tri_xy[tri], sc.tri_sign[tri], sc.tri_bbox[tri], aliased,
                                    n, ox, oy, tw, th, pitch, edges, st)
                    npartial += 1
                ti += 1
            cover_draw(st, ts, depth, sc.draw_rule[d], _paint(sc, d), n, rect, pix, bits, shaded)
        resolve_tile(ts, nn, ox, oy - row0, tw, th, pitch, lut, out, words, rgba, codes)
        counts[t, 0] = ndraws
        counts[t, 1] = npartial
        counts[t, 2] = nfull
        counts[t, 3] = se - bins.seg_off[t]
        counts[t, 4] = cycles() - start


def frame_features(sc, bins) -> tuple:
    """Which of FEATURES the frame's bins and draws hold (True) or lack (False)."""
    return (bins.tri_ids.shape[0] > 0, bins.seg_ids.shape[0] > 0,
            bool((sc.draw_kind != PAINT_SOLID).any()), bins.layer_ids.shape[0] > 0)


def _covers(variant, needs) -> bool:
    return all(v or not f for v, f in zip(variant, needs))


def tile_variant(sc, bins) -> tuple:
    """The variant that draws this frame: one this process has already called that has every
    feature the frame holds, else for a process's first frame the first of VARIANTS that has
    them, for a later one the full kernel. The full one wherever the compiled module serves
    the kernel or its harvest records it (tilerast.aot)."""
    kernel = raster_tiles_kernel
    if jit.RECORDED is not None or (isinstance(kernel, jit.Kernel) and kernel.entries):
        return FULL
    if FULL not in _called and os.path.exists(os.path.join(jit.CACHE_DIR, FULL_MARK)):
        _called.add(FULL)
    needs = frame_features(sc, bins)
    for variant in _called:
        if _covers(variant, needs):
            return variant
    if _called:
        # a process drawing a second kind of frame (a directory of files, a viewer) is likely
        # to meet more: the full kernel now, not each variant in turn (at most two compiles)
        return FULL
    return next(v for v in VARIANTS if _covers(v, needs))


def variant_ready(sc, bins) -> bool:
    """Whether this process has called the variant that draws this frame (a pool's parent
    compiles a new one before its workers, which then load it from the cache)."""
    return tile_variant(sc, bins) in _called


def raster_tiles(tiles, sc, bins, st, ts, n, tile_size, width, height, background, lut, out,
                 counts, row0) -> None:
    """raster_tiles_kernel on the variant that draws this frame (tile_variant): a choice made
    once per run of tiles, in Python, never per tile or per draw."""
    variant = tile_variant(sc, bins)
    flags = tuple(True if f else None for f in variant)
    raster_tiles_kernel(tiles, sc, bins, st, ts, n, tile_size, width, height, background, lut,
                        out, counts, row0, *flags)
    if variant not in _called:
        _called.add(variant)
        if variant == FULL and not isinstance(raster_tiles_kernel, jit.Kernel):
            try:
                open(os.path.join(jit.CACHE_DIR, FULL_MARK), "a").close()
            except OSError:   # a read-only cache: the variants are chosen as without it
                pass
