"""PATH draws (sparse scanlines, tilerast.raster_path / bin_path) against their twins.

- the naive twin: tests/naive.edge_winding counts every edge's crossing per sample, and
  naive_render blends per sample: the render must match it bit for bit;
- the triangle path: the same contours as a signed fan tree (FILL) give the same winding
  numbers sample for sample (the crossing rule is the top-left rule), so the same bytes;
- every tiling and sample rate, solid paints (blended while the scanlines are walked) and
  gradient paints (through the stencil and cover_draw), aliased draws, edges far off screen
  and beyond the guard box, horizontal edges, shared edges.
"""
from __future__ import annotations

import numpy as np
import pytest
from hypothesis import assume, given, settings
from hypothesis import strategies as st

from frontend.curves import Contours
from frontend.tessellate import fill_edges, fill_triangles
from tilerast.commands import ALIASED, CommandListBuilder, PaintKind, Rule, Spread
from tilerast.affine import Affine
from tilerast.gradient import gradient_ramp
from tilerast.intdiv import floor_div, log2_or_minus1
from tilerast.render import RenderSettings, render_commands
from tilerast.setup import setup_commands
from tilerast.viewport import Viewport

from .naive import naive_render

W, H = 70, 50


def _lists(polys, rule, flags=0, gradient=False):
    """(PATH CommandList, FILL CommandList) of the same closed polygons and paint."""
    contours = Contours.from_polylines(polys, [True] * len(polys))
    out = []
    for as_path in (True, False):
        b = CommandListBuilder()
        if gradient:
            ramp = gradient_ramp([(0.0, (1.0, 0.2, 0.1, 1.0)), (1.0, (0.1, 0.3, 1.0, 0.6))])
            paint = b.gradient_paint(PaintKind.LINEAR, ramp, Affine(W, 0, 0, H, 0, 0),
                                     (0.0, 0.0, 0.0), Spread.PAD, 1.0)
        else:
            b.solid_paint((0.9, 0.6, 0.1, 1.0))
            paint = b.solid_paint((0.2, 0.5, 0.9, 0.6))
            b.fill(np.array([[0, 0], [W, 0], [0, H]], float), [[0, 1, 2]], Rule.NONZERO, 0)
        if as_path:
            b.path(contours.points, fill_edges(contours), rule, paint, flags)
        else:
            pts, tris = fill_triangles(contours)
            b.fill(pts, tris, rule, paint, flags)
        out.append(b.build())
    return out


def _render(cl, n, tile, view=None):
    view = view or Viewport.fit(W, H, W, H)
    return render_commands(cl, view, RenderSettings(sample_rate=n, tile_size=tile,
                                                    workers=1)).image


def _check(polys, rule, n, tile, flags=0, gradient=False, view=None):
    path, fan = _lists(polys, rule, flags, gradient)
    view = view or Viewport.fit(W, H, W, H)
    img = _render(path, n, tile, view)
    sc, _ = setup_commands(path, view.get_matrix(), W, H, "linear")
    assert len(sc.edge_fx) and (sc.draw_op == 5).any()
    assert np.array_equal(img, naive_render(sc, W, H, n, "linear"))
    assert np.array_equal(img, _render(fan, n, tile, view))
    return img


def _star(cx, cy, r, k, step):
    a = np.arange(k) * step * 2 * np.pi / k
    return np.stack([cx + r * np.sin(a), cy - r * np.cos(a)], axis=1)


@pytest.mark.parametrize("n", [1, 2, 3, 4, 8])
@pytest.mark.parametrize("tile", [8, 16, 64])
@pytest.mark.parametrize("rule", [Rule.NONZERO, Rule.EVENODD])
def test_stars_and_holes_match_both_twins(n, tile, rule):
    polys = [_star(30, 25, 22, 7, 3), _star(50, 30, 15, 5, 2),
             np.array([[5, 5], [65, 5], [65, 45], [5, 45]], float)[::-1],
             np.array([[20, 20], [40, 20], [40, 30], [20, 30]], float)]
    img = _check(polys, rule, n, tile)
    assert (img[..., 3] > 0).mean() > 0.5


@pytest.mark.parametrize("n", [1, 4])
def test_aliased_and_gradient_draws_match(n):
    polys = [_star(35, 25, 24, 9, 4)]
    _check(polys, Rule.EVENODD, n, 16, flags=ALIASED)
    _check(polys, Rule.NONZERO, n, 16, gradient=True)


@pytest.mark.parametrize("n", [1, 4])
def test_geometry_off_screen_and_horizontal_edges(n):
    """Edges far left (carry the winding in the backdrop), above, below and right of the
    screen, and horizontal ones that cross tile sides (a triangle whose lower edge is
    horizontal and whose tip is off screen to the right)."""
    polys = [np.array([[-500, -40], [300, 10], [-200, 400]], float),
             np.array([[60, 10], [90, 30], [40, 30]], float),
             np.array([[10, 47.5], [30, 47.5], [30, 60], [10, 60]], float),
             np.array([[-3000, 12], [-2990, 12], [-2990, 14.5], [-3000, 14.5]], float)]
    _check(polys, Rule.NONZERO, n, 16)
    _check(polys, Rule.EVENODD, n, 8)


def test_beyond_the_guard_box_covers_the_screen():
    polys = [np.array([[-1e30, -1e30], [1e30, -1e30], [0, 1e30]]),
             np.array([[-1e9, 20], [1e9, 20.5], [1e9, 21], [-1e9, 21.2]])]
    path, _ = _lists(polys, Rule.EVENODD)
    view = Viewport.fit(W, H, W, H)
    sc, stats = setup_commands(path, view.get_matrix(), W, H, "linear")
    assert stats.clipped >= 2
    img = _render(path, 4, 16)
    assert np.array_equal(img, naive_render(sc, W, H, 4, "linear"))
    alpha = img[..., 3]   # the 0.6 paint everywhere but in the even-odd band y = 20..21.2
    assert (alpha[:19] >= 153).all() and (alpha[22:] >= 153).all()
    assert alpha[20, 60] < 153


def test_many_edges_cut_at_the_guard_box():
    """A star whose 60 spikes reach 1e7 px, far beyond the guard box: every spike's edges
    are cut (setup's edge buffer grows past its first size), and the screen shows the
    star's core and the spikes' roots as the signed fan of the same polygon draws them."""
    a = np.arange(120) * np.pi / 60
    r = np.where(np.arange(120) % 2 == 0, 1e7, 12.0)
    star = np.stack([35 + r * np.sin(a), 25 - r * np.cos(a)], axis=1)
    path, _ = _lists([star], Rule.NONZERO)
    sc, stats = setup_commands(path, Viewport.fit(W, H, W, H).get_matrix(), W, H, "linear")
    assert stats.clipped >= 100 and len(sc.edge_fx) > len(path.edges) + 16
    img = _check([star], Rule.NONZERO, 2, 16)
    assert (img[25, 37:46, 3] == 153).all()   # the core, right of the opaque corner triangle


@pytest.mark.parametrize("n", [1, 4, 8])
def test_shared_edges_cancel_exactly(n):
    """A grid of squares as one path, each square its own contour: the inner edges run both
    ways and cancel, so the result is the outer square, with no seam sample."""
    polys = [np.array([[x, y], [x + 9.3, y], [x + 9.3, y + 7.7], [x, y + 7.7]])
             for x in 4 + 9.3 * np.arange(6) for y in 3.5 + 7.7 * np.arange(6)]
    img = _check(polys, Rule.NONZERO, n, 16)
    one = _check([np.array([[4, 3.5], [4 + 6 * 9.3, 3.5], [4 + 6 * 9.3, 3.5 + 6 * 7.7],
                            [4, 3.5 + 6 * 7.7]])], Rule.NONZERO, n, 16)
    assert np.array_equal(img, one)


@pytest.mark.parametrize("n", [1, 3, 4])
def test_shapes_spanning_a_few_rows_of_a_tile(n):
    """Shapes that cross only some rows of a 64-pixel tile, whose rows above and below are
    not walked: small ones inside the tile, one that starts far left and ends mid-tile (its
    winding enters through the backdrop and the rays down the tile's left side), and one
    covering the rows below its last edge (a winding that stays nonzero to the tile's
    foot)."""
    polys = [np.array([[10, 20.3], [18, 20.3], [14, 26.7]], float),
             np.array([[30, 5.2], [33.7, 5.2], [33.7, 6.1], [30, 6.1]], float),
             np.array([[-400, 30.5], [45, 33.25], [-400, 37.8]], float),
             np.array([[50, 44.6], [68, 44.6], [68, 90], [50, 90]], float)]
    for rule in (Rule.NONZERO, Rule.EVENODD):
        _check(polys, rule, n, 64)
        _check(polys, rule, n, 64, flags=ALIASED)


@settings(max_examples=40, deadline=None)
@given(pts=st.lists(st.tuples(st.floats(-30, 100), st.floats(-30, 80)), min_size=3,
                    max_size=12),
       n=st.sampled_from([1, 2, 4]), tile=st.sampled_from([8, 16, 32]),
       rule=st.sampled_from([Rule.NONZERO, Rule.EVENODD]),
       zoom=st.sampled_from([1.0, 7.5, 0.3]))
def test_random_polygons_any_tiling_and_zoom(pts, n, tile, rule, zoom):
    poly = np.array(pts, float)
    assume(len(np.unique(poly, axis=0)) >= 3)
    view = Viewport(35.0, 25.0, 25.0 / zoom, W, H)
    path, fan = _lists([poly], rule)
    sc, _ = setup_commands(path, view.get_matrix(), W, H, "linear")
    img = _render(path, n, tile, view)
    assert np.array_equal(img, naive_render(sc, W, H, n, "linear"))
    assert np.array_equal(img, _render(fan, n, tile, view))


@settings(max_examples=200, deadline=None)
@given(st.integers(-2**40, 2**40), st.sampled_from([1, 2, 3, 4, 5, 8, 48, 64, 96, 2**16, 3 * 2**14,
                                                    2**20]))
def test_floor_div_by_shift_is_floor_division(a, b):
    """The shift taken for a power-of-two divisor floors as // does, negative numbers too."""
    shift = log2_or_minus1(b)
    assert (shift >= 0) == (b & (b - 1) == 0) and (shift < 0 or 1 << shift == b)
    assert floor_div(a, b, shift) == a // b
