"""flatten_path against de Casteljau sampled densely: deviation, point counts, bookkeeping."""
import numpy as np
import pytest

from frontend.curves import Contours, flatten_path
from frontend.scene import PathData, Verb

from .naive_geometry import bezier_point, distance_to_polyline

M, L, Q, C, Z = Verb.MOVE, Verb.LINE, Verb.QUAD, Verb.CUBIC, Verb.CLOSE


def path(verbs, points):
    return PathData(np.array(verbs, np.uint8), np.array(points, float).reshape(-1, 2))


def max_deviation(ctrl, tolerance, samples=4001):
    verb = Q if len(ctrl) == 3 else C
    poly = flatten_path(path([M, verb], ctrl), tolerance).points
    ts = np.linspace(0, 1, samples)
    curve = bezier_point(ctrl, ts)
    # both ways: no stretch of curve far from the polyline, no polyline vertex off the curve
    back = distance_to_polyline(poly[:: max(1, len(poly) // 50)], curve).max()
    return max(distance_to_polyline(curve, poly).max(), back), poly


def random_curves(seed, count, degree):
    rng = np.random.default_rng(seed)
    return [rng.uniform(-100, 100, (degree + 1, 2)) for _ in range(count)]


@pytest.mark.parametrize("degree", [2, 3])
@pytest.mark.parametrize("tolerance", [1e-3, 0.1, 5.0])
def test_random_curves_stay_within_tolerance(degree, tolerance):
    count = 4 if tolerance < 0.01 else 12     # fine tolerances: few curves, long polylines
    for ctrl in random_curves(degree * 7 + int(tolerance * 1000), count, degree):
        dev, poly = max_deviation(ctrl, tolerance)
        assert dev <= tolerance * (1 + 1e-9)
        assert np.array_equal(poly[0], ctrl[0]) and np.array_equal(poly[-1], ctrl[-1])


@pytest.mark.parametrize("ctrl", [
    [(0, 0), (100, 100), (0, 100), (100, 0)],       # cusp-like loop
    [(0, 0), (100, 0), (0, 0), (100, 0)],            # collinear, reverses twice
    [(0, 0), (50, 80), (50, 80), (100, 0)],          # coincident middle controls
    [(10, 10), (10, 10), (10, 10), (60, 10)],        # degenerate start
])
def test_cusps_and_degenerate_controls(ctrl):
    ctrl = np.array(ctrl, float)
    for tol in (1e-2, 1.0):
        dev, _ = max_deviation(ctrl, tol)
        assert dev <= tol * (1 + 1e-9)


def test_fully_degenerate_cubic_is_a_dot():
    c = flatten_path(path([M, C], [(5, 5)] * 4), 0.1)
    assert c.points.tolist() == [[5, 5]] and c.starts.tolist() == [0, 1]


def test_huge_tolerance_gives_a_chord():
    c = flatten_path(path([M, C], [(0, 0), (1, 2), (3, 2), (4, 0)]), 1e9)
    assert c.points.tolist() == [[0, 0], [4, 0]]


def test_point_count_grows_as_inverse_sqrt_tolerance():
    ctrl = [(0, 0), (30, 200), (170, -100), (200, 50)]
    n = [len(flatten_path(path([M, C], ctrl), tol).points) - 1 for tol in (1e-1, 1e-3, 1e-5)]
    assert 8 < n[1] / n[0] < 12 and 9 < n[2] / n[1] < 11


def test_lines_are_not_subdivided_and_duplicates_drop():
    c = flatten_path(path([M, L, L, L, L], [(0, 0), (3, 0), (3, 0), (3, 4), (0, 0)]), 1e-6)
    assert c.points.tolist() == [[0, 0], [3, 0], [3, 4], [0, 0]]
    assert c.closed.tolist() == [False]


def test_subpath_bookkeeping():
    verbs = [M, L, L, Z, L, Z, Z, M, M, Q, M, Z]
    pts = [(0, 0), (10, 0), (10, 10), (5, 5), (7, 7), (8, 8), (9, 9), (10, 10), (3, 3)]
    c = flatten_path(path(verbs, pts), 0.5)
    polys = [c.contour(i).tolist() for i in range(len(c))]
    assert polys == [[[0, 0], [10, 0], [10, 10]],
                     [[0, 0], [5, 5]],             # drawing after CLOSE restarts at (0, 0)
                     [[7, 7]],                      # a lone MOVE is a 1-point contour
                     [[8, 8], [10, 10]],            # a straight quad is one step
                     [[3, 3]]]
    assert c.closed.tolist() == [True, True, False, False, True]


def test_closed_contour_drops_repeated_first_point():
    c = flatten_path(path([M, L, L, L, Z], [(0, 0), (1, 0), (1, 1), (0, 0)]), 0.1)
    assert c.points.tolist() == [[0, 0], [1, 0], [1, 1]]


def test_empty_path_and_bad_tolerance():
    c = flatten_path(PathData.empty(), 0.1)
    assert len(c) == 0 and c.points.shape == (0, 2) and c.starts.tolist() == [0]
    with pytest.raises(ValueError):
        flatten_path(path([M, L], [(0, 0), (1, 1)]), 0.0)


def test_many_curves_at_once_match_one_by_one():
    curves = random_curves(3, 300, 3)
    verbs, pts = [], []
    for ctrl in curves:
        verbs += [M, C]
        pts += list(ctrl)
    together = flatten_path(path(verbs, pts), 0.05)
    for i, ctrl in enumerate(curves):
        alone = flatten_path(path([M, C], ctrl), 0.05).points
        assert np.array_equal(together.contour(i), alone)


def test_from_polylines_enforces_invariants():
    c = Contours.from_polylines([[(0, 0), (0, 0), (1, 0), (0, 0)], [(2, 2)]], [True, False])
    assert c.points.tolist() == [[0, 0], [1, 0], [2, 2]] and c.starts.tolist() == [0, 2, 3]
