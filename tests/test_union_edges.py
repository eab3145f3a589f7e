"""Strokes (UNION fills) become PATH edges in setup (tilerast.union_edges): at every sample
the edges' winding number is (up to one sign for all) the number of the draw's snapped
triangles covering it, so nonzero over the edges is the union, sample for sample; fan
diagonals cancel."""
from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from frontend.curves import Contours
from frontend.scene import LineCap, LineJoin
from frontend.stroke import stroke_triangles
from tilerast.commands import CommandListBuilder, Op, Rule
from tilerast.setup import _screen_triangles, setup_commands
from tilerast.viewport import Viewport

from .naive import edge_winding, inside_samples, sample_lattice

W, H = 48, 40


def _check(polyline, width, cap, join, closed, n, cancels=False):
    contours = Contours.from_polylines([np.array(polyline, float)], [closed])
    pts, tris = stroke_triangles(contours, width, cap, join, 4.0, 0.05)
    if len(tris) == 0:
        return
    b = CommandListBuilder()
    b.fill(pts, tris, Rule.UNION, b.solid_paint((0.1, 0.2, 0.9, 0.5)))
    cl = b.build()
    m = Viewport.fit(W, H, W, H).get_matrix()
    sc, _ = setup_commands(cl, m, W, H, "linear")
    tri, _, _, _, _, _ = _screen_triangles(cl, m.apply(cl.points), W, H)
    assert len(sc.tri_xy) == 0 and sc.draw_op[0] == Op.PATH
    px, py = sample_lattice(W, H, n)
    count = np.zeros(px.shape, np.int64)
    for xy in tri:
        count += inside_samples(xy, n, px, py)
    wind = edge_winding(sc.edge_fx, n, px, py)
    assert (wind <= 0).all() or (wind >= 0).all()   # every triangle turned the same way
    assert np.array_equal(np.abs(wind), count)
    assert len(sc.edge_fx) <= 3 * len(tri)
    if cancels:   # rectangles and fans of more than one triangle lose their shared edges
        assert len(sc.edge_fx) < 0.8 * 3 * len(tri)


@pytest.mark.parametrize("n", [1, 4])
@pytest.mark.parametrize("join", [LineJoin.ROUND, LineJoin.MITER, LineJoin.BEVEL])
def test_stroke_edges_count_the_covering_triangles(n, join):
    _check([[4, 30], [20, 6], [30, 33], [44, 8], [40, 36]], 5.0, LineCap.ROUND, join, False, n,
           cancels=True)
    _check([[8, 8], [40, 10], [24, 34]], 3.3, LineCap.SQUARE, join, True, n, cancels=True)


@settings(max_examples=25, deadline=None)
@given(pts=st.lists(st.tuples(st.floats(-5, 55), st.floats(-5, 45)), min_size=2, max_size=7),
       width=st.floats(0.8, 9.0), closed=st.booleans(),
       cap=st.sampled_from(list(LineCap)), join=st.sampled_from(list(LineJoin)))
def test_random_strokes(pts, width, closed, cap, join):
    _check(pts, width, cap, join, closed, 2)
