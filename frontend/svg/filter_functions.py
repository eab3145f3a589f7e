"""CSS filter functions (`blur()`, `drop-shadow()`, `brightness()`, ...) as Filters.

Input: the `filter` property text; for one function its argument text, the filtered
content's bounding box (x, y, w, h), the viewport and the element's computed style (for
`currentColor`). Output: `split_functions(text)` -> [(name, args)] (url() gives the id as
args) or None when the list does not parse; `function_filter(...)` -> a one-primitive
`Filter`, or None when the arguments are invalid (usvg then ignores the whole list).

As usvg (crates/usvg/src/parser/filter.rs) and svgtypes (filter_functions.rs) do it: a
function's region is the bounding box grown by 50 % on each side for blur() and
drop-shadow() and by 10 % for the others, its primitive works in sRGB; amounts are
numbers or percentages, not negative, 1 when missing, and grayscale / sepia / invert /
opacity clamp at 1; hue-rotate takes an angle with a unit (a bare 0 aside); blur() and
drop-shadow() take lengths that are not percentages, drop-shadow()'s colour first or last
(currentColor and a missing colour are the element's `color`).
"""
from __future__ import annotations

import math
import re

from frontend.filters.model import SOURCE_GRAPHIC, Filter, Primitive

from .color import parse_color
from .units import NUMBER, Viewport, parse_length, to_user

_FUNC = re.compile(r"\s*([a-z-]+)\s*\(([^()]*(?:\([^()]*\)[^()]*)*)\)\s*", re.I)
_NAMES = {"url", "blur", "drop-shadow", "brightness", "contrast", "grayscale", "hue-rotate",
          "invert", "opacity", "saturate", "sepia"}
_ANGLE = re.compile(r"\s*(%s)(deg|grad|rad|turn)?\s*\Z" % NUMBER)
_TO_DEG = {"deg": 1.0, "grad": 0.9, "rad": 180.0 / math.pi, "turn": 360.0}
_AMOUNT = re.compile(r"\s*(%s)(%%)?\s*\Z" % NUMBER)
_TOKEN = re.compile(r"\s*([a-z]+\([^()]*\)|#[0-9a-f]+|[^\s(),]+)", re.I)


def split_functions(text: str):
    pos, out = 0, []
    while pos < len(text):
        m = _FUNC.match(text, pos)
        if not m or m.group(1).lower() not in _NAMES:
            return None if text[pos:].strip() else out
        name, args = m.group(1).lower(), m.group(2).strip()
        if name == "url":
            args = args.strip("'\"").strip()
            if not args.startswith("#") or len(args) < 2:
                return None
            args = args[1:]
        out.append((name, args))
        pos = m.end()
    return out


def _amount(args: str):
    if not args:
        return 1.0
    m = _AMOUNT.fullmatch(args)
    if not m:
        return None
    v = float(m.group(1)) / (100.0 if m.group(2) else 1.0)
    return None if v < 0 or not math.isfinite(v) else v


def _length(text: str, vp: Viewport, positive: bool):
    ln = parse_length(text)
    if ln is None or ln[1] == "%" or (positive and ln[0] < 0):
        return None
    return to_user(ln, vp)


def _matrix(kind: str, a: float) -> tuple:
    """The feColorMatrix values usvg writes for grayscale() and sepia()."""
    b = 1.0 - min(a, 1.0)
    if kind == "grayscale":
        rows = ((0.2126 + 0.7874 * b, 0.7152 - 0.7152 * b, 0.0722 - 0.0722 * b),
                (0.2126 - 0.2126 * b, 0.7152 + 0.2848 * b, 0.0722 - 0.0722 * b),
                (0.2126 - 0.2126 * b, 0.7152 - 0.7152 * b, 0.0722 + 0.9278 * b))
    else:
        rows = ((0.393 + 0.607 * b, 0.769 - 0.769 * b, 0.189 - 0.189 * b),
                (0.349 - 0.349 * b, 0.686 + 0.314 * b, 0.168 - 0.168 * b),
                (0.272 - 0.272 * b, 0.534 - 0.534 * b, 0.131 + 0.869 * b))
    return tuple(v for r in rows for v in (*r, 0.0, 0.0)) + (0.0, 0.0, 0.0, 1.0, 0.0)


def _kind(name: str, args: str, vp: Viewport, style):
    """(kind, params) for one function, or None when its arguments are invalid."""
    ident = ("identity", ())
    if name == "blur":
        s = _length(args, vp, True) if args else 0.0
        return None if s is None else ("blur", {"sx": s, "sy": s})
    if name == "drop-shadow":
        return _drop_shadow(args, vp, style)
    if name == "hue-rotate":
        m = _ANGLE.fullmatch(args) if args else None
        if args and (m is None or (m.group(2) is None and float(m.group(1)) != 0.0)):
            return None
        deg = float(m.group(1)) * _TO_DEG[m.group(2) or "deg"] if m else 0.0
        return "color_matrix", {"type": "hueRotate", "value": deg}
    a = _amount(args)
    if a is None:
        return None
    if name in ("grayscale", "sepia"):
        return "color_matrix", {"type": "matrix", "values": _matrix(name, a)}
    if name == "saturate":
        return "color_matrix", {"type": "saturate", "value": a}
    if name == "invert":
        a = min(a, 1.0)
        t = ("table", (a, 1.0 - a))
        return "component_transfer", {"funcs": (t, t, t, ident)}
    if name == "opacity":
        return "component_transfer", {"funcs": (ident, ident, ident,
                                                ("table", (0.0, min(a, 1.0))))}
    if name == "brightness":
        f = ("linear", (a, 0.0))
    else:   # contrast
        f = ("linear", (a, -0.5 * a + 0.5))
    return "component_transfer", {"funcs": (f, f, f, ident)}


def _drop_shadow(args: str, vp: Viewport, style):
    if "," in re.sub(r"\([^()]*\)", "", args):   # svgtypes separates by spaces only
        return None
    tokens = _TOKEN.findall(args)
    if not tokens:
        return None
    color = None

    def take_color(i):
        if i < len(tokens):
            if tokens[i] == "currentColor":
                return "current", i + 1
            c = parse_color(tokens[i])
            if c is not None:
                return c, i + 1
        return None, i
    color, i = take_color(0)
    lengths = []
    while i < len(tokens) and len(lengths) < 3:
        ln = _length(tokens[i], vp, len(lengths) == 2)
        if ln is None:
            break
        lengths.append(ln)
        i += 1
    if len(lengths) < 2:
        return None
    if color is None:
        color, i = take_color(i)
    if i != len(tokens):
        return None
    if color is None or color == "current":
        color = style["color"]
    std = lengths[2] if len(lengths) == 3 else 0.0
    return "drop_shadow", {"dx": lengths[0], "dy": lengths[1], "sx": std, "sy": std,
                           "color": (color.r, color.g, color.b, color.a)}


def function_filter(name: str, args: str, bbox, vp: Viewport, style):
    got = _kind(name, args, vp, style)
    if got is None:
        return None
    kind, params = got
    grow = 0.5 if kind in ("blur", "drop_shadow") else 0.1
    x, y, w, h = bbox
    rect = (x - grow * w, y - grow * h, w * (1 + 2 * grow), h * (1 + 2 * grow))
    return Filter(rect, (Primitive(kind, rect, (SOURCE_GRAPHIC,), "result", False, params),))
