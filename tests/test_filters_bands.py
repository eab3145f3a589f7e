"""Filter blurs spread over the pool (frontend.filters.bands, TilePool.run_bands): the same
bytes as in one piece for every band count, worker count and tile size, small blurs kept
in-process, and a failing band task reported as the pool reports a failing tile. A whole
filtered scene on the pool is in tests/test_determinism.py."""
from __future__ import annotations

import numpy as np
import pytest

from frontend.filters import bands
from frontend.filters.blur import gaussian_blur, plan
from tilerast.pool import TilePool, WorkerError

RNG = np.random.default_rng(7)
# sx, sy pairs: the recursive filter (both axes, one only), box passes (both axes, one
# only, one axis under 2)
SIGMAS = [(0.6, 1.5), (1.5, 0.0), (0.0, 0.8), (2.0, 5.5), (4.0, 0.0), (1.2, 3.0),
          (11.0, 11.0)]


@pytest.fixture(scope="module")
def pool():
    with TilePool(2) as p:
        yield p


def _banded(data, sx, sy, nx, ny):
    """The band tasks run here, band by band, over a dict standing in for the arena."""
    mid = np.empty(data.shape, np.float32 if plan(sx, sy).box else np.float64)
    v = {"src": data, "mid": mid, "out": np.empty_like(data)}
    p = plan(sx, sy)
    if sx > 0:
        for b in range(nx):
            bands._x_band(v, b, nx, sx, p, "mid" if sy > 0 else "out")
    if sy > 0:
        for b in range(ny):
            bands._y_band(v, b, ny, sy, p, "mid" if sx > 0 else "src")
    return v["out"]


@pytest.mark.parametrize("sx,sy", SIGMAS)
def test_bands_give_the_bytes_of_one_piece(sx, sy):
    data = RNG.random((4, 23, 31)).astype(np.float32)
    whole = gaussian_blur(data, sx, sy)
    for nx, ny in ((1, 1), (2, 3), (7, 5), (23, 31)):
        assert np.array_equal(_banded(data, sx, sy, nx, ny), whole), (nx, ny)


@pytest.mark.parametrize("sx,sy", SIGMAS)
def test_pool_blur_gives_the_bytes_of_one_piece(sx, sy, pool, monkeypatch):
    monkeypatch.setattr(bands, "POOL_PIXELS", 0)
    data = RNG.random((4, 40, 29)).astype(np.float32)
    got = bands.blur(data, sx, sy, pool)
    assert pool.started and np.array_equal(got, gaussian_blur(data, sx, sy))


def test_small_blurs_and_foreign_pools_stay_in_process(pool):
    assert not bands.on_pool((4, 64, 64), pool)             # under POOL_PIXELS
    assert bands.on_pool((4, 1024, 1024), pool)
    assert not bands.on_pool((4, 1024, 1024), TilePool(1))  # one worker: nothing to share
    assert not bands.on_pool((4, 1024, 1024), None)
    other = TilePool(2)
    other._owner = -1   # as a flatten part's forked copy of its parent's pool
    assert not other.usable_here and not bands.on_pool((4, 1024, 1024), other)


def fail_band(v, band, bands_, at):
    if band == at:
        raise ValueError("band %d failed" % band)
    v["out"][band] = band


def test_a_failing_band_is_a_worker_error_and_the_pool_recovers(pool):
    with pytest.raises(WorkerError, match="band 3 failed"):
        pool.run_bands([(fail_band, 6, (3,))], {}, {"out": ((6,), np.int64)})
    got = pool.run_bands([(fail_band, 6, (-1,))], {}, {"out": ((6,), np.int64)})["out"]
    assert got.tolist() == list(range(6))
