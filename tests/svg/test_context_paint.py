"""context-fill / context-stroke (frontend.svg.context_paint): the paints a marker or a <use>
copy takes from its context element, as usvg resolves them (the expected values follow
from the rules in the module docstring; resvg's own tests painting/context/* agree)."""
import pytest

from frontend.scene import Color, LinearGradient, Pattern

from .helpers import leaves, svg

GREEN, BLUE, RED = Color(0.0, 128 / 255, 0.0), Color(0.0, 0.0, 1.0), Color(1.0, 0.0, 0.0)
ARROW = ('<marker id="m" markerWidth="20" markerHeight="20" refX="10" refY="10" '
         'overflow="visible"><path d="M 10 0 L 16 20 H 4 Z" %s/></marker>')


def painted(scene):
    return [(n.fill.paint if n.fill else None, n.stroke.paint if n.stroke else None, t)
            for n, t, _ in leaves(scene)]


def world_gradient_point(t, paint, p):
    """Where gradient-space point p lands on the canvas for a shape at world transform t."""
    return (t @ paint.transform).apply_point(*p)


def test_marker_takes_the_paths_stroke_and_fill_swapped():
    scene = svg(ARROW % 'fill="context-stroke" stroke="context-fill" fill-opacity="0.5"'
                + '<path d="M 10 10 L 50 10" fill="green" stroke="blue" stroke-opacity="0.2" '
                'marker-end="url(#m)"/>')
    (_, _, _), (f, s, _) = painted(scene)
    assert (f, s) == (BLUE, GREEN)
    marker = leaves(scene)[1][0]
    assert marker.fill.opacity == 0.5, "the element's own fill-opacity, not the context's"
    assert marker.stroke.opacity == 1.0, "the context's stroke-opacity is not taken"
    assert not scene.warnings


def test_marker_in_marker_takes_the_inner_path():
    inner = ('<marker id="in" markerWidth="20" markerHeight="20" overflow="visible">'
             '<rect width="2" height="2" fill="context-stroke" stroke="context-fill"/></marker>')
    outer = ('<marker id="out" markerWidth="20" markerHeight="20" overflow="visible">'
             '<path d="M 0 0 L 5 5" fill="red" stroke="context-fill" marker-end="url(#in)"/>'
             '</marker>')
    scene = svg(inner + outer + '<path d="M 10 10 L 50 10" fill="green" stroke="blue" '
                'marker-end="url(#out)"/>')
    paints = [(f, s) for f, s, _ in painted(scene)]
    # the path; the outer marker's path (stroke = the path's fill); the inner rect
    # (fill = the outer marker path's stroke, stroke = its fill)
    assert paints == [(GREEN, BLUE), (RED, GREEN), (GREEN, RED)]


def test_gradient_context_stays_where_the_path_put_it():
    grad = ('<linearGradient id="g" gradientUnits="userSpaceOnUse" x1="10" x2="90">'
            '<stop offset="0" stop-color="red"/><stop offset="1" stop-color="blue"/>'
            '</linearGradient>')
    scene = svg(grad + ARROW % 'fill="context-stroke"' +
                '<path d="M 10 10 L 50 40 L 90 10" fill="none" stroke="url(#g)" '
                'stroke-width="2" marker-mid="url(#m)" marker-end="url(#m)"/>')
    rows = painted(scene)
    (_, ps, pt), marks = rows[0], rows[1:]
    assert len(marks) == 2 and all(isinstance(f, LinearGradient) for f, _, _ in marks)
    for f, _, t in marks:   # scaled by the stroke width, rotated: the gradient does not move
        for p in ((f.x1, f.y1), (f.x2, f.y2), (3.0, 7.0)):
            assert world_gradient_point(t, f, p) == pytest.approx(
                world_gradient_point(pt, ps, p))
    assert marks[0][0] is not marks[1][0], "each instance sees it from its own transform"


def test_use_is_the_context_and_the_nearest_use_wins():
    body = ('<defs><path id="p" d="M 10 10 H 90 V 90 Z" fill="context-stroke" '
            'stroke="context-fill"/></defs>'
            '<use id="u2" href="#p" fill="blue" stroke="green"/>'
            '<use href="#u2" fill="yellow" stroke="red" x="5"/>')
    rows = painted(svg(body))
    assert [(f, s) for f, s, _ in rows] == [(GREEN, BLUE), (GREEN, BLUE)]


def test_use_bounding_box_gradient_spans_what_the_use_draws():
    grad = ('<linearGradient id="g"><stop offset="0" stop-color="red"/>'
            '<stop offset="1" stop-color="blue"/></linearGradient>')
    body = (grad + '<defs><g id="g1"><rect x="20" y="30" width="40" height="10" '
            'fill="context-fill"/><rect x="50" y="60" width="30" height="40" '
            'transform="translate(10 0)" fill="context-fill"/></g></defs>'
            '<use href="#g1" fill="url(#g)" transform="translate(3 4)"/>')
    rows = painted(svg(body))
    assert len(rows) == 2
    for f, _, t in rows:
        # the box of both rects (the second moved by its own transform): x 20..90, y 30..100,
        # in the use's space; the canvas adds the use's translate
        assert world_gradient_point(t, f, (0.0, 0.0)) == pytest.approx((23.0, 34.0))
        assert world_gradient_point(t, f, (1.0, 1.0)) == pytest.approx((93.0, 104.0))


def test_pattern_context_in_use_keeps_its_tiles_in_place():
    body = ('<pattern id="pt" patternUnits="userSpaceOnUse" width="20" height="20">'
            '<rect width="10" height="10" fill="green"/></pattern>'
            '<defs><rect id="r" x="0" y="0" width="50" height="50" transform="rotate(30)" '
            'fill="context-fill"/></defs><use href="#r" fill="url(#pt)"/>')
    (f, _, t), = painted(svg(body))
    assert isinstance(f, Pattern)
    # the tile's corner (20, 20) in pattern space stays at (20, 20) of the use's space
    assert (t @ f.transform).apply_point(20.0, 20.0) == pytest.approx((20.0, 20.0))


def test_without_a_context_element_nothing_is_painted_and_nothing_warned():
    scene = svg('<rect width="50" height="50" fill="context-fill" stroke="context-stroke"/>'
                '<rect width="5" height="5" fill="red"/>')
    assert [(f, s) for f, s, _ in painted(scene)] == [(RED, None)]
    assert not scene.warnings


def test_a_lines_fill_is_its_markers_context_though_the_line_has_none():
    scene = svg(ARROW % 'fill="context-fill"' +
                '<line x1="10" y1="10" x2="50" y2="10" stroke="blue" marker-end="url(#m)"/>')
    assert [(f, s) for f, s, _ in painted(scene)] == [(None, BLUE), (Color(0, 0, 0), None)]


def test_marker_without_context_paints_is_shared_by_every_path():
    scene = svg(ARROW % 'fill="#333"' + "".join(
        '<path d="M 10 %d L 50 %d" stroke="%s" marker-end="url(#m)"/>' % (y, y, c)
        for y, c in ((10, "red"), (30, "blue"))))
    marks = [n for n, _, _ in leaves(scene)][1::2]
    assert marks[0].path is not marks[1].path      # baked per instance
    assert marks[0].fill is marks[1].fill, "one content for every context"
    scene = svg(ARROW % 'fill="context-stroke"' + "".join(
        '<path d="M 10 %d L 50 %d" stroke="%s" marker-end="url(#m)"/>' % (y, y, c)
        for y, c in ((10, "red"), (30, "blue"))))
    assert [n.fill.paint for n, _, _ in leaves(scene)][1::2] == [RED, BLUE]


def test_a_used_subtree_is_searched_for_context_paints_once(monkeypatch):
    from frontend.svg import context_paint
    calls = []
    real = context_paint.mentions_context
    monkeypatch.setattr(context_paint, "mentions_context",
                        lambda els, declared: calls.append(1) or real(els, declared))
    scene = svg('<defs><g id="g">' + '<rect width="1" height="1" fill="red"/>' * 20
                + '</g></defs>' + '<use href="#g" fill="blue"/>' * 50)
    assert len(leaves(scene)) == 20 * 50
    assert len(calls) == 1, "one search of the target, not one per use"
