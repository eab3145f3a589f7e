"""A stroke drawn as its outline (frontend.stroke_outline, a nonzero PATH draw) covers the
samples that the union of its pieces (frontend.stroke's triangles, the UNION draw a clipped
stroke still is) covers. The two differ only within a hair (a few 1/FIXED_ONE px) of an edge:
a sample the union covers and the outline does not lies by an outline edge (its merged
corners round differently); one the outline covers and the union does not lies by one of the
union's edges (where a rectangle's end runs straight from corner to corner and the join's
side through the snapped vertex, the union has a crack up to a hair wide inside the stroke;
the outline, whose sides through the vertex cancel, has none)."""
from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from frontend.curves import Contours
from frontend.scene import LineCap, LineJoin
from frontend.stroke import stroke_triangles
from frontend.stroke_outline import stroke_outline
from frontend.svg import load_scene
from frontend.flatten import flatten_scene
from frontend.tessellate import ring_edges
from tilerast.commands import CommandListBuilder, Op, Rule
from tilerast.setup import setup_commands
from tilerast.viewport import Viewport

from .naive import edge_winding, sample_lattice

W, H = 48, 40
HAIR = 4.0   # 1/FIXED_ONE px: rounding of the merged corners, with room for the snapping


def _edges_of(b: CommandListBuilder):
    cl = b.build()
    sc, _ = setup_commands(cl, Viewport.fit(W, H, W, H).get_matrix(), W, H, "linear")
    assert len(sc.tri_xy) == 0 and (sc.draw_op == Op.PATH).all()
    return sc.edge_fx


def _distance_to_edges(edge_fx, n, px, py):
    """Distance (1/FIXED_ONE px) from each lattice point to the nearest edge."""
    best = np.full(px.shape, np.inf)
    qx, qy = px / n, py / n
    for x0, y0, x1, y1 in np.asarray(edge_fx, float):
        dx, dy = x1 - x0, y1 - y0
        t = np.clip(((qx - x0) * dx + (qy - y0) * dy) / max(dx * dx + dy * dy, 1e-12), 0, 1)
        best = np.minimum(best, np.hypot(qx - x0 - t * dx, qy - y0 - t * dy))
    return best


def _check(polyline, width, cap, join, closed, n, fewer=False):
    contours = Contours.from_polylines([np.array(polyline, float)], [closed])
    pts, tris = stroke_triangles(contours, width, cap, join, 4.0, 0.05)
    opts, loops = stroke_outline(contours, width, cap, join, 4.0, 0.05)
    union = np.zeros((0, 4), np.int32)
    if len(tris):   # (the stroker drops triangles whose area is zero in floating point)
        b = CommandListBuilder()
        b.fill(pts, tris, Rule.UNION, b.solid_paint((0.1, 0.2, 0.9, 0.5)))
        union = _edges_of(b)
    b = CommandListBuilder()
    b.path(opts, ring_edges(loops), Rule.NONZERO, b.solid_paint((0.1, 0.2, 0.9, 0.5)))
    outline = _edges_of(b)
    px, py = sample_lattice(W, H, n)
    want = edge_winding(union, n, px, py) != 0
    wind = edge_winding(outline, n, px, py)
    assert (wind >= 0).all() or (wind <= 0).all()
    lost = want & (wind == 0)
    assert (_distance_to_edges(outline, n, px[lost], py[lost]) <= HAIR).all()
    gained = ~want & (wind != 0)
    assert (_distance_to_edges(union, n, px[gained], py[gained]) <= HAIR).all()
    if fewer:   # a polyline with joins: its pieces' edges inside the outline are gone
        assert len(outline) < len(union)
    return len(outline), len(union)


@pytest.mark.parametrize("n", [1, 4])
@pytest.mark.parametrize("join", list(LineJoin))
@pytest.mark.parametrize("cap", list(LineCap))
def test_outline_covers_what_the_pieces_cover(n, join, cap):
    _check([[4, 30], [20, 6], [30, 33], [44, 8], [40, 36]], 5.0, cap, join, False, n, True)
    _check([[8, 8], [40, 10], [24, 34]], 3.3, cap, join, True, n, True)
    ang = np.linspace(0, 2 * np.pi, 90, endpoint=False)     # a flattened curve
    outline, union = _check(np.stack([24 + 15 * np.cos(ang),
                                      20 + 12 * np.sin(3 * ang) * np.cos(ang)], 1),
                            2.5, cap, join, False, n, True)
    if join == LineJoin.MITER:    # two edges a segment instead of a rectangle and a join
        assert outline < 0.5 * union
    for dot in ([[30.3, 20.6]], [[1.25, 1.25], [1.25, 1.25]]):   # a round dot: the same corners
        _check(dot, 7.3 if len(dot) == 1 else 2.0, cap, join, False, n)


@settings(max_examples=25, deadline=None)
@given(pts=st.lists(st.tuples(st.floats(-5, 55), st.floats(-5, 45)), min_size=2, max_size=7),
       width=st.floats(0.8, 9.0), closed=st.booleans(),
       cap=st.sampled_from(list(LineCap)), join=st.sampled_from(list(LineJoin)))
def test_random_strokes(pts, width, closed, cap, join):
    _check(pts, width, cap, join, closed, 2)


def test_strokes_are_outline_paths_unless_clipped():
    svg = b"""<svg xmlns="http://www.w3.org/2000/svg" width="40" height="40">
      <clipPath id="c"><rect width="20" height="40"/></clipPath>
      <path d="M5 5 L35 30" stroke="red" stroke-width="4"/>
      <svg x="0" y="0" width="20" height="40"><path d="M5 5 L35 30" stroke="blue"
        stroke-width="4"/></svg>
    </svg>"""
    cl = flatten_scene(load_scene(svg), 1.0)
    assert cl.draws["op"].tolist() == [Op.PATH, Op.FILL]
    assert cl.draws["rule"].tolist() == [Rule.NONZERO, Rule.UNION]
