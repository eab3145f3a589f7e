"""Computed style: property values parsed, `inherit` and inheritance applied.

Input: an element (from `parse`), the parent's computed style and the document's `StyleSheet`.
Output: `compute_style(el, parent, sheet)` -> a new computed-style dict with every property
in `INITIAL` parsed (see the value kinds below). Invalid values are ignored, so the property
keeps its inherited or initial value (SVG's and CSS's error rule); `inherit` takes the parent's.

The cascade itself (presentation attribute < sheet < `style`, then the !important ones)
is `frontend.svg.css`. `transform` and the `marker` shorthand count only from CSS.

Value kinds: paint = None (none) | Color | CURRENT | UrlPaint | one of CONTEXT; stroke-width = (value, unit);
caps, joins and rules are `frontend.scene` enums; opacities are floats in 0..1; color a Color;
antialias / smooth_images / hidden booleans; display the keyword; font-size px; transform an
Affine or None (from CSS only; the attribute is read by the resolver); stroke-dasharray None
(solid) or a tuple of lengths, stroke-dashoffset a length; marker-* an id or None;
paint-order a permutation of PAINT_ORDER.
"""
from __future__ import annotations

import re
from itertools import repeat
from typing import NamedTuple

import numpy as np

from frontend.scene import Color, FillRule, LineCap, LineJoin

from frontend.text.properties import TEXT_PROPERTIES

from .color import parse_color
from .css import StyleSheet
from .transform import parse_transform
from .units import DEFAULT_FONT_SIZE, parse_font_size, parse_length, parse_number, \
    parse_opacity

CURRENT = "currentColor"
CONTEXT = ("context-fill", "context-stroke")   # SVG 2: frontend.svg.context_paint
PAINT_ORDER = ("fill", "stroke", "markers")


class UrlPaint(NamedTuple):
    ref: str                 # the referenced id
    fallback: object         # a paint (None = `none`) or MISSING when no fallback was given


class _Missing:
    """The sentinel for an invalid value, and for a url() paint with no fallback."""

    def __repr__(self) -> str:
        return "MISSING"


MISSING = _Missing()

INITIAL = {
    "fill": Color(0.0, 0.0, 0.0), "stroke": None, "stroke-width": (1.0, ""),
    "stroke-linecap": LineCap.BUTT, "stroke-linejoin": LineJoin.MITER,
    "stroke-miterlimit": 4.0, "fill-rule": FillRule.NONZERO, "fill-opacity": 1.0,
    "stroke-opacity": 1.0, "opacity": 1.0, "color": Color(0.0, 0.0, 0.0),
    "display": "inline", "visibility": "visible", "shape-rendering": True,
    "image-rendering": True, "font-size": DEFAULT_FONT_SIZE, "transform": None,
    "stroke-dasharray": None, "stroke-dashoffset": (0.0, ""), "marker-start": None,
    "marker-mid": None, "marker-end": None, "paint-order": PAINT_ORDER,
    "clip-rule": FillRule.NONZERO, "clip-path": None, "mask": None, "mix-blend-mode": "normal",
    "isolation": "auto", "mask-type": "luminance",
}
_NOT_INHERITED_INITIAL = {name: INITIAL[name] for name in (
    "opacity", "display", "transform", "clip-path", "mask", "mix-blend-mode", "isolation",
    "mask-type")}
_FIRST = frozenset({"font-size", "color"})

_CAPS = {"butt": LineCap.BUTT, "round": LineCap.ROUND, "square": LineCap.SQUARE}
# SVG 2's `arcs` join falls back to miter where it is not supported (resvg does the same).
_JOINS = {"miter": LineJoin.MITER, "round": LineJoin.ROUND, "bevel": LineJoin.BEVEL,
          "miter-clip": LineJoin.MITER_CLIP, "arcs": LineJoin.MITER}
_RULES = {"nonzero": FillRule.NONZERO, "evenodd": FillRule.EVENODD}
_ALIASED_SHAPES = {"crispedges", "optimizespeed"}
PIXELATED = {"optimizespeed", "pixelated", "crisp-edges"}
_URL = re.compile(r"url\(\s*['\"]?#([^)'\"]*)['\"]?\s*\)\s*(.*)\Z", re.S)


def parse_paint(text: str):
    """A paint value, or MISSING when invalid."""
    t = text.strip()
    if t == "none":
        return None
    if t == CURRENT:
        return CURRENT
    if t in CONTEXT:
        return t
    m = _URL.match(t) if t.startswith("url(") else None   # most paints are colours: no regex
    if m:
        rest = m.group(2).strip()
        fallback = MISSING if not rest else parse_paint(rest)
        if isinstance(fallback, UrlPaint) or fallback in CONTEXT or \
                (rest and fallback is MISSING):
            return MISSING   # an invalid fallback makes the whole value invalid, as in resvg
        return UrlPaint(m.group(1).strip(), fallback)
    c = parse_color(t)
    return MISSING if c is None else c


def _keyword(table):
    return lambda t, parent: table.get(t.strip(), MISSING)


def _opacity(t, parent):
    v = parse_opacity(t)
    return MISSING if v is None else v


def _stroke_width(t, parent):
    ln = parse_length(t)
    return MISSING if ln is None or ln[0] < 0 else ln


def _miter(t, parent):
    v = parse_number(t)
    return MISSING if v is None or v < 1.0 else v   # a limit below 1 is invalid (SVG 1.1)


def _color(t, parent):
    if t.strip() == CURRENT:
        return parent["color"]
    c = parse_color(t)
    return MISSING if c is None else c


def _font_size(t, parent):
    v = parse_font_size(t, parent["font-size"])
    return MISSING if v is None else v


def _transform(t, parent):
    a = parse_transform(t)
    return MISSING if a is None else a


def _dasharray(t, parent):
    """None (solid) or a tuple of lengths; negative or unparsable lists are invalid."""
    t = t.strip()
    if t == "none":
        return None
    out = []
    for part in re.split(r"\s*,\s*|\s+", t):
        ln = parse_length(part)
        if ln is None or ln[0] < 0:
            return MISSING
        out.append(ln)
    return tuple(out) if out else MISSING


def _length(t, parent):
    ln = parse_length(t)
    return MISSING if ln is None else ln


def _marker(t, parent):
    t = t.strip()
    if t == "none":
        return None
    m = _URL.match(t)
    return m.group(1).strip() if m and not m.group(2).strip() else MISSING


def _paint_order(t, parent):
    """SVG 2's paint-order: the keywords given, then the missing ones in the normal order;
    an unknown or repeated keyword makes it `normal` (resvg's parser does the same)."""
    words = t.split()
    if words == ["normal"] or len(set(words)) != len(words) or \
            any(w not in PAINT_ORDER for w in words):
        return PAINT_ORDER
    return tuple(words) + tuple(w for w in PAINT_ORDER if w not in words)


def _ident(t, parent):
    return t.strip()


_PARSERS = {
    "fill": lambda t, p: parse_paint(t), "stroke": lambda t, p: parse_paint(t),
    "stroke-width": _stroke_width, "stroke-linecap": _keyword(_CAPS),
    "stroke-linejoin": _keyword(_JOINS), "stroke-miterlimit": _miter,
    "fill-rule": _keyword(_RULES), "fill-opacity": _opacity, "stroke-opacity": _opacity,
    "opacity": _opacity, "color": _color, "display": _ident,
    "visibility": lambda t, p: t.strip() if t.strip() in ("visible", "hidden", "collapse")
    else MISSING,
    "shape-rendering": lambda t, p: t.strip().lower() not in _ALIASED_SHAPES,
    "image-rendering": lambda t, p: t.strip().lower() not in PIXELATED,
    "font-size": _font_size, "transform": _transform,
    "stroke-dasharray": _dasharray, "stroke-dashoffset": _length, "marker-start": _marker,
    "marker-mid": _marker, "marker-end": _marker, "paint-order": _paint_order,
    "clip-rule": _keyword(_RULES), "clip-path": _ident, "mask": _ident,
    "mix-blend-mode": _ident, "isolation": _ident, "mask-type": _ident,
}
# text properties stay raw strings here; frontend.text reads them with resvg's rules
_PARSERS.update((name, _ident) for name in TEXT_PROPERTIES)
INITIAL.update((name, None) for name in TEXT_PROPERTIES)
# `transform` the attribute is geometry; font-kerning, mix-blend-mode and isolation are CSS
# only (usvg ignores the attributes)
PRESENTATION = frozenset(_PARSERS) - {"transform", "font-kerning", "mix-blend-mode",
                                      "isolation"}
_CASCADED = frozenset(_PARSERS) | {"marker"}


def declared(el, sheet: StyleSheet) -> dict[str, str]:
    """The raw declarations that apply to `el`, cascade applied (frontend.svg.css)."""
    out = sheet.cascade(el, PRESENTATION, _CASCADED)
    marker = out.pop("marker", None)
    if marker is not None:
        # `marker` is a shorthand of CSS only (the attribute is ignored, as in resvg)
        for name in ("marker-start", "marker-mid", "marker-end"):
            out.setdefault(name, marker)
    return out


# (property, raw text) -> parsed value (MISSING included), for the properties whose value does
# not depend on the parent's style: a document repeats a few fill, opacity and stroke strings
# thousands of times. The values are immutable (tuples, enums, frozen dataclasses, Affine), so
# elements share them. 1 << 16 entries (a few MB) bound a long directory run; past it the
# cache starts again.
_VALUES: dict = {}
_VALUES_MAX = 1 << 16
_UNCACHED = _FIRST   # font-size and color read the parent's style


def _parse_value(name: str, text: str, out: dict, parent: dict):
    """`text` parsed as property `name`'s value (MISSING when invalid), not found in _VALUES
    (whose own object stands for "not cached" there: it is never a value); not for
    `inherit`."""
    if name in _UNCACHED:
        return _PARSERS[name](text, parent)
    if len(_VALUES) >= _VALUES_MAX:
        _VALUES.clear()
    value = _VALUES[(name, text)] = _PARSERS[name](text, out)
    return value


_HEX6 = re.compile(r"#[0-9a-fA-F]{6}")


def prime_paints(fills: set[str], strokes: set[str]) -> None:
    """Put the value of each `#rrggbb` text of `fills` and `strokes` (a document's fill
    and stroke attributes) into the value cache, computed at once: b_tris10k has 10,000
    distinct fills, each of which cost parse_paint's layers (about 4 us) when its element
    met it. The colour is parse_color's for the text (the same arithmetic), one object for
    both properties, as parse_color's cache gives."""
    new = [t for t in fills | strokes if _HEX6.fullmatch(t) and
           (("fill", t) not in _VALUES or ("stroke", t) not in _VALUES)]
    if not new:
        return
    if len(_VALUES) + 2 * len(new) >= _VALUES_MAX:
        _VALUES.clear()
    v = np.array(list(map(int, [t[1:] for t in new], repeat(16))), np.int64)
    reds, greens, blues = ((v >> 16) / 255.0).tolist(), (((v >> 8) & 255) / 255.0).tolist(), \
        ((v & 255) / 255.0).tolist()
    for t, colour in zip(new, map(Color, reds, greens, blues, repeat(1.0))):
        if t in fills:
            _VALUES[("fill", t)] = colour
        if t in strokes:
            _VALUES[("stroke", t)] = colour


def compute_style(el, parent: dict, sheet: StyleSheet) -> dict:
    """The computed style of `el` given its parent's."""
    out = parent | _NOT_INHERITED_INITIAL
    attrib = el.attrib
    if "style" in attrib or sheet.matches(el):
        decls = declared(el, sheet)
    else:   # the presentation attributes are all the cascade has (most elements)
        decls = {k: v for k, v in attrib.items() if k in PRESENTATION}
    # font-size and color first: em lengths and currentColor depend on them.
    names = decls if _FIRST.isdisjoint(decls) else \
        sorted(decls, key=lambda n: n not in _FIRST)
    for name in names:
        text = decls[name]
        value = _VALUES.get((name, text), _VALUES)   # a hit: parsed before, never `inherit`
        if value is _VALUES:
            if text.strip() == "inherit":
                out[name] = parent[name]
                continue
            value = _parse_value(name, text, out, parent)
        if value is not MISSING:
            out[name] = value
    return out
