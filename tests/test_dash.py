"""The dasher (frontend.dash) against a naive twin in exact arithmetic, and dashes measured
on rendered output."""
from fractions import Fraction as F
import random

import numpy as np
import pytest

from frontend.api import render_svg
from frontend.curves import Contours
from frontend.dash import MAX_DASHES, dash_contours

# unit steps with rational lengths: axis steps and 3-4-5 triangles
STEPS = [(1, 0), (0, 1), (-1, 0), (0, -1), (3, 4), (-4, 3), (3, -4), (-3, -4)]


def naive_dashes(poly, closed, dashes, offset):
    """Dashes of one polyline as lists of exact points: the arc-length intervals where the
    pattern (shifted by offset) is on, a closed polyline's last and first joined."""
    pts = [tuple(map(F, p)) for p in poly]
    ring = pts + [pts[0]] if closed else pts
    segs = []
    for a, b in zip(ring[:-1], ring[1:]):
        d2 = (b[0] - a[0]) ** 2 + (b[1] - a[1]) ** 2
        length = F(int(round(float(d2) ** 0.5 * 1)))   # the steps make whole lengths
        assert length * length == d2
        segs.append((a, b, length))
    total_len = sum(s[2] for s in segs)
    d = [F(x) for x in dashes]
    period = sum(d)
    phase = F(offset) % period
    s, k, intervals = -phase, 0, []
    while s < total_len:
        if k % 2 == 0:
            lo, hi = max(s, F(0)), min(s + d[k % len(d)], total_len)
            if hi > lo:
                intervals.append([lo, hi])
        s += d[k % len(d)]
        k += 1

    def at(u):
        for a, b, length in segs:
            if u <= length:
                return (a[0] + (b[0] - a[0]) * u / length, a[1] + (b[1] - a[1]) * u / length)
            u -= length
        return ring[-1]

    def piece(lo, hi):
        out, acc = [at(lo)], F(0)
        for a, b, length in segs[:-1]:
            acc += length
            if lo < acc < hi:
                out.append(b)
        out.append(at(hi))
        return out

    if closed and intervals and intervals[0][0] == 0 and intervals[-1][1] == total_len:
        if len(intervals) == 1:
            return [pts], [True]
        first = intervals.pop(0)
        last = intervals.pop()
        intervals.append(None)
        joined = piece(*last) + piece(*first)[1:]
        return [piece(*iv) for iv in intervals[:-1]] + [joined], [False] * len(intervals)
    return [piece(*iv) for iv in intervals], [False] * len(intervals)


def random_polyline(rng):
    x, y = rng.randint(-20, 20), rng.randint(-20, 20)
    pts = [(x, y)]
    if rng.random() < 0.3:   # a rectangle: closes along whole steps
        w, h = rng.randint(1, 9), rng.randint(1, 9)
        return [(x, y), (x + w, y), (x + w, y + h), (x, y + h)]
    for _ in range(rng.randint(1, 7)):
        dx, dy = rng.choice(STEPS)
        k = rng.randint(1, 4)
        x, y = x + dx * k, y + dy * k
        if (x, y) != pts[-1]:
            pts.append((x, y))
    return pts


def _whole_closing(p):
    d2 = (p[0][0] - p[-1][0]) ** 2 + (p[0][1] - p[-1][1]) ** 2
    return round(d2 ** 0.5) ** 2 == d2


def as_set(polys):
    return sorted(tuple(round(float(v), 9) for p in poly for v in p) for poly in polys)


@pytest.mark.parametrize("seed", range(60))
def test_dasher_matches_exact_twin(seed):
    rng = random.Random(seed)
    polys = [random_polyline(rng) for _ in range(rng.randint(1, 3))]
    polys = [p for p in polys if len(p) >= 2]
    closed = [rng.random() < 0.7 and len(p) >= 3 and _whole_closing(p) for p in polys]
    # dyadic lengths: the float walk makes the same on/off decisions as the exact one
    dashes = [rng.choice([0.5, 1, 1.25, 2, 3, 4.5]) for _ in range(rng.choice([2, 4, 6]))]
    offset = rng.choice([0, 0.75, -2.5, 7, 100.25])
    expect = []
    for p, c in zip(polys, closed):
        got, _ = naive_dashes(p, c, dashes, offset)
        expect += got
    contours = Contours.from_polylines([np.array(p, float) for p in polys], closed)
    out = dash_contours(contours, dashes, offset)
    polys_out = [out.contour(i).tolist() for i in range(len(out))]
    assert as_set(polys_out) == as_set(expect)


def test_closed_contour_joins_first_and_last_dash():
    square = Contours.from_polylines([np.array([[0, 0], [10, 0], [10, 10], [0, 10.0]])], [True])
    # 40 long, 6 on / 4 off from 2 into the pattern: on over -2..4, 8..14, ..., 38..44
    out = dash_contours(square, [6, 4], 2)
    assert len(out) == 4
    joined = [out.contour(i).tolist() for i in range(len(out))]
    # the dash that starts at (0, 2) on the last side runs through (0, 0) to (4, 0)
    assert [[0.0, 2.0], [0.0, 0.0], [4.0, 0.0]] in joined


def test_zero_length_dashes_are_tiny_pieces_along_the_path():
    line = Contours.from_polylines([np.array([[0, 0], [0, 30.0]])], [False])
    out = dash_contours(line, [0, 10], 0)
    assert len(out) == 4   # at 0, 10, 20, 30
    for i in range(len(out)):
        a, b = out.contour(i)
        assert a[0] == b[0] == 0.0 and 0 < b[1] - a[1] < 1e-6   # along +y


def test_too_many_dashes_refused():
    line = Contours.from_polylines([np.array([[0, 0], [1e6, 0.0]])], [False])
    assert dash_contours(line, [0.25, 0.25], 0) is None
    assert MAX_DASHES == 1_000_000


def _line_svg(dash):
    return ('<svg xmlns="http://www.w3.org/2000/svg" width="200" height="20">'
            '<path d="M 10 10 L 190 10" stroke="black" stroke-width="4" '
            'stroke-dasharray="%s"/></svg>' % dash).encode()


@pytest.mark.parametrize("n", [1, 2, 4, 8])
@pytest.mark.parametrize("dash,share,edges", [("10 10", 0.5, 18), ("3.3 1.7", 0.66, 72),
                                               ("1 2", 1 / 3, 120)])
def test_dash_ink_is_the_pattern_share(n, dash, share, edges):
    img = render_svg(_line_svg(dash), sample_rate=n, color_space="srgb")
    ink = img[..., 3].astype(np.float64).sum() / 255.0 / 4.0   # px of length, 4 px wide
    # each dash end may be off by one sample column (1/n px) and an 8-bit code a pixel
    assert abs(ink - 180 * share) <= edges / n / 2 + 180 * 2 / 255


def test_dashes_before_the_transform():
    """Under scale(4, 1) a 5-unit dash is 20 px long along x and the pattern is measured in
    user units, not device pixels."""
    doc = ('<svg xmlns="http://www.w3.org/2000/svg" width="200" height="40">'
           '<path transform="scale(4 1)" d="M 5 20 L 45 20" stroke="black" '
           'stroke-width="8" stroke-dasharray="5 5"/></svg>').encode()
    img = render_svg(doc, sample_rate=4, color_space="srgb")
    row = img[20, :, 3]
    assert row[20:40].min() == 255 and row[40:60].max() == 0 and row[60:80].min() == 255
