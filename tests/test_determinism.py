"""The output is byte-identical for every --workers and --tile-size (geometry lives in global
fixed point and a tile is only a clip), at every sample rate."""
from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from frontend.api import output_size, render_file
from frontend.filters import bands
from frontend.flatten import flatten_scene
from frontend.svg import load_scene
from tilerast import render as render_mod
from tilerast.pool import TilePool
from tilerast.render import RenderSettings
from tilerast.viewport import Viewport

from .shared_data import SEED_SVG, require

REPO = Path(__file__).resolve().parents[1]
SCENES = [
    "cmu462/illustration/05_lion.svg",        # many polygons, translucent strokes
    "cmu462/illustration/07_lines.svg",       # hairlines
    "stanford-cs248/alpha/04_tree.svg",       # images with alpha
    "cmu462/hardcore/01_degenerate_square1.svg",  # slivers sharing a vertex
]
# The demo this wide is a middle-sized frame: worth a warm pool, not worth forking one
# (its estimated work lies between the two thresholds; checked by the tests that use it).
MIDDLE_WIDTH = 2400


def _middle_frame_cost(demo: Path) -> float:
    scene = load_scene(demo)
    w, h = output_size(scene, MIDDLE_WIDTH, None, None)
    viewport = Viewport.fit(scene.width, scene.height, w, h)
    job = render_mod.prepare(flatten_scene(scene, viewport.scale), viewport, RenderSettings(), {})
    return float(job.costs.sum())


@pytest.fixture(scope="module")
def pool():
    with TilePool(2) as p:
        yield p


@pytest.mark.parametrize("n", [1, 4])
@pytest.mark.parametrize("name", SCENES + ["demo"])
def test_identical_for_every_worker_count_and_tile_size(name, n, pool, monkeypatch):
    path = REPO / "svg/samples/tilerast-demo.svg" if name == "demo" else require(SEED_SVG) / name
    monkeypatch.setattr(render_mod, "IN_PROCESS_COST", 0.0)  # use the pool even when small
    ref = render_file(path, settings=RenderSettings(sample_rate=n, workers=1, tile_size=64)).image
    for tile in (16, 37, 128, 512):
        for p in (None, pool):
            r = render_file(path, settings=RenderSettings(sample_rate=n, workers=1,
                                                          tile_size=tile), pool=p)
            assert np.array_equal(r.image, ref), f"tile {tile}, pool {p is not None}"
            if p is not None:
                assert r.result.workers_used == 2 and set(np.unique(r.result.tile_worker)) <= {0, 1}


def test_a_pool_forks_only_for_a_frame_that_repays_the_fork(monkeypatch):
    demo = REPO / "svg/samples/tilerast-demo.svg"
    settings = RenderSettings(workers=2)
    with TilePool(2) as p:
        cost = _middle_frame_cost(demo)
        assert render_mod.IN_PROCESS_COST <= cost < \
            render_mod.IN_PROCESS_COST * render_mod.COLD_POOL_FACTOR
        r = render_file(demo, width=MIDDLE_WIDTH, settings=settings, pool=p)
        assert r.result.workers_used == 1 and not p.started
        with monkeypatch.context() as m:
            m.setattr(render_mod, "IN_PROCESS_COST", 0.0)
            assert render_file(demo, settings=settings, pool=p).result.workers_used == 2
        assert p.started
        # forked, the pool takes the frame: its cost is above a warm pool's threshold
        warm = render_file(demo, width=MIDDLE_WIDTH, settings=settings, pool=p)
        assert warm.result.workers_used == 2 and np.array_equal(warm.image, r.image)


def test_a_started_pool_takes_every_frame_worth_a_warm_pool():
    """TilePool.start() forks up front (as the viewer does), so a frame the unforked pool
    would keep in-process goes to the workers, with the same pixels."""
    demo = REPO / "svg/samples/tilerast-demo.svg"
    settings = RenderSettings(workers=2)
    alone = render_file(demo, width=MIDDLE_WIDTH, settings=RenderSettings(workers=1))
    with TilePool(2).start() as p:
        assert p.started
        r = render_file(demo, width=MIDDLE_WIDTH, settings=settings, pool=p)
        assert r.result.workers_used == 2 and np.array_equal(r.image, alone.image)


@pytest.mark.parametrize("workers", [1, 2, 16])
def test_chunks_cover_the_tile_order_once_and_shrink(workers):
    """Every tile in exactly one chunk, in the order given; the chunks' estimated cost falls
    from a share of the whole to at most 1/_TAIL of a worker's share (the last one: what is
    left), so that workers finish close together."""
    from tilerast import pool as pool_mod
    costs = np.random.default_rng(7).exponential(1.0, 4096)
    order = np.argsort(-costs, kind="stable").astype(np.int32)
    cuts = pool_mod._chunks(order, costs, workers)
    assert cuts[0] == 0 and cuts[-1] == len(order) and np.all(np.diff(cuts) > 0)
    share = [costs[order[a:b]].sum() for a, b in zip(cuts[:-1], cuts[1:])]
    total, smallest = costs.sum(), costs.sum() / (workers * pool_mod._TAIL)
    assert share[0] <= total / (pool_mod._SHARE * workers) + costs.max()
    assert share[0] > 4 * share[-2] and share[-2] <= smallest + costs.max()
    assert len(cuts) - 1 <= workers * pool_mod._TAIL
    assert list(pool_mod._chunks(order[:0], costs[:0], workers)) == [0]


# small, exact and box blurs, one axis each way, a rotated filtered group
FILTER_SVG = b"""<svg xmlns="http://www.w3.org/2000/svg" width="160" height="120">
<filter id="s" x="-0.3" y="-0.3" width="1.6" height="1.6"><feOffset dx="3" dy="5"/>
<feGaussianBlur stdDeviation="6 2.5"/><feColorMatrix values="0 0 0 0 0 0 0 0 0 0
0 0 0 0 0 0 0 0 0.5 0"/><feBlend in="SourceGraphic"/></filter>
<filter id="e"><feGaussianBlur stdDeviation="1.3 0.7"/></filter>
<rect x="10" y="10" width="80" height="50" rx="9" fill="#c33" filter="url(#s)"/>
<circle cx="110" cy="75" r="30" fill="#36c" filter="url(#e)"/>
<g filter="url(#s)" transform="rotate(20 80 60)"><circle cx="60" cy="90" r="15" fill="#3a3"/>
</g></svg>"""


def _render_filters(tile, workers=1, pool=None):
    settings = RenderSettings(sample_rate=2, tile_size=tile, workers=workers)
    return render_file(FILTER_SVG, settings=settings, pool=pool).image


def test_filter_scene_identical_for_every_worker_count_and_tile_size(pool, monkeypatch):
    """Filter blurs cut into bands on the pool's workers (frontend.filters.bands) change
    no byte either."""
    ref = _render_filters(64)
    calls = []
    real = TilePool.run_bands
    monkeypatch.setattr(TilePool, "run_bands",
                        lambda self, *a, **k: calls.append(1) or real(self, *a, **k))
    monkeypatch.setattr(bands, "POOL_PIXELS", 0)            # every blur on the pool
    monkeypatch.setattr(render_mod, "IN_PROCESS_COST", 0.0)  # and the frame
    for tile in (16, 37, 128):
        assert np.array_equal(_render_filters(tile, pool=pool), ref), f"tile {tile}, given pool"
        assert np.array_equal(_render_filters(tile, workers=2), ref), f"tile {tile}, own pool"
    assert len(calls) == 3 * 6   # the three filtered elements' blurs, in each of 6 renders
