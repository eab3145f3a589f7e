"""Fuzzing (hypothesis) of the SVG, transform and path-data parsers: whatever the text, they
return a value or a one-line `SvgError`, never another exception, and the geometry they
return is finite. No per-example deadline: on a loaded machine one flakes; speed is measured
in bench/."""
from __future__ import annotations

import math

import numpy as np
from hypothesis import HealthCheck, given, settings, strategies as st

from frontend.svg import SvgError, load_scene
from frontend.svg.pathdata import parse_path
from frontend.svg.transform import parse_transform

from .helpers import doc

FAST = settings(max_examples=300, deadline=None, suppress_health_check=[HealthCheck.too_slow])
number = st.one_of(st.floats(allow_nan=True, allow_infinity=True).map(repr),
                   st.integers(-10**40, 10**40).map(str),
                   st.sampled_from(["1e999", "-0", ".5e-3", "1.", "+.e1", "nan", "inf", "--1"]))
sep = st.sampled_from([" ", ",", "", " , ", "\n", "\t"])


@FAST
@given(st.lists(st.tuples(st.sampled_from(["matrix", "translate", "scale", "rotate", "skewX",
                                           "skewY", "bogus", ""]),
                          st.lists(number, max_size=7), sep), max_size=5)
       | st.text(max_size=60).map(lambda t: [("", [t], "")]))
def test_fuzz_transform(items):
    text = " ".join("%s(%s)" % (name, s.join(args)) if name else "".join(args)
                    for name, args, s in items)
    t = parse_transform(text)
    assert t is None or all(math.isfinite(v) for v in t)


@FAST
@given(st.lists(st.tuples(st.sampled_from("MmLlHhVvCcSsQqTtAaZzX"), st.lists(number, max_size=8),
                          sep), max_size=12))
def test_fuzz_path_with_extreme_numbers(items):
    d = " ".join(c + s + s.join(args) for c, args, s in items)
    p, err = parse_path(d)
    assert err is None or isinstance(err, str) and "\n" not in err
    assert np.isfinite(p.points).all()


ELEMENTS = ["rect", "circle", "ellipse", "line", "polyline", "polygon", "path", "g", "use",
            "svg", "symbol", "image", "defs", "switch", "linearGradient", "stop", "style", "x:y"]
ATTRS = ["x", "y", "width", "height", "r", "rx", "cx", "d", "points", "transform", "fill",
         "stroke", "stroke-width", "opacity", "style", "href", "id", "viewBox", "display",
         "preserveAspectRatio", "font-size", "class"]
value = st.one_of(number, st.text(max_size=12),
                  st.sampled_from(["#a", "url(#a)", "none", "inherit", "10%", "1em", "5mm",
                                   "0 0 10 10", "M0 0L9 9Z", "xMidYMid slice", "a"]))


@st.composite
def element(draw, depth=0):
    tag = draw(st.sampled_from(ELEMENTS))
    attrs = draw(st.dictionaries(st.sampled_from(ATTRS), value, max_size=4))
    text = "".join(' %s="%s"' % (k, v.replace("&", "&amp;").replace('"', "&quot;")
                                 .replace("<", "&lt;")) for k, v in attrs.items())
    kids = draw(st.lists(element(depth + 1), max_size=3)) if depth < 3 else []
    return "<%s%s>%s</%s>" % (tag, text, "".join(kids), tag)


@settings(max_examples=200, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(st.lists(element(), max_size=4), st.sampled_from(['width="40" height="40"', "",
                                                         'viewBox="0 0 -1 1"', 'width="1e30"']))
def test_fuzz_svg_documents(body, attrs):
    text = doc("".join(body), attrs).decode()
    clean = "".join(ch for ch in text if ch.isprintable() or ch in "\n\t")
    try:
        scene = load_scene(clean.encode())
    except SvgError as e:
        assert "\n" not in str(e)
        return
    assert scene.width > 0 and scene.height > 0 or not math.isfinite(scene.width * scene.height)
    assert all(isinstance(w, str) and "\n" not in w for w in scene.warnings)


@settings(max_examples=150, deadline=None)
@given(st.binary(max_size=200) | st.text(max_size=200).map(str.encode))
def test_fuzz_raw_bytes(data):
    try:
        load_scene(data)
    except SvgError as e:
        assert "\n" not in str(e)
