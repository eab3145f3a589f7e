"""Presentation attributes, `style=""`, a simple <style> sheet, and inheritance.

Input: an element (from `parse`), the parent's computed style and the document's `StyleSheet`.
Output: `compute_style(el, parent, sheet)` -> a new computed-style dict with every property
in `INITIAL` parsed (see the value kinds below). Invalid values are ignored, so the property
keeps its inherited or initial value (SVG's and CSS's error rule); `inherit` takes the parent's.

Cascade, lowest first: presentation attribute, sheet rules by specificity then order,
the `style` attribute. `!important` is accepted and treated as a normal declaration.
Sheet selectors: `*`, type, `.class`, `#id` and compounds of them, in comma lists; rules with
combinators, pseudo-classes or attribute selectors are skipped. @-rules are skipped.

Value kinds: paint = None (none) | Color | CURRENT | UrlPaint; stroke-width = (value, unit);
caps, joins and rules are `frontend.scene` enums; opacities are floats in 0..1; color a Color;
antialias / smooth_images / hidden booleans; display the keyword; font-size px; transform an
Affine or None (from `style` only; the attribute is read by the resolver).
"""
from __future__ import annotations

import re
from typing import NamedTuple

from frontend.scene import Color, FillRule, LineCap, LineJoin

from frontend.text.properties import TEXT_PROPERTIES, expand_font_shorthand

from .color import parse_color
from .transform import parse_transform
from .units import DEFAULT_FONT_SIZE, parse_font_size, parse_length, parse_number, \
    parse_opacity

CURRENT = "currentColor"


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
}
_NOT_INHERITED_INITIAL = {name: INITIAL[name] for name in ("opacity", "display", "transform")}
_FIRST = frozenset({"font-size", "color"})

_CAPS = {"butt": LineCap.BUTT, "round": LineCap.ROUND, "square": LineCap.SQUARE}
# SVG 2's `arcs` join falls back to miter where it is not supported (resvg does the same).
_JOINS = {"miter": LineJoin.MITER, "round": LineJoin.ROUND, "bevel": LineJoin.BEVEL,
          "miter-clip": LineJoin.MITER_CLIP, "arcs": LineJoin.MITER}
_RULES = {"nonzero": FillRule.NONZERO, "evenodd": FillRule.EVENODD}
_ALIASED_SHAPES = {"crispedges", "optimizespeed"}
PIXELATED = {"optimizespeed", "pixelated", "crisp-edges"}
_URL = re.compile(r"url\(\s*['\"]?#([^)'\"]*)['\"]?\s*\)\s*(.*)\Z", re.S)
_COMMENT = re.compile(r"/\*.*?\*/", re.S)


def parse_paint(text: str):
    """A paint value, or MISSING when invalid."""
    t = text.strip()
    if t == "none":
        return None
    if t == CURRENT:
        return CURRENT
    m = _URL.match(t)
    if m:
        rest = m.group(2).strip()
        fallback = MISSING if not rest else parse_paint(rest)
        if isinstance(fallback, UrlPaint) or (rest and fallback is MISSING):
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
}
# text properties stay raw strings here; frontend.text reads them with resvg's rules
_PARSERS.update((name, _ident) for name in TEXT_PROPERTIES)
INITIAL.update((name, None) for name in TEXT_PROPERTIES)
# `transform` the attribute is geometry; font-kerning is CSS only (usvg ignores the attribute)
PRESENTATION = frozenset(_PARSERS) - {"transform", "font-kerning"}


def parse_declarations(text: str) -> dict[str, str]:
    """`a: b; c: d` into a dict (later wins), comments and `!important` removed."""
    out = {}
    for decl in _COMMENT.sub("", text).split(";"):
        name, sep, value = decl.partition(":")
        if not sep:
            continue
        value = re.sub(r"!\s*important\s*\Z", "", value.strip(), flags=re.I).strip()
        if value:
            name = name.strip().lower()
            if name == "font":   # the shorthand, as its longhands
                out.update(expand_font_shorthand(value) or {})
            else:
                out[name] = value
    return out


class _Selector(NamedTuple):
    tag: str | None
    id: str | None
    classes: tuple
    specificity: tuple


_SIMPLE = re.compile(r"(\*|[A-Za-z][\w-]*)?((?:[#.][\w-]+)*)\Z")


def _selector(text: str) -> _Selector | None:
    m = _SIMPLE.match(text.strip())
    if not m or not text.strip():
        return None
    tag = None if m.group(1) in (None, "*") else m.group(1)
    parts = re.findall(r"([#.])([\w-]+)", m.group(2))
    ids = [v for k, v in parts if k == "#"]
    classes = tuple(v for k, v in parts if k == ".")
    if len(ids) > 1:
        return None
    return _Selector(tag, ids[0] if ids else None, classes,
                     (len(ids), len(classes), 1 if tag else 0))


class StyleSheet:
    """The rules of every <style> element, in document order."""

    def __init__(self, texts: list[str]):
        self.rules = []
        order = 0
        for text in texts:
            body = _COMMENT.sub("", text)
            body = re.sub(r"@[^{;]*(?:;|\{[^{}]*(?:\{[^{}]*\}[^{}]*)*\})", "", body)
            for sel_text, decl_text in re.findall(r"([^{}]+)\{([^{}]*)\}", body):
                decls = parse_declarations(decl_text)
                for one in sel_text.split(","):
                    sel = _selector(one)
                    if sel is not None and decls:
                        self.rules.append((sel.specificity, order, sel, decls))
                        order += 1
        self.rules.sort(key=lambda r: (r[0], r[1]))

    def matching(self, el) -> list[dict[str, str]]:
        if not self.rules:
            return []
        classes = set((el.get("class") or "").split())
        eid = el.get("id")
        return [decls for _, _, s, decls in self.rules
                if (s.tag is None or s.tag == el.tag) and (s.id is None or s.id == eid)
                and all(c in classes for c in s.classes)]


def declared(el, sheet: StyleSheet) -> dict[str, str]:
    """The raw declarations that apply to `el`, cascade applied."""
    out = {k: v for k, v in el.attrib.items() if k in PRESENTATION}
    for decls in sheet.matching(el):
        out.update((k, v) for k, v in decls.items() if k in _PARSERS)
    style = el.get("style")
    if style:
        out.update((k, v) for k, v in parse_declarations(style).items() if k in _PARSERS)
    return out


def compute_style(el, parent: dict, sheet: StyleSheet) -> dict:
    """The computed style of `el` given its parent's."""
    out = parent | _NOT_INHERITED_INITIAL
    decls = declared(el, sheet)
    # font-size and color first: em lengths and currentColor depend on them.
    names = sorted(decls, key=lambda n: n not in _FIRST) if _FIRST & decls.keys() else decls
    for name in names:
        text = decls[name]
        if text.strip() == "inherit":
            out[name] = parent[name]
            continue
        value = _PARSERS[name](text, out if name not in _FIRST else parent)
        if value is not MISSING:
            out[name] = value
    return out
