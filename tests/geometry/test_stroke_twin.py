"""The stroke kernels against their numpy twin (naive_stroke): the same points and triangles
in the same order, bit for bit, for every cap and join, so renders stay byte-identical."""
import math

import numpy as np
import pytest
from hypothesis import given, settings, strategies as st

from frontend.curves import Contours
from frontend.scene import LineCap, LineJoin
from frontend.stroke import stroke_triangles

from . import naive_stroke

CAPS, JOINS = list(LineCap), list(LineJoin)


def assert_same(contours, width, cap, join, limit, tol):
    points, tris = stroke_triangles(contours, width, cap, join, limit, tol)
    want_points, want_tris = naive_stroke.stroke_triangles(contours, width, cap, join, limit, tol)
    assert points.dtype == np.float64 and tris.dtype == np.int32
    assert points.shape == want_points.shape and tris.shape == want_tris.shape
    assert np.array_equal(points.view(np.int64), want_points.view(np.int64))  # -0.0 too
    assert np.array_equal(tris, want_tris)


def random_contours(rng, k):
    """k polylines of 1..9 points, on an integer grid (collinear runs, exact reversals and
    right angles) or off it, half of them closed."""
    polys = []
    for _ in range(k):
        n = int(rng.integers(1, 10))
        if rng.random() < 0.5:
            polys.append(rng.integers(-6, 7, (n, 2)).astype(float))
        else:
            polys.append(np.cumsum(rng.normal(0, 10, (n, 2)), axis=0))
    return Contours.from_polylines(polys, rng.random(k) < 0.5)


@pytest.mark.parametrize("cap", CAPS)
@pytest.mark.parametrize("join", JOINS)
def test_random_contours_every_style(cap, join):
    rng = np.random.default_rng(int(cap) * 10 + int(join))
    for _ in range(60):
        contours = random_contours(rng, int(rng.integers(1, 6)))
        width = float(rng.uniform(0.2, 12))
        limit = float(rng.choice([0.5, 1.0, math.sqrt(2), rng.uniform(1, 8)]))
        tol = float(rng.choice([1e-3, 0.05, 1.0, 50.0]))
        assert_same(contours, width, cap, join, limit, tol)


@pytest.mark.parametrize("cap", CAPS)
@pytest.mark.parametrize("join", JOINS)
def test_special_contours(cap, join):
    """Dots, a closed 2-point contour, a straight run, a reversal, a join at the limit."""
    d1 = (-0.875, math.sqrt(0.234375))            # a miter of exactly 4 x width at (10, 0)
    polys = [[(5, 5)], [(0, 0), (10, 0)], [(0, 0), (5, 0), (10, 0), (3, 0)],
             [(0, 0), (10, 0), (10 + 8 * d1[0], 8 * d1[1])], [(-0.0, 1), (-0.0, 2), (3, 2)]]
    for closed in (False, True):
        contours = Contours.from_polylines(polys, [closed] * len(polys))
        for limit in (4.0, np.nextafter(4.0, 0.0)):
            assert_same(contours, 2.0, cap, join, limit, 1e-3)


@settings(max_examples=60, deadline=None)
@given(st.lists(st.lists(st.tuples(st.integers(-20, 20), st.integers(-20, 20)), min_size=1,
                         max_size=6), min_size=1, max_size=4),
       st.integers(0, 15), st.floats(0.1, 20), st.sampled_from(CAPS), st.sampled_from(JOINS),
       st.floats(0.5, 10), st.sampled_from([1e-3, 0.1, 5.0]))
def test_property_same_as_twin(polys, closed_bits, width, cap, join, limit, tol):
    closed = [bool(closed_bits >> i & 1) for i in range(len(polys))]
    contours = Contours.from_polylines([np.array(p, float) for p in polys], closed)
    assert_same(contours, width, cap, join, limit, tol)
