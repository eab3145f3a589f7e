"""The fast paths of the tile kernels against brute-force supersampling (tests/naive.py).

Each case aims at one path: row spans with whole-pixel runs (wide triangles, slivers thinner
than a sample, vertices on pixel, sample and tile corners), the opaque store that skips
blending, runs that end exactly at a tile's edge, the pixel-centre (aliased) spans, and fans
whose runs cancel. Every case must equal the brute-force image byte for byte, for several
tile sizes and sample rates.
"""
from __future__ import annotations

import numpy as np
import pytest

from tilerast.commands import CommandListBuilder, Rule
from tilerast.render import RenderSettings, render_commands
from tilerast.setup import setup_commands
from tilerast.viewport import Viewport

from .naive import naive_render

W, H = 37, 29


def _check(cl, n, tiles=(8, 16, 64)):
    vp = Viewport.fit(W, H, W, H)
    sc, _ = setup_commands(cl, vp.get_matrix(), W, H, "linear")
    slow = naive_render(sc, W, H, n, "linear")
    for t in tiles:
        fast = render_commands(cl, vp, RenderSettings(sample_rate=n, tile_size=t,
                                                      workers=1)).image
        assert np.array_equal(fast, slow), f"tile size {t}"


@pytest.mark.parametrize("n", [1, 2, 4, 5, 8])
def test_wide_and_sliver_triangles(n):
    b = CommandListBuilder()
    b.fill([[0.3, 0.2], [36.9, 1.1], [18.2, 28.7]], [[0, 1, 2]], Rule.NONZERO,
           b.solid_paint((0.9, 0.1, 0.1, 0.6)))
    # a sliver thinner than one sample, nearly horizontal, crossing tile edges
    b.fill([[-3.0, 10.01], [40.0, 10.04], [40.0, 10.09]], [[0, 1, 2]], Rule.NONZERO,
           b.solid_paint((0.1, 0.9, 0.1, 0.8)))
    # vertices on pixel corners and tile corners (8 and 16)
    b.fill([[8.0, 8.0], [24.0, 8.0], [16.0, 24.0]], [[0, 1, 2]], Rule.NONZERO,
           b.solid_paint((0.1, 0.2, 0.9, 0.5)))
    _check(b.build(), n)


@pytest.mark.parametrize("n", [1, 3, 4])
def test_opaque_store_over_translucent_and_split_pixels(n):
    b = CommandListBuilder()
    b.fill([[2.5, 1.5], [30.0, 4.0], [6.0, 27.0]], [[0, 1, 2]], Rule.NONZERO,
           b.solid_paint((0.2, 0.4, 0.6, 0.4)))
    # opaque, covering the translucent triangle's edge pixels whole and in part
    b.fill([[0.0, 0.0], [20.3, 0.0], [20.3, 29.0], [0.0, 29.0]], [[0, 1, 2], [0, 2, 3]],
           Rule.NONZERO, b.solid_paint((1.0, 0.8, 0.0, 1.0)))
    b.fill([[10.1, 3.3], [36.0, 12.7], [14.6, 25.2]], [[0, 1, 2]], Rule.NONZERO,
           b.solid_paint((0.0, 0.0, 0.0, 1.0)))
    _check(b.build(), n)


@pytest.mark.parametrize("n", [2, 4])
def test_runs_to_the_tile_edge_and_cancelling_fans(n):
    rng = np.random.default_rng(7)
    b = CommandListBuilder()
    # a star polygon as one signed fan: runs of opposite sign overlap and cancel
    k = 11
    ang = np.arange(k) * (2 * np.pi * 4 / k)
    pts = np.c_[18 + 17 * np.cos(ang), 14 + 15 * np.sin(ang)]
    fan = [[0, i, i + 1] for i in range(1, k - 1)]
    b.fill(pts, fan, Rule.EVENODD, b.solid_paint((0.7, 0.3, 0.9, 0.9)))
    b.fill(pts + rng.random(2), fan, Rule.NONZERO, b.solid_paint((0.3, 0.6, 0.2, 0.5)))
    # a rectangle that ends exactly at x = 16 and x = 32 (tile edges at 8 and 16)
    b.fill([[3.0, 2.0], [16.0, 2.0], [16.0, 20.0], [3.0, 20.0]], [[0, 1, 2], [0, 2, 3]],
           Rule.UNION, b.solid_paint((0.0, 0.5, 1.0, 0.75)))
    _check(b.build(), n)


@pytest.mark.parametrize("n", [1, 4])
def test_aliased_spans(n):
    b = CommandListBuilder()
    b.fill([[0.5, 0.5], [36.5, 3.5], [9.5, 28.5]], [[0, 1, 2]], Rule.NONZERO,
           b.solid_paint((0.2, 0.8, 0.4, 0.7)), flags=1)
    b.fill([[4.0, 20.0], [30.0, 20.0], [17.0, 2.0]], [[0, 1, 2]], Rule.NONZERO,
           b.solid_paint((0.9, 0.1, 0.4, 1.0)), flags=1)
    _check(b.build(), n)


def _expand(ts, nn):
    """Layer 0 of a tile state as explicit samples: (4, pixels, N*N)."""
    col, split, samp = ts.col[0], ts.split[0], ts.samp[0]
    out = np.repeat(col[:, :, None], nn, axis=2)
    for p in np.nonzero(split >= 0)[0]:
        b = split[p]
        out[:, p, :] = samp[:, b * nn:(b + 1) * nn]
    return out


@pytest.mark.parametrize("n", [1, 2, 4, 8])
def test_blend_pixels_and_runs_against_per_sample_blending(n):
    """blend_run and blend_pixels (the row loops' batched blends) against source-over done
    sample by sample on the expanded tile, for translucent and opaque colours, pixels that
    are split already, uniform ones, and uniform ones that kept a block."""
    from tilerast.blend import blend_pixels, blend_run, full_bits, materialize, new_tile_state
    nn = n * n
    rng = np.random.default_rng(n)
    ts = new_tile_state(1, 8, n)
    ts.const[0] = (0.1, 0.2, 0.3, 0.5)
    materialize(ts, 0)
    ref = _expand(ts, nn)
    kept_block = False
    one = np.float32(1.0)
    pix = np.empty(8, np.int32)
    bits = np.empty(8, np.uint64)
    for step in range(60):
        a = np.float32(1.0 if step % 5 == 0 else rng.uniform(0.1, 0.9))
        color = (rng.uniform(0, 1, 4).astype(np.float32) * a)
        color[3] = a
        row = int(rng.integers(8)) * 8
        if step % 2:
            p0 = row + int(rng.integers(8))
            p1 = p0 + int(rng.integers(0, row + 8 - p0 + 1))
            blend_run(ts.col[0], ts.split[0], ts.samp[0], p0, p1, nn, color)
            ref[:, p0:p1, :] = color[:, None, None] + ref[:, p0:p1, :] * (one - a)
        else:
            count = int(rng.integers(1, 9))
            pix[:count] = row + rng.permutation(8)[:count]
            for i in range(count):
                m = int(rng.integers(1, 1 << nn)) if nn < 64 else int(rng.integers(1, 1 << 62))
                bits[i] = np.uint64(m) & full_bits(nn)
                for k in range(nn):
                    if (m >> k) & 1:
                        p = pix[i]
                        ref[:, p, k] = color + ref[:, p, k] * (one - a)
            blend_pixels(ts.col[0], ts.split[0], ts.samp[0], ts.nblk, 0, nn, color, pix, bits,
                         count)
        assert np.array_equal(_expand(ts, nn), ref), f"step {step}"
        kept_block |= bool((ts.split[0] <= -2).any())
    assert kept_block   # an opaque run made split pixels uniform again
