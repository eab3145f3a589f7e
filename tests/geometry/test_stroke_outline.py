"""stroke_outline against the SVG stroke area written out piece by piece (naive_geometry's
stroke_primitives): nonzero winding of its loops covers every point deep inside the pieces
and none clearly outside, and the winding is never negative (every loop turns one way)."""
import math

import numpy as np
import pytest
from hypothesis import given, settings, strategies as st

from frontend.curves import Contours, flatten_path
from frontend.scene import LineCap, LineJoin, PathData, Verb
from frontend.stroke_outline import stroke_outline

from .naive_geometry import crossing_winding, distance_to_polyline
from .test_stroke import ZIGZAG, check_against_pieces, probe

CAPS, JOINS = list(LineCap), list(LineJoin)


def winding(contours, width, cap, join, limit, tol, q):
    points, loops = stroke_outline(contours, width, cap, join, limit, tol)
    assert points.dtype == np.float64 and loops[0] == 0 and loops[-1] == len(points)
    w = crossing_winding([points[a:b] for a, b in zip(loops[:-1], loops[1:])], q)
    assert (w >= 0).all() or (w <= 0).all(), (w.min(), w.max())
    return w


def check_outline(poly, closed, width, cap, join, limit=4.0, tol=1e-3, samples=1500, seed=0):
    contours = Contours.from_polylines([np.asarray(poly, float)], [closed])
    check_against_pieces(contours.contour(0), closed, width, cap, join, limit, tol, samples,
                         seed, lambda q: winding(contours, width, cap, join, limit, tol, q) != 0)


@pytest.mark.parametrize("cap", CAPS)
@pytest.mark.parametrize("join", JOINS)
@pytest.mark.parametrize("closed", [False, True])
def test_zigzag_every_style(cap, join, closed):
    check_outline(ZIGZAG, closed, 6.0, cap, join)


@pytest.mark.parametrize("join", JOINS)
@pytest.mark.parametrize("degrees", [0.5, 30.0, 89.0, 91.0, 179.0])
@pytest.mark.parametrize("limit", [4.0, 200.0])
def test_sharp_and_shallow_joins(join, degrees, limit):
    """The outer side takes the tip, the inner side the crossing of the offset lines where
    the turn and the segments allow it; a thick stroke on short segments may not."""
    a = math.radians(degrees)
    for width in (2.0, 9.0, 30.0):
        poly = [(0, 0), (10, 0), (10 - 10 * math.cos(a), 10 * math.sin(a))]
        check_outline(poly, False, width, LineCap.BUTT, join, limit, samples=3000)


@pytest.mark.parametrize("join", JOINS)
@pytest.mark.parametrize("segments", [3, 8, 64, 400])
@pytest.mark.parametrize("ratio", [0.2, 0.99, 1.0, 1.01, 2.0, 2.2, 6.0])
def test_polygon_circles_of_every_thickness(join, segments, ratio):
    """A circle of radius 10 as a polygon, stroked up to far past its centre: the inner side's
    short cuts must not overlap (a hole in the middle) however many segments there are."""
    ang = np.linspace(0, 2 * np.pi, segments, endpoint=False)
    poly = 10 * np.stack([np.cos(ang), np.sin(ang)], axis=1)
    for closed in (True, False):
        check_outline(poly, closed, 10 * ratio, LineCap.BUTT, join, samples=2000, seed=segments)


@pytest.mark.parametrize("cap", CAPS)
@pytest.mark.parametrize("join", JOINS)
def test_cusps_reversals_and_closed_two_point_contours(cap, join):
    check_outline([(0, 0), (10, 0), (4, 0)], False, 3.0, cap, join)
    check_outline([(0, 0), (10, 0), (4, 0.001), (8, 5)], False, 3.0, cap, join)
    check_outline([(0, 0), (5, 0), (10, 0), (3, 0)], True, 3.0, cap, join)
    check_outline([(0, 0), (10, 0)], True, 3.0, cap, join)


@pytest.mark.parametrize("cap", CAPS)
def test_zero_length_subpaths_are_dots(cap):
    path = PathData(np.array([Verb.MOVE, Verb.LINE, Verb.MOVE, Verb.CLOSE], np.uint8),
                    np.array([(5, 5), (5, 5), (20, 5)], float))
    contours = flatten_path(path, 0.1)
    q = np.array([(5 + 1.9, 5 + 0.2), (5 - 1.39, 5 + 1.39), (5 + 1.9, 5 + 1.9), (5 + 2.1, 5),
                  (20.5, 5.5)])
    expect = {LineCap.BUTT: [False, False, False, False, False],
              LineCap.ROUND: [True, True, False, False, True],
              LineCap.SQUARE: [True, True, True, False, True]}[cap]
    got = winding(contours, 4.0, cap, LineJoin.MITER, 4.0, 1e-3, q) != 0
    assert got.tolist() == expect
    check_outline([(0.0, 0.0)], False, 4.0, cap, LineJoin.ROUND)


def test_miter_limit_switches_exactly_at_the_limit():
    # the miter of test_stroke's twin of this test: exactly 4 x width at V, no rounding
    V, d1 = np.array([10.0, 0.0]), np.array([-0.875, math.sqrt(0.234375)])
    contours = Contours.from_polylines([np.array([(0.0, 0.0), tuple(V), tuple(V + 8 * d1)])],
                                       [False])
    bisector = (np.array([1.0, 0.0]) - d1) / np.linalg.norm(np.array([1.0, 0.0]) - d1)
    near_tip = V + 3.95 * bisector
    below = np.nextafter(4.0, 0.0)
    for join in (LineJoin.MITER, LineJoin.MITER_CLIP):
        for limit, tip in ((4.0, True), (below, join == LineJoin.MITER_CLIP), (1.0, False)):
            w = winding(contours, 2.0, LineCap.BUTT, join, limit, 1e-3, near_tip)
            assert (w != 0).tolist() == [tip], (join, limit)


def test_round_pieces_stay_within_tolerance():
    for tol in (1.0, 0.1, 0.01):
        contours = Contours.from_polylines([np.array([(0.0, 0.0)])], [False])
        ang = np.linspace(0, 2 * np.pi, 720, endpoint=False)
        circle = np.stack([np.cos(ang), np.sin(ang)], axis=1)
        inner = winding(contours, 20.0, LineCap.ROUND, LineJoin.ROUND, 4.0, tol,
                        circle * (10 - tol - 1e-9))
        outer = winding(contours, 20.0, LineCap.ROUND, LineJoin.ROUND, 4.0, tol,
                        circle * (10 + 1e-9))
        assert (inner != 0).all() and (outer == 0).all()


def test_smooth_curves_cost_two_edges_a_segment():
    """A flattened circle's segments turn a little each: a mitered stroke is then one point
    per vertex and side (the reason for this module); a bevel or a one-chord round join adds
    its chord on the outer side."""
    ang = np.linspace(0, 2 * np.pi, 200, endpoint=False)
    contours = Contours.from_polylines([50 * np.stack([np.cos(ang), np.sin(ang)], 1)], [True])
    for join, per_vertex in ((LineJoin.MITER, 2), (LineJoin.ROUND, 3), (LineJoin.BEVEL, 3)):
        points, loops = stroke_outline(contours, 4.0, LineCap.BUTT, join, 4.0, 0.1)
        assert len(points) == per_vertex * 200 and len(loops) == 3


def test_no_width_no_loops():
    contours = Contours.from_polylines([np.array([(0.0, 0.0), (1.0, 0.0)])], [False])
    for w in (0.0, -1.0, float("nan")):
        points, loops = stroke_outline(contours, w, LineCap.BUTT, LineJoin.MITER, 4.0, 0.1)
        assert points.shape == (0, 2) and loops.tolist() == [0]


polylines = st.lists(st.tuples(st.integers(-30, 30), st.integers(-30, 30)), min_size=1, max_size=7)


@settings(max_examples=60, deadline=None)
@given(polylines, st.booleans(), st.floats(0.5, 12), st.sampled_from(CAPS),
       st.sampled_from(JOINS), st.floats(1.0, 10.0), st.integers(0, 2**31 - 1))
def test_property_matches_the_svg_pieces(poly, closed, width, cap, join, limit, seed):
    poly = np.array(poly, float)
    poly = poly[np.r_[True, (np.diff(poly, axis=0) != 0).any(axis=1)]]
    check_outline(poly, closed and len(poly) > 1, width, cap, join, limit, samples=300,
                  seed=seed)


@settings(max_examples=40, deadline=None)
@given(st.integers(5, 80), st.floats(0.01, 1.5), st.floats(0.05, 3.0), st.floats(0.2, 10.0),
       st.booleans(), st.sampled_from(CAPS), st.sampled_from(JOINS), st.integers(0, 2**31 - 1))
def test_property_wiggles_and_spirals(k, bend, step, width, closed, cap, join, seed):
    """Random smooth-to-jagged polylines, the shape of flattened curves: many short segments
    that turn a little (the inner short cut) or a lot (the path through the vertex)."""
    rng = np.random.default_rng(seed)
    th = np.cumsum(rng.normal(0, bend, k))
    d = rng.uniform(0.3, 1.0, k) * step
    poly = np.cumsum(np.stack([np.cos(th) * d, np.sin(th) * d], axis=1), axis=0)
    check_outline(poly, closed, width, cap, join, 4.0, samples=800, seed=seed)


def test_round_round_is_the_distance_band():
    poly = np.array([(0, 0), (20, 0), (22, 15), (5, 3), (30, 30)], float)
    contours = Contours.from_polylines([poly], [False])
    q = probe(poly, 4.0, 4.0, 4000, 1)
    d = distance_to_polyline(q, poly)
    covered = winding(contours, 4.0, LineCap.ROUND, LineJoin.ROUND, 4.0, 1e-3, q) != 0
    assert covered[d <= 2.0 - 2e-3].all()
    assert not covered[d >= 2.0 + 1e-9].any()
