"""The document-wide readers (frontend.svg.docvalues, frontend.svg.transform_batch,
style.prime_paints) against the one-element readers they stand for: for any set of texts
each value is either left to the one-element reader (None) or exactly its value, bit for
bit (signed zeros included); and the plain forms that documents write are read, not left.
"""
from __future__ import annotations

import struct

import numpy as np
from hypothesis import HealthCheck, given, settings, strategies as st

from frontend.svg import style
from frontend.svg.docvalues import MIN_BATCH, DocumentValues, point_lists
from frontend.svg.parse import parse_document
from frontend.svg.pathdata import parse_points
from frontend.svg.style import parse_paint, prime_paints
from frontend.svg.transform import parse_transform
from frontend.svg.transform_batch import transform_lists

from .test_fast_readers import good_number, number, pad, sep, transform_lists as lists

SOME = settings(max_examples=400, deadline=None, suppress_health_check=[HealthCheck.too_slow])


def _bits(t):
    return None if t is None else struct.pack("6d", *t)


@SOME
@given(st.lists(st.one_of(lists(), st.text(alphabet="scale(1.5e-0, )\t\x00", max_size=30)),
                min_size=1, max_size=12))
def test_transform_batch_is_parse_transform(texts):
    for text, got in zip(texts, transform_lists(texts)):
        if got is not None:
            assert type(got) is type(parse_transform(text))
            assert _bits(got) == _bits(parse_transform.__wrapped__(text)), text


plain_item = st.tuples(st.sampled_from(["translate", "scale", "rotate", "skewX", "matrix"]),
                       st.lists(st.floats(-1e4, 1e4).map(repr), min_size=6, max_size=6))
_ARGS = {"translate": 2, "scale": 1, "rotate": 3, "skewX": 1, "matrix": 6}


@SOME
@given(st.lists(st.lists(plain_item, min_size=1, max_size=6), min_size=1, max_size=8),
       st.sampled_from([" ", ",", ", ", ""]), st.sampled_from([" ", ",", " , "]))
def test_transform_batch_reads_plain_lists(spec, between, inside):
    texts = [between.join("%s(%s)" % (n, inside.join(args[:_ARGS[n]])) for n, args in items)
             for items in spec]
    got = transform_lists(texts)
    assert all(a is not None for a in got), texts
    assert [_bits(a) for a in got] == [_bits(parse_transform.__wrapped__(t)) for t in texts]


@st.composite
def point_texts(draw):
    nums = draw(st.lists(st.one_of(number, good_number, good_number), max_size=9))
    out = draw(pad)
    for k, v in enumerate(nums):
        out += (draw(sep) if k else "") + v
    return out + draw(st.sampled_from(["", " ", ",", "\n", "x"]))


def _same_points(got, text):
    ref, msg = parse_points(text)
    assert msg is None, text
    assert got.dtype == ref.dtype and got.shape == ref.shape, text
    assert got.tobytes() == ref.tobytes(), text


@SOME
@given(st.lists(st.one_of(point_texts(), st.text(alphabet="1.5e-, \n\x00", max_size=20)),
                min_size=1, max_size=12))
def test_point_batch_is_parse_points(texts):
    for text, got in zip(texts, point_lists(texts)):
        if got is not None:
            _same_points(got, text)


@SOME
@given(st.lists(st.lists(st.floats(allow_nan=False, allow_infinity=False).map(repr),
                         min_size=1, max_size=6).map(lambda v: v + v), min_size=1, max_size=8),
       st.sampled_from([" ", ",", ", ", "\n"]), st.sampled_from(["", "1-2", "1,,2", ",3 4"]))
def test_point_batch_reads_plain_lists(spec, between, odd_one):
    texts = [between.join(v) for v in spec] + ([odd_one] if odd_one else [])
    got = point_lists(texts)
    for text, points in zip(texts, got):
        if text is odd_one:   # not in the plain form: parse_points reads it, the rest not
            assert points is None
        else:
            assert points is not None, text
            _same_points(points, text)


# enough distinct values of each kind for the batch readers (docvalues.MIN_BATCH)
_MANY = "".join('<g transform="translate(%d 4) rotate(%d.5)"><polygon points="%d 2 3 4 5 1" '
                'fill="#%06x"/></g>' % (k, k, k, k * 999) for k in range(MIN_BATCH))
_DOC = ("""<svg xmlns="http://www.w3.org/2000/svg" width="50" height="50">%s
<g transform="translate(3 4) rotate(30)"><polygon points="1 2 3 4 5 1"/>
<polyline points="1,2 3,4 5"/><polygon points="1-2 3 4"/></g>
<g transform="scale(2) bogus(1)"/><rect transform="rotate(1e999)"/><rect transform=" "/>
<polygon points="1e999 2"/><polyline/><rect/></svg>""" % _MANY).encode()


def _same_as_one_element_readers(values, elements):
    for el in elements:
        assert _bits(values.transform(el)) == _bits(parse_transform(el.get("transform")))
        if el.tag in ("polygon", "polyline"):
            got, ref = values.points(el), parse_points(el.get("points"))
            assert got[1] == ref[1] and got[0].tobytes() == ref[0].tobytes()
            assert got[0].shape == ref[0].shape


def test_document_values_are_the_one_element_readers():
    root, _ = parse_document(_DOC)
    values = DocumentValues(root)
    other, _ = parse_document(_DOC)   # another tree's elements: read one by one
    values.transform(root)
    values.points(root)
    assert len(values._transforms) >= MIN_BATCH and len(values._points) >= MIN_BATCH
    _same_as_one_element_readers(values, list(root.iter()) + list(other.iter()))


def test_a_scope_reads_only_its_elements_and_gives_the_same_values():
    many = "".join('<g transform="translate(%d 4)"><polygon points="%d 2 3 4 5 1"/></g>'
                   % (k, k) for k in range(2 * MIN_BATCH))
    root, _ = parse_document(_DOC.replace(b"<rect/>", many.encode()))
    values = DocumentValues(root)
    skipped = list(root)[:MIN_BATCH // 2]   # a quarter of the batch groups, with their subtrees
    values.scope(frozenset(skipped))
    values.transform(root)
    values.points(root)
    inside = {el for g in skipped for el in g.iter()}
    assert inside and not inside & (values._transforms.keys() | values._points.keys())
    assert len(values._transforms) >= MIN_BATCH
    _same_as_one_element_readers(values, root.iter())


def test_prime_paints_gives_parse_paints_values():
    fills = {"#0ec7dd", "#FFFFFF", "#a1B2c3", "#abc", " #123456", "#12345g", "red", "#1234567"}
    strokes = {"#FFFFFF", "#00ff00", "blue"}
    style._VALUES.clear()
    prime_paints(fills, strokes)
    primed = {key: v for key, v in style._VALUES.items()}
    assert set(primed) == {("fill", "#0ec7dd"), ("fill", "#FFFFFF"), ("fill", "#a1B2c3"),
                           ("stroke", "#FFFFFF"), ("stroke", "#00ff00")}
    assert primed[("fill", "#FFFFFF")] is primed[("stroke", "#FFFFFF")]
    for (name, text), value in primed.items():
        assert value == parse_paint(text)
        assert np.array([value.r, value.g, value.b]).tobytes() == \
            np.array([parse_paint(text).r, parse_paint(text).g, parse_paint(text).b]).tobytes()
