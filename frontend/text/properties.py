"""The CSS properties of text, as the style cascade carries them.

Input: nothing. Output: `TEXT_PROPERTIES`, the names `frontend.svg.style` keeps as raw
strings (stripped) in every computed style, and `NOT_INHERITED`, the ones resvg reads only
from an element itself or its direct parent (usvg's `find_attribute` for non-inheritable
presentation attributes). `frontend.text.chunks` interprets the strings.
`expand_font_shorthand(value)` splits CSS's `font` into those longhands.
"""
from __future__ import annotations

import re

TEXT_PROPERTIES = (
    "font-family", "font-weight", "font-style", "font-stretch", "font-variant",
    "font-kerning", "kerning", "font-variation-settings", "font-optical-sizing",
    "text-anchor", "letter-spacing", "word-spacing", "baseline-shift", "dominant-baseline",
    "alignment-baseline", "text-decoration", "writing-mode", "direction", "unicode-bidi",
    "text-rendering",
)
NOT_INHERITED = frozenset({"baseline-shift", "dominant-baseline", "alignment-baseline",
                           "text-decoration"})

_STYLES = {"italic", "oblique"}
_WEIGHT_WORDS = {"bold", "bolder", "lighter"} | {str(w) for w in range(100, 1000, 100)}
_STRETCHES = {"ultra-condensed", "extra-condensed", "condensed", "semi-condensed",
              "semi-expanded", "expanded", "extra-expanded", "ultra-expanded"}
_SIZE_WORDS = {"xx-small", "x-small", "small", "medium", "large", "x-large", "xx-large",
               "smaller", "larger"}
_SIZE = re.compile(r"[+-]?(?:\d+\.?\d*|\.\d+)(?:[eE][+-]?\d+)?(?:[a-zA-Z]+|%)?\Z")


def expand_font_shorthand(value: str) -> dict | None:
    """CSS's `font` shorthand as its longhands (the unset ones reset to their initial
    values, as usvg does), or None when it is not valid:
    [style || variant || weight || stretch]? size[/line-height]? family-list."""
    tokens = value.strip().split(None)
    out = {"font-style": "normal", "font-variant": "normal", "font-weight": "normal",
           "font-stretch": "normal", "font-kerning": "auto"}
    for i, tok in enumerate(tokens):
        size = tok.split("/", 1)[0]
        if size in _SIZE_WORDS or (_SIZE.match(size) and size[:1] not in "+-"):
            family = " ".join(tokens[i + 1:])
            if tok.endswith("/") and i + 1 < len(tokens):   # "12px / 1.5 serif"
                family = " ".join(tokens[i + 2:])
            elif "/" not in tok and i + 1 < len(tokens) and tokens[i + 1].startswith("/"):
                rest = tokens[i + 1][1:]
                family = " ".join(tokens[i + (2 if rest else 3):])
            if not family:
                return None
            out["font-size"] = size
            out["font-family"] = family
            return out
        if tok == "normal":
            continue
        if tok in _STYLES:
            out["font-style"] = tok
        elif tok == "small-caps":
            out["font-variant"] = tok
        elif tok in _WEIGHT_WORDS:
            out["font-weight"] = tok
        elif tok in _STRETCHES:
            out["font-stretch"] = tok
        else:
            return None
    return None
