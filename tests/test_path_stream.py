"""PATH draws set up and binned while the list is built (tilerast.path_stream): the same
SetupScene and Bins as setup and binning after the list is complete, and the same bytes.

The builder hands on runs of as few as 50 edges here (PATH_CHUNK), so small scenes come in
many runs, with layers open across would-be cuts, bulk fills and lists from forked parts.
"""
from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from frontend.api import render_scene
from frontend.flatten import flatten_scene
from frontend.svg import load_scene
from tilerast import commands, setup
from tilerast.bin import _streamed, bin_commands
from tilerast.path_stream import PathStream
from tilerast.render import RenderSettings
from tilerast.setup import setup_commands
from tilerast.viewport import Viewport

from .shared_data import SEED_SVG, require
from .test_threads import _same, _stars

REPO = Path(__file__).resolve().parents[1]
N, TILE = 4, 16


SVGS = [REPO / "svg/samples/tilerast-demo.svg"] + [
    SEED_SVG / name for name in ("cmu462/illustration/05_lion.svg",
                                 "cmu462/illustration/08_monkeytree.svg",
                                 "cmu462/alpha/04_scotty.svg")]


def _both(cl, view, stream) -> tuple[bool, bool]:
    """Check the streamed setup and bins against those of no stream; whether setup took the
    stream's PATH edges, and whether binning took its bins."""
    w, h = view.width, view.height
    m = view.get_matrix()
    paths = stream.result(cl)
    sc0, st0 = setup_commands(cl, m, w, h, "linear")
    own = []   # the calls in which setup computed its own PATH edges
    screen_edges = setup._screen_edges
    setup._screen_edges = lambda *a: own.append(1) or screen_edges(*a)
    try:
        sc1, st1 = setup_commands(cl, m, w, h, "linear", 1, paths)
    finally:
        setup._screen_edges = screen_edges
    _same(sc0, sc1, "scene")
    assert st0 == st1
    _same(bin_commands(sc0, w, h, TILE, N), bin_commands(sc1, w, h, TILE, N, 1, paths), "bins")
    return not own, paths is not None and _streamed(paths, sc1, w, h, TILE, N)


@pytest.mark.parametrize("svg", SVGS, ids=lambda p: p.name)
def test_streamed_setup_is_the_setup_of_the_whole_list(svg, monkeypatch):
    require(svg)   # a seed file is skipped where ../shared is absent
    monkeypatch.setattr(commands, "PATH_CHUNK", 50)
    scene = load_scene(svg)
    view = Viewport.fit(scene.width, scene.height, 300, 300)
    stream = PathStream(view.get_matrix(), view.width, view.height, N, TILE)
    cl = flatten_scene(scene, view.scale, on_paths=stream)
    taken, binned = _both(cl, view, stream)
    assert taken == binned == (len(cl.edges) > 0)   # the stream's setup and bins taken


def test_streamed_stars_with_cut_edges_and_union_strokes(monkeypatch):
    """Union strokes merge edges into setup's list after the stream: binning falls back to
    binning the merged list, and the result is still that of no stream."""
    monkeypatch.setattr(commands, "PATH_CHUNK", 50)
    cl, view = _stars()
    stream = PathStream(view.get_matrix(), view.width, view.height, N, TILE)
    rebuilt = commands.CommandListBuilder(on_paths=stream)
    rebuilt.extend(cl)
    taken, binned = _both(rebuilt.build(), view, stream)
    assert taken, "the streamed setup should be taken"
    assert not binned, "the merged list must be binned anew, not from the stream's bins"


def test_a_stream_for_another_frame_or_list_is_not_taken(monkeypatch):
    monkeypatch.setattr(commands, "PATH_CHUNK", 50)
    scene = load_scene(REPO / "svg/samples/tilerast-demo.svg")
    view = Viewport.fit(scene.width, scene.height, 300, 300)
    other = Viewport.fit(scene.width, scene.height, 310, 300)
    stream = PathStream(other.get_matrix(), other.width, other.height, N, TILE)
    cl = flatten_scene(scene, view.scale, on_paths=stream)
    taken, binned = _both(cl, view, stream)   # another affine and size: setup computes its own
    assert not taken and not binned
    stream = PathStream(view.get_matrix(), view.width, view.height, N, TILE)
    half = commands.CommandListBuilder(on_paths=stream)
    half.extend(cl)
    half.build()
    b = commands.CommandListBuilder()
    b.extend(cl)
    b.extend(cl)
    assert stream.result(b.build()) is None   # more edges than were streamed


def test_an_error_on_the_stream_thread_reaches_the_caller():
    stream = PathStream((1, 0, 0, 1, 0, 0), 10, 10, N, TILE)
    stream(0, [(5, 0, 0, 0, 1, 0, 1.0)], np.zeros((1, 2)), 0, None)   # no edges
    with pytest.raises(TypeError):
        stream.result(commands.CommandListBuilder().build())


def test_rendered_bytes_with_and_without_the_stream(monkeypatch):
    monkeypatch.setattr(commands, "PATH_CHUNK", 50)
    scene = load_scene(REPO / "svg/samples/tilerast-demo.svg")
    one = render_scene(scene, 320, 240, RenderSettings(workers=1)).image
    two = render_scene(scene, 320, 240, RenderSettings(workers=2)).image
    assert np.array_equal(one, two)
