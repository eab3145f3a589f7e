"""The resolve stage's fast readers against the general ones they stand in front of: for
any text a fast reader either declines (and the general reader decides) or gives exactly
the general reader's value, bit for bit (signed zeros included)."""
from __future__ import annotations

import re
import struct

from hypothesis import HealthCheck, given, settings, strategies as st

from frontend.svg import pathdata, transform

MANY = settings(max_examples=3000, deadline=None, suppress_health_check=[HealthCheck.too_slow])


def _bits(t):
    return None if t is None else struct.pack("6d", *t)


good_number = st.one_of(
    st.floats(-1e6, 1e6).map(lambda v: "%.*f" % (abs(hash(v)) % 4, v)),
    st.floats(allow_nan=False, allow_infinity=False).map(repr),
    st.integers(-10**6, 10**6).map(str),
    st.sampled_from(["0", "-0", "+0", ".5", "1.", "1.e2", "-.5e-3", "1E+3", "1e999"]))
bad_number = st.sampled_from(["1e", "e1", ".", "1-2", "1.5.5", "+-1", "nan", "inf", "1_0",
                              "0x10", "", "--1"])
# mostly the valid forms (which the fast reader must compute exactly), some broken ones
# (which it must leave to the general reader or read as it does)
number = st.one_of(good_number, good_number, good_number, bad_number)
sep = st.sampled_from([" ", ",", ", ", " , ", "  ", "\n", "\t"] * 3
                      + [",,", "", " ,", "\f", ";"])
name = st.sampled_from(["matrix", "translate", "scale", "rotate", "skewX", "skewY"] * 3
                       + ["Rotate", "bogus", ""])
joiner = st.sampled_from([" ", "", ",", " , ", "\n"] * 3 + [",,", " ,, ", ";", "\f"])
pad = st.sampled_from(["", " ", "\t", "\n "] * 3 + ["\f"])


@st.composite
def transform_lists(draw):
    items = []
    for n, p1, s, p2 in draw(st.lists(st.tuples(name, pad, sep, pad), min_size=1,
                                      max_size=5)):
        arity = draw(st.sampled_from(transform.ARITY.get(n, (1,)) + (0, 4)))
        args = draw(st.lists(number, min_size=arity, max_size=arity))
        items.append("%s%s(%s%s%s)" % (n, p1, p1, s.join(args), p2))
    text = draw(joiner).join(items)
    return draw(pad) + text + draw(st.sampled_from(["", " ", "", ",", ")", "x"]))


@MANY
@given(st.one_of(transform_lists(), st.text(alphabet="rotate(1.5e-0, )\t", max_size=40)))
def test_plain_transform_is_the_general_reader(text):
    got = transform._plain_transform(text)
    if got is not transform._GENERAL and text.strip():
        assert _bits(got) == _bits(transform._general_transform(text)), text


def test_plain_transform_takes_the_common_forms():
    for text in ("rotate(13.61) translate(108.0,0) scale(0.72) rotate(-16.56)",
                 "translate(512,512) scale(1.6)", "matrix(1 0 0 1 10 20)",
                 " translate(1, 2) , scale(2)\n", "skewX(30)skewY(-10)", "rotate(45 10 10)"):
        got = transform._plain_transform(text)
        assert got is not transform._GENERAL, text
        assert _bits(got) == _bits(transform._general_transform(text)), text


_OLD_NOT_PLAIN = re.compile(r"[^0-9.eE+\-, \t\r\n]|(?:\A|,)[ \t\r\n]*,")   # one search


def _plain_numbers_reference(text):
    if _OLD_NOT_PLAIN.search(text):
        return None
    try:
        return list(map(float, text.replace(",", " ").split()))
    except ValueError:
        return None


@MANY
@given(st.text(alphabet="0123456789.,,,   e-+\t\nx", max_size=30))
def test_plain_numbers_test_is_the_single_search(text):
    assert pathdata._plain_numbers(text) == _plain_numbers_reference(text), text
