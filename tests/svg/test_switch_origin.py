"""<switch> conditions and transform-origin (frontend.svg.switch, frontend.svg.painting)."""
import pytest

from frontend.svg.painting import parse_origin

from .helpers import leaves, svg


@pytest.mark.parametrize("attrs,rendered", [
    ('systemLanguage="en"', True), ('systemLanguage="en-GB"', True),
    ('systemLanguage="fr, en-US"', True), ('systemLanguage="eng"', False),
    ('systemLanguage="is"', False), ('requiredExtensions=""', False),
    ('requiredFeatures="http://www.w3.org/TR/SVG11/feature#Shape"', True),
    ('requiredFeatures="http://www.w3.org/TR/SVG11/feature#Font"', False),
])
def test_switch_takes_the_first_child_that_passes(attrs, rendered):
    scene = svg('<switch><rect id="a" %s width="5" height="5"/>'
                '<rect id="b" width="5" height="5"/><rect id="c" width="5" height="5"/>'
                '</switch>' % attrs)
    assert [n.id for n, _, _ in leaves(scene)] == (["a"] if rendered else ["b"])


@pytest.mark.parametrize("text,expected", [
    ("center", ((50.0, "%"), (50.0, "%"))),
    ("top", ((50.0, "%"), (0.0, "%"))),
    ("left", ((0.0, "%"), (50.0, "%"))),
    ("right bottom", ((100.0, "%"), (100.0, "%"))),
    ("bottom right", ((100.0, "%"), (100.0, "%"))),
    ("25% top", ((25.0, "%"), (0.0, "%"))),
    ("10 20px 30", ((10.0, ""), (20.0, "px"))),
    ("nonsense", None), ("", None),
])
def test_parse_origin(text, expected):
    assert parse_origin(text) == expected


def test_transform_about_the_origin():
    scene = svg('<rect id="r" x="60" y="60" width="80" height="80" transform="rotate(90)" '
                'transform-origin="100 100"/>')
    (node, t, _), = leaves(scene)
    x, y = (scene.root.transform.inverse() @ t).apply_point(60.0, 60.0)
    assert (x, y) == pytest.approx((140.0, 60.0))   # rotated about the rect's centre
