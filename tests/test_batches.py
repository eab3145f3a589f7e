"""Plain fills, strokes, hairlines and hairline-outlined fills drawn in bulk
(frontend.fill_batch, frontend.stroke_batch, frontend.hairline_batch) give the CommandList of
one shape at a time.

Every SVG shipped in the repository (svg/, the robustness corpus) and the seed and bench SVGs
of ../shared is flattened at two view scales (SCALES) with the batch (its minimum size set to 1, so
that every run of plain shapes takes it; strokes also in slices, as a builder that streams
its paths takes them) and with no shape taken for it. Every array of the CommandLists must
be the same, byte for byte, and the batch must have drawn shapes.
"""
from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import frontend.fill_batch as fill_batch
import frontend.flatten as flatten
import frontend.hairline_batch as hairline_batch
import frontend.stroke_batch as stroke_batch
from frontend.curves import NO_BOX
from frontend.svg import SvgError, load_scene
from tilerast.affine import Affine

from .shared_data import BENCH_SCENES, seed_files

REPO = Path(__file__).resolve().parents[1]
OWN = sorted((REPO / "svg").rglob("*.svg")) + sorted((REPO / "tests").rglob("*.svg"))
FIELDS = ("points", "triangles", "segments", "edges", "draws", "paints")
# batch: (its module, the test that admits a shape, the flush that draws a run)
BATCHES = {"fills": (fill_batch, "is_plain_fill", "flush_fills"),
           "strokes": (stroke_batch, "is_plain_stroke", "flush_strokes"),
           "hairlines": (hairline_batch, "is_plain_hairline", "flush_hairlines"),
           "outlined": (hairline_batch, "is_outlined_fill", "flush_outlined")}
# the shapes each batch must have drawn in the repository's SVGs and in the shared ones: the
# repository's hold few plain strokes and fewer hairlines
MIN_DRAWN = {"fills": (30, 1000), "strokes": (30, 1000), "hairlines": (5, 100),
             "outlined": (5, 300)}
# the view scales each batch is checked at; a shape's outline is a hairline (under a
# device pixel) at an icon's scale, where most outlines of the seed files are
SCALES = {"outlined": (0.08, 0.5)}


def _variants(scene, scale, batch, monkeypatch):
    """The CommandList one shape at a time; the batched ones (for strokes also with a
    streaming builder, which takes a run in slices: here of a shape or a few); the shapes
    the batch drew."""
    module, admits, flush = BATCHES[batch]
    monkeypatch.setattr(module, "MIN_BATCH", 1)
    drawn = []
    real_flush = getattr(flatten, flush)

    def counted(fl, shapes, *args):
        drawn.append(len(shapes))
        real_flush(fl, shapes, *args)

    with monkeypatch.context() as m:
        m.setattr(flatten, flush, counted)
        batched = [flatten.flatten_scene(scene, scale)]
        if batch == "strokes":
            m.setattr(stroke_batch, "FIRST_SLICE", 1)
            m.setattr(stroke_batch, "PATH_CHUNK", 40)
            batched.append(flatten.flatten_scene(scene, scale, on_paths=lambda *a: None))
    with monkeypatch.context() as m:
        m.setattr(flatten, admits, lambda *a: False)
        single = flatten.flatten_scene(scene, scale)
    return single, batched, sum(drawn)


def _same(files, batch, monkeypatch):
    checked = shapes = 0
    for f in files:
        try:
            scene = load_scene(f)
        except SvgError:
            continue   # the corpus holds files that are meant to fail
        for scale in SCALES.get(batch, (1.0, 3.7)):
            single, batched, drawn = _variants(scene, scale, batch, monkeypatch)
            for a in batched:
                for name in FIELDS:
                    x, y = getattr(a, name), getattr(single, name)
                    assert x.dtype == y.dtype and x.shape == y.shape, (f, scale, name)
                    assert x.tobytes() == y.tobytes(), (f, scale, name)
            checked += 1
            shapes += drawn
    return checked, shapes


@pytest.mark.parametrize("batch", sorted(BATCHES))
def test_batched_shapes_equal_one_by_one_on_the_repository_svgs(batch, monkeypatch):
    checked, shapes = _same(OWN, batch, monkeypatch)
    assert checked > 50 and shapes >= MIN_DRAWN[batch][0]


@pytest.mark.parametrize("batch", sorted(BATCHES))
def test_batched_shapes_equal_one_by_one_on_the_seed_and_bench_svgs(batch, monkeypatch):
    files = seed_files() + (sorted(BENCH_SCENES.glob("*.svg")) if BENCH_SCENES.exists() else [])
    if not files:
        pytest.skip("../shared is absent (the seed and bench SVGs live beside the project)")
    checked, shapes = _same(files, batch, monkeypatch)
    assert checked >= len(files) and shapes >= MIN_DRAWN[batch][1]


def test_a_fill_batch_takes_the_plain_fills_only():
    """The batch's test, shape by shape: coloured fills only, no stroke, no dot."""
    from frontend.scene import Color, Fill, LinearGradient, PathData, Shape, Stroke
    tri = PathData(np.array([0, 1, 1, 4], np.uint8),
                   np.array([[0, 0], [4, 0], [0, 4]], np.float64))
    red = Color(1, 0, 0)
    assert fill_batch.is_plain_fill(Shape(tri, fill=Fill(red)))
    assert fill_batch.is_plain_fill(Shape(tri, fill=Fill(red), stroke=Stroke(red, width=0.0)))
    assert not fill_batch.is_plain_fill(Shape(tri, fill=Fill(red), stroke=Stroke(red)))
    assert not fill_batch.is_plain_fill(Shape(tri, stroke=Stroke(red)))
    assert not fill_batch.is_plain_fill(Shape(tri, fill=Fill(red), point=True))
    assert not fill_batch.is_plain_fill(Shape(PathData.empty(), fill=Fill(red)))
    grad = LinearGradient(0.0, 0.0, 1.0, 0.0, stops=((0.0, red), (1.0, red)))
    assert not fill_batch.is_plain_fill(Shape(tri, fill=Fill(grad)))


def test_a_stroke_batch_takes_the_plain_strokes_of_a_pixel_or_more_only():
    """Coloured strokes at least a pixel wide on screen, with a coloured fill or none, no
    dot; a thinner stroke is a hairline, drawn one shape at a time."""
    from frontend.scene import Color, Fill, LinearGradient, PathData, Shape, Stroke
    line = PathData(np.array([0, 1], np.uint8), np.array([[0, 0], [4, 0]], np.float64))
    red = Color(1, 0, 0)
    one, half = Affine(), Affine.scale(0.5, 0.5)
    plain = stroke_batch.is_plain_stroke
    assert plain(Shape(line, stroke=Stroke(red, width=1.0)), one, 1.0)
    assert plain(Shape(line, stroke=Stroke(red, width=1.0)), half, 2.0)
    assert not plain(Shape(line, stroke=Stroke(red, width=1.0)), half, 1.0)   # 0.5 px
    assert not plain(Shape(line, stroke=Stroke(red, width=0.0)), one, 1.0)
    assert plain(Shape(line, fill=Fill(red), stroke=Stroke(red)), one, 1.0)
    assert not plain(Shape(line, stroke=Stroke(red), point=True), one, 1.0)
    assert not plain(Shape(PathData.empty(), stroke=Stroke(red)), one, 1.0)
    grad = LinearGradient(0.0, 0.0, 1.0, 0.0, stops=((0.0, red), (1.0, red)))
    assert not plain(Shape(line, stroke=Stroke(grad)), one, 1.0)
    assert not plain(Shape(line, fill=Fill(grad), stroke=Stroke(red)), one, 1.0)



def test_a_hairline_batch_takes_unfilled_solid_strokes_under_a_pixel_only():
    """Coloured strokes thinner than a pixel on screen, unfilled, undashed, no dot; a
    filled one stays on the one-shape path."""
    from frontend.scene import Color, Fill, LinearGradient, PathData, Shape, Stroke
    line = PathData(np.array([0, 1], np.uint8), np.array([[0, 0], [4, 0]], np.float64))
    red = Color(1, 0, 0)
    one, half = Affine(), Affine.scale(0.5, 0.5)
    plain = hairline_batch.is_plain_hairline
    assert plain(Shape(line, stroke=Stroke(red, width=0.5)), one, 1.0)
    assert plain(Shape(line, stroke=Stroke(red, width=1.0)), half, 1.0)   # 0.5 px
    assert not plain(Shape(line, stroke=Stroke(red, width=1.0)), one, 1.0)
    assert not plain(Shape(line, stroke=Stroke(red, width=0.0)), one, 1.0)
    assert not plain(Shape(line, fill=Fill(red), stroke=Stroke(red, width=0.5)), one, 1.0)
    assert not plain(Shape(line, stroke=Stroke(red, width=0.5), point=True), one, 1.0)
    assert not plain(Shape(line, stroke=Stroke(red, width=0.5, dashes=(1.0, 1.0))), one, 1.0)
    grad = LinearGradient(0.0, 0.0, 1.0, 0.0, stops=((0.0, red), (1.0, red)))
    assert not plain(Shape(line, stroke=Stroke(grad, width=0.5)), one, 1.0)


def test_an_outlined_batch_takes_colour_fills_with_a_solid_hairline_outline_only():
    """Filled with a colour and stroked with a colour thinner than a pixel on screen,
    undashed, no dot, no glyph path; an unfilled hairline is the hairline batch's."""
    from frontend.scene import Color, Fill, LinearGradient, PathData, Shape, Stroke
    tri = PathData(np.array([0, 1, 1, 4], np.uint8),
                   np.array([[0, 0], [4, 0], [0, 4]], np.float64))
    red = Color(1, 0, 0)
    one, half = Affine(), Affine.scale(0.5, 0.5)
    outlined = hairline_batch.is_outlined_fill
    assert outlined(Shape(tri, fill=Fill(red), stroke=Stroke(red, width=0.5)), one, 1.0)
    assert outlined(Shape(tri, fill=Fill(red), stroke=Stroke(red, width=1.0)), half, 1.0)
    assert not outlined(Shape(tri, fill=Fill(red), stroke=Stroke(red, width=1.0)), one, 1.0)
    assert not outlined(Shape(tri, fill=Fill(red), stroke=Stroke(red, width=0.0)), one, 1.0)
    assert not outlined(Shape(tri, stroke=Stroke(red, width=0.5)), one, 1.0)
    assert not outlined(Shape(tri, fill=Fill(red)), one, 1.0)
    assert not outlined(Shape(tri, fill=Fill(red), stroke=Stroke(red, width=0.5),
                              point=True), one, 1.0)
    assert not outlined(Shape(tri, fill=Fill(red), stroke=Stroke(red, width=0.5,
                                                                 dashes=(1.0, 1.0))), one, 1.0)
    assert not outlined(Shape(PathData.empty(), fill=Fill(red),
                              stroke=Stroke(red, width=0.5)), one, 1.0)
    grad = LinearGradient(0.0, 0.0, 1.0, 0.0, stops=((0.0, red), (1.0, red)))
    assert not outlined(Shape(tri, fill=Fill(grad), stroke=Stroke(red, width=0.5)), one, 1.0)
    assert not outlined(Shape(tri, fill=Fill(red), stroke=Stroke(grad, width=0.5)), one, 1.0)


def _naive_pairs(sizes, closed):
    """Each contour's segments as a ring of points would give them, one contour at a time."""
    out, at = [], 0
    for n, c in zip(sizes, closed):
        ring = list(range(at, at + n)) + ([at] if c and n >= 2 else [])
        out += [(a, b) for a, b in zip(ring[:-1], ring[1:])] if n >= 2 else []
        at += n
    return np.array(out, np.int64).reshape(-1, 2)


@given(st.lists(st.tuples(st.integers(0, 5), st.booleans()), max_size=8))
def test_segment_pairs_are_each_contours_ring_in_order(contours):
    """Empty contours, lone points, open and closed ones, in any mix."""
    sizes = [n for n, _ in contours]
    closed = np.array([c for _, c in contours], bool)
    starts = np.concatenate([[0], np.cumsum(sizes, dtype=np.int64)]).astype(np.int64)
    got = hairline_batch.segment_pairs(starts, closed)
    assert got.dtype == np.int64 and np.array_equal(got, _naive_pairs(sizes, closed))

_ENTRIES = st.one_of(st.floats(allow_nan=True, allow_infinity=True),
                     st.sampled_from([0.0, -0.0, 1.0, -1.0, 1e-300, 1e100, 1e200, 1e308]))


@pytest.mark.parametrize("view_scale", [1.0, 3.7, 0.0])
@given(xforms=st.lists(st.tuples(*[_ENTRIES] * 6), min_size=1, max_size=8))
@settings(max_examples=150, deadline=None)
def test_many_transforms_get_the_tolerance_and_keep_box_of_one_at_a_time(view_scale, xforms):
    """Flattener.local_many, what a fill batch under many transforms takes, against
    local, which the one-shape path takes: the same numbers, an infinite box for none."""
    canvas = np.array([[0.0, 0.0], [300.0, 200.0]])
    fl = flatten.Flattener(view_scale, 0.25, flatten.ImageFilter.TRILINEAR, [], canvas)
    xforms += [tuple(Affine.rotate(33.0) @ Affine.scale(2.0, 0.5)), (1, 0, 0, 1, 0, 0)]
    tol, box = fl.local_many(np.array(xforms, np.float64))
    for i, t in enumerate(xforms):
        one_tol, one_box = fl.local(Affine(*t))
        assert tol[i] == one_tol
        want = NO_BOX if one_box is None else one_box
        assert np.array_equal(box[i], want, equal_nan=True), (t, box[i], want)


def test_dashed_strokes_and_the_fills_between_them_batch_as_one_by_one(monkeypatch):
    """Dashed strokes (closed and open, offsets, a zero-length dash with round caps, a
    pattern past the dash cap) and marker fills between them: one run of the stroke batch
    gives the CommandList of one shape at a time."""
    import sys
    sys.path.insert(0, str(REPO / "bench"))
    from painting_scene import map_svg
    extra = ('<polygon points="10,10 90,12 50,80" fill="none" stroke="#123" stroke-width="3" '
             'stroke-dasharray="7 3 0 3" stroke-linecap="round" stroke-dashoffset="-4"/>'
             '<path d="M 5 5 C 40 90 80 -30 99 60 Z" fill="#abc" stroke="#321" '
             'stroke-width="2" stroke-dasharray="5" stroke-dashoffset="2.5"/>'
             '<path d="M 0 50 H 1000" stroke="red" stroke-dasharray="0.0004"/>')
    doc = map_svg(count=40).replace("</svg>", extra + "</svg>").encode()
    scene = load_scene(doc)
    for scale in (1.0, 3.7):
        single, batched, drawn = _variants(scene, scale, "strokes", monkeypatch)
        for a in batched:
            for name in FIELDS:
                x, y = getattr(a, name), getattr(single, name)
                assert x.shape == y.shape and x.tobytes() == y.tobytes(), (scale, name)
        assert drawn >= 3 * 40 + 3   # the strokes and their markers' fills
    # the path past the dash cap warns in each of the 6 flattens (3 variants, 2 scales)
    assert sum("drawn solid" in w for w in scene.warnings) == 6
