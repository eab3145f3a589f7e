"""Setup's one-pass kernels against their twins in whole numpy arrays (tests/naive.py), bit
for bit: hairline segments on screen (segment_pass: literal cases, degenerate ones (NaN,
infinity, overflowing spans, points, lines along a side, outside a side, exactly on one) and
random ones, at origins other than (0, 0)), and draw boxes grown by their rows' boxes
(union_bbox)."""
from __future__ import annotations

import numpy as np
import pytest

from tilerast.setup import union_bbox
from tilerast.setup_edges import segment_pass

from .naive import screen_segments
from .naive import union_bbox as naive_union_bbox


def _check(pts, ox=0, oy=0, width=16, height=12):
    pts = np.ascontiguousarray(pts, np.float64).reshape(-1, 2)
    segs = np.arange(len(pts) - len(pts) % 2, dtype=np.int32).reshape(-1, 2)
    draw = (np.arange(len(segs)) // 2).astype(np.int32)
    got = segment_pass(pts, segs, draw, ox, oy, width, height)
    want = screen_segments(pts, segs, draw, ox, oy, width, height)
    for g, w in zip(got[:3], want[:3]):
        assert g.dtype == w.dtype and g.shape == w.shape and np.array_equal(g, w)
    assert got[3] == want[3]
    return got


def test_a_segment_across_the_screen_is_cut_at_its_sides():
    fx, draw, box, dropped = _check([[-4.0, 6.0], [20.0, 6.0]])
    assert fx.tolist() == [[0, 6 * 256, 16 * 256, 6 * 256]] and draw.tolist() == [0]
    assert box.tolist() == [[0, 5, 16, 8]] and dropped == 0


def test_degenerate_segments():
    nan, inf = np.nan, np.inf
    fx, draw, _, dropped = _check([
        [1.0, 1.0], [1.0, 1.0],          # a point: snaps to one, dropped
        [nan, 2.0], [3.0, 4.0],          # non-finite: dropped and counted
        [inf, 2.0], [3.0, 4.0],
        [-1e308, 5.0], [1e308, 5.0],     # its span overflows to infinity
        [0.0, -3.0], [10.0, -3.0],       # parallel to the top, outside it
        [0.0, 0.0], [16.0, 0.0],         # along the top side
        [16.0, 0.0], [16.0, 12.0],       # along the right side
        [2.0, 3.0], [2.0000001, 3.0],    # shorter than a fixed-point step
        [-5.0, -5.0], [30.0, 30.0],      # a diagonal cut at both ends
    ])
    assert dropped == 2 and len(fx) >= 3


@pytest.mark.parametrize("origin", [(0, 0), (32, -16), (-7, 5)])
def test_random_segments_match_the_twin(origin):
    rng = np.random.default_rng(25)
    ox, oy = origin
    pts = rng.uniform(-30, 50, (4000, 2)) + origin
    pts[rng.random(4000) < 0.05] = np.nan
    pts[rng.random(4000) < 0.05, 0] = 1e300
    pts[::7] = np.round(pts[::7])   # endpoints on pixel edges
    pts[1::13] = pts[0::13][:len(pts[1::13])]   # zero-length ones
    _check(pts, ox, oy, 40, 24)


def test_no_segments():
    fx, draw, box, dropped = _check(np.zeros((0, 2)))
    assert fx.shape == (0, 4) and draw.shape == (0,) and box.shape == (0, 4) and dropped == 0


@pytest.mark.parametrize("rows", [0, 1, 7, 500])
def test_draw_boxes_grow_as_the_twin_grows_them(rows):
    rng = np.random.default_rng(rows)
    draws = 12
    owner = np.sort(rng.integers(0, draws, rows)).astype(np.int32)
    lo = rng.integers(-50, 100, (rows, 2))
    bbox = np.concatenate([lo, lo + rng.integers(0, 40, (rows, 2))], axis=1).astype(np.int32)
    start = np.zeros((draws, 4), np.int32)
    start[:, :2] = np.iinfo(np.int32).max
    start[::3] = [5, 5, 9, 9]   # a box some draws have already
    got, want = start.copy(), start.copy()
    union_bbox(bbox, owner, got)
    naive_union_bbox(bbox, owner, want)
    assert np.array_equal(got, want)
