"""stroke_triangles against the SVG stroke area written out piece by piece (naive twin)."""
import math

import numpy as np
import pytest
from hypothesis import given, settings, strategies as st

from frontend.curves import Contours, flatten_path
from frontend.scene import LineCap, LineJoin, PathData, Verb
from frontend.stroke import stroke_triangles

from .naive_geometry import (distance_to_polyline, stroke_depth, stroke_gap, stroke_primitives,
                             triangle_covered)

CAPS, JOINS = list(LineCap), list(LineJoin)


def stroke(poly, closed, width, cap=LineCap.BUTT, join=LineJoin.MITER, limit=4.0, tol=1e-3):
    contours = Contours.from_polylines([poly], [closed])
    points, tris = stroke_triangles(contours, width, cap, join, limit, tol)
    assert points.dtype == np.float64 and tris.dtype == np.int32 and tris.shape[1] == 3
    return contours.contour(0), points, tris


def probe(poly, width, reach, samples, seed):
    """Random points near the polyline (within reach) and in its padded bounding box."""
    rng = np.random.default_rng(seed)
    poly = np.asarray(poly, float)
    seg = rng.integers(0, max(len(poly) - 1, 1), samples)
    t = rng.uniform(0, 1, (samples, 1))
    on = poly[seg] + t * (poly[np.minimum(seg + 1, len(poly) - 1)] - poly[seg])
    near = on + rng.uniform(-reach, reach, (samples, 2))
    lo, hi = poly.min(axis=0) - reach, poly.max(axis=0) + reach
    return np.concatenate([near, rng.uniform(lo, hi, (samples // 2, 2))])


def check_against_pieces(ring, closed, width, cap, join, limit, tol, samples, seed, covers):
    """Deep inside the SVG stroke => covered; clearly outside it => not covered, where
    `covers(q)` says which of the points q a stroker's output covers."""
    regions = stroke_primitives(ring, closed, width, cap, join, limit)
    h = width / 2
    q = probe(ring, width, h * (limit + 1.5), samples, seed)
    covered = covers(q)
    inside = stroke_depth(regions, q) >= tol + 1e-9 * h   # round pieces sit within tol inside
    outside = stroke_gap(regions, q) >= 1e-9 * h
    assert covered[inside].all(), q[inside & ~covered][:5]
    assert not covered[outside].any(), q[outside & covered][:5]
    return q, covered


def check_stroke(poly, closed, width, cap, join, limit=4.0, tol=1e-3, samples=1500, seed=0):
    ring, points, tris = stroke(poly, closed, width, cap, join, limit, tol)
    return check_against_pieces(ring, closed, width, cap, join, limit, tol, samples, seed,
                                lambda q: triangle_covered(points, tris, q))


ZIGZAG = [(0, 0), (30, 0), (35, 20), (10, 22), (40, 40), (41, 0), (60, 10), (20, 10.5)]


@pytest.mark.parametrize("cap", CAPS)
@pytest.mark.parametrize("join", JOINS)
@pytest.mark.parametrize("closed", [False, True])
def test_zigzag_every_style(cap, join, closed):
    check_stroke(ZIGZAG, closed, 6.0, cap, join)


@pytest.mark.parametrize("join", JOINS)
@pytest.mark.parametrize("degrees", [1.0, 179.0])
@pytest.mark.parametrize("limit", [4.0, 200.0])
def test_sharp_and_shallow_joins(join, degrees, limit):
    """An angle of `degrees` between the two segments at the vertex (10, 0)."""
    a = math.radians(degrees)
    poly = [(0, 0), (10, 0), (10 - 10 * math.cos(a), 10 * math.sin(a))]
    check_stroke(poly, False, 2.0, LineCap.BUTT, join, limit, samples=3000)


def test_round_round_is_the_distance_band():
    poly = [(0, 0), (20, 0), (22, 15), (5, 3), (30, 30)]
    ring, points, tris = stroke(poly, False, 4.0, LineCap.ROUND, LineJoin.ROUND)
    q = probe(ring, 4.0, 4.0, 4000, 1)
    d = distance_to_polyline(q, ring)
    covered = triangle_covered(points, tris, q)
    assert covered[d <= 2.0 - 2e-3].all()
    assert not covered[d >= 2.0 + 1e-9].any()


@pytest.mark.parametrize("cap", CAPS)
@pytest.mark.parametrize("join", JOINS)
def test_cusp_where_the_path_reverses(cap, join):
    check_stroke([(0, 0), (10, 0), (4, 0)], False, 3.0, cap, join)
    check_stroke([(0, 0), (10, 0), (4, 0.001), (8, 5)], False, 3.0, cap, join)


@pytest.mark.parametrize("join", JOINS)
def test_closed_two_point_contour_reverses_at_both_ends(join):
    check_stroke([(0, 0), (10, 0)], True, 3.0, LineCap.BUTT, join)


def test_closed_square_has_joins_at_the_start():
    _, points, tris = stroke([(0, 0), (10, 0), (10, 10), (0, 10)], True, 2.0)
    corners = [(-0.95, -0.95), (10.95, 10.95)]          # miter tips of the start and a corner
    assert triangle_covered(points, tris, corners).all()
    _, points, tris = stroke([(0, 0), (10, 0), (10, 10), (0, 10)], False, 2.0)
    assert not triangle_covered(points, tris, [(-0.5, -0.95)]).any()   # butt: open start


@pytest.mark.parametrize("cap", CAPS)
def test_zero_length_subpath(cap):
    path = PathData(np.array([Verb.MOVE, Verb.LINE, Verb.MOVE, Verb.CLOSE], np.uint8),
                    np.array([(5, 5), (5, 5), (20, 5)], float))
    contours = flatten_path(path, 0.1)
    assert np.diff(contours.starts).tolist() == [1, 1]
    points, tris = stroke_triangles(contours, 4.0, cap, LineJoin.MITER, 4.0, 1e-3)
    q = np.array([(5 + 1.9, 5 + 0.2), (5 - 1.39, 5 + 1.39), (5 + 1.9, 5 + 1.9), (5 + 2.1, 5),
                  (20.5, 5.5)])
    expect = {LineCap.BUTT: [False, False, False, False, False],
              LineCap.ROUND: [True, True, False, False, True],
              LineCap.SQUARE: [True, True, True, False, True]}[cap]
    assert triangle_covered(points, tris, q).tolist() == expect
    check_stroke([(0.0, 0.0)], False, 4.0, cap, LineJoin.ROUND)


def test_miter_limit_switches_exactly_at_the_limit():
    # cos(angle between segments) = -0.875 exactly (checked below): miter length / width is
    # 1 / sin(angle / 2) = sqrt(2 / (1 - 0.875)) = 4 with no rounding, so limit 4 must miter
    # (SVG bevels only when the ratio EXCEEDS the limit) and the next float below must bevel.
    V, d1 = np.array([10.0, 0.0]), np.array([-0.875, math.sqrt(0.234375)])
    poly = [(0.0, 0.0), tuple(V), tuple(V + 8 * d1)]
    assert ((V + 8 * d1 - V) / np.linalg.norm(8 * d1))[0] == -0.875
    bisector = (np.array([1.0, 0.0]) - d1) / np.linalg.norm(np.array([1.0, 0.0]) - d1)
    near_tip = [V + 3.95 * bisector]                # the tip is 4 * h = 4 from V
    below = np.nextafter(4.0, 0.0)
    for join in (LineJoin.MITER, LineJoin.MITER_CLIP):
        for limit, tip in ((4.0, True), (below, join == LineJoin.MITER_CLIP), (1.0, False)):
            _, points, tris = stroke(poly, False, 2.0, join=join, limit=limit)
            assert triangle_covered(points, tris, near_tip).tolist() == [tip], (join, limit)
    # a right angle: the ratio is sqrt(2)
    poly = [(0, 0), (10, 0), (10, 10)]
    for limit, tip in ((math.sqrt(2) * (1 + 1e-9), True), (math.sqrt(2) * (1 - 1e-9), False)):
        _, points, tris = stroke(poly, False, 2.0, join=LineJoin.MITER, limit=limit)
        assert triangle_covered(points, tris, [(10.9, -0.9)]).tolist() == [tip], limit
        check_stroke(poly, True, 2.0, LineCap.BUTT, LineJoin.MITER, limit, samples=3000)


def test_miter_clip_cuts_at_limit_times_half_width():
    poly = [(0, 0), (10, 0), (0, 1)]               # a sharp turn: an 11.4 x width miter
    _, points, tris = stroke(poly, False, 2.0, join=LineJoin.MITER_CLIP, limit=3.0)
    bisector = np.array([1.0, 0.0]) - np.array([-10.0, 1.0]) / math.hypot(10, 1)
    bisector /= np.linalg.norm(bisector)
    V = np.array([10.0, 0.0])
    assert triangle_covered(points, tris, [V + 2.99 * bisector]).all()
    assert not triangle_covered(points, tris, [V + 3.01 * bisector]).any()
    check_stroke(poly, False, 2.0, LineCap.BUTT, LineJoin.MITER_CLIP, 3.0, samples=3000)


def test_no_width_no_triangles():
    for w in (0.0, -1.0, float("nan")):
        _, points, tris = stroke([(0, 0), (1, 0)], False, w)
        assert len(tris) == 0 and points.shape == (0, 2)


def test_round_pieces_stay_within_tolerance():
    for tol in (1.0, 0.1, 0.01):
        ring, points, tris = stroke([(0, 0), (0, 0.0)], False, 20.0, LineCap.ROUND, tol=tol)
        ang = np.linspace(0, 2 * np.pi, 720, endpoint=False)
        circle = np.stack([np.cos(ang), np.sin(ang)], axis=1)
        assert triangle_covered(points, tris, circle * (10 - tol - 1e-9)).all()
        assert not triangle_covered(points, tris, circle * (10 + 1e-9)).any()


polylines = st.lists(st.tuples(st.integers(-30, 30), st.integers(-30, 30)), min_size=1, max_size=7)


@settings(max_examples=40, deadline=None)
@given(polylines, st.floats(0.5, 12), st.integers(0, 2**31 - 1))
def test_property_round_stroke_covers_the_distance_band(poly, width, seed):
    ring, points, tris = stroke(np.array(poly, float), False, width, LineCap.ROUND, LineJoin.ROUND)
    q = probe(ring, width, width, 300, seed)
    d = distance_to_polyline(q, ring)
    covered = triangle_covered(points, tris, q)
    assert covered[d <= width / 2 - 2e-3].all()
    assert not covered[d >= width / 2 + 1e-9].any()


@settings(max_examples=40, deadline=None)
@given(polylines, st.booleans(), st.floats(0.5, 12), st.sampled_from(CAPS),
       st.sampled_from(JOINS), st.floats(1.0, 10.0), st.integers(0, 2**31 - 1))
def test_property_matches_the_svg_pieces(poly, closed, width, cap, join, limit, seed):
    check_stroke(np.array(poly, float), closed, width, cap, join, limit, samples=300, seed=seed)
