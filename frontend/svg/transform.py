"""The `transform` attribute, `viewBox` and `preserveAspectRatio`.

Input: attribute strings and rectangles. Output:
- `parse_transform(text)` -> `Affine`, or None when the list is invalid (resvg and browsers
  then ignore the whole attribute, i.e. identity). An empty string is the identity.
- `parse_view_box(text)` -> (x, y, w, h) with w, h > 0, or None (invalid: ignored).
- `parse_aspect(text)` -> `Aspect(align_x, align_y, slice)`; align None means `none`.
- `view_box_transform(vb, aspect, w, h)` -> the `Affine` that maps the viewBox onto a
  viewport of size w x h at the origin (SVG 2, "the viewBox attribute", steps 1-8).
- `fit_rect(size, viewport, aspect)` -> where content of `size` lands inside `viewport`.
"""
from __future__ import annotations

import math
import re
from functools import lru_cache
from typing import NamedTuple

from tilerast.affine import Affine

from .units import NUMBER, parse_number_list

WSP = r"[ \t\r\n]*"
_ITEM = re.compile(r"%s(matrix|translate|scale|rotate|skewX|skewY)%s\(%s([^()]*?)%s\)%s"
                   % (WSP, WSP, WSP, WSP, WSP))
_SEP = re.compile(r",%s" % WSP)
_ARGS = re.compile(r"(%s)(?:%s,?%s)?" % (NUMBER, WSP, WSP))

# Allowed argument counts per transform function.
ARITY = {"matrix": (6,), "translate": (1, 2), "scale": (1, 2), "rotate": (1, 3),
          "skewX": (1,), "skewY": (1,)}


# The form nearly every file writes, numbers apart by commas and/or whitespace: all of them
# are read in one findall. Anything else (numbers run together as in "1-2", stray commas)
# goes through the general loop below.
PLAIN_BODY = re.compile(r"(?:%s)(?:(?:%s,%s|[ \t\r\n]+)(?:%s))*" % (NUMBER, WSP, WSP, NUMBER))
_NUMBER = re.compile(NUMBER)


def _numbers(body: str) -> list[float] | None:
    """A transform function's arguments, or None when they are not a list of numbers."""
    if PLAIN_BODY.fullmatch(body):
        out = list(map(float, _NUMBER.findall(body)))
        return out if all(map(math.isfinite, out)) else None
    return _numbers_in_turn(body)


def _numbers_in_turn(body: str) -> list[float] | None:
    """`_numbers` for any text, one number at a time (numbers run together, stray commas)."""
    out, pos = [], 0
    while pos < len(body):
        m = _ARGS.match(body, pos)
        if not m:
            return None
        out.append(float(m.group(1)))
        pos = m.end()
    if body.rstrip().endswith(","):
        return None
    return out if all(map(math.isfinite, out)) else None


@lru_cache(maxsize=4096)   # "scale(0.72)", "translate(10,0)": items recur across lists
def _item(name: str, body: str) -> Affine | None:
    """One transform function with its argument text, or None when the arguments are bad."""
    args = _numbers(body)
    if args is None or len(args) not in ARITY[name]:
        return None
    return item_affine(name, args)


def item_affine(name: str, a: list[float]) -> Affine:
    """One transform function's matrix from its arguments (their count already checked)."""
    if name == "matrix":
        return Affine(*a)
    if name == "translate":
        return Affine.translate(a[0], a[1] if len(a) == 2 else 0.0)
    if name == "scale":
        return Affine.scale(a[0], a[1] if len(a) == 2 else None)
    if name == "rotate":
        return Affine.rotate(*a)
    if name == "skewX":
        return Affine.skew_x(a[0])
    return Affine.skew_y(a[0])


def _split_items(text: str) -> list[tuple[str, str]] | None:
    """A transform list's (function, argument text) pairs, or None when it is not a list of
    items apart by whitespace or one comma (parse_transform reads the common plain form with
    _plain_transform first: what comes here is rare)."""
    out, pos, n = [], 0, len(text)
    while True:
        m = _ITEM.match(text, pos)
        if not m:
            return None
        out.append((m.group(1), m.group(2)))
        pos = m.end()
        if pos == n:
            return out
        sep = _SEP.match(text, pos)
        if sep:
            pos = sep.end()
            if pos == n:
                return None   # a trailing comma


@lru_cache(maxsize=4096)   # the same transform string recurs across many elements
def parse_transform(text: str | None) -> Affine | None:
    """A transform list as one `Affine` (leftmost applied last), or None when invalid."""
    if text is None:
        return Affine()
    if not text.strip():
        return Affine()
    got = _plain_transform(text)
    return _general_transform(text) if got is _GENERAL else got


_GENERAL = object()   # _plain_transform's "not the plain form: ask the general reader"
_WS = " \t\r\n"
# one item of plain numbers with what follows it up to the next item: whitespace, at most
# one comma; the whole match is captured so that findall's items can be seen to cover the text
_PLAIN_ITEM = re.compile(r"((matrix|translate|scale|rotate|skewX|skewY)%s\(%s(%s)%s\)%s,?%s)"
                         % (WSP, WSP, PLAIN_BODY.pattern, WSP, WSP, WSP))


def _plain_transform(text: str):
    """The list in the form nearly every file writes (valid items of plain numbers, apart
    by whitespace or one comma) as an `Affine`, with the general reader's arithmetic, in
    half its time (e_xform: 5,461 distinct lists, no cache hit); `_GENERAL` for anything
    else, invalid lists included."""
    start = len(text) - len(text.lstrip(_WS))
    items = _PLAIN_ITEM.findall(text, start)
    # findall skips what does not match: the items are the whole text only when their
    # lengths add up to it
    if sum(len(m[0]) for m in items) != len(text) - start or text.rstrip(_WS)[-1:] == ",":
        return _GENERAL
    a, b, c, d, e, f = 1.0, 0.0, 0.0, 1.0, 0.0, 0.0
    for _, name, body in items:
        args = list(map(float, body.replace(",", " ").split()))
        n = len(args)
        if n not in ARITY[name]:
            return _GENERAL
        # the item as item_affine makes it, then `result @ item` as Affine.__matmul__ computes it;
        # an infinite number (past 1.8e308) makes translate and scale infinite, which the
        # finite check at the end sees, and the rest raise on it
        if name == "translate":
            m = (1.0, 0.0, 0.0, 1.0, args[0], args[1] if n == 2 else 0.0)
        elif name == "scale":
            m = (args[0], 0.0, 0.0, args[1] if n == 2 else args[0], 0.0, 0.0)
        elif not all(map(math.isfinite, args)):
            return _GENERAL
        elif name == "rotate" and n == 1:
            r = math.radians(args[0])
            cs, sn = math.cos(r), math.sin(r)
            m = (cs, sn, -sn, cs, 0.0, 0.0)
        else:
            m = item_affine(name, args)
        ma, mb, mc, md, me, mf = m
        a, b, c, d, e, f = (a * ma + c * mb, b * ma + d * mb, a * mc + c * md, b * mc + d * md,
                            a * me + c * mf + e, b * me + d * mf + f)
    result = Affine(a, b, c, d, e, f)
    return result if items and all(map(math.isfinite, result)) else _GENERAL


def _general_transform(text: str) -> Affine | None:
    """parse_transform for any non-blank text, one item at a time."""
    result = Affine()
    items = _split_items(text)
    if items is None:
        return None
    for name, body in items:
        item = _item(name, body)
        if item is None:
            return None
        result = result @ item
    return result if all(map(math.isfinite, result)) else None


def parse_view_box(text: str | None) -> tuple[float, float, float, float] | None:
    nums = parse_number_list(text)
    if nums is None or len(nums) != 4 or nums[2] <= 0 or nums[3] <= 0:
        return None
    return (nums[0], nums[1], nums[2], nums[3])


class Aspect(NamedTuple):
    align_x: float | None = 0.5   # 0 = min, 0.5 = mid, 1 = max; None = `none`
    align_y: float = 0.5
    slice: bool = False


_ALIGN = {"min": 0.0, "mid": 0.5, "max": 1.0}
_ASPECT = re.compile(r"\s*(?:defer\s+)?(none|x(min|mid|max)y(min|mid|max))"
                     r"(?:\s+(meet|slice))?\s*", re.I)


def parse_aspect(text: str | None) -> Aspect:
    """preserveAspectRatio; the default `xMidYMid meet` when missing or invalid."""
    m = _ASPECT.fullmatch(text or "")
    if not m:
        return Aspect()
    slice_ = (m.group(4) or "meet").lower() == "slice"
    if m.group(1).lower() == "none":
        return Aspect(None, 0.0, slice_)
    return Aspect(_ALIGN[m.group(2).lower()], _ALIGN[m.group(3).lower()], slice_)


def fit_rect(size: tuple[float, float], viewport: tuple[float, float, float, float],
             aspect: Aspect) -> tuple[float, float, float, float]:
    """The (x, y, w, h) that content of `size` (w, h) takes inside `viewport`."""
    cw, ch = size
    vx, vy, vw, vh = viewport
    if aspect.align_x is None:
        return (vx, vy, vw, vh)
    sx, sy = vw / cw, vh / ch
    s = max(sx, sy) if aspect.slice else min(sx, sy)
    w, h = cw * s, ch * s
    return (vx + (vw - w) * aspect.align_x, vy + (vh - h) * aspect.align_y, w, h)


def view_box_transform(vb: tuple[float, float, float, float], aspect: Aspect,
                       width: float, height: float) -> Affine:
    """Maps the viewBox `vb` onto the viewport (0, 0, width, height)."""
    x, y, w, h = fit_rect((vb[2], vb[3]), (0.0, 0.0, width, height), aspect)
    sx, sy = w / vb[2], h / vb[3]
    return Affine(sx, 0.0, 0.0, sy, x - vb[0] * sx, y - vb[1] * sy)
