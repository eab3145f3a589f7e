"""fill_triangles: the signed fan's winding sum against a naive crossing-number count."""
import numpy as np
from hypothesis import given, settings, strategies as st

from frontend.curves import Contours
from frontend.tessellate import fill_triangles

from .naive_geometry import crossing_winding, fan_orientation, triangle_winding


def check_winding(polygons, closed=None, samples=1500, seed=0, eps=1e-9):
    """Winding from the fan equals the crossing count at random points off every edge."""
    closed = [True] * len(polygons) if closed is None else closed
    contours = Contours.from_polylines(polygons, closed)
    points, tris = fill_triangles(contours)
    assert tris.dtype == np.int32 and points.dtype == np.float64
    assert np.all(fan_orientation(points, tris) != 0)
    allpts = np.concatenate([np.asarray(p, float) for p in polygons])
    lo, hi = allpts.min(axis=0) - 1, allpts.max(axis=0) + 1
    q = np.random.default_rng(seed).uniform(lo, hi, (samples, 2))
    got, tie = triangle_winding(points, tris, q, eps)
    q, got = q[~tie], got[~tie]
    expected = crossing_winding([contours.contour(i) for i in range(len(contours))], q)
    np.testing.assert_array_equal(got, expected)
    return expected, q


def star(n, k, r=10.0, centre=(0.0, 0.0)):
    a = 2 * np.pi * np.arange(n) * k / n
    return np.stack([centre[0] + r * np.sin(a), centre[1] + r * np.cos(a)], axis=1)


def circle(n, r, clockwise=False):
    a = 2 * np.pi * np.arange(n) / n * (-1 if clockwise else 1)
    return np.stack([r * np.cos(a), r * np.sin(a)], axis=1)


def test_pentagram_centre_winds_twice():
    poly = star(5, 2)
    check_winding([poly])
    points, tris = fill_triangles(Contours.from_polylines([poly], [True]))
    w, tie = triangle_winding(points, tris, [(0.01, 0.02)])   # off the fan's diagonals
    assert abs(w[0]) == 2 and not tie[0]            # nonzero fills the centre, evenodd leaves a hole


def test_rings_opposite_and_same_direction():
    w, _ = check_winding([circle(40, 10), circle(40, 5, clockwise=True)])
    assert set(np.abs(w)) == {0, 1}
    w, _ = check_winding([circle(40, 10), circle(40, 5)])
    assert set(np.abs(w)) == {0, 1, 2}


def test_spiral():
    t = np.linspace(0, 6 * np.pi, 300)
    outer = np.stack([t * np.cos(t), t * np.sin(t)], axis=1)
    inner = (outer * 0.8)[::-1]
    check_winding([np.concatenate([outer, inner])])


def test_touching_contours_and_shared_vertices():
    a = [(0, 0), (4, 0), (4, 4), (0, 4)]
    b = [(4, 0), (8, 0), (8, 4), (4, 4)]              # shares an edge with a
    c = [(4, 4), (6, 7), (2, 7)]                      # touches at one vertex
    check_winding([a, b, c])


def test_self_intersecting_outlines():
    bowtie = [(0, 0), (10, 10), (10, 0), (0, 10)]
    figure8 = [(0, 0), (5, 5), (10, 0), (10, 10), (5, 5), (0, 10)]
    check_winding([bowtie])
    check_winding([figure8])
    check_winding([star(7, 3), star(9, 4, centre=(3, 1))])


def test_open_contours_fill_as_closed_and_degenerates_vanish():
    tri = [(0, 0), (5, 0), (0, 5)]
    check_winding([tri], closed=[False])
    points, tris = fill_triangles(Contours.from_polylines([[(0, 0)], [(0, 0), (1, 1)],
                                                           [(0, 0), (1, 1), (2, 2)]],
                                                          [True, True, True]))
    assert tris.shape == (0, 3)


def test_collinear_runs_skip_zero_area_triangles():
    poly = [(0, 0), (1, 0), (2, 0), (3, 0), (3, 3)]
    points, tris = fill_triangles(Contours.from_polylines([poly], [True]))
    assert len(tris) == 2            # of the tree's three, (p0, p1, p2) lies on a line
    check_winding([poly])


def test_huge_concave_polygon():
    # 200,000 vertices: a comb of 1,000 teeth, each tooth 200 points along a wiggly outline.
    n = 200_000
    x = np.linspace(0, 1000, n)
    y = 10 + 5 * np.sin(x * 2 * np.pi) + 3 * np.sin(x * 37.0)
    poly = np.concatenate([np.stack([x, y], 1), [[1000, -5], [0, -5]]])
    contours = Contours.from_polylines([poly], [True])
    points, tris = fill_triangles(contours)
    assert len(tris) <= n
    q = np.random.default_rng(1).uniform((0, -6), (1000, 20), (150, 2))
    got, tie = triangle_winding(points, tris, q)
    q, got = q[~tie], got[~tie]
    assert len(q) > 140
    np.testing.assert_array_equal(got, crossing_winding([contours.contour(0)], q))


def test_fan_tree_keeps_triangles_local():
    # The plain fan from point 0 would give bounding boxes adding up to ~800x the circle's.
    ring = circle(5000, 100)
    points, tris = fill_triangles(Contours.from_polylines([ring], [True]))
    assert len(tris) == 4998
    corners = points[tris]
    extent = corners.max(axis=1) - corners.min(axis=1)
    assert (extent[:, 0] * extent[:, 1]).sum() < 3.0 * 200 * 200
    assert np.isclose(np.abs(fan_orientation(points, tris)).sum() / 2, np.pi * 100**2, rtol=1e-3)


@settings(max_examples=60, deadline=None)
@given(st.lists(st.tuples(st.integers(-20, 20), st.integers(-20, 20)), min_size=3, max_size=25),
       st.integers(0, 2**31 - 1))
def test_random_polygons(verts, seed):
    check_winding([np.array(verts, float)], samples=300, seed=seed)
