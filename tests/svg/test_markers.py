"""Markers (frontend.svg.marker_geometry, frontend.svg.markers): vertex angles at
corners, cusps and curve ends, and the marker groups the resolver makes."""
import math

import pytest

from frontend.scene import Color, Group, Shape
from frontend.svg.marker_geometry import marker_vertices, segments, vertex_angle
from frontend.svg.pathdata import parse_path

from .helpers import leaves, svg


def angles(d, kind):
    segs = segments(parse_path(d)[0])
    return [round(vertex_angle(segs, i), 6) for _, i in marker_vertices(segs, kind)]


@pytest.mark.parametrize("d,kind,expected,why", [
    ("M 0 0 L 10 0 L 10 10", "mid", [45.0], "a right turn: the bisector of 0 and 90"),
    ("M 0 0 L 10 0 L 0 0", "mid", [90.0],
     "a cusp (0 then 180): half-way is 90; it is not flipped (|d| is not over 90)"),
    ("M 0 0 L 10 0 L 20 -0.000001 L 30 0", "mid", [360.0 - 2.8647890e-6, 0.0],
     "nearly straight on: the bisector stays along the path (-1e-7 rad / 2, then 0)"),
    ("M 0 0 L 10 0 L 0 0.0001", "mid", [90.0 - 2.8647890e-4],
     "just short of a cusp, turning right: out is 180 - 1e-5 rad, half of it"),
    ("M 0 0 L 10 0 L 0 -0.0001", "mid", [270.0 + 2.8647890e-4],
     "the other side of the cusp: |d| is just over 90, so the bisector turns by 180"),
    ("M 0 0 L 10 0", "start", [0.0], "start: the first segment's direction"),
    ("M 0 0 L 10 10", "end", [45.0], "end: the last segment's direction"),
    ("M 0 0 C 0 0 10 10 10 0", "start", [0.0],
     "a first control point on the start: the direction to the end point instead"),
    ("M 0 0 C 0 10 10 10 10 0", "start", [90.0], "start: towards the first control point"),
    ("M 0 0 C 0 10 10 0 10 0", "end", [315.0],
     "a last control point on the end: from the first control point instead"),
    ("M 0 0 L 10 0 L 10 10 Z", "end", [225.0],
     "a closed path ends at its start, in the closing segment's direction"),
])
def test_marker_angles(d, kind, expected, why):
    assert angles(d, kind) == pytest.approx(expected, abs=1e-6), why


def test_mid_markers_include_moves_and_close_ends():
    segs = segments(parse_path("M 0 0 L 10 0 M 20 0 L 30 0 Z")[0])
    pts = [p for p, _ in marker_vertices(segs, "mid")]
    assert pts == [(10.0, 0.0), (20.0, 0.0), (30.0, 0.0)]
    assert [p for p, _ in marker_vertices(segs, "end")] == [(20.0, 0.0)]


MARKER = ('<marker id="m" refX="1" refY="2" markerWidth="4" markerHeight="6" orient="auto">'
          '<rect width="4" height="6" fill="blue"/></marker>')


def test_marker_instances_take_the_instance_transform():
    scene = svg(MARKER + '<path d="M 10 10 L 50 10 L 50 50" stroke="black" stroke-width="2"'
                ' marker-start="url(#m)" marker-mid="url(#m)" marker-end="url(#m)"/>')
    rows = leaves(scene)
    assert isinstance(rows[0][0], Shape) and rows[0][0].stroke is not None
    marks = [n for n, _, _ in rows[1:]]
    assert len(marks) == 3
    # the end marker: at (50, 50), turned 90 degrees, scaled by the stroke width, the
    # reference point (1, 2) on the vertex: the rect's corner (0, 0) goes to
    # (50, 50) + rotate90(2 * ((0, 0) - (1, 2))) = (50, 50) + rotate90((-2, -4)) = (54, 48);
    # a plain colour fill takes the transform into its points
    assert tuple(marks[2].path.points[0]) == pytest.approx((54.0, 48.0))
    assert marks[2].transform == rows[0][0].transform
    # the content lies inside the marker's box: nothing to clip
    assert not [g for g in _groups(scene.root) if g.clip is not None]


def test_marker_overflowing_its_box_is_a_clipped_group():
    scene = svg(MARKER.replace('width="4" height="6" fill', 'width="5" height="6" fill')
                + '<path d="M 10 10 L 50 10 L 50 50" stroke="black" stroke-width="2" '
                'marker-end="url(#m)"/>')
    groups = [g for g in _groups(scene.root) if g.clip is not None]
    assert [g.clip for g in groups] == [(0.0, 0.0, 4.0, 6.0)]
    x, y = groups[0].transform.apply_point(1.0, 2.0)
    assert (x, y) == pytest.approx((50.0, 50.0))
    x, y = groups[0].transform.apply_point(2.0, 2.0)   # one unit along +x of the marker
    assert (x, y) == pytest.approx((50.0, 52.0))         # goes down: 90 deg, scale 2


def _groups(g):
    for c in g.children:
        if isinstance(c, Group):
            yield c
            yield from _groups(c)


def test_recursive_marker_is_skipped_with_a_warning():
    scene = svg('<marker id="m" markerWidth="9" markerHeight="9"><path d="M 0 0 L 5 5" '
                'stroke="red" marker-end="url(#m)"/></marker>'
                '<path d="M 10 10 L 50 10" stroke="black" marker-end="url(#m)"/>')
    assert any("recursive marker" in w for w in scene.warnings)
    assert len(leaves(scene)) == 2   # the path and one level of the marker's content


def test_paint_order_stroke_first_and_markers_between():
    scene = svg(MARKER + '<path d="M 10 10 L 50 10 Z" fill="red" stroke="black" '
                'paint-order="stroke markers" marker-end="url(#m)"/>')
    kinds = [("fill" if n.fill else "") + ("stroke" if n.stroke else "")
             for n, _, _ in leaves(scene)]
    assert kinds == ["stroke", "fill", "fill"]   # stroke, the marker's rect, the fill
    assert math.isfinite(leaves(scene)[0][1].a)


def test_context_paint_is_drawn_not_warned():
    scene = svg('<marker id="m"><rect width="3" height="3" fill="context-stroke"/></marker>'
                '<path d="M 10 10 L 50 10" stroke="black" marker-end="url(#m)"/>')
    assert not scene.warnings
    assert leaves(scene)[1][0].fill.paint == Color(0.0, 0.0, 0.0)


def test_marker_reference_to_nothing_is_warned():
    scene = svg('<rect id="r" width="1" height="1"/><path d="M 10 10 L 50 10" stroke="black" '
                'marker-end="url(#r)" marker-start="url(#missing)"/>')
    assert sum("is not a <marker>" in w for w in scene.warnings) == 2
