"""raster_tri.triangle_span (a row's covered lattice interval, from float estimates made exact)
against its twin in exact integer division, over the whole range setup allows: vertices
anywhere in the guard box, rows and windows near the triangle and far from it, both lattice
strides."""
from __future__ import annotations

import numpy as np
from hypothesis import assume, given, settings
from hypothesis import strategies as st

from tilerast.limits import FIXED_ONE, GUARD_PX, MAX_SAMPLE_RATE
from tilerast.raster_tri import HALF, span_next, span_start, triangle_edges, triangle_span

LATTICE = GUARD_PX * FIXED_ONE   # a setup vertex, in 1/FIXED_ONE px, is within +-LATTICE


def span_twin(edges, stride, offset, py, k0, k1):
    """The same interval with Python's exact integer floor division."""
    lo, hi = k0, k1
    for a, b, c in edges.tolist():
        r = a * offset + b * py + c
        if a > 0:
            lo = max(lo, -(r // (a * stride)))
        elif a < 0:
            hi = min(hi, r // (-a * stride) + 1)
        elif r < 0:
            return lo, lo
    return lo, hi


def assert_same_span(got, want):
    """The same interval, or both empty (an empty one's ends mean nothing)."""
    if want[1] <= want[0]:
        assert got[1] <= got[0]
    else:
        assert got == want


# vertices on half pixels put samples exactly on edges: a quotient that is a whole number,
# which a float estimate alone can put one off
coord = st.one_of(st.integers(-LATTICE, LATTICE), st.integers(-4096, 4096),
                  st.integers(-64, 64).map(lambda v: v * HALF))


@settings(max_examples=3000, deadline=None)
@given(xy=st.lists(coord, min_size=6, max_size=6), n=st.integers(1, MAX_SAMPLE_RATE),
       row=st.integers(-LATTICE, LATTICE), near=st.booleans(), aliased=st.booleans(),
       k0=st.integers(-(1 << 20), 1 << 20), width=st.integers(0, 512))
def test_span_matches_exact_division(xy, n, row, near, aliased, k0, width):
    edges = np.zeros((3, 3), np.int64)
    assume(triangle_edges(np.array(xy, np.int64), n, edges))
    if near:   # a row and a window through the triangle, where the bounds fall inside
        row = (xy[1] + xy[3] + xy[5]) // 3 + row % 2048 // HALF * HALF
        k0 = ((xy[0] + xy[2] + xy[4]) // 3) * n // FIXED_ONE - width // 2
    step = FIXED_ONE * n
    if aliased:   # a pixel row: pixel centres
        args = (step, HALF * n, (row // FIXED_ONE) * step + HALF * n, k0, k0 + width)
    else:         # a sample row
        args = (FIXED_ONE, HALF, (row // FIXED_ONE) * step + FIXED_ONE * (row % n) + HALF,
                k0 * n, (k0 + width) * n)
    assert_same_span(triangle_span(edges, *args), span_twin(edges, *args))


@settings(max_examples=2000, deadline=None)
@given(a=st.integers(1 << 20, (1 << 29) - 1), sign=st.sampled_from([1, -1]),
       n=st.integers(1, MAX_SAMPLE_RATE), k=st.integers(-(1 << 20), 1 << 20),
       rem=st.sampled_from([-1, 0, 1]))
def test_span_bound_at_a_large_quotient_edge(a, sign, n, k, rem):
    """An edge whose function at the bound is k * d + rem with k * d beyond 2**53, where the
    float quotient rounds to the wrong side of k: the integer check must set it right."""
    stride = FIXED_ONE * n
    d = a * stride
    edges = np.zeros((3, 3), np.int64)
    edges[0] = (sign * a, 0, 0)
    edges[0, 2] = sign * (k * d + rem) - sign * a * HALF   # r = sign * (k * d + rem)
    edges[1] = (0, 0, 0)   # always inside: r = 0
    edges[2] = (0, 0, 0)
    args = (stride, HALF, 0, -k - 8, -k + 8)   # the bound is near -k
    assert_same_span(triangle_span(edges, *args), span_twin(edges, *args))


@settings(max_examples=1500, deadline=None)
@given(xy=st.lists(coord, min_size=6, max_size=6), n=st.integers(1, MAX_SAMPLE_RATE),
       row=st.integers(-LATTICE, LATTICE), near=st.booleans(),
       k0=st.integers(-(1 << 20), 1 << 20), width=st.integers(0, 512),
       rows=st.integers(1, 40))
def test_span_stepping_matches_exact_division_row_after_row(xy, n, row, near, k0, width, rows):
    """span_start / span_next, the bounds stepped down consecutive sample rows as a DDA,
    against the twin's division at every row."""
    edges = np.zeros((3, 3), np.int64)
    assume(triangle_edges(np.array(xy, np.int64), n, edges))
    if near:   # rows through the triangle, from above its top vertex
        row = min(xy[1], xy[3], xy[5]) - FIXED_ONE + row % (64 * FIXED_ONE)
        k0 = ((xy[0] + xy[2] + xy[4]) // 3) * n // FIXED_ONE - width // 2
    py = (row // FIXED_ONE) * FIXED_ONE * n + HALF
    state = span_start(edges, py)
    window = (k0 * n, (k0 + width) * n)
    for j in range(rows):
        lo, hi, state = span_next(state, *window)
        assert_same_span((lo, hi), span_twin(edges, FIXED_ONE, HALF, py + j * FIXED_ONE,
                                             *window))
