"""Triangle rasterization into a tile's stencil: edge functions on the global sample lattice.

Input: one setup triangle (fixed-point vertices, winding sign), the tile rectangle and the
sample rate N. Output: winding counts added to the `Stencil` scratch of the tile:
`tile_w` (the triangle covers the whole tile), `pix_w[p]` (it covers all N*N samples of pixel
p) or `samp_w` (per sample, only for pixels it covers in part).

Edge functions are evaluated in int64 on the sample lattice, 1/(FIXED_ONE*N) px: the sample
(sx, sy) of pixel (X, Y) sits at lattice (X*FIXED_ONE*N + FIXED_ONE*sx + FIXED_ONE/2, ...),
which is exactly (X + (sx + 0.5)/N) px. The top-left rule decides samples on an edge: they
belong to the triangle when nudging the sample by (+eps, +eps^2) moves it inside, i.e. when
the inward edge normal (A, B) has A > 0, or A == 0 and B > 0. That rule depends only on
geometry, never on the tile, so shared edges are watertight and every tile size agrees.
"""
from __future__ import annotations

from typing import NamedTuple

import numpy as np

from .intdiv import floor_div, log2_or_minus1
from .jit import njit, njit_inline
from .limits import FIXED_ONE

HALF = FIXED_ONE // 2

# Stencil.meta slots
M_TOUCHED = 0   # sample blocks in use (pixels with per-sample counts)
M_TILE_W = 1    # winding added to every sample of the tile
M_RX0 = 2       # tile-local pixel region that per-pixel or per-sample counts touched
M_RY0 = 3
M_RX1 = 4
M_RY1 = 5


class TileRect(NamedTuple):
    """A tile of the frame as the draw kernels take it: its first pixel's frame position,
    its size (the frame's last tiles are cut short) and the row pitch of its scratch."""
    ox: int      # frame x of the tile's first pixel
    oy: int      # frame y
    tw: int      # width in pixels, <= tile size
    th: int      # height
    pitch: int   # pixels per row of the tile's scratch arrays (the tile size)


class Stencil(NamedTuple):
    pix_w: np.ndarray    # (T*T,) int32
    run_w: np.ndarray    # (T*(T+1),) int32, runs of whole pixels: +w at the start, -w past the end
    blk_of: np.ndarray   # (T*T,) int32, -1 or the sample block of the pixel
    samp_w: np.ndarray   # (T*T*N*N,) int32
    touched: np.ndarray  # (T*T,) int32, the pixel of each sample block
    row_lo: np.ndarray   # (T,) int32: per tile row, the touched pixels [row_lo, row_hi);
    row_hi: np.ndarray   # (T,) int32   cover visits only those (empty: lo = T, hi = 0)
    meta: np.ndarray     # (8,) int64
    pix_a: np.ndarray    # (T*T,) float32, a hairline draw's coverage per pixel
    # scanline scratch of a PATH draw (tilerast.raster_path), all zero between draws
    acc: np.ndarray      # (T*N * (T*N + 1),) int32, crossings per sample: pixel row y,
                         # sample column k, sample row sy at ((y*(cols+1) + k)*M + sy)
    row_start: np.ndarray  # (T*N,) int32, crossings left of the row's first sample
    ray: np.ndarray      # (T*N,) int32, winding steps carried down the tile's left side
    dirty: np.ndarray    # (T*T,) uint8, pixels with a crossing inside
    dlist: np.ndarray    # (T*T,) int32, per pixel row the dirty pixels' x, unsorted
    dcount: np.ndarray   # (T,) int32, how many of them


def new_stencil(tile_size: int, n: int) -> Stencil:
    tt = tile_size * tile_size
    rows = tile_size * n
    meta = np.zeros(8, np.int64)
    meta[M_RX0] = meta[M_RY0] = 1 << 30
    return Stencil(np.zeros(tt, np.int32), np.zeros(tile_size * (tile_size + 1), np.int32),
                   np.full(tt, -1, np.int32),
                   np.zeros(tt * n * n, np.int32), np.zeros(tt, np.int32),
                   np.full(tile_size, tile_size, np.int32), np.zeros(tile_size, np.int32), meta,
                   np.zeros(tt, np.float32), np.zeros(rows * (rows + 1), np.int32),
                   np.zeros(rows, np.int32), np.zeros(rows, np.int32), np.zeros(tt, np.uint8),
                   np.zeros(tt, np.int32), np.zeros(tile_size, np.int32))


@njit
def triangle_edges(xy, n, out):
    """Fill out (3, 3) int64 with A, B, C of the three inward edge functions
    E(px, py) = A*px + B*py + C >= 0 (top-left bias folded into C), lattice coordinates.
    Returns False for a degenerate triangle."""
    x0 = xy[0] * n
    y0 = xy[1] * n
    x1 = xy[2] * n
    y1 = xy[3] * n
    x2 = xy[4] * n
    y2 = xy[5] * n
    area = (x1 - x0) * (y2 - y0) - (x2 - x0) * (y1 - y0)
    if area == 0:
        return False
    s = 1 if area > 0 else -1
    vx = (x0, x1, x2)
    vy = (y0, y1, y2)
    for i in range(3):
        j = (i + 1) % 3
        a = -s * (vy[j] - vy[i])
        b = s * (vx[j] - vx[i])
        c = -a * vx[i] - b * vy[i]
        if not (a > 0 or (a == 0 and b > 0)):
            c -= 1  # not a top/left edge: samples exactly on it are outside
        out[i, 0] = a
        out[i, 1] = b
        out[i, 2] = c
    return True


@njit_inline
def rect_edge_range(edges, i, px_lo, px_hi, py_lo, py_hi):
    """Min and max of edge i over the lattice rectangle [px_lo, px_hi] x [py_lo, py_hi]."""
    a = edges[i, 0]
    b = edges[i, 1]
    c = edges[i, 2]
    lo = c + (a * px_lo if a > 0 else a * px_hi) + (b * py_lo if b > 0 else b * py_hi)
    hi = c + (a * px_hi if a > 0 else a * px_lo) + (b * py_hi if b > 0 else b * py_lo)
    return lo, hi


@njit_inline
def extend_region(meta, x0, y0, x1, y1):
    if x0 < meta[M_RX0]:
        meta[M_RX0] = x0
    if y0 < meta[M_RY0]:
        meta[M_RY0] = y0
    if x1 > meta[M_RX1]:
        meta[M_RX1] = x1
    if y1 > meta[M_RY1]:
        meta[M_RY1] = y1


@njit_inline
def touch_row(st, y, x0, x1):
    """Tile-local row y had pixels [x0, x1) touched."""
    if x0 < st.row_lo[y]:
        st.row_lo[y] = x0
    if x1 > st.row_hi[y]:
        st.row_hi[y] = x1


@njit_inline
def add_sample(st, p, s, nn, v):
    b = st.blk_of[p]
    if b < 0:
        b = st.meta[M_TOUCHED]
        st.meta[M_TOUCHED] = b + 1
        st.blk_of[p] = b
        st.touched[b] = p
    st.samp_w[b * nn + s] += v


@njit
def triangle_span(edges, stride, offset, py, k0, k1):
    """The integers k in [k0, k1) whose lattice point (k * stride + offset, py) is inside all
    three edges: a half-open interval [lo, hi), empty when lo >= hi. Exact integer bounds of
    A * (k * stride + offset) + B * py + C >= 0, so it agrees with the per-sample test.

    Each bound is a quotient, estimated in float64 and made exact in integers: an int64
    division costs 20-45 cycles (12 ns on this 2-core EPYC, against 2 for the float one),
    and b_tris10k takes several million of them. The estimate is within 0.5 of the quotient
    while that is below 2**50 (edge functions are below 2**60, limits.GUARD_PX); a bound more
    than 2 beyond [k0, k1) decides the span without an exact quotient."""
    lo = k0
    hi = k1
    for i in range(3):
        a = edges[i, 0]
        r = a * offset + edges[i, 1] * py + edges[i, 2]
        if a > 0:        # k >= ceil(-r / d)
            d = a * stride
            q = -r / d
            if q <= lo - 2:
                continue
            if q >= hi + 2:
                return lo, lo
            k = np.int64(np.ceil(q))
            while (k - 1) * d >= -r:
                k -= 1
            while k * d < -r:
                k += 1
            lo = max(lo, k)
        elif a < 0:      # k <= floor(r / d)
            d = -a * stride
            q = r / d
            if q >= hi + 1:
                continue
            if q <= lo - 2:
                return lo, lo
            k = np.int64(np.floor(q))
            while k * d > r:
                k -= 1
            while (k + 1) * d <= r:
                k += 1
            hi = min(hi, k + 1)
        elif r < 0:
            return lo, lo
    return lo, hi


@njit_inline
def _edge_start(edges, i, py):
    """Edge i's stepping state at sample row py: (kind, q, rem, dq, drem, d), see span_start."""
    a = edges[i, 0]
    r = a * HALF + edges[i, 1] * py + edges[i, 2]
    step = edges[i, 1] * FIXED_ONE
    if a == 0:   # kind 0: the sign of r (kept in q, stepped by dq) decides the whole row
        return (0, r, 0, step, 0, 1)
    d = abs(a) * FIXED_ONE
    q = r // d
    dq = step // d
    return (1 if a > 0 else -1, q, r - q * d, dq, step - dq * d, d)


@njit_inline
def _edge_bound(e, lo, hi):
    """[lo, hi) cut by edge state e's bound at its row (empty stays empty)."""
    if e[0] > 0:
        return max(lo, -e[1]), hi
    if e[0] < 0:
        return lo, min(hi, e[1] + 1)
    return (lo, hi) if e[1] >= 0 else (lo, lo)


@njit_inline
def _edge_step(e):
    """Edge state e one sample row (FIXED_ONE) further down."""
    kind, q, rem, dq, drem, d = e
    if kind == 0:
        return (kind, q + dq, rem, dq, drem, d)
    rem += drem
    q += dq
    if rem >= d:
        rem -= d
        q += 1
    return (kind, q, rem, dq, drem, d)


@njit_inline
def span_start(edges, py):
    """The exact stepping of triangle_span's sample-row bounds (stride FIXED_ONE, offset
    HALF) from sample row py down, one row (FIXED_ONE) at a time: pass it to span_next.

    Per edge, r(py) = A * HALF + B * py + C grows by B * FIXED_ONE a row, and its bound is
    -floor(r / d) (A > 0) or floor(r / d) + 1 (A < 0), d = |A| * FIXED_ONE: the quotient and
    remainder are kept and stepped as a DDA, so a sample row costs additions, not the three
    divisions of triangle_span (measured: 4.5 ns a sample row, 10 with triangle_span; two
    divisions an edge here, once per triangle and tile). The state is a tuple, kept in
    registers: in an array, its stores could alias the stencil's and cost reloads."""
    return (_edge_start(edges, 0, py), _edge_start(edges, 1, py), _edge_start(edges, 2, py))


@njit_inline
def span_next(state, k0, k1):
    """(lo, hi, next state): the covered sample columns [lo, hi) within [k0, k1) of the
    state's sample row (those of triangle_span, exactly; empty when lo >= hi), and the
    state of the row below."""
    e0, e1, e2 = state
    lo, hi = _edge_bound(e0, k0, k1)
    lo, hi = _edge_bound(e1, lo, hi)
    lo, hi = _edge_bound(e2, lo, hi)
    return lo, hi, (_edge_step(e0), _edge_step(e1), _edge_step(e2))


@njit_inline
def _edge_samples(st, prow, xa, xb, n, slo, shi, sign):
    """Per-sample counts for pixels [xa, xb) of a row, from the N sample-row spans."""
    nn = n * n
    for x in range(xa, xb):
        p = prow + x
        for sy in range(n):
            g0 = max(slo[sy], x * n)
            g1 = min(shi[sy], x * n + n)
            for g in range(g0, g1):
                add_sample(st, p, sy * n + g - x * n, nn, sign)


@njit
def raster_triangle(xy, sign, bbox, aliased, n, ox, oy, tw, th, pitch, edges, st):
    """Add `sign` to the stencil where the triangle covers samples of the tile
    (tile origin ox, oy; size tw x th; stencil row pitch `pitch`).

    Row spans: per sample row the covered samples are one interval of the row, found from the
    edge equations. Pixels whose N rows are all covered are a run of the pixel row, added to
    `run_w` at its two ends (cover sums it up along the row); only the few pixels at the ends
    of the spans get per-sample counts. So a triangle costs its height times N plus its edge
    pixels, not its area."""
    if not triangle_edges(xy, n, edges):
        return
    x0 = max(bbox[0], ox)
    y0 = max(bbox[1], oy)
    x1 = min(bbox[2], ox + tw)
    y1 = min(bbox[3], oy + th)
    if x0 >= x1 or y0 >= y1:
        return
    step = FIXED_ONE * n             # lattice units per pixel
    nshift = log2_or_minus1(n)
    rp = pitch + 1                   # run_w rows hold one end slot past the tile
    slo = np.empty(n, np.int64)
    shi = np.empty(n, np.int64)
    ux0 = x1
    ux1 = x0
    uy0 = y1
    uy1 = y0
    span = span_start(edges, y0 * step + HALF)   # (aliased draws take triangle_span)
    for y in range(y0, y1):
        rrow = (y - oy) * rp - ox
        if aliased:  # the pixel centre decides, as for N = 1
            lo, hi = triangle_span(edges, step, HALF * n, y * step + HALF * n, x0, x1)
            if lo >= hi:
                continue
            st.run_w[rrow + lo] += sign
            st.run_w[rrow + hi] -= sign
            touch_row(st, y - oy, lo - ox, hi - ox)
            ux0 = min(ux0, lo)
            ux1 = max(ux1, hi)
            uy0 = min(uy0, y)
            uy1 = y + 1
            continue
        f0 = x0
        f1 = x1
        a0 = x1
        a1 = x0
        for sy in range(n):
            lo, hi, span = span_next(span, x0 * n, x1 * n)
            slo[sy] = lo
            shi[sy] = hi
            if lo >= hi:
                f1 = f0
                continue
            f0 = max(f0, -floor_div(-lo, n, nshift))   # first pixel with all of this row's
            f1 = min(f1, floor_div(hi, n, nshift))     # samples
            a0 = min(a0, floor_div(lo, n, nshift))
            a1 = max(a1, -floor_div(-hi, n, nshift))
        if a0 >= a1:
            continue
        touch_row(st, y - oy, a0 - ox, a1 - ox)
        ux0 = min(ux0, a0)
        ux1 = max(ux1, a1)
        uy0 = min(uy0, y)
        uy1 = y + 1
        if f0 < f1:
            st.run_w[rrow + f0] += sign
            st.run_w[rrow + f1] -= sign
        else:
            f0 = a1
            f1 = a1
        prow = (y - oy) * pitch - ox
        _edge_samples(st, prow, a0, f0, n, slo, shi, sign)
        _edge_samples(st, prow, f1, a1, n, slo, shi, sign)
    if ux0 < ux1:
        extend_region(st.meta, ux0 - ox, uy0 - oy, ux1 - ox, uy1 - oy)


@njit
def classify_triangle_tile(edges, n, x0, y0, x1, y1):
    """0: no sample of pixels [x0, x1) x [y0, y1) inside; 2: all inside; 1: partial."""
    step = FIXED_ONE * n
    px_lo = x0 * step + HALF
    py_lo = y0 * step + HALF
    px_hi = (x1 - 1) * step + FIXED_ONE * (n - 1) + HALF
    py_hi = (y1 - 1) * step + FIXED_ONE * (n - 1) + HALF
    full = True
    for i in range(3):
        lo, hi = rect_edge_range(edges, i, px_lo, px_hi, py_lo, py_hi)
        if hi < 0:
            return 0
        if lo < 0:
            full = False
    return 2 if full else 1
