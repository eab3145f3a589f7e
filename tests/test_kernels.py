"""Each kernel against its naive twin (tests/naive.py), and the whole backend against the
brute-force per-sample renderer, exactly: tiny literal grids, random and degenerate cases."""
from __future__ import annotations

import numpy as np
import pytest

from tilerast import pool as pool_mod
from tilerast import render as render_mod
from tilerast.affine import Affine
from tilerast.bin import bin_commands
from tilerast.commands import CommandListBuilder, ImageFilter, Rule
from tilerast.pool import TilePool
from tilerast.render import RenderSettings, render_commands
from tilerast.setup import setup_commands
from tilerast.viewport import Viewport

from .naive import hairline_coverage, inside_samples, naive_bins, naive_render, sample_lattice


def _render_both(cl, w, h, n, tile, cs="linear", pool=None):
    vp = Viewport.fit(w, h, w, h)
    fast = render_commands(cl, vp, RenderSettings(sample_rate=n, tile_size=tile, color_space=cs),
                           pool=pool).image
    sc, _ = setup_commands(cl, vp.get_matrix(), w, h, cs)
    return fast, naive_render(sc, w, h, n, cs)


def _random_scene(rng, w, h, ntri=12, with_layers=True):
    b = CommandListBuilder()
    for i in range(ntri):
        pts = rng.random((3, 2)) * [w * 1.4, h * 1.4] - [w * 0.2, h * 0.2]
        if i % 4 == 0:  # snap some vertices to pixel and tile corners
            pts = np.round(pts / 4) * 4
        alpha = 1.0 if i % 3 == 0 else float(rng.random())
        paint = b.solid_paint((*rng.random(3), alpha))
        kind = i % 6
        if kind == 1:  # a signed fan with evenodd
            fan = rng.random((6, 2)) * [w, h]
            b.fill(fan, [[0, k, k + 1] for k in range(1, 5)], Rule.EVENODD, paint)
        elif kind == 2:   # a polyline, then a reversal that overlaps itself (clamped to 1)
            b.hairline(pts, [[0, 1], [1, 2], [2, 1]], paint, float(rng.random()),
                       flags=(i // 6) % 2)
        elif kind == 3 and with_layers:
            b.push_layer()
            b.fill(pts, [[0, 1, 2]], Rule.NONZERO, paint)
            b.fill(pts[::-1] + 1.5, [[0, 1, 2]], Rule.UNION, b.solid_paint((0.2, 0.9, 0.1, 0.7)))
            b.pop_layer(float(rng.random()))
        elif kind == 4:
            b.point(rng.random((1, 2)) * [w, h], paint)
        elif kind == 5:
            b.fill(pts, [[0, 1, 2]], Rule.NONZERO, paint, flags=1)  # aliased
        else:
            b.fill(pts, [[0, 1, 2]], Rule.NONZERO, paint)
    return b.build()


def test_inside_samples_tiny_literal_grid():
    # a right triangle over a 4x4 pixel grid at N=1: centres with (x+.5) + (y+.5) < 4 are
    # inside; the centres exactly on the diagonal are not, its inward normal points up-left
    xy = np.array([0, 0, 4, 0, 0, 4]) * 256
    px, py = sample_lattice(4, 4, 1)
    got = inside_samples(xy, 1, px, py).astype(int)
    expect = np.array([[1, 1, 1, 0], [1, 1, 0, 0], [1, 0, 0, 0], [0, 0, 0, 0]])
    # centre (x+.5)+(y+.5) < 4 means x + y < 3; on x + y == 3 the diagonal edge is not top-left
    assert (got == expect).all()


def test_shared_edge_is_covered_exactly_once():
    px, py = sample_lattice(16, 16, 3)
    quad = np.array([[1.3, 2.1], [14.2, 3.7], [12.9, 15.1], [2.2, 13.8]]) * 256
    a = np.rint(np.concatenate([quad[0], quad[1], quad[2]])).astype(np.int64)
    b = np.rint(np.concatenate([quad[0], quad[2], quad[3]])).astype(np.int64)
    ia, ib = inside_samples(a, 3, px, py), inside_samples(b, 3, px, py)
    assert not (ia & ib).any()
    # and the union equals the quad with the diagonal decided one way only
    both = inside_samples(b[[0, 1, 4, 5, 2, 3]], 3, px, py)
    assert (ib == both).all()


@pytest.mark.parametrize("n", [1, 2, 3, 4])
def test_bins_match_brute_force(n):
    rng = np.random.default_rng(n)
    cl = _random_scene(rng, 37, 29, ntri=30, with_layers=False)
    sc, _ = setup_commands(cl, Affine(), 37, 29, "linear")
    for tile in (8, 16):
        bins = bin_commands(sc, 37, 29, tile, n)
        expect = naive_bins(sc, 37, 29, tile, n)
        for t, e in enumerate(expect):
            got = list(bins.tri_ids[bins.tri_off[t]:bins.tri_off[t + 1]])
            # the fast binner may keep a triangle that misses every sample (it is exact on the
            # tile's corners, not on each sample); it may never miss one, nor misjudge "full"
            assert set(e) <= set(got)
            extra = set(got) - set(e)
            assert all(x & 1 == 0 and (x | 1) not in e for x in extra)


def _coverage_grid(seg_px, aliased, w=12, h=10):
    seg = np.rint(np.array(seg_px, float) * 256).astype(np.int64)
    out = np.zeros((h, w))
    for x, y, a in hairline_coverage(seg, aliased):
        if 0 <= x < w and 0 <= y < h:
            out[y, x] += a
    return out


def test_hairline_twin_literal_grids():
    # on a row of pixel centres: the row alone, whole columns; half-way between two rows: halves
    g = _coverage_grid([2, 5.5, 6, 5.5], False)
    assert (g[5, 2:6] == 1).all() and g.sum() == 4
    g = _coverage_grid([2, 5, 6, 5], False)
    assert (g[4, 2:6] == 0.5).all() and (g[5, 2:6] == 0.5).all() and g.sum() == 4
    # a quarter of a pixel above a centre row: 3/4 and 1/4; the ends cover half a column
    g = _coverage_grid([2.5, 5.25, 4.5, 5.25], False)
    assert g[5, 2] == g[5, 4] == 0.375 and g[4, 2] == g[4, 4] == 0.125 and g[5, 3] == 0.75
    # Bresenham: the diagonal through pixel centres visits (i, i), the end excluded
    g = _coverage_grid([0.5, 0.5, 4.5, 4.5], True)
    assert g.sum() == 4 and all(g[i, i] == 1 for i in range(4))
    # steep: one pixel per row, the column nearest the line at the row's centre
    g = _coverage_grid([1.5, 0.5, 3.5, 8.5], True)
    assert g.sum() == 8 and (g.sum(axis=1)[:8] == 1).all()
    assert [int(np.flatnonzero(g[y])[0]) for y in range(8)] == [1, 1, 2, 2, 2, 2, 3, 3]


def test_hairline_twin_keeps_the_ink_in_every_octant():
    """Anti-aliased coverage adds up to the major-axis length (1 per pixel of run); the aliased
    line has one pixel per column centre in [u0, u1)."""
    rng = np.random.default_rng(7)
    for _ in range(200):
        seg = np.rint(rng.random(4) * 40 * 256).astype(np.int64)
        major = max(abs(seg[2] - seg[0]), abs(seg[3] - seg[1]))
        if major == 0:
            continue
        aa = hairline_coverage(seg, False)
        assert abs(sum(a for _, _, a in aa) - major / 256) < 1e-9
        assert all(a >= 0 for _, _, a in aa)
        u0, u1 = sorted((seg[0], seg[2]) if abs(seg[2] - seg[0]) >= abs(seg[3] - seg[1])
                        else (seg[1], seg[3]))
        centres = sum(1 for i in range(-1, 42) if u0 <= i * 256 + 128 < u1)
        assert len(hairline_coverage(seg, True)) == centres


@pytest.mark.parametrize("n", [1, 2, 3, 4])
@pytest.mark.parametrize("tile", [8, 16])
def test_render_matches_brute_force(n, tile):
    rng = np.random.default_rng(100 * n + tile)
    for _ in range(3):
        cl = _random_scene(rng, 30, 22)
        fast, slow = _render_both(cl, 30, 22, n, tile, cs="srgb" if n % 2 else "linear")
        assert np.array_equal(fast, slow)


def test_image_paint_matches_brute_force():
    rng = np.random.default_rng(3)
    b = CommandListBuilder()
    tex = rng.integers(0, 256, (5, 7, 4), dtype=np.uint8)
    to_world = Affine.translate(3.3, 2.1) @ Affine.rotate(20) @ Affine.scale(2.5, 1.7)
    for filt in (ImageFilter.NEAREST, ImageFilter.BILINEAR):
        p = b.image_paint(tex, to_world, 0.8, filt)
        quad = to_world.apply(np.array([[0, 0], [7, 0], [7, 5], [0, 5]], float))
        b.fill(quad, [[0, 1, 2], [0, 2, 3]], Rule.NONZERO, p)
    fast, slow = _render_both(b.build(), 24, 20, 4, 8)
    assert np.array_equal(fast, slow)


def test_pool_output_identical_to_brute_force(monkeypatch):
    monkeypatch.setattr(render_mod, "IN_PROCESS_COST", 0.0)
    rng = np.random.default_rng(11)
    cl = _random_scene(rng, 50, 41, ntri=40)
    with TilePool(2) as pool:
        fast, slow = _render_both(cl, 50, 41, 4, 8, pool=pool)
    assert np.array_equal(fast, slow)


def test_pool_inherits_the_first_frame_and_copies_later_ones(monkeypatch):
    """The frame a pool is forked for reaches its workers by inheritance, the next frames
    through the arena; both are exact, and the parent keeps no frame's arrays for them."""
    monkeypatch.setattr(render_mod, "IN_PROCESS_COST", 0.0)
    rng = np.random.default_rng(13)
    with TilePool(2) as pool:
        for ntri in (30, 10, 50):
            fast, slow = _render_both(_random_scene(rng, 44, 37, ntri=ntri), 44, 37, 2, 8,
                                      pool=pool)
            assert np.array_equal(fast, slow)
            assert pool_mod._inherited == {}
        assert len(pool.pids()) == 2


def test_a_pool_forked_before_its_frame_draws_it_exactly(monkeypatch):
    """TilePool.start_for forks the workers before the job exists (the CLI: before the
    parse), around an arena whose first bytes the frame takes: the job's inputs then go
    through the arena, and frames of that size, then of other sizes, are exact."""
    monkeypatch.setattr(render_mod, "IN_PROCESS_COST", 0.0)
    rng = np.random.default_rng(15)
    with TilePool(2).start_for(44, 37) as pool:
        assert len(pool.pids()) == 2   # forked before any frame
        for w, h in ((44, 37), (44, 37), (61, 23)):
            fast, slow = _render_both(_random_scene(rng, w, h, ntri=30), w, h, 2, 8,
                                      pool=pool)
            assert np.array_equal(fast, slow)
            assert pool_mod._inherited == {}


def test_a_pool_forked_before_a_job_too_big_to_copy_forks_anew_at_it(monkeypatch):
    """A first job whose inputs exceed _EARLY_COPY_LIMIT is drawn by workers forked at it,
    which inherit the inputs (start_for's workers leave); later frames stay on those."""
    monkeypatch.setattr(render_mod, "IN_PROCESS_COST", 0.0)
    monkeypatch.setattr(pool_mod, "_EARLY_COPY_LIMIT", 0)
    rng = np.random.default_rng(16)
    with TilePool(2).start_for(44, 37) as pool:
        early, pids = pool.pids(), []
        for _ in range(2):
            fast, slow = _render_both(_random_scene(rng, 44, 37, ntri=30), 44, 37, 2, 8,
                                      pool=pool)
            assert np.array_equal(fast, slow)
            pids.append(pool.pids())
    assert len(pids[0]) == 2 and set(pids[0]).isdisjoint(early) and pids[1] == pids[0]


def test_populate_maps_the_pages_so_that_writing_them_takes_no_fault():
    import mmap
    import resource
    m = mmap.mmap(-1, 8 << 20)
    try:
        m.madvise(pool_mod._MADV_POPULATE_WRITE, 0, 4096)
    except OSError:
        pytest.skip("this kernel has no MADV_POPULATE_WRITE (Linux 5.14)")
    pool_mod.populate(m, len(m))
    a = np.frombuffer(m, np.uint8)
    before = resource.getrusage(resource.RUSAGE_SELF).ru_minflt
    a[::4096] = 1   # one byte a page, 2,048 pages
    assert resource.getrusage(resource.RUSAGE_SELF).ru_minflt - before < 64
    del a
    m.close()


def test_a_pool_is_made_for_a_frame_only_when_the_frame_repays_forking_it(monkeypatch):
    cl = _random_scene(np.random.default_rng(14), 40, 30, ntri=20)
    vp = Viewport.fit(40, 30, 40, 30)
    two = RenderSettings(sample_rate=2, tile_size=8, workers=2)
    ref = render_commands(cl, vp, RenderSettings(sample_rate=2, tile_size=8, workers=1)).image
    monkeypatch.setattr(render_mod, "IN_PROCESS_COST", 0.0)   # a running pool would be used
    small = render_commands(cl, vp, two)
    assert small.workers_used == 1 and np.array_equal(small.image, ref)
    monkeypatch.setattr(render_mod, "OWN_POOL_COST", 0.0)
    made = render_commands(cl, vp, two)
    assert made.workers_used == 2 and np.array_equal(made.image, ref)


def test_degenerate_and_huge_triangles():
    b = CommandListBuilder()
    p = b.solid_paint((0.9, 0.1, 0.1, 0.6))
    b.fill([[1, 1], [5, 5], [9, 9]], [[0, 1, 2]], Rule.NONZERO, p)          # collinear
    b.fill([[3, 3], [3, 3], [3, 3]], [[0, 1, 2]], Rule.NONZERO, p)          # one point
    b.fill([[1, 1], [1, 1], [9, 2]], [[0, 1, 2]], Rule.NONZERO, p)          # repeated vertex
    b.fill([[np.nan, 0], [5, 5], [0, 9]], [[0, 1, 2]], Rule.NONZERO, p)     # NaN: dropped
    b.fill([[-1e30, -1e30], [1e30, -1e30], [0, 1e30]], [[0, 1, 2]], Rule.NONZERO, p)
    b.fill([[1e15, 1e15], [1e15 + 1, 1e15], [1e15, 1e15 + 1]], [[0, 1, 2]], Rule.NONZERO, p)
    b.fill([[2, 2], [2 + 1e-6, 2], [2, 14]], [[0, 1, 2]], Rule.NONZERO, p)   # sliver
    fast, slow = _render_both(b.build(), 16, 16, 4, 8)
    assert np.array_equal(fast, slow)
    assert (fast[..., 3] > 0).all()  # the 1e30 triangle covers the whole canvas


@pytest.mark.parametrize("n", [1, 2, 4])
def test_translucent_mesh_has_no_seams(n):
    """A grid of triangles sharing edges, under a fractional transform: every sample inside
    is blended exactly once, so the interior is one flat colour."""
    g = 9
    xs, ys = np.meshgrid(np.linspace(0, 1, g), np.linspace(0, 1, g))
    pts = np.stack([xs.ravel(), ys.ravel()], axis=1)
    tris = []
    for j in range(g - 1):
        for i in range(g - 1):
            a, b_, c, d = j * g + i, j * g + i + 1, (j + 1) * g + i, (j + 1) * g + i + 1
            tris += [[a, b_, d], [a, d, c]]
    b = CommandListBuilder()
    paint = b.solid_paint((0.2, 0.4, 0.8, 0.5))
    xf = Affine.translate(20.37, 19.11) @ Affine.rotate(17.3) @ Affine.scale(23.7, 21.9)
    for t in tris:  # separate draws: a seam would blend twice
        b.fill(xf.apply(pts), [t], Rule.NONZERO, paint)
    fast = render_commands(b.build(), Viewport.fit(48, 48, 48, 48),
                           RenderSettings(sample_rate=n, tile_size=8)).image
    centre = fast[22:30, 22:30].reshape(-1, 4)
    assert (centre == centre[0]).all() and centre[0, 3] == 128


def test_pool_frame_without_copy_outlives_the_pool(monkeypatch):
    monkeypatch.setattr(render_mod, "IN_PROCESS_COST", 0.0)
    rng = np.random.default_rng(12)
    cl = _random_scene(rng, 40, 30, ntri=20)
    vp = Viewport.fit(40, 30, 40, 30)
    settings = RenderSettings(sample_rate=2, tile_size=8)
    ref = render_commands(cl, vp, settings).image
    with TilePool(2) as pool:
        view = render_commands(cl, vp, settings, pool=pool, copy_frame=False).image
        assert np.array_equal(view, ref)
    assert np.array_equal(view, ref)  # still mapped after close: the frame holds the arena
