"""Property-based tests (hypothesis) of the triangle and line kernels, called directly on one
tile's stencil: nothing is written outside the primitive's pixel box, triangle coverage
equals an exact rational inside test (fractions.Fraction, the top-left rule from first
principles), and it does not depend on the order of the vertices; a hairline gives a tile exactly the
twin's coverage of the tile's pixels, whatever tile the line is cut into."""
from __future__ import annotations

import itertools
from fractions import Fraction

import numpy as np
from hypothesis import assume, given, settings, strategies as st

from tilerast.limits import FIXED_ONE
from tilerast.raster_line import raster_segment
from tilerast.raster_tri import new_stencil, raster_triangle

from ..naive import hairline_coverage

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


@settings(max_examples=200, deadline=None)
@given(st.lists(coord, min_size=4, max_size=4), st.booleans(),
       st.integers(-T, T), st.integers(-T, T))
def test_hairline_gives_each_tile_its_own_pixels_of_the_line(seg, aliased, ox, oy):
    """A tile of size T at (ox, oy) gets exactly the twin's coverage of its pixels, so any
    tiling of the screen adds up to the whole line, and nothing outside the line's box."""
    assume(seg[:2] != seg[2:])
    s = new_stencil(T, 1)
    raster_segment(np.array(seg, np.int64), aliased, ox, oy, T, T, T, s)
    got = s.pix_a.reshape(T, T)
    want = np.zeros((T, T), np.float32)
    for x, y, a in hairline_coverage(seg, aliased):
        if a > 0 and 0 <= x - ox < T and 0 <= y - oy < T:
            want[y - oy, x - ox] += np.float32(a)
    assert np.array_equal(got, want)
    lo_x, lo_y = min(seg[0], seg[2]) // FIXED_ONE - 1, min(seg[1], seg[3]) // FIXED_ONE - 1
    hi_x, hi_y = max(seg[0], seg[2]) // FIXED_ONE + 2, max(seg[1], seg[3]) // FIXED_ONE + 2
    ys, xs = np.nonzero(got)
    assert ((xs + ox >= lo_x) & (xs + ox < hi_x) & (ys + oy >= lo_y) & (ys + oy < hi_y)).all()
    for y in range(T):   # the cover loop visits every written pixel
        row = np.flatnonzero(got[y])
        if len(row):
            assert s.row_lo[y] <= row[0] and row[-1] < s.row_hi[y]
