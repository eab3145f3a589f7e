"""What a clipped or masked group costs per tile (tilerast.mask_bins): a tile its clip covers
whole draws the group straight into the layer below where that gives the same bits, a mask
that is opaque white over a tile (a vignette's plateau) is left out there, and a tile the
masked content does not touch renders no mask; each against the brute-force renderer
(tests/naive.py, which composites every layer) bit for bit, for several tile sizes."""
from __future__ import annotations

import numpy as np
import pytest

from frontend.flatten import flatten_scene
from frontend.svg import load_scene
from tilerast.bin import bin_commands
from tilerast.commands import CommandListBuilder, Composite, Rule
from tilerast.render import RenderSettings, render_commands
from tilerast.setup import setup_commands
from tilerast.viewport import Viewport

from .naive import naive_render
from .test_clipmask import _rect, _ring, _star, _svg

TILES = (8, 16, 64)


def _check(cl, w, h, n=2, cs="srgb"):
    """The image at every tile size equals the naive one; the setup scene for the caller."""
    vp = Viewport.fit(w, h, w, h)
    sc, _ = setup_commands(cl, vp.get_matrix(), w, h, cs)
    expected = naive_render(sc, w, h, n, cs)
    for tile in TILES:
        got = render_commands(cl, vp, RenderSettings(sample_rate=n, tile_size=tile,
                                                     color_space=cs)).image
        assert np.array_equal(got, expected), f"tile {tile}"
    return sc


def _layers_per_tile(sc, w, h, tile, rule=None):
    """Layer entries per tile (only those of layers with `rule`, when given), (rows, cols)."""
    bins = bin_commands(sc, w, h, tile, 2)
    ids = bins.layer_ids
    tile_of = np.repeat(np.arange(len(bins.layer_off) - 1), np.diff(bins.layer_off))
    if rule is not None:   # a pop carries its push's composite
        tile_of = tile_of[sc.draw_rule[ids] == rule]
    tx, ty = -(-w // tile), -(-h // tile)
    return np.bincount(tile_of, minlength=tx * ty).reshape(ty, tx)


@pytest.mark.parametrize("seed", range(6))
def test_a_clip_covering_tiles_whole_draws_the_group_without_its_layer(seed):
    """Translucent and opaque fills in a clipped group over a backdrop: the tiles inside the
    clip whose draws allow it have no layer at all, and the bytes are those of the layers."""
    rng = np.random.default_rng(seed)
    w, h = 96, 80
    b = CommandListBuilder()
    b.path(*_ring(_rect(0, 0, w, h)), Rule.NONZERO, b.solid_paint((0.9, 0.8, 0.1, 0.7)))
    b.push_layer()
    for i in range(6):
        alpha = 1.0 if i % 2 else 0.3 + 0.6 * rng.random()
        b.path(*_ring(_star(*(rng.random(2) * [w, h]), 6, 30, turn=rng.random())),
               Rule.NONZERO if i % 3 else Rule.EVENODD, b.solid_paint((*rng.random(3), alpha)))
    b.push_layer(Composite.CLIP)
    b.path(*_ring(_star(w / 2, h / 2, 30, 60, k=6, turn=rng.random())), Rule.NONZERO,
           b.solid_paint((0, 0, 0, 1)))
    b.pop_layer(1.0)
    b.pop_layer(1.0)
    cl = b.build()
    sc = _check(cl, w, h)
    layers = _layers_per_tile(sc, w, h, 8)
    assert (layers == 0).any() and (layers == 4).any()   # somewhere no layer, elsewhere both


def test_the_group_keeps_its_layer_where_translucent_draws_overlap():
    """Two translucent fills over one another: drawn straight below they would round
    differently from their layer's composite, so the layer stays, in every tile."""
    w = h = 32
    b = CommandListBuilder()
    b.path(*_ring(_rect(0, 0, w, h)), Rule.NONZERO, b.solid_paint((0.2, 0.4, 0.9, 0.6)))
    b.push_layer()
    b.path(*_ring(_rect(0, 0, w, h)), Rule.NONZERO, b.solid_paint((0.9, 0.1, 0.3, 0.55)))
    b.path(*_ring(_rect(0, 0, w, h)), Rule.NONZERO, b.solid_paint((0.1, 0.8, 0.3, 0.35)))
    b.push_layer(Composite.CLIP)   # past the canvas: no edge in any tile
    b.path(*_ring(_rect(-4, -4, w + 8, h + 8)), Rule.NONZERO, b.solid_paint((0, 0, 0, 1)))
    b.pop_layer(1.0)
    b.pop_layer(1.0)
    sc = _check(b.build(), w, h)
    layers = _layers_per_tile(sc, w, h, 8)
    assert (layers == 2).all()   # the group's push and pop; the clip layer is gone


@pytest.mark.parametrize("background", [(0.0, 0.0, 0.0, 0.0), (0.3, 0.5, 0.7, 0.6)])
def test_a_group_first_on_a_transparent_frame_needs_no_layer_where_its_clip_is_whole(
        background):
    """Overlapping translucent fills, clipped, with nothing under them: over a transparent
    frame the layer below is zero, so the group draws straight into it (no layer entries
    in the tiles its clip covers whole); over a coloured background it keeps its layer.
    Both give the naive renderer's bytes."""
    rng = np.random.default_rng(3)
    w, h = 64, 48
    b = CommandListBuilder()
    b.push_layer()
    for _ in range(5):
        b.path(*_ring(_star(*(rng.random(2) * [w, h]), 8, 28, turn=rng.random())),
               Rule.NONZERO, b.solid_paint((*rng.random(3), 0.3 + 0.5 * rng.random())))
    b.push_layer(Composite.CLIP)
    b.path(*_ring(_rect(4, 4, w - 8, h - 8)), Rule.NONZERO, b.solid_paint((0, 0, 0, 1)))
    b.pop_layer(1.0)
    b.pop_layer(1.0)
    cl = b.build()
    vp = Viewport.fit(w, h, w, h)
    sc, _ = setup_commands(cl, vp.get_matrix(), w, h, "srgb")
    expected = naive_render(sc, w, h, 2, "srgb", background)
    for tile in TILES:
        got = render_commands(cl, vp, RenderSettings(sample_rate=2, tile_size=tile,
                                                     color_space="srgb",
                                                     background=background)).image
        assert np.array_equal(got, expected), f"tile {tile}"
    bins = bin_commands(sc, w, h, 16, 2, clear=background[3] == 0.0)
    inner = np.diff(bins.layer_off).reshape(3, 4)[1, 1:3]   # tiles inside the clip whole
    assert (inner == (0 if background[3] == 0.0 else 2)).all()


def _vignette(body: str, size: int = 128) -> bytes:
    return _svg('<radialGradient id="g" cx="64" cy="64" r="64" gradientUnits="userSpaceOnUse">'
                '<stop offset="0" stop-color="#fff"/><stop offset="0.6" stop-color="#fff"/>'
                '<stop offset="1" stop-color="#000"/></radialGradient>'
                '<mask id="m" maskUnits="userSpaceOnUse" x="0" y="0" width="128" height="128">'
                '<rect width="128" height="128" fill="url(#g)"/></mask>'
                f'<g mask="url(#m)">{body}</g>', size=size)


@pytest.mark.parametrize("cs", ["srgb", "linear"])
def test_a_luminance_mask_white_over_a_tile_is_left_out_there(cs):
    """Inside the gradient's white plateau (t <= 0.6) the mask is a factor of exactly 1:
    those tiles have no mask layer; the ring outside keeps it."""
    w = h = 128
    cl = flatten_scene(load_scene(_vignette(
        '<rect width="128" height="128" fill="#c33" fill-opacity="0.8"/>'
        '<circle cx="60" cy="70" r="30" fill="#39c" fill-opacity="0.6"/>', size=w)))
    sc = _check(cl, w, h, cs=cs)
    masks = _layers_per_tile(sc, w, h, 16, Composite.LUMINANCE)
    assert masks[3:5, 3:5].sum() == 0          # the middle: within 0.6 * 64 of the centre
    assert (masks[0, :] > 0).all() and (masks[:, 0] > 0).all()   # the border: not white


def test_a_mask_is_rendered_only_in_the_tiles_its_content_touches():
    """Two small shapes far apart under a full-canvas mask that is not white anywhere: the
    tiles between them (inside the group's box) have neither the group nor its mask."""
    w = h = 128
    svg = _svg('<linearGradient id="g"><stop offset="0" stop-color="#888"/>'
               '<stop offset="1" stop-color="#444"/></linearGradient>'
               '<mask id="m" maskUnits="userSpaceOnUse" x="0" y="0" width="128" height="128">'
               '<rect width="128" height="128" fill="url(#g)"/></mask>'
               '<g mask="url(#m)"><rect x="2" y="2" width="10" height="10" fill="#f00"/>'
               '<rect x="116" y="116" width="10" height="10" fill="#00f"/></g>', size=w)
    sc = _check(flatten_scene(load_scene(svg)), w, h)
    masks = _layers_per_tile(sc, w, h, 16, Composite.LUMINANCE)
    everything = _layers_per_tile(sc, w, h, 16)
    assert masks[0, 0] > 0 and masks[7, 7] > 0
    assert masks.sum() == masks[0, 0] + masks[7, 7] and everything[3, 3] == 0


@pytest.mark.parametrize("transform", ["", ' gradientTransform="rotate(30 64 64) scale(1 0.6)"'])
def test_white_tile_against_every_pixel_shade(transform):
    """mask_white.white_tile says a tile is white only where the gradient kernel shades
    every pixel centre of it opaque white (its brute-force twin), and says so for the
    tiles well inside the plateau."""
    from tilerast.gradient import sample_gradient
    from tilerast.mask_bins import _structure
    from tilerast.mask_white import white_spans, white_tile

    w = h = 128
    svg = _vignette('<rect width="128" height="128" fill="#c33"/>').replace(
        b'gradientUnits="userSpaceOnUse"', b'gradientUnits="userSpaceOnUse"' + transform.encode())
    vp = Viewport.fit(w, h, w, h)
    sc, _ = setup_commands(flatten_scene(load_scene(svg)), vp.get_matrix(), w, h, "srgb")
    span, cum, white_one = white_spans(sc, _structure(sc.draw_op)[1])
    assert white_one
    d = int(np.flatnonzero(span[:, 0] >= 0)[0])
    inv = np.ascontiguousarray(sc.draw_inv, np.float64)
    grad = np.ascontiguousarray(sc.draw_grad, np.float64)
    out = np.empty(4, np.float32)
    tile, said, whites = 8, 0, 0
    for ty in range(h // tile):
        for tx in range(w // tile):
            white = True
            for y in range(ty * tile, ty * tile + tile):
                for x in range(tx * tile, tx * tile + tile):
                    sample_gradient(sc.tex_data, sc.tex_info, sc.draw_tex[d], sc.draw_inv[d],
                                    sc.draw_grad[d], sc.draw_kind[d], sc.draw_color[d, 3],
                                    x + 0.5, y + 0.5, out)
                    white &= bool((out == 1.0).all())
            says = white_tile(d, tx, ty, tile, sc.draw_kind, grad, inv, span, cum)
            assert white or not says, (tx, ty)
            said += says
            whites += white
    # the corner test misses only tiles whose farthest corner reads the plateau's last
    # entry (i + 1 beyond it by the 1e-6 margin): nearly all white tiles are found
    assert whites >= 16 and said >= 0.8 * whites
