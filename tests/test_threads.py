"""Setup's and binning's PATH kernels over runs of whole draws on threads (tilerast.threads):
every thread count gives the arrays of one thread, element for element.

The scenes are split into runs as short as one edge (MIN_PART = 1), so small scenes take
every path the big ones do: edges far beyond the guard box (cut, pieces dropped right of
the screen), clipped strokes (UNION edges), translucent layers, draws over many tiles.
"""
from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from frontend.curves import Contours
from frontend.flatten import flatten_scene
from frontend.scene import LineCap, LineJoin
from frontend.stroke import stroke_triangles
from frontend.svg import load_scene
from frontend.tessellate import fill_edges
from tilerast import threads
from tilerast.bin import bin_commands
from tilerast.commands import CommandListBuilder, Op, Rule
from tilerast.render import RenderSettings, render_commands
from tilerast.setup import setup_commands
from tilerast.viewport import Viewport

from .shared_data import SEED_SVG, require

REPO = Path(__file__).resolve().parents[1]
W, H = 150, 110


def _stars():
    """Stars whose spikes reach 1e7 px (cut at the guard box, some pieces right of the
    screen) and small ones, some inside a translucent layer, and between them zigzag
    strokes drawn as UNION fills (as clipped strokes are)."""
    b = CommandListBuilder()
    rng = np.random.default_rng(7)
    for i in range(12):
        if i == 4:
            b.push_layer()
        k = int(rng.integers(5, 40))
        a = np.arange(2 * k) * np.pi / k
        far = 1e7 if i % 3 == 0 else rng.uniform(10, 60)
        r = np.where(np.arange(2 * k) % 2 == 0, far, rng.uniform(3, 9))
        cx, cy = rng.uniform(0, W), rng.uniform(0, H)
        star = np.stack([cx + r * np.sin(a), cy - r * np.cos(a)], axis=1)
        c = Contours.from_polylines([star], [True])
        paint = b.solid_paint((rng.uniform(), rng.uniform(), rng.uniform(), 0.7))
        b.path(c.points, fill_edges(c), Rule.EVENODD if i % 2 else Rule.NONZERO, paint)
        if i % 4 == 1:
            zigzag = Contours.from_polylines([rng.uniform(0, [W, H], (6, 2))], [False])
            pts, tris = stroke_triangles(zigzag, 4.0, LineCap.ROUND, LineJoin.MITER, 4.0, 0.1)
            b.fill(pts, tris, Rule.UNION, paint)
        if i == 8:
            b.pop_layer(0.5)
    return b.build(), Viewport.fit(W, H, W, H)


def _svg(path: Path, width: int):
    scene = load_scene(path)
    view = Viewport.fit(scene.width, scene.height, width, width)
    return flatten_scene(scene, view.scale), view


def _scenes():
    yield "stars", _stars
    yield "demo", lambda: _svg(REPO / "svg/samples/tilerast-demo.svg", 300)
    for name in ("cmu462/illustration/05_lion.svg", "cmu462/illustration/08_monkeytree.svg"):
        yield name, lambda name=name: _svg(require(SEED_SVG) / name, 200)


def _setup_and_bin(cl, view, n, count):
    w, h = view.width, view.height
    sc, stats = setup_commands(cl, view.get_matrix(), w, h, "linear", count)
    return sc, stats, bin_commands(sc, w, h, 16, n, count)


def _same(a, b, what):
    for field in a._fields:
        x, y = getattr(a, field), getattr(b, field)
        assert x.dtype == y.dtype and np.array_equal(x, y), f"{what}.{field}"


@pytest.mark.parametrize("name,make", list(_scenes()), ids=[n for n, _ in _scenes()])
def test_every_thread_count_gives_the_arrays_of_one(name, make, monkeypatch):
    monkeypatch.setattr(threads, "MIN_PART", 1)
    cl, view = make()
    sc1, stats1, bins1 = _setup_and_bin(cl, view, 4, 1)
    assert len(sc1.edge_fx) > 0
    for count in (2, 3, 7):
        sc, stats, bins = _setup_and_bin(cl, view, 4, count)
        _same(sc1, sc, f"{count} threads: scene")
        _same(bins1, bins, f"{count} threads: bins")
        assert stats == stats1


def test_the_stars_take_the_paths_compared(monkeypatch):
    """The stars scene has cut edges, UNION strokes and splits into several runs."""
    cl, view = _stars()
    sc, stats, _ = _setup_and_bin(cl, view, 4, 1)
    assert stats.clipped > 50
    assert ((cl.draws["rule"] == Rule.UNION) & (sc.draw_op == Op.PATH)).sum() == 3
    monkeypatch.setattr(threads, "MIN_PART", 1)
    assert len(threads.draw_parts(sc.edge_draw, 4)) == 5


def test_threaded_render_is_byte_identical(monkeypatch):
    monkeypatch.setattr(threads, "MIN_PART", 1)
    cl, view = _stars()
    one = render_commands(cl, view, RenderSettings(workers=1)).image
    two = render_commands(cl, view, RenderSettings(workers=2)).image
    assert np.array_equal(one, two)


@settings(max_examples=200, deadline=None)
@given(sizes=st.lists(st.integers(1, 30), min_size=1, max_size=40),
       count=st.integers(1, 9), min_part=st.integers(1, 50))
def test_draw_parts_cut_between_draws(sizes, count, min_part):
    draw = np.repeat(np.arange(len(sizes)) * 2, sizes)   # sorted, with gaps in the ids
    old = threads.MIN_PART
    threads.MIN_PART = min_part
    try:
        cuts = threads.draw_parts(draw, count)
    finally:
        threads.MIN_PART = old
    assert cuts[0] == 0 and cuts[-1] == len(draw)
    assert (np.diff(cuts) > 0).all() and len(cuts) - 1 <= count
    assert all(draw[c - 1] != draw[c] for c in cuts[1:-1])
    if len(draw) < 2 * min_part:
        assert len(cuts) == 2


def test_run_all_keeps_order_and_raises():
    assert threads.run_all([lambda i=i: i * i for i in range(5)]) == [0, 1, 4, 9, 16]
    assert threads.run_all([]) == []

    def fail():
        raise ValueError("bad run")
    with pytest.raises(ValueError, match="bad run"):
        threads.run_all([lambda: 1, fail, lambda: 2])
