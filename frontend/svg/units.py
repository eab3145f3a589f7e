"""SVG numbers, lengths and opacities.

Input: attribute strings and a `Viewport` (the nearest viewport's size in user units and the
element's font size). Output: plain floats in user units, or None for an invalid value (the
caller then applies SVG's error rule: ignore the attribute). NaN and infinities are invalid.

Units: none/px, mm, cm, in, pt, pc, Q (absolute, at CSS's 96 px per inch), em (the font size),
ex (half the font size, as resvg and most browsers approximate it) and % (of the viewport
width, height, or sqrt((w^2 + h^2) / 2) for lengths that are neither). The viewport units
vw/vh/vmin/vmax are rejected as invalid: resvg's reference images for
shapes/rect/vw-and-vh-values and vmin-and-vmax-values render nothing, and resvg is the judge.
"""
from __future__ import annotations

import math
import re
from dataclasses import dataclass
from functools import lru_cache

NUMBER = r"[+-]?(?:\d+\.?\d*|\.\d+)(?:[eE][+-]?\d+)?"
_LENGTH = re.compile(r"\s*(%s)\s*(px|mm|cm|in|pt|pc|q|em|ex|%%)?\s*" % NUMBER, re.I)
_NUMBER = re.compile(r"\s*(%s)\s*" % NUMBER)
_PERCENT_OR_NUMBER = re.compile(r"\s*(%s)\s*(%%)?\s*" % NUMBER)

# CSS absolute units in px: 96 px per inch, 2.54 cm per inch, 72 pt and 6 pc per inch,
# 40 Q (quarter-millimetres) per cm.
ABSOLUTE = {"": 1.0, "px": 1.0, "in": 96.0, "cm": 96.0 / 2.54, "mm": 96.0 / 25.4,
            "q": 96.0 / 101.6, "pt": 96.0 / 72.0, "pc": 96.0 / 6.0}

# The initial font size in px: usvg's (Options::font_size), not CSS's 16; resvg is the judge
# (text/font-size/em-on-the-root-element renders 3em as 36 px).
DEFAULT_FONT_SIZE = 12.0
# usvg's named font sizes: steps of 1.2 from the parent's size ("medium" keeps it)
_NAMED_FONT_SIZES = {"xx-small": -3, "x-small": -2, "small": -1, "medium": 0, "large": 1,
                     "x-large": 2, "xx-large": 3, "smaller": -1, "larger": 1}

Length = tuple  # (value: float, unit: str), unit lower-case, "" for a bare number


@dataclass(frozen=True)
class Viewport:
    width: float
    height: float
    font_size: float = DEFAULT_FONT_SIZE

    @property
    def diagonal(self) -> float:
        """The reference length for percentages that are neither horizontal nor vertical."""
        return math.sqrt((self.width ** 2 + self.height ** 2) / 2.0)


@lru_cache(maxsize=4096)   # attribute values repeat across elements
def parse_number(text: str | None) -> float | None:
    if text is None:
        return None
    m = _NUMBER.fullmatch(text)
    if not m:
        return None
    v = float(m.group(1))
    return v if math.isfinite(v) else None


@lru_cache(maxsize=4096)
def parse_length(text: str | None) -> Length | None:
    """`text` as (value, unit), or None when it is not a length."""
    if text is None:
        return None
    m = _LENGTH.fullmatch(text)
    if not m:
        return None
    v = float(m.group(1))
    if not math.isfinite(v):
        return None
    return (v, (m.group(2) or "").lower())


def to_user(length: Length, vp: Viewport, axis: str = "xy") -> float:
    """A parsed length in user units; `axis` is "x", "y" or "xy" (the diagonal), for %."""
    v, unit = length
    if unit in ABSOLUTE:
        return v * ABSOLUTE[unit]
    if unit == "em":
        return v * vp.font_size
    if unit == "ex":
        return v * vp.font_size / 2.0
    ref = vp.width if axis == "x" else vp.height if axis == "y" else vp.diagonal
    return v * ref / 100.0


def length_attr(text: str | None, vp: Viewport, axis: str, default: float | None = 0.0
                ) -> float | None:
    """An attribute's value in user units; `default` when it is missing or invalid."""
    ln = parse_length(text)
    return default if ln is None else to_user(ln, vp, axis)


@lru_cache(maxsize=4096)
def parse_opacity(text: str | None) -> float | None:
    """A number or a percentage, clamped to 0..1; None when invalid."""
    if text is None:
        return None
    m = _PERCENT_OR_NUMBER.fullmatch(text)
    if not m:
        return None
    v = float(m.group(1))
    if not math.isfinite(v):
        return None
    if m.group(2):
        v /= 100.0
    return min(max(v, 0.0), 1.0)


def parse_font_size(text: str | None, parent: float) -> float | None:
    """`font-size` in px: a length, where em and % are relative to the parent's font size,
    or a named size."""
    if text is not None and text.strip() in _NAMED_FONT_SIZES:
        return parent * 1.2 ** _NAMED_FONT_SIZES[text.strip()]
    ln = parse_length(text)
    if ln is None:
        return None
    v, unit = ln
    if unit == "%":
        return v * parent / 100.0
    return to_user(ln, Viewport(0.0, 0.0, parent)) if v >= 0 else None


def parse_number_list(text: str | None) -> list[float] | None:
    """A viewBox-style list of numbers separated by whitespace and/or commas."""
    if text is None:
        return None
    parts = [p for p in re.split(r"[\s,]+", text.strip()) if p]
    out = []
    for p in parts:
        v = parse_number(p)
        if v is None:
            return None
        out.append(v)
    return out
