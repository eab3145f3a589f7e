"""PATH rasterization into a tile's stencil: sparse scanlines over a contour's edges.

Input: the edges of one PATH draw that the binner gave this tile (`edge_fx` rows, fixed
point, in contour direction), the tile's backdrop (the winding number at the tile's first
sample row just right of its left side, tilerast.bin_path), the tile rectangle and the
sample rate N. Output: the draw's winding numbers in the `Stencil` in the form the triangle
path leaves them for `blend.cover_draw`: whole-pixel runs in `run_w` (pixels whose N*N
samples share one winding number), per-pixel counts in `pix_w` and per-sample counts only
for pixels whose samples differ; or, for a solid paint, that coverage blended straight into
the tile state as the rows are walked (what cover_draw would make of the stencil, bit for
bit).

Crossing rule: an edge counts for a sample when the sample row lies in [y_top, y_bottom) of
the edge and the edge crosses that row at or left of the sample. That is the top-left rule
(a sample on an edge belongs to the area to its right or below), so the winding numbers
equal those of the contours' signed fan on the triangle path, sample for sample.

Winding at a sample = backdrop (all edges' crossings of the first row left of the tile)
+ how the winding along the tile's left side changes down the tile + this row's crossings
inside the tile up to the sample. An edge not in this tile's list lies, within the tile's
rows, wholly left or wholly right of it; along a chain of such edges the left crossings
telescope to steps at the chain's ends, which are endpoints of listed edges. So a listed
edge adds, besides its crossings (those left of the tile at the row's start), a step down
the left side at each endpoint left of the tile: +1 from its end point, -1 from its start
point ("rays"). The values at the first row are subtracted again, since the backdrop
already holds them.

Cost: one division per edge per sample row it crosses, N*N work per pixel that an edge
crosses, and runs for the rest; the interior of a large shape costs its rows, not its area.
"""
from __future__ import annotations

import numpy as np

from .blend import EVENODD, bit_run, blend_pixels, blend_run, covered, full_bits, materialize
from .intdiv import ceil_div, floor_div, log2_or_minus1
from .jit import njit, njit_inline
from .limits import FIXED_ONE
from .raster_tri import HALF, add_sample, extend_region, touch_row


@njit_inline
def downward(x0, y0, x1, y1):
    """The edge with y growing from its first point, and +1 if it ran so, -1 if it ran up."""
    if y0 > y1:
        return x1, y1, x0, y0, -1
    return x0, y0, x1, y1, 1


@njit_inline
def _ray(ray, vy, top, rows, sign):
    """A step of `sign` down the left side from the first sample row at or below vy;
    returns what it adds to the first row, and the row (`rows`: none)."""
    j = ceil_div(vy - top - HALF, FIXED_ONE)
    if j >= rows:
        return 0, rows
    if j < 0:
        j = 0
    ray[j] += sign
    return (sign if j == 0 else 0), j


@njit_inline
def _crossings(row_start, acc, dirty, dlist, dcount, x0, y0, x1, y1, left, top, rows, cols,
               m, mshift, pitch):
    """Add one edge's crossings of the tile's sample rows; returns its left crossing of the
    first row (+-1 or 0) and the rows [j0, j1) it crosses. mshift: log2_or_minus1(m)."""
    x0, y0, x1, y1, d = downward(x0, y0, x1, y1)
    dy = y1 - y0
    dx = x1 - x0
    j0 = max(ceil_div(y0 - top - HALF, FIXED_ONE), 0)
    j1 = min(ceil_div(y1 - top - HALF, FIXED_ONE), rows)
    if j0 >= j1:
        return 0, j0, j1
    first = 0
    step = FIXED_ONE * dy
    apitch = cols + 1
    # the crossing at row j is at or left of sample column k iff num <= k * step, so the
    # row's column is k = ceil(num / step) = -floor(t / step), t = -num; t falls by
    # FIXED_ONE * dx a row, so its quotient q and remainder r are stepped exactly, as a DDA:
    # two divisions an edge, not one a row (each 20-45 cycles)
    ys = top + j0 * FIXED_ONE + HALF
    num = (x0 - left - HALF) * dy + (ys - y0) * dx
    if j0 == 0 and (x0 - left) * dy + (ys - y0) * dx <= 0:
        first = d
    q = (-num) // step
    r = -num - q * step
    dq = (-FIXED_ONE * dx) // step
    dr = -FIXED_ONE * dx - dq * step
    for j in range(j0, j1):
        k = -q
        q += dq
        r += dr
        if r >= step:
            r -= step
            q += 1
        # the indices are >= 0: unsigned, without the wrap-around of a negative index
        if k <= 0:
            row_start[np.uint64(j)] += d
        elif k < cols:
            y = floor_div(j, m, mshift)
            x = floor_div(k, m, mshift)
            acc[np.uint64((y * apitch + k) * m + j - y * m)] += d
            p = np.uint64(y * pitch + x)
            if dirty[p] == 0:
                dirty[p] = 1
                yu = np.uint64(y)
                dlist[np.uint64(y * pitch + dcount[yu])] = x
                dcount[yu] += 1
    return first, j0, j1


@njit_inline
def _sort_row(dlist, c, base):
    """dlist[base:base + c], the dirty pixels of a row, ascending (insertion sort: a few)."""
    for i in range(1, c):
        v = dlist[base + i]
        j = i - 1
        while j >= 0 and dlist[base + j] > v:
            dlist[base + j + 1] = dlist[base + j]
            j -= 1
        dlist[base + j + 1] = v


@njit_inline
def _block_bits4(acc, ab, w, rule):
    """A 4 x 4 pixel's covered samples as bits (sample sy * 4 + sx), from its block of acc
    at ab (crossings, column by column: acc[ab + sx * 4 + sy]) and the windings w (4,) of
    its sample rows just left of it, which it steps past the pixel; the block is cleared.
    The general loop of raster_path with constant counts and unsigned indices: unrolled,
    without the negative-index checks of each access (the dearest part of the scanline
    walk on c_strokes2k's strokes)."""
    cb = np.uint64(0)
    evenodd = rule == EVENODD
    for sy in range(4):
        ws = w[sy]
        for sx in range(4):
            ws += acc[ab + np.uint64(sx * 4 + sy)]
            on = (ws & 1) != 0 if evenodd else ws != 0
            cb |= np.uint64(on) << np.uint64(sy * 4 + sx)
        w[sy] = ws
    for k in range(16):
        acc[ab + np.uint64(k)] = 0
    return cb


@njit
def raster_path(edge_fx, edge_ids, lo, hi, backdrop, aliased, n, rect, st, scratch, direct,
                target):
    """The draw's edges edge_ids[lo:hi] in the tile rect (a raster_tri.TileRect; see the
    module docstring): their winding numbers into the stencil, or with `direct` (a solid
    paint) the paint blended right away as cover_draw would blend that stencil, bit for bit,
    without writing it: target (ts, l, rule, color) is the tile state, its layer, the fill
    rule and the colour. scratch (w, vals, pix, bits): `w` (N,) and `vals` (N*N,) int64,
    `pix` (T,) int32 and `bits` (T,) uint64. Aliased draws take one sample at the pixel
    centre, as on the triangle path."""
    ox, oy, tw, th, pitch = rect
    w, vals, pix, bits = scratch
    ts, l, rule, color = target
    m = 1 if aliased else n
    mshift = log2_or_minus1(m)
    nn = n * n
    rows = th * m
    cols = tw * m
    left = ox * m * FIXED_ONE
    top = oy * m * FIXED_ONE
    # the arrays, once: the row loop calling helpers that took the NamedTuples (not inlined)
    # spent three times the cycles it spends now (measured on the tiger's fills)
    row_start = st.row_start
    ray = st.ray
    acc = st.acc
    dirty = st.dirty
    dlist = st.dlist
    dcount = st.dcount
    run_w = st.run_w
    pix_w = st.pix_w
    meta = st.meta
    first = 0
    jlo = rows   # the sample rows [jlo, jhi) that an edge crosses or a ray steps in
    jhi = 0
    for i in range(lo, hi):
        e = edge_ids[i]
        x0 = np.int64(edge_fx[e, 0]) * m
        y0 = np.int64(edge_fx[e, 1]) * m
        x1 = np.int64(edge_fx[e, 2]) * m
        y1 = np.int64(edge_fx[e, 3]) * m
        f, j0, j1 = _crossings(row_start, acc, dirty, dlist, dcount, x0, y0, x1, y1, left, top,
                               rows, cols, m, mshift, pitch)
        first += f
        if j0 < j1:
            jlo = min(jlo, j0)
            jhi = max(jhi, j1)
        if x0 <= left:
            f, j0 = _ray(ray, y0, top, rows, -1)
            first += f
            jlo = min(jlo, j0)
            jhi = max(jhi, j0 + 1 if j0 < rows else 0)
        if x1 <= left:
            f, j0 = _ray(ray, y1, top, rows, 1)
            first += f
            jlo = min(jlo, j0)
            jhi = max(jhi, j0 + 1 if j0 < rows else 0)
    # Above row jlo every sample row holds the same winding (first is 0 there unless jlo is
    # 0), and from row jhi on too: where that winding is 0 the pixel rows have nothing to
    # draw and are not walked (a small shape in a tile costs its own rows, not the tile's).
    carry = backdrop - first
    jhi = max(jhi, jlo)
    jstart = 0 if carry != 0 else floor_div(jlo, m, mshift) * m
    for j in range(jstart, jhi):
        carry += ray[j]
        ray[j] = 0
        row_start[j] += carry
    jend = rows if carry != 0 else -floor_div(-jhi, m, mshift) * m
    for j in range(jhi, jend):
        row_start[j] += carry
    if direct:
        materialize(ts, l)
    col = ts.col[l]
    split = ts.split[l]
    samp = ts.samp[l]
    nblk = ts.nblk
    apitch = cols + 1
    rp = pitch + 1
    full = full_bits(nn)
    ux0 = tw
    ux1 = 0
    uy0 = th
    uy1 = 0
    for y in range(floor_div(jstart, m, mshift), floor_div(jend, m, mshift)):
        # unsigned indices: with signed ones LLVM made these few stores a vector scatter,
        # for the wrap-around a negative index would take (2.5 % of the walk on c_strokes2k)
        ym = np.uint64(y * m)
        for s in range(n):   # an aliased draw's one sample row stands for all N
            w[s] = row_start[ym + np.uint64(s if m == n else 0)]
        for s in range(np.uint64(m)):
            row_start[ym + s] = 0
        prow = y * pitch
        nd = dcount[y]
        if nd > 1:   # (a call taking arrays costs reference counts: not for every row)
            _sort_row(dlist, nd, prow)
        rrow = y * rp
        x = 0
        rx0 = tw
        rx1 = 0
        run0 = -1   # direct: the first pixel of the current run of covered whole pixels
        nb = 0      # direct: the row's partly covered pixels, in pix / bits
        for i in range(nd + 1):
            xd = dlist[prow + i] if i < nd else tw
            if x < xd:   # pixels without a crossing: each sample row keeps its winding
                uniform = True
                for s in range(1, n):
                    if w[s] != w[0]:
                        uniform = False
                if uniform:
                    cb = full if covered(w[0], rule) else np.uint64(0)
                    if w[0] != 0:
                        if not direct:
                            run_w[rrow + x] += w[0]
                            run_w[rrow + xd] -= w[0]
                        rx0 = min(rx0, x)
                        rx1 = xd
                else:   # the rows differ (an edge passed between them, further left)
                    cb = np.uint64(0)
                    if direct:
                        for sy in range(n):
                            if covered(w[sy], rule):
                                cb |= bit_run(sy * n, n)
                    else:
                        for xp in range(x, xd):
                            for sy in range(n):
                                if w[sy] != 0:
                                    for sx in range(n):
                                        add_sample(st, prow + xp, sy * n + sx, nn, w[sy])
                    rx0 = min(rx0, x)
                    rx1 = xd
                if direct:
                    if cb == full:
                        if run0 < 0:
                            run0 = x
                    else:
                        if run0 >= 0:
                            blend_run(col, split, samp, prow + run0, prow + x, nn, color)
                            run0 = -1
                        if cb:
                            for xp in range(x, xd):
                                pix[nb] = prow + xp
                                bits[nb] = cb
                                nb += 1
            if i == nd:
                break
            p = prow + xd
            dirty[p] = 0
            # the pixel's M*M crossings are one block of acc, column by column; each sample
            # row's winding is summed in a register (w[sy] += in the array was a store and
            # a reload per sample, the dearest instructions of the tiger's raster)
            ab = (y * apitch + xd * m) * m
            if not direct:
                for sy in range(m):
                    ws = w[sy]
                    for sx in range(m):
                        a = ab + sx * m + sy
                        ws += acc[a]
                        acc[a] = 0
                        vals[sy * m + sx] = ws
                    w[sy] = ws
                same = True
                for k in range(1, m * m):
                    if vals[k] != vals[0]:
                        same = False
                if same:
                    pix_w[p] += vals[0]
                else:
                    for k in range(nn):
                        if vals[k] != 0:
                            add_sample(st, p, k, nn, vals[k])
            elif m == 4:   # N = 4, the default: _block_bits4
                cb = _block_bits4(acc, np.uint64(ab), w, rule)
            else:   # only which samples are covered matters: their bits, straight away
                cb = np.uint64(0)
                for sy in range(m):
                    ws = w[sy]
                    for sx in range(m):
                        a = ab + sx * m + sy
                        ws += acc[a]
                        acc[a] = 0
                        if covered(ws, rule):
                            cb |= np.uint64(1) << np.uint64(sy * m + sx)
                    w[sy] = ws
                if m < n and cb:   # aliased: the centre's coverage is every sample's
                    cb = full
            if m < n:   # aliased: the centre's winding is every sample's
                for s in range(1, n):
                    w[s] = w[0]
            if direct:
                if cb == full:
                    if run0 < 0:
                        run0 = xd
                else:
                    if run0 >= 0:
                        blend_run(col, split, samp, prow + run0, p, nn, color)
                        run0 = -1
                    if cb:
                        pix[nb] = p
                        bits[nb] = cb
                        nb += 1
            rx0 = min(rx0, xd)
            rx1 = xd + 1
            x = xd + 1
        if direct:
            if run0 >= 0:
                blend_run(col, split, samp, prow + run0, prow + tw, nn, color)
            if nb:
                blend_pixels(col, split, samp, nblk, l, nn, color, pix, bits, nb)
        dcount[y] = 0
        if rx0 < rx1 and not direct:
            touch_row(st, y, rx0, rx1)
            ux0 = min(ux0, rx0)
            ux1 = max(ux1, rx1)
            uy0 = min(uy0, y)
            uy1 = y + 1
    if ux0 < ux1:
        extend_region(meta, ux0, uy0, ux1, uy1)
