"""The flattened-glyph cache (frontend.glyph_cache) and its placement kernel
(frontend.glyph_place): the kernel against its naive twin, the cached polylines against
the true outlines on the device, each distinct glyph flattened once, and renders through
the cache against the same text flattened in place."""
from __future__ import annotations

import numpy as np
import pytest

from frontend import glyph_cache
from frontend.api import font_options, render_svg
from frontend.curves import flatten_path
from frontend.flatten import flatten_scene
from frontend.glyph_cache import ARENA, GlyphPath, InstanceTable
from frontend.glyph_place import place_glyphs
from frontend.scene import Group, PathData, Shape
from frontend.svg import load_scene
from frontend.text.fontdb import FontDB
from tilerast.affine import Affine

from . import naive
from .shared_data import FONTS, REFERENCE_FONTS, require


def _arena(rng, glyphs: int):
    """A random arena: glyph j has j % 3 contours (glyph 0 none) of 3-6 points."""
    pts, starts, first, box = [], [0], [0], []
    for j in range(glyphs):
        mine = []
        for _ in range(j % 3):
            ring = rng.uniform(-50, 50, (int(rng.integers(3, 7)), 2))
            mine.append(ring)
            pts.append(ring)
            starts.append(starts[-1] + len(ring))
        first.append(len(starts) - 1)
        allp = np.concatenate(mine) if mine else np.zeros((1, 2))
        box.append([*allp.min(axis=0), *allp.max(axis=0)])
    return (np.concatenate(pts), np.array(starts, np.int64), np.array(first, np.int64),
            np.array(box, np.float64))


@pytest.mark.parametrize("seed", range(6))
def test_place_glyphs_matches_naive_twin(seed):
    rng = np.random.default_rng(seed)
    points, starts, first, box = _arena(rng, 7)
    n = int(rng.integers(0, 40))
    glyph = rng.integers(0, 7, n).astype(np.int64)
    xf = np.column_stack([rng.uniform(-2, 2, (n, 4)), rng.uniform(-300, 300, (n, 2))])
    cuts = np.sort(rng.integers(0, n + 1, 3))
    sstart = np.array([0, *cuts, n], np.int64)   # shapes with no instances among them
    keep = np.array([-100.0, -100.0, 100.0, 100.0])   # some instances beyond it
    got = place_glyphs(points, starts, first, box, glyph, xf, sstart, keep)
    want = naive.place_glyphs(points, starts, first, box, glyph, xf, sstart, keep)
    for g, w in zip(got, want):
        np.testing.assert_array_equal(g, w)


def test_place_glyphs_degenerate():
    points, starts, first, box = _arena(np.random.default_rng(1), 3)
    none = np.zeros(0, np.int64)
    npts, pts, edges = place_glyphs(points, starts, first, box, none, np.zeros((0, 6)),
                                    np.zeros(1, np.int64), np.array([0.0, 0.0, 1.0, 1.0]))
    assert len(npts) == 0 and pts.shape == (0, 2) and edges.shape == (0, 2)
    # an instance exactly on the keep box's edge stays; one a hair beyond it goes
    g = np.array([1, 1], np.int64)
    x0 = box[1, 0]
    xf = np.array([[1.0, 0, 0, 1, 10.0 - x0, 0], [1.0, 0, 0, 1, 10.0 - x0 + 1e-9, 0]])
    keep = np.array([-1e9, -1e9, 10.0, 1e9])
    npts, _, _ = place_glyphs(points, starts, first, box, g, xf, np.array([0, 1, 2]), keep)
    assert npts[0] == starts[first[2]] - starts[first[1]] and npts[1] == 0


def _face():
    require(FONTS)
    db = FontDB(font_options(**REFERENCE_FONTS))
    return db.query(["Noto Sans"], 400, "normal", 5)


def _glyph_path(face, text: str, size: float, x=10.0, y=50.0) -> GlyphPath:
    g = size / face.upem
    gids = [face.shape([ord(c)], False, {})[0].gid for c in text]
    mats = [Affine(g, 0.0, 0.0, -g, x + i * 0.6 * size, y) for i in range(len(text))]
    return GlyphPath([(face, ())], np.zeros(len(gids), np.int64), np.array(gids, np.int64),
                     np.array(mats, np.float64))


def test_glyph_path_curves_are_the_placed_outlines():
    face = _face()
    path = _glyph_path(face, "a b@", 17.0)
    verbs, points = [], []
    for gid, m in zip(path.gids.tolist(), path.mats):
        v, p = face.outline(gid)
        if len(v):
            verbs.append(v)
            points.append(Affine(*m).apply(p))
    np.testing.assert_array_equal(path.verbs, np.concatenate(verbs))
    np.testing.assert_allclose(path.points, np.concatenate(points), rtol=0, atol=1e-12)
    assert not path.is_empty()
    assert _glyph_path(face, "   ", 17.0).is_empty()


def _distances(p: np.ndarray, poly: np.ndarray) -> np.ndarray:
    """Each point of p to the nearest segment of the closed polyline poly."""
    a, b = poly, np.roll(poly, -1, axis=0)
    ab = b - a
    t = np.clip(((p[:, None] - a) * ab).sum(-1) / np.maximum((ab * ab).sum(-1), 1e-300), 0, 1)
    near = a + t[..., None] * ab
    return np.sqrt(((p[:, None] - near) ** 2).sum(-1)).min(axis=1)


@pytest.mark.parametrize("size", [2.5, 11.0, 40.0, 300.0])
def test_cached_polylines_keep_the_device_tolerance(size):
    face = _face()
    gid = face.shape([ord("S")], False, {})[0].gid   # curves of every curvature
    g = size / face.upem
    view = Affine(1.3, 0.4, -0.2, 1.1, 5.0, 7.0)   # a rotated, sheared, scaled view
    m = Affine(g, 0.0, 0.0, -g, 20.0, 60.0)
    path = GlyphPath([(face, ())], np.zeros(1, np.int64), np.array([gid], np.int64),
                     np.array([m], np.float64))
    table = InstanceTable([Shape(path, None, None)], [view], 1.0)
    xf, s = table.xf, table.scale
    assert table.ok[0]
    tol = 0.1
    k = int(np.ceil(glyph_cache.CLASS_STEPS * np.log2(s[0])))
    glyph = ARENA.lookup(face, (), k, tol, path.gids)
    npts, placed, _ = place_glyphs(ARENA.points, ARENA.starts, ARENA.first, ARENA.box, glyph,
                                   xf, np.array([0, 1], np.int64), np.array([-1e9, -1e9, 1e9, 1e9]))
    v, p = face.outline(gid)
    fine = flatten_path(PathData(v, (view @ m).apply(p)), tol / 1000)
    assert npts[0] == len(placed) > 0
    at = 0
    cached = ARENA.first[glyph[0]]
    for c in range(len(fine)):
        ring = fine.contour(c)
        n = ARENA.starts[cached + c + 1] - ARENA.starts[cached + c]
        mine = placed[at:at + n]
        at += n
        # both ways: every cached point near the curve, every curve point near the chords
        assert _distances(mine, ring).max() <= tol * 1.001 + tol / 1000
        assert _distances(ring, mine).max() <= tol * 1.001 + tol / 1000


def _page(text: str, size: float = 12.0, extra: str = "", transform: str = "") -> bytes:
    return ('<svg xmlns="http://www.w3.org/2000/svg" width="400" height="120">%s'
            '<text x="5" y="40" font-family="Noto Sans" font-size="%g" transform="%s">%s'
            '</text></svg>' % (extra, size, transform, text)).encode()


def _grows(svg: bytes) -> int:
    scene = load_scene(svg, fonts=font_options(**REFERENCE_FONTS))
    before = ARENA.n_points
    flatten_scene(scene, 1.0)
    return ARENA.n_points - before


def test_each_distinct_glyph_is_flattened_once():
    require(FONTS)
    ARENA.clear()
    once = _grows(_page("xq", 13.0))
    assert once > 0
    ARENA.clear()
    assert _grows(_page("xq" * 500, 13.0)) == once   # a thousand instances, two glyphs
    assert _grows(_page("qxxq", 13.0)) == 0          # the next page pays nothing
    # nor the same glyphs turned, whose scale differs in its last bits
    assert _grows(_page("qxxq", 13.0, transform="rotate(37)")) == 0
    # another scale is another class (and a font size would be another font: Noto Sans has
    # an optical size axis, which follows font-size)
    assert _grows(_page("qxxq", 13.0, transform="scale(1.01)")) > 0


def test_text_off_the_canvas_draws_no_edges():
    require(FONTS)
    fonts = font_options(**REFERENCE_FONTS)
    # beyond the canvas and the backend's guard band (GUARD_PX) around it
    far = load_scene(_page("far away").replace(b'x="5"', b'x="-300000"'), fonts=fonts)
    near = load_scene(_page("far away"), fonts=fonts)
    assert len(flatten_scene(far, 1.0).edges) == 0
    assert len(flatten_scene(near, 1.0).edges) > 0


def _shapes(node) -> list:
    out, todo = [], [node]
    while todo:
        n = todo.pop()
        if isinstance(n, Group):
            todo.extend(n.children)
        elif isinstance(n, Shape):
            out.append(n)
    return out


# text between rectangles (a fill batch of more than MIN_BATCH shapes), a gradient fill, a
# stroked fill, a rotated and a tiny text: every route through the cache
_MIXED = "".join('<rect x="%d" y="30" width="9" height="40" fill="#%02x4080"/>' % (i * 20, i * 10)
                 for i in range(20)) + (
    '<defs><linearGradient id="g"><stop offset="0" stop-color="red"/>'
    '<stop offset="1" stop-color="blue"/></linearGradient></defs>'
    '<text x="5" y="90" font-family="Noto Serif" font-size="20" fill="url(#g)">Gradient</text>'
    '<text x="150" y="90" font-family="Noto Sans" font-size="22" fill="#ff0" stroke="#000" '
    'stroke-width="0.8">Stroked</text>'
    '<text x="300" y="20" font-family="Noto Mono" font-size="9" rotate="0 30 60 90">Tilt</text>'
    '<text x="300" y="110" font-family="Noto Sans" font-size="3">tiny text at three px</text>')


def test_renders_through_the_cache_match_text_flattened_in_place(monkeypatch):
    require(FONTS)
    svg = _page("Winding resolve: kerning AV Wa, 0123", 15.0, _MIXED).replace(
        b"</svg>", b'<rect x="60" y="20" width="30" height="60" fill="#0a0" opacity="0.7"/>'
        b"</svg>")
    scene = load_scene(svg, fonts=font_options(**REFERENCE_FONTS))
    assert sum(type(s.path) is GlyphPath for s in _shapes(scene.root)) >= 5
    cached = render_svg(svg, 400, 120, **REFERENCE_FONTS).astype(int)
    monkeypatch.setattr(glyph_cache, "MAX_EM_PX", 0.0)   # every glyph path flattened in place
    in_place = render_svg(svg, 400, 120, **REFERENCE_FONTS).astype(int)
    diff = np.abs(cached - in_place).max(axis=2)
    # both are within 0.1 px of the outlines: they differ only where an edge moved by less
    # than that across a sample, a few 16ths of a pixel at glyph edges
    assert (diff > 0).mean() < 0.01
    assert diff.max() <= 64
    assert np.abs(cached - in_place).mean() < 0.05


def test_instance_table_sends_huge_or_broken_glyphs_to_the_flattener():
    face = _face()
    shapes = [Shape(_glyph_path(face, "ab", size), None, None) for size in (10.0, 5000.0)]
    t = InstanceTable(shapes, [Affine()] * 2, 1.0)
    assert t.ok.tolist() == [True, False]        # an em of 5,000 px is flattened in place
    np.testing.assert_array_equal(t.sstart, [0, 2, 4])
    assert InstanceTable(shapes[:1], [Affine(np.nan, 0, 0, 1, 0, 0)], 1.0).ok.tolist() == [False]
    assert InstanceTable(shapes[:1], [Affine()], 1.0).ok.tolist() == [True]


def test_glyphs_flattened_together_are_those_flattened_one_by_one():
    face = _face()
    gids = np.array(sorted({face.shape([ord(c)], False, {})[0].gid
                            for c in "Sphinx of black quartz, judge my vow! @%&8"}), np.int64)
    together, alone = glyph_cache.GlyphArena(), glyph_cache.GlyphArena()
    a = together.lookup(face, (), -40, 0.1, gids)
    b = np.array([alone.lookup(face, (), -40, 0.1, gids[i:i + 1])[0] for i in range(len(gids))])
    for x, y in zip(a.tolist(), b.tolist()):
        ca, cb = together.first[x:x + 2], alone.first[y:y + 2]
        pa = together.points[together.starts[ca[0]]:together.starts[ca[1]]]
        pb = alone.points[alone.starts[cb[0]]:alone.starts[cb[1]]]
        np.testing.assert_array_equal(pa, pb)
        np.testing.assert_array_equal(np.diff(together.starts[ca[0]:ca[1] + 1]),
                                      np.diff(alone.starts[cb[0]:cb[1] + 1]))
        np.testing.assert_array_equal(together.box[x], alone.box[y])
        if len(pa):
            np.testing.assert_array_equal(together.box[x], [*pa.min(axis=0), *pa.max(axis=0)])
    assert together.n_points == alone.n_points > 0


def test_text_renders_the_same_bytes_for_every_worker_count_and_tile_size():
    require(FONTS)
    svg = _page("Tile-parallel text, every glyph cached: AVA WAW 0123", 17.0, _MIXED)
    ARENA.clear()
    first = render_svg(svg, 400, 120, workers=1, tile_size=64, **REFERENCE_FONTS)
    for workers, tile in ((2, 16), (2, 64), (1, 32)):
        again = render_svg(svg, 400, 120, workers=workers, tile_size=tile, **REFERENCE_FONTS)
        assert again.tobytes() == first.tobytes(), (workers, tile)
