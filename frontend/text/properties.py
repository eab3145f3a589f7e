"""The CSS properties of text, as the style cascade carries them.

Input: nothing. Output: `TEXT_PROPERTIES`, the names `frontend.svg.style` keeps as raw
strings (stripped) in every computed style, and `NOT_INHERITED`, the ones resvg reads only
from an element itself or its direct parent (usvg's `find_attribute` for non-inheritable
presentation attributes). `frontend.text.chunks` interprets the strings.
"""
from __future__ import annotations

TEXT_PROPERTIES = (
    "font-family", "font-weight", "font-style", "font-stretch", "font-variant",
    "font-kerning", "kerning", "font-variation-settings", "font-optical-sizing",
    "text-anchor", "letter-spacing", "word-spacing", "baseline-shift", "dominant-baseline",
    "alignment-baseline", "text-decoration", "writing-mode", "direction", "unicode-bidi",
    "text-rendering",
)
NOT_INHERITED = frozenset({"baseline-shift", "dominant-baseline", "alignment-baseline",
                           "text-decoration"})
