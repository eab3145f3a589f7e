"""Binning of PATH draws: per tile, the draw's edges that touch it and its backdrop.

Input: the SetupScene's `edge_fx` / `edge_draw` (sorted by draw), the draws' flags, rules
and pixel boxes, the screen size, tile size and sample rate. Output: the path fields of
`tilerast.bin.Bins`:
- `ent_draw`, `ent_backdrop`, `ent_eoff` / `ent_edges`: one entry per (tile, draw) that
  the draw paints, in draw order: its edge ids (CSR) and the backdrop, the winding number
  of the tile's first sample row just right of the tile's left side;
- `path_off` / `path_ent`: per tile (CSR) its entries, ascending, so in draw order.
A tile an edge touches gets an entry; a tile no edge touches gets one only when its
backdrop is inside by the draw's rule, and then with no edges (the whole tile is covered).

Which tiles an edge touches: those whose column range meets the edge's x extent within
the tile row (rounded outwards): tilerast.raster_path needs every edge that is not wholly
left or wholly right of the tile within its rows. The backdrop of tile (c, r) counts every
edge crossing row r's first sample row at or left of the tile's left side x = c * T: per
edge one crossing per tile row, added at the first column right of it, then summed along
the row (Vello's backdrop prefix sum).
"""
from __future__ import annotations

import numpy as np

from .commands import ALIASED, Rule
from .intdiv import ceil_div, floor_div, log2_or_minus1
from .jit import njit, njit_inline
from .limits import FIXED_ONE
from .raster_path import downward
from .raster_tri import HALF
from .threads import draw_parts, run_all

EVENODD = int(Rule.EVENODD)
FLAG_ALIASED = ALIASED
# Room for the edge lists to start with, in entries per edge: most edges touch one or two
# tiles (f_tigerlike at 4096^2 has 1.06 entries an edge, c_strokes2k 1.5)
ENTRIES_PER_EDGE = 2


@njit
def grow(a, need):
    """`a` with room for at least `need` rows (twice as many as before, or need), its rows
    copied; `a` itself when it has the room."""
    if need <= a.shape[0]:
        return a
    b = np.empty((max(need, 2 * a.shape[0]),) + a.shape[1:], a.dtype)
    copy_rows(b, a, a.shape[0])
    return b


@njit
def copy_rows(dst, src, rows):
    """dst[:rows] = src[:rows] for C-contiguous arrays of one row shape, element by element:
    numba's array assignment checks the shapes with an error message whose formatting code
    costs a process on an empty kernel cache some 5 s of compile (bench/RESULTS.md)."""
    d = dst.reshape(dst.size)
    s = src.reshape(src.size)
    per_row = src.size // src.shape[0] if src.shape[0] else 0
    for i in range(rows * per_row):
        d[i] = s[i]


@njit_inline
def _x_at(x0, y0, dx, dy, y):
    """floor and ceil of the edge's x at lattice row y (y0 <= y <= y0 + dy, dy > 0)."""
    num = x0 * dy + (y - y0) * dx
    return num // dy, ceil_div(num, dy)


@njit
def bin_path_edges(edge_fx, edge_draw, e_start, e_stop, draw_flags, draw_rule, draw_bbox, n,
                   tile_size, tiles_x, tiles_y, ent_edges):
    """The path fields of Bins for the draws of edges e_start .. e_stop (whole draws);
    the edge lists go into `ent_edges`, grown here when they need more room."""
    ne = e_stop
    ent_draw = np.empty(16, np.int32)
    ent_bd = np.empty(16, np.int32)
    ent_tile = np.empty(16, np.int32)
    ent_eoff = np.zeros(17, np.int64)
    nent = 0
    nref = 0
    pair_tile = np.empty(64, np.int32)
    pair_edge = np.empty(64, np.int32)
    e = e_start
    while e < ne:
        d = edge_draw[e]
        e_end = e
        while e_end < ne and edge_draw[e_end] == d:
            e_end += 1
        m = 1 if (draw_flags[d] & FLAG_ALIASED) else n
        band = tile_size * FIXED_ONE * m          # lattice units per tile
        bshift = log2_or_minus1(band)
        tx0 = draw_bbox[d, 0] // tile_size
        ty0 = draw_bbox[d, 1] // tile_size
        tx1 = (draw_bbox[d, 2] - 1) // tile_size + 1
        ty1 = (draw_bbox[d, 3] - 1) // tile_size + 1
        if draw_bbox[d, 0] >= draw_bbox[d, 2] or draw_bbox[d, 1] >= draw_bbox[d, 3]:
            e = e_end
            continue
        bw = tx1 - tx0
        bh = ty1 - ty0
        backdrop = np.zeros(bh * (bw + 1), np.int32)
        count = np.zeros(bh * bw + 1, np.int64)
        npair = 0
        for k in range(e, e_end):
            x0 = np.int64(edge_fx[k, 0]) * m
            y0 = np.int64(edge_fx[k, 1]) * m
            x1 = np.int64(edge_fx[k, 2]) * m
            y1 = np.int64(edge_fx[k, 3]) * m
            x0, y0, x1, y1, d_ = downward(x0, y0, x1, y1)
            dx = x1 - x0
            dy = y1 - y0
            if dy == 0:   # no crossings; it goes to the tiles it passes for its endpoints
                r0 = floor_div(y0, band, bshift)
                r1 = r0 + 1 if (y0 != r0 * band and ty0 <= r0 < ty1) else r0
            else:
                r0 = max(floor_div(y0, band, bshift), ty0)
                r1 = min(floor_div(y1 - 1, band, bshift) + 1, ty1)
            for r in range(r0, r1):
                ys = r * band + HALF                   # the band's first sample row
                if y0 <= ys < y1:
                    num = x0 * dy + (ys - y0) * dx
                    c = ceil_div(num, band * dy)       # first tile side at or right of it
                    c = min(max(c, tx0), tx1) - tx0
                    backdrop[(r - ty0) * (bw + 1) + c] += d_
                # the edge's x where it enters and leaves the band (its ends when inside)
                fa, ca, fb, cb = x0, x0, x1, x1
                if y0 < r * band:
                    fa, ca = _x_at(x0, y0, dx, dy, r * band)
                if y1 > (r + 1) * band:
                    fb, cb = _x_at(x0, y0, dx, dy, (r + 1) * band)
                c0 = max(floor_div(min(fa, fb), band, bshift), tx0)
                c1 = min(floor_div(max(ca, cb), band, bshift) + 1, tx1)
                if c0 >= c1:
                    continue
                if npair + c1 - c0 > pair_tile.shape[0]:   # (not a call an edge: refcounts)
                    pair_tile = grow(pair_tile, npair + c1 - c0)
                    pair_edge = grow(pair_edge, npair + c1 - c0)
                for c in range(c0, c1):
                    t = (r - ty0) * bw + (c - tx0)
                    pair_tile[npair] = t
                    pair_edge[npair] = k
                    npair += 1
                    count[t + 1] += 1
        for t in range(bh * bw):
            count[t + 1] += count[t]
        cursor = count[:bh * bw].copy()
        order = np.empty(npair, np.int32)
        for i in range(npair):
            t = pair_tile[i]
            order[cursor[t]] = pair_edge[i]
            cursor[t] += 1
        ent_draw = grow(ent_draw, nent + bh * bw)
        ent_bd = grow(ent_bd, nent + bh * bw)
        ent_tile = grow(ent_tile, nent + bh * bw)
        ent_eoff = grow(ent_eoff, nent + bh * bw + 1)
        ent_edges = grow(ent_edges, nref + npair)
        for r in range(bh):
            b = 0
            for c in range(bw):
                b += backdrop[r * (bw + 1) + c]
                t = r * bw + c
                k0 = count[t]
                k1 = count[t + 1]
                if k0 == k1:
                    inside = (b & 1) != 0 if draw_rule[d] == EVENODD else b != 0
                    if not inside:
                        continue
                ent_draw[nent] = d
                ent_bd[nent] = b
                ent_tile[nent] = (ty0 + r) * tiles_x + tx0 + c
                for i in range(k0, k1):
                    ent_edges[nref] = order[i]
                    nref += 1
                nent += 1
                ent_eoff[nent] = nref
        e = e_end
    ntiles = tiles_x * tiles_y
    off = np.zeros(ntiles + 1, np.int64)
    for i in range(nent):
        off[ent_tile[i] + 1] += 1
    for t in range(ntiles):
        off[t + 1] += off[t]
    cur = off[:ntiles].copy()
    ent = np.empty(nent, np.int32)
    for i in range(nent):
        ent[cur[ent_tile[i]]] = i
        cur[ent_tile[i]] += 1
    return off, ent, ent_draw[:nent], ent_bd[:nent], ent_eoff[:nent + 1], ent_edges[:nref]


@njit
def _merge_tile_lists(offs, ents, first_ent):
    """One tile CSR from the runs' ones: offs (runs, tiles + 1) their offsets, ents their
    entry lists end to end, first_ent (runs + 1) where each run's entries start in the
    merged entry arrays (and its list in `ents`). Per tile, run 0's entries come first, then
    run 1's and so on, each shifted by its run's first_ent: ascending, as one run's."""
    k = offs.shape[0]
    ntiles = offs.shape[1] - 1
    off = np.zeros(ntiles + 1, np.int64)
    for t in range(ntiles):
        c = 0
        for i in range(k):
            c += offs[i, t + 1] - offs[i, t]
        off[t + 1] = off[t] + c
    out = np.empty(off[ntiles], np.int32)
    w = 0
    for t in range(ntiles):
        for i in range(k):
            for j in range(offs[i, t], offs[i, t + 1]):
                out[w] = ents[first_ent[i] + j] + first_ent[i]
                w += 1
    return off, out


def bin_paths(sc, tiles_x: int, tiles_y: int, tile_size: int, n: int,
              threads: int = 1) -> tuple:
    """(path_off, path_ent, ent_draw, ent_backdrop, ent_eoff, ent_edges), the runs of whole
    draws binned on up to `threads` threads (tilerast.threads): the same arrays for any
    count, since a draw's entries depend on its own edges only."""
    cuts = draw_parts(sc.edge_draw, threads)
    # the edge lists' buffer comes from numpy, which asks for huge pages for big arrays:
    # fewer page faults than the kernel's own allocation
    parts = run_all([lambda a=a, b=b: bin_path_edges(sc.edge_fx, sc.edge_draw, a, b, sc.draw_flags,
                                                     sc.draw_rule, sc.draw_bbox, n, tile_size,
                                                     tiles_x, tiles_y,
                                                     np.empty(ENTRIES_PER_EDGE * (b - a) + 64,
                                                              np.int32))
                     for a, b in zip(cuts[:-1], cuts[1:])])
    return parts[0] if len(parts) == 1 else merge_runs(parts)


def merge_runs(parts: list, edge_base=None, draw_base=None) -> tuple:
    """The path fields of Bins from those of consecutive runs of draws, in draw order: each
    run's edge ids shifted by its edge_base and its draw ids by its draw_base (zeros when
    the runs binned the whole list's edges and draws)."""
    k = len(parts)
    edge_base = np.zeros(k, np.int64) if edge_base is None else edge_base
    draw_base = np.zeros(k, np.int64) if draw_base is None else draw_base
    nents = np.array([len(p[2]) for p in parts], np.int64)
    first_ent = np.concatenate([[0], np.cumsum(nents)])
    nrefs = np.array([len(p[5]) for p in parts], np.int64)
    first_ref = np.concatenate([[0], np.cumsum(nrefs)])
    off, ent = _merge_tile_lists(np.stack([p[0] for p in parts]),
                                 np.concatenate([p[1] for p in parts]), first_ent)
    eoff = np.concatenate([p[4][:-1] + r for p, r in zip(parts, first_ref)] + [first_ref[-1:]])
    return (off, ent,
            np.concatenate([p[2] + np.int32(b) for p, b in zip(parts, draw_base)]),
            np.concatenate([p[3] for p in parts]), eoff,
            np.concatenate([p[5] + np.int32(b) for p, b in zip(parts, edge_base)]))
