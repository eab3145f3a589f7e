"""Property-based tests (hypothesis) of the triangle and line kernels, called directly on one
tile's stencil: nothing is written outside the primitive's pixel box, triangle coverage
equals an exact rational inside test (fractions.Fraction, the top-left rule from first
principles), and it does not depend on the order of the vertices; a line visits exactly the
Bresenham cells inside the tile, whatever tile the line is cut into."""
from __future__ import annotations

import itertools
from fractions import Fraction

import numpy as np
from hypothesis import given, settings, strategies as st

from tilerast.limits import FIXED_ONE
from tilerast.raster_line import raster_segment
from tilerast.raster_tri import new_stencil, raster_triangle

from ..naive import hairline_band

T = 8          # tile edge in pixels: the whole test canvas is one tile
# vertices within two pixels around the tile, in 1/FIXED_ONE px, so edges cross its border
coord = st.integers(-2 * FIXED_ONE, (T + 2) * FIXED_ONE)
triangle = st.lists(coord, min_size=6, max_size=6)
rate = st.integers(1, 4)


def _coverage(st_, n: int) -> np.ndarray:
    """Per-sample winding of the stencil, (T*n, T*n), from its pixel counts, its runs of
    whole pixels (+w at a run's start, -w past its end, summed along the row) and its
    per-sample counts."""
    out = np.zeros((T * n, T * n), np.int64)
    runs = np.cumsum(st_.run_w.reshape(T, T + 1)[:, :T], axis=1).ravel()
    for p in range(T * T):
        y, x = divmod(p, T)
        block = np.full(n * n, st_.pix_w[p] + runs[p], np.int64)
        b = st_.blk_of[p]
        if b >= 0:
            block += st_.samp_w[b * n * n:(b + 1) * n * n]
        out[y * n:(y + 1) * n, x * n:(x + 1) * n] = block.reshape(n, n)
    return out


def _bbox(xy) -> np.ndarray:
    xs, ys = np.array(xy[0::2]), np.array(xy[1::2])
    return np.array([np.clip(xs.min() // FIXED_ONE, 0, T), np.clip(ys.min() // FIXED_ONE, 0, T),
                     np.clip(xs.max() // FIXED_ONE + 1, 0, T),
                     np.clip(ys.max() // FIXED_ONE + 1, 0, T)], np.int32)


def _raster(xy, n: int):
    s = new_stencil(T, n)
    raster_triangle(np.array(xy, np.int64), 1, _bbox(xy), False, n, 0, 0, T, T, T,
                    np.empty((3, 3), np.int64), s)
    return s


def _exact_inside(xy, n: int) -> np.ndarray:
    """Sample (X + (sx + 1/2)/n, Y + (sy + 1/2)/n) inside the triangle, in exact rationals."""
    v = [(Fraction(xy[2 * i], FIXED_ONE), Fraction(xy[2 * i + 1], FIXED_ONE)) for i in range(3)]
    area = (v[1][0] - v[0][0]) * (v[2][1] - v[0][1]) - (v[2][0] - v[0][0]) * (v[1][1] - v[0][1])
    out = np.zeros((T * n, T * n), bool)
    if area == 0:
        return out
    if area < 0:
        v = [v[0], v[2], v[1]]
    edges = []
    for i in range(3):
        (ax, ay), (bx, by) = v[i], v[(i + 1) % 3]
        nx, ny = -(by - ay), bx - ax              # inward normal
        edges.append((ax, ay, bx, by, nx > 0 or (nx == 0 and ny > 0)))
    for gy in range(T * n):
        py = Fraction(2 * gy + 1, 2 * n)
        for gx in range(T * n):
            px = Fraction(2 * gx + 1, 2 * n)
            ok = True
            for ax, ay, bx, by, owns in edges:
                e = (bx - ax) * (py - ay) - (by - ay) * (px - ax)
                if e < 0 or (e == 0 and not owns):
                    ok = False
                    break
            out[gy, gx] = ok
    return out


@settings(max_examples=120, deadline=None)
@given(triangle, rate)
def test_triangle_coverage_is_the_exact_rational_inside_test(xy, n):
    cov = _coverage(_raster(xy, n), n)
    assert set(np.unique(cov)) <= {0, 1}
    assert np.array_equal(cov == 1, _exact_inside(xy, n))


@settings(max_examples=150, deadline=None)
@given(triangle, rate)
def test_triangle_writes_nothing_outside_its_box(xy, n):
    s = _raster(xy, n)
    x0, y0, x1, y1 = _bbox(xy)
    pix = s.pix_w.reshape(T, T) != 0
    runs = s.run_w.reshape(T, T + 1)
    pix |= np.cumsum(runs[:, :T], axis=1) != 0
    assert (runs[:, :x0] == 0).all() and (runs[:, x1 + 1:] == 0).all()   # run ends in the box
    assert (runs[:y0] == 0).all() and (runs[y1:] == 0).all()
    touched = np.zeros((T, T), bool)
    touched.ravel()[s.touched[:s.meta[0]]] = True
    outside = np.ones((T, T), bool)
    outside[y0:y1, x0:x1] = False
    assert not pix[outside].any() and not touched[outside].any()
    assert (s.blk_of >= 0).sum() == s.meta[0]


@settings(max_examples=80, deadline=None)
@given(triangle, rate)
def test_triangle_coverage_does_not_depend_on_vertex_order(xy, n):
    pts = [tuple(xy[2 * i:2 * i + 2]) for i in range(3)]
    ref = _coverage(_raster(xy, n), n)
    for perm in itertools.permutations(pts):
        assert np.array_equal(_coverage(_raster([c for p in perm for c in p], n), n), ref)


cell = st.integers(-3, 4 * T + 3)


@settings(max_examples=200, deadline=None)
@given(st.lists(cell, min_size=4, max_size=4), st.integers(1, 4),
       st.integers(0, T - 1), st.integers(0, T - 1))
def test_line_visits_the_bresenham_cells_of_the_tile_only(cells, n, ox, oy):
    """A tile of size T at (ox, oy) gets exactly the hairline's cells (each Bresenham cell and
    its band of N cells across the major axis) inside it, so any tiling of the screen adds up
    to the whole line."""
    gx0, gy0, gx1, gy1 = [max(0, min(c, (2 * T) * n - 1)) for c in cells]   # screen-clipped
    if (gx0, gy0) == (gx1, gy1):
        return
    s = new_stencil(T, n)
    raster_segment(np.array([gx0, gy0, gx1, gy1], np.int64), n, ox, oy, T, T, T, s)
    got = _coverage(s, n)
    want = np.zeros_like(got)
    # the line's pixel box, grown by the band's one pixel
    lo_x, lo_y = min(gx0, gx1) // n - 1, min(gy0, gy1) // n - 1
    hi_x, hi_y = max(gx0, gx1) // n + 2, max(gy0, gy1) // n + 2
    for gx, gy in hairline_band(gx0, gy0, gx1, gy1, n, 1 << 20, 1 << 20):
        lx, ly = gx - ox * n, gy - oy * n
        if 0 <= lx < T * n and 0 <= ly < T * n:
            want[ly, lx] += 1
    assert np.array_equal(got, want)
    ys, xs = np.nonzero(got)          # tile-local samples written: all in the line's pixel box
    assert ((xs // n + ox >= lo_x) & (xs // n + ox < hi_x)).all()
    assert ((ys // n + oy >= lo_y) & (ys // n + oy < hi_y)).all()
