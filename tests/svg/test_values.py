"""Unit tests of the attribute-value parsers: colours, lengths, opacities, transforms, pAR."""
import math

import pytest
from hypothesis import given, settings, strategies as st

from frontend.scene import Color
from frontend.svg import transform
from frontend.svg.color import parse_color
from frontend.svg.transform import Aspect, fit_rect, parse_aspect, parse_transform, \
    parse_view_box, view_box_transform
from frontend.svg.units import Viewport, parse_length, parse_number, parse_opacity, to_user
from tilerast.affine import Affine


def close(c, *rgba):
    return all(abs(a - b) < 1e-3 for a, b in zip((c.r, c.g, c.b, c.a), rgba))


@pytest.mark.parametrize("text,rgba", [
    ("#f00", (1, 0, 0, 1)), ("#F008", (1, 0, 0, 0x88 / 255)), ("#00ff00", (0, 1, 0, 1)),
    ("#0000FF80", (0, 0, 1, 128 / 255)), ("rgb(0, 127, 0)", (0, 127 / 255, 0, 1)),
    ("rgb( 0 ,  127 , 0 )", (0, 127 / 255, 0, 1)), ("rgb(10%, 50%, 0%)", (0.1, 0.5, 0, 1)),
    ("rgb(0.5, 127.9, 0)", (0.5 / 255, 127.9 / 255, 0, 1)),
    ("rgb(300, -5, 0)", (1, 0, 0, 1)), ("rgba(0, 127, 0, 0.5)", (0, 127 / 255, 0, 0.5)),
    ("rgba(0, 127, 0, -1)", (0, 127 / 255, 0, 0)), ("rgb(0 127 0 / 50%)", (0, 127 / 255, 0, .5)),
    ("hsl(120, 100%, 25%)", (0, 0.5, 0, 1)), ("hsl(360, 100%, 50%)", (1, 0, 0, 1)),
    ("hsla(120, 100%, 25%, 0.5)", (0, 0.5, 0, 0.5)), ("transparent", (0, 0, 0, 0)),
    ("RebeccaPurple", (0x66 / 255, 0x33 / 255, 0x99 / 255, 1)), ("  green ", (0, 128 / 255, 0, 1)),
])
def test_colours(text, rgba):
    c = parse_color(text)
    assert c is not None and close(c, *rgba), (text, c)


def test_hsl_999_is_279_degrees():
    c = parse_color("hsl(279, 100%, 25%)")
    assert close(parse_color("hsl(999, 100%, 25%)"), c.r, c.g, c.b, c.a)


@pytest.mark.parametrize("text", ["#qqq", "#aaz", "#12345", "qwe13212", "rgb(1,2)", "",
                                  "rgb(1,2,3,4,5)", "hsl(10%, 1%, 1%)", "url(#a)", "rgb(nan,1,1)"])
def test_invalid_colours(text):
    assert parse_color(text) is None


def _naive_hex(digits: str):
    """The hex notations as CSS Color 4 spells them: pairs of digits, or doubled digits."""
    if len(digits) in (3, 4):
        vals = [int(ch * 2, 16) for ch in digits]
    elif len(digits) in (6, 8):
        vals = [int(digits[i:i + 2], 16) for i in range(0, len(digits), 2)]
    else:
        return None
    return Color(*(v / 255.0 for v in vals + [255] * (4 - len(vals))))


@settings(max_examples=300, deadline=None)
@given(st.text(alphabet="0123456789abcdefABCDEF", min_size=1, max_size=9))
def test_hex_colours_match_the_digit_by_digit_reading(digits):
    assert parse_color("#" + digits) == _naive_hex(digits)


def test_lengths():
    vp = Viewport(200, 100, 10)
    cases = {"10": 10, "10px": 10, "1in": 96, "2.54cm": 96, "25.4mm": 96, "72pt": 96,
             "6pc": 96, "101.6Q": 96, "2em": 20, "2ex": 10, "1e1": 10, " 5 ": 5}
    for text, want in cases.items():
        assert to_user(parse_length(text), vp, "x") == pytest.approx(want), text
    assert to_user(parse_length("50%"), vp, "x") == pytest.approx(100)
    assert to_user(parse_length("50%"), vp, "y") == pytest.approx(50)
    diag = math.sqrt((200 ** 2 + 100 ** 2) / 2)
    assert to_user(parse_length("100%"), vp, "xy") == pytest.approx(diag)
    for bad in ["44mmx", "inherit", "", "1e999", "nan", "5vw", "px", "1 px 2"]:
        assert parse_length(bad) is None, bad


def test_numbers_and_opacity():
    assert parse_number("1.5") == 1.5 and parse_number("1e400") is None
    assert parse_number("inf") is None and parse_number("1mm") is None
    assert parse_opacity("50%") == 0.5 and parse_opacity("2") == 1.0
    assert parse_opacity("-1") == 0.0 and parse_opacity("0.1mm") is None


def approx_affine(a, b):
    return all(abs(x - y) < 1e-9 for x, y in zip(a, b))


@pytest.mark.parametrize("text,want", [
    ("", Affine()), ("   ", Affine()),
    ("matrix(1 0 0 1 10 20)", Affine.translate(10, 20)),
    ("matrix(1,0,0,1,10,20)", Affine.translate(10, 20)),
    ("translate(10)", Affine.translate(10, 0)), ("translate(10,-5)", Affine.translate(10, -5)),
    ("translate(10-5)", Affine.translate(10, -5)),
    ("scale(2)", Affine.scale(2)), ("scale(2 3)", Affine.scale(2, 3)),
    ("rotate(90)", Affine.rotate(90)), ("rotate(90 10 10)", Affine.rotate(90, 10, 10)),
    ("skewX(30)", Affine.skew_x(30)), ("skewY(30)", Affine.skew_y(30)),
    ("translate(10) scale(2)", Affine.translate(10) @ Affine.scale(2)),
    ("  translate ( 10 , 20 ) ,scale( 2 )  ", Affine.translate(10, 20) @ Affine.scale(2)),
    ("translate(10)scale(2)", Affine.translate(10) @ Affine.scale(2)),
])
def test_transforms(text, want):
    assert approx_affine(parse_transform(text), want), text


@pytest.mark.parametrize("text", ["translate(10", "scale()", "rotate(1 2)", "matrix(1 2 3)",
                                  "foo(1)", "translate(10),", "translate(1,,2)", "scale(1e999)",
                                  "translate(10) x", "skewX(nan)"])
def test_invalid_transforms(text):
    assert parse_transform(text) is None


def test_view_box_and_aspect():
    assert parse_view_box("0 0 200 100") == (0, 0, 200, 100)
    assert parse_view_box("0,0,200,100") == (0, 0, 200, 100)
    for bad in ["0 0 0 100", "0 0 -1 1", "0 0 1", "a b c d", None]:
        assert parse_view_box(bad) is None
    assert parse_aspect(None) == Aspect(0.5, 0.5, False)
    assert parse_aspect("xMinYMax slice") == Aspect(0.0, 1.0, True)
    assert parse_aspect("none").align_x is None
    assert parse_aspect("bogus") == Aspect()


@pytest.mark.parametrize("aspect,want", [
    ("xMinYMin meet", (0, 0, 100, 50)), ("xMidYMid meet", (0, 25, 100, 50)),
    ("xMaxYMax meet", (0, 50, 100, 50)), ("xMinYMin slice", (0, 0, 200, 100)),
    ("xMidYMid slice", (-50, 0, 200, 100)), ("xMaxYMax slice", (-100, 0, 200, 100)),
    ("none", (0, 0, 100, 100)),
])
def test_fit_rect(aspect, want):
    assert fit_rect((20, 10), (0, 0, 100, 100), parse_aspect(aspect)) == pytest.approx(want)


def test_view_box_transform_maps_corners():
    t = view_box_transform((10, 10, 20, 10), parse_aspect("xMidYMid"), 100, 100)
    assert t.apply_point(10, 10) == pytest.approx((0, 25))
    assert t.apply_point(30, 20) == pytest.approx((100, 75))


def test_colour_type():
    assert isinstance(parse_color("red"), Color)


@settings(max_examples=400, deadline=None)
@given(st.lists(st.sampled_from(["1", "-2.5", ".5", "3.", "1e3", "-1E-2", "1e400", " ", ",",
                                 ", ", "\n", ",,", "-", "e"]), max_size=12).map("".join))
def test_plain_transform_arguments_read_as_the_general_loop(body):
    """The one-findall reading of plain arguments gives the numbers the token loop gives."""
    fast = transform._numbers(body)
    if transform.PLAIN_BODY.fullmatch(body):
        assert fast == transform._numbers_in_turn(body)
