"""Clip paths, masks, blend modes and isolation in the backend: a clip exact per sample,
every composite against its naive twin, per-tile culling, byte-identical output for every
tile size and worker count, and the streamed setup inside layers (the SVG cases are in
tests/test_clipmask_svg.py)."""
from __future__ import annotations

import math

import numpy as np
import pytest

from tilerast.bin import bin_commands
from tilerast.commands import CommandListBuilder, Composite, Op, Rule
from tilerast.render import RenderSettings, render_commands
from tilerast.setup import setup_commands
from tilerast.viewport import Viewport

from .naive import _over, edge_winding, naive_render, resolve, sample_lattice


def _ring(points) -> tuple[np.ndarray, np.ndarray]:
    pts = np.asarray(points, np.float64)
    k = len(pts)
    return pts, np.stack([np.arange(k), (np.arange(k) + 1) % k], axis=1)


def _star(cx, cy, r0, r1, k=5, turn=0.0):
    a = np.arange(2 * k) * math.pi / k + turn
    r = np.where(np.arange(2 * k) % 2 == 0, r1, r0)
    return np.stack([cx + r * np.cos(a), cy + r * np.sin(a)], axis=1)


def _render(cl, w, h, n=4, tile=64, cs="srgb"):
    vp = Viewport.fit(w, h, w, h)
    return render_commands(cl, vp, RenderSettings(sample_rate=n, tile_size=tile,
                                                  color_space=cs)).image


def _clipped(shape, clip, rgba=(0.2, 0.6, 0.9, 0.8), clip_rule=Rule.NONZERO):
    b = CommandListBuilder()
    b.path(*_ring(_rect(0, 0, 40, 40)), Rule.NONZERO, b.solid_paint((1, 1, 1, 1)))
    b.push_layer()
    b.path(*_ring(shape), Rule.NONZERO, b.solid_paint(rgba))
    b.push_layer(Composite.CLIP)
    b.path(*_ring(clip), clip_rule, b.solid_paint((0, 0, 0, 1)))
    b.pop_layer(1.0)
    b.pop_layer(1.0)
    return b.build()


def _rect(x, y, w, h):
    return [(x, y), (x + w, y), (x + w, y + h), (x, y + h)]


@pytest.mark.parametrize("clip", ["rect", "star"])
@pytest.mark.parametrize("n", [1, 3, 4])
def test_a_clipped_shape_is_the_shape_drawn_inside_the_clip_bit_for_bit(clip, n):
    """The brute-force renderer draws the shape only at the samples inside both the shape
    and the clip, in one layer: the tile renderer (clip layer, culling) gives the same bytes,
    here where the shape's edge runs along the clip's edge too."""
    w = h = 40
    shape = _star(20, 20, 7.3, 19.1, turn=0.3)
    region = _rect(5.25, 3.5, 24.0, 30.125) if clip == "rect" else _star(21, 19, 6.1, 17.7)
    region = np.vstack([region, shape[:2]]) if clip == "star" else region   # a shared edge
    cl = _clipped(shape, region)
    vp = Viewport.fit(w, h, w, h)
    sc, _ = setup_commands(cl, vp.get_matrix(), w, h, "srgb")
    px, py = sample_lattice(w, h, n)
    inside = [edge_winding(sc.edge_fx[sc.edge_draw == d], n, px, py) != 0 for d in (0, 2, 4)]
    frame = np.zeros((h * n, w * n, 4), np.float32)
    for cov, d in ((inside[0], 0), (inside[1] & inside[2], 2)):
        frame[cov] = _over(np.broadcast_to(sc.draw_color[d], frame.shape)[cov], frame[cov])
    expected = resolve(frame, w, h, n, "srgb")
    for tile in (8, 16, 64):
        got = _render(cl, w, h, n, tile)
        assert np.array_equal(got, expected), f"tile {tile}"
    assert np.array_equal(naive_render(sc, w, h, n, "srgb"), expected)


def _random_layers(rng, mode, w, h):
    """Translucent stars, then a layer of stars composited by `mode`; a mask layer (which
    must come last in the layer it masks) masks a layer of stars and a translucent rect."""
    b = CommandListBuilder()
    masking = mode >= Composite.CLIP
    if masking:
        b.push_layer()
    for _ in range(3):
        b.path(*_ring(_star(*(rng.random(2) * [w, h]), 3, 14, turn=rng.random())),
               Rule.NONZERO, b.solid_paint((*rng.random(3), 0.3 + 0.7 * rng.random())))
    if masking:
        b.push_layer()
        b.path(*_ring(_rect(0, 0, w, h)), Rule.NONZERO, b.solid_paint((0.1, 0.9, 0.4, 0.7)))
        b.pop_layer(0.8)
    b.push_layer(mode)
    for _ in range(3):
        b.path(*_ring(_star(*(rng.random(2) * [w, h]), 4, 16, turn=rng.random())),
               Rule.EVENODD, b.solid_paint((*rng.random(3), 0.2 + 0.8 * rng.random())))
    b.pop_layer(float(0.4 + 0.6 * rng.random()))
    if masking:
        b.pop_layer(1.0)
    return b.build()


def test_a_mask_layer_must_come_last_in_its_layer():
    b = CommandListBuilder()
    b.push_layer()
    b.push_layer(Composite.CLIP)
    b.path(*_ring(_rect(0, 0, 5, 5)), Rule.NONZERO, b.solid_paint((0, 0, 0, 1)))
    b.pop_layer(1.0)
    b.path(*_ring(_rect(0, 0, 9, 9)), Rule.NONZERO, b.solid_paint((1, 0, 0, 1)))
    b.pop_layer(1.0)
    with pytest.raises(ValueError, match="mask layer"):
        setup_commands(b.build(), Viewport.fit(9, 9, 9, 9).get_matrix(), 9, 9, "srgb")


@pytest.mark.parametrize("cs", ["srgb", "linear"])
@pytest.mark.parametrize("mode", list(Composite))
def test_every_composite_matches_its_naive_twin(mode, cs):
    """Each of the 16 blend modes and both masks, over translucent random shapes, equals the
    per-sample brute-force composite (tests/naive.py) bit for bit, at every tile size."""
    rng = np.random.default_rng(int(mode) + 100)
    w, h, n = 37, 29, 2
    cl = _random_layers(rng, mode, w, h)
    vp = Viewport.fit(w, h, w, h)
    sc, _ = setup_commands(cl, vp.get_matrix(), w, h, cs)
    expected = naive_render(sc, w, h, n, cs)
    for tile in (8, 16, 64):
        assert np.array_equal(_render(cl, w, h, n, tile, cs), expected), f"tile {tile}"


def test_cull_drops_what_the_clip_hides_and_what_it_covers_whole():
    """Per tile: the content outside the clip's box is not binned at all, a tile the clip
    misses (inside its box) loses the group, a tile it covers whole loses the clip layer
    (and here the group's layer: tests/test_clip_tiles.py)."""
    w = h = 256
    b = CommandListBuilder()
    b.push_layer()
    b.path(*_ring(_rect(0, 0, 256, 256)), Rule.NONZERO, b.solid_paint((1, 0, 0, 1)))
    b.push_layer(Composite.CLIP)
    # an annulus: its hole misses the middle tile, its ring covers tiles whole
    b.path(*_ring(_rect(16, 16, 160, 160)), Rule.EVENODD, b.solid_paint((0, 0, 0, 1)))
    b.path(*_ring(_rect(80, 80, 32, 32)), Rule.NONZERO, b.solid_paint((0, 0, 0, 0.5)))
    b.pop_layer(1.0)
    b.pop_layer(1.0)
    cl = b.build()
    sc, _ = setup_commands(cl, Viewport.fit(w, h, w, h).get_matrix(), w, h, "srgb")
    bins = bin_commands(sc, w, h, 32, 4)
    per_tile = np.diff(bins.path_off)
    tiles_x = 8
    # outside the clip's box [16, 176): nothing at all
    assert per_tile[7 * tiles_x + 7] == 0 and np.diff(bins.layer_off)[7 * tiles_x + 7] == 0
    # tile (1, 1) = [32, 64)^2 lies inside the ring whole: content only, no clip layer, and
    # (its content one opaque fill) no layer for the group either
    t = 1 * tiles_x + 1
    assert per_tile[t] == 1 and np.diff(bins.layer_off)[t] == 0
    # tile (0, 0) meets the ring's edge: content, clip draw and both layers
    assert per_tile[0] == 2 and np.diff(bins.layer_off)[0] == 4
    img = _render(cl, w, h, 4, 32)
    assert (img[40, 40] == [255, 0, 0, 255]).all() and img[200, 200, 3] == 0
    assert img[8, 8, 3] == 0


def _svg(body: str, size=100, extra="") -> bytes:
    return (f'<svg xmlns="http://www.w3.org/2000/svg" xmlns:xlink="http://www.w3.org/1999/'
            f'xlink" width="{size}" height="{size}" {extra}>{body}</svg>').encode()


def _clip_mask_blend_scene() -> bytes:
    """Clips (a star, rotated rects), a luminance mask over a clip and a blend mode."""
    stars = "".join(f'<path d="M{x},{y} l20,50 l-50,-32 h62 l-50,32 z" fill="#{c}" '
                    f'fill-opacity="0.8" clip-path="url(#r{i % 3})"/>'
                    for i, (x, y, c) in enumerate([(40, 10, "c33"), (120, 60, "3c3"),
                                                   (60, 120, "33c"), (150, 150, "cc3")]))
    body = ('<clipPath id="star"><path d="M100,5 L125,80 L195,80 L140,125 L160,195 L100,150 '
            'L40,195 L60,125 L5,80 L75,80 Z"/></clipPath>'
            '<radialGradient id="g"><stop offset="0.5" stop-color="#fff"/>'
            '<stop offset="1" stop-color="#000"/></radialGradient>'
            '<mask id="m"><rect width="200" height="200" fill="url(#g)"/></mask>'
            + "".join(f'<clipPath id="r{i}"><rect x="{30 + 40 * i}" y="20" width="90" '
                      f'height="150" transform="rotate({10 * i + 5} 100 100)"/></clipPath>'
                      for i in range(3))
            + '<g mask="url(#m)"><g clip-path="url(#star)"><rect width="200" height="200" '
            'fill="#e94"/>' + stars + '</g></g><circle cx="100" cy="100" r="60" fill="#39f" '
            'style="mix-blend-mode:multiply"/>')
    return _svg(body, 200)


def test_identical_for_every_worker_count_and_tile_size(monkeypatch, tmp_path):
    """Clips, a luminance mask, a blend mode and per-tile culling: the same bytes for every
    tile size, in-process or on two workers."""
    from frontend.api import render_file
    from tilerast import render as render_mod
    from tilerast.pool import TilePool
    path = tmp_path / "clipmask.svg"
    path.write_bytes(_clip_mask_blend_scene())
    monkeypatch.setattr(render_mod, "IN_PROCESS_COST", 0.0)   # use the pool even when small
    ref = render_file(path, settings=RenderSettings(workers=1, tile_size=64)).image
    assert ref[100, 100, 3] == 255 and ref[2, 2, 3] == 0
    with TilePool(2) as pool:
        for tile in (8, 16, 37, 128):
            for p, workers in ((None, 1), (pool, 1), (pool, 2)):   # 2: a streamed setup
                got = render_file(path, settings=RenderSettings(workers=workers,
                                                                tile_size=tile), pool=p).image
                assert np.array_equal(got, ref), f"tile {tile}, pool {p is not None}"


def test_streamed_setup_inside_layers_is_the_setup_of_the_whole_list(monkeypatch):
    """Runs of PATH draws are handed on while clip and mask layers are open: the stream's
    edges and bins are taken, and they are those of the whole list."""
    from frontend.flatten import flatten_scene
    from frontend.svg import load_scene
    from tilerast import commands
    from tilerast.path_stream import PathStream
    from .test_path_stream import N, TILE, _both
    monkeypatch.setattr(commands, "PATH_CHUNK", 10)
    scene = load_scene(_clip_mask_blend_scene())
    view = Viewport.fit(scene.width, scene.height, 300, 300)
    stream = PathStream(view.get_matrix(), view.width, view.height, N, TILE)
    cl = flatten_scene(scene, view.scale, on_paths=stream)
    paths, binned = _both(cl, view, stream)
    assert paths is not None and binned
    op = cl.draws["op"]
    depth = np.cumsum((op == commands.Op.PUSH_LAYER).astype(int) - (op == commands.Op.POP_LAYER))
    cuts = [first + count for first, count, *_ in stream._runs[:-1]]
    assert any(depth[c - 1] > 0 for c in cuts)   # a run ended inside an open layer


def _boxes_reference(op, rule, bbox):
    """layer_boxes' twin, recursive over the layer tree: a layer's box is the union of its
    draws' and ordinary sublayers' boxes, cut to each direct mask's own box; its masks take
    it; every layer is then cut to its parent's box, and a pop has its push's box."""
    out = bbox.copy()
    empty = (0, 0, 0, 0)

    def union(a, b):
        if b[0] >= b[2] or b[1] >= b[3]:
            return a
        if a is None:
            return tuple(b)
        return (min(a[0], b[0]), min(a[1], b[1]), max(a[2], b[2]), max(a[3], b[3]))

    def cut(a, b):
        r = (max(a[0], b[0]), max(a[1], b[1]), min(a[2], b[2]), min(a[3], b[3]))
        return r if r[0] < r[2] and r[1] < r[3] else empty

    def layer(p):   # -> (own box, index of its pop); fills `out` for its sublayers
        content, masks, d = None, [], p + 1
        while op[d] != Op.POP_LAYER:
            if op[d] == Op.PUSH_LAYER:
                box, end = layer(d)
                if rule[d] >= Composite.CLIP:
                    masks.append((d, box))
                else:
                    content = union(content, box)
                d = end + 1
                continue
            content = union(content, bbox[d])
            d += 1
        box = content or empty
        for _, m in masks:
            box = cut(box, m)
        out[p] = box
        for m, _ in masks:
            out[m] = box
        return box, d

    d = 0
    while d < len(op):
        if op[d] == Op.PUSH_LAYER:
            d = layer(d)[1]
        d += 1
    stack = []
    for d in range(len(op)):
        if op[d] == Op.PUSH_LAYER:
            if stack:
                out[d] = cut(out[d], out[stack[-1]])
            stack.append(d)
        elif op[d] == Op.POP_LAYER:
            out[d] = out[stack.pop()]
    return out


@pytest.mark.parametrize("seed", range(20))
def test_layer_boxes_match_their_twin(seed):
    """Random trees of draws, ordinary layers and mask layers (masks last in their layer)."""
    from tilerast.mask_bins import layer_boxes
    rng = np.random.default_rng(seed)
    op, rule, boxes = [], [], []

    def draws(depth):
        for _ in range(rng.integers(1, 4)):
            x, y = rng.integers(0, 120, 2)
            op.append(Op.PATH)
            rule.append(0)
            boxes.append((x, y, x + rng.integers(40, 160), y + rng.integers(40, 160)))
            if depth < 4 and rng.random() < 0.4:
                group(depth + 1, Composite.NORMAL)
        if depth < 4 and rng.random() < 0.5:   # masks: the layer's last entries
            for _ in range(rng.integers(1, 3)):
                group(depth + 1, Composite.CLIP if rng.random() < 0.5 else Composite.LUMINANCE)

    def group(depth, mode):
        op.append(Op.PUSH_LAYER)
        rule.append(mode)
        boxes.append((0, 0, 0, 0))
        draws(depth)
        op.append(Op.POP_LAYER)
        rule.append(mode)
        boxes.append((0, 0, 0, 0))

    for _ in range(3):
        group(0, Composite.NORMAL)
    op, rule = np.array(op, np.uint8), np.array(rule, np.uint8)
    bbox = np.array(boxes, np.int32)
    expected = _boxes_reference(op, rule, bbox)
    got = bbox.copy()
    assert layer_boxes(op, rule, got)
    assert np.array_equal(got, expected)
    push = op == Op.PUSH_LAYER   # the cases are not all empty, and masks do cut
    assert (got[push, 0] < got[push, 2]).mean() > 0.3
    assert (rule[push] >= Composite.CLIP).any()
    from tilerast.setup import _layer_bboxes   # the boxes without masks: unions only
    unions = bbox.copy()
    _layer_bboxes(op, None, unions)
    assert (unions[push] != got[push]).any()
