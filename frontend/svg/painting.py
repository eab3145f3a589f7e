"""Resolver helpers for static painting: a computed style's dash pattern in user units,
the parts a paint order splits a shape into, and `transform-origin`.

Input: a computed style (frontend.svg.style) and the element's viewport; for the paint
order a `frontend.scene.Shape`; for transform-origin the element and its transform.
Output: `dash_pattern(style, vp)` -> (dashes or None, offset); `paint_order_parts(shape,
order)` -> the shapes and the "markers" placeholder in paint order;
`with_origin(text, vp, transform)` -> the transform about the origin.
"""
from __future__ import annotations

from dataclasses import replace

from frontend.scene import Shape

from tilerast.affine import Affine

from .units import Viewport, parse_length, to_user


def dash_pattern(style: dict, vp: Viewport) -> tuple[tuple | None, float]:
    """SVG's rules: lengths and percentages (of the viewport's diagonal) in user units, an
    odd list repeated to an even one; a list that sums to zero means solid (negative
    values already made the whole property invalid)."""
    lengths = style["stroke-dasharray"]
    if not lengths:
        return None, 0.0
    dashes = tuple(to_user(ln, vp, "xy") for ln in lengths)
    if not sum(dashes) > 0:
        return None, 0.0
    if len(dashes) % 2:
        dashes = dashes * 2
    return dashes, to_user(style["stroke-dashoffset"], vp, "xy")


def paint_order_parts(shape: Shape, order: tuple, markers: list) -> list:
    """The nodes that paint `shape` and its markers in `order` (resvg's reading of SVG 2's
    paint-order: markers first or last keep the path whole, its fill and stroke in the
    order of the other two; markers in the middle split it into a fill and a stroke)."""
    mk = markers   # the instances themselves: a group around them would only be walked

    def single(kind: str) -> list:
        if kind == "fill" and shape.fill is not None:
            return [replace(shape, stroke=None)] if shape.stroke is not None else [shape]
        if kind == "stroke" and shape.stroke is not None:
            return [replace(shape, fill=None)] if shape.fill is not None else [shape]
        return []

    def whole(first: str) -> list:
        if first == "stroke" and shape.fill is not None and shape.stroke is not None:
            return single("stroke") + single("fill")
        return [shape] if shape.fill is not None or shape.stroke is not None else []

    if order[0] == "markers":
        return mk + whole(order[1])
    if order[1] == "markers":
        return single(order[0]) + mk + single(order[2])
    return whole(order[0]) + mk


_X_WORDS = {"left": (0.0, "%"), "center": (50.0, "%"), "right": (100.0, "%")}
_Y_WORDS = {"top": (0.0, "%"), "center": (50.0, "%"), "bottom": (100.0, "%")}


def parse_origin(text: str | None):
    """`transform-origin` as two lengths (x, y), or None when missing or invalid: one or
    two values (a third, z, is ignored), keywords in either order, lengths and
    percentages; a lone value is x (or y for top / bottom) with the other centred."""
    if not text:
        return None
    words = text.replace(",", " ").split()[:2]
    if not words:
        return None
    if len(words) == 1:
        w = words[0]
        if w in _Y_WORDS and w != "center":
            return (50.0, "%"), _Y_WORDS[w]
        x = _X_WORDS.get(w) or parse_length(w)
        return None if x is None else (x, (50.0, "%"))
    a, b = words
    if a in _Y_WORDS and a != "center" or b in _X_WORDS and b != "center":
        a, b = b, a   # "top left", "bottom 20%": the vertical keyword first
    x = _X_WORDS.get(a) or parse_length(a)
    y = _Y_WORDS.get(b) or parse_length(b)
    if x is None or y is None:
        return None
    return x, y


def with_origin(text: str | None, vp: Viewport, t: Affine) -> Affine:
    """`t` about the transform origin (percentages of the viewport, as resvg takes them)."""
    origin = parse_origin(text)
    if origin is None or t == Affine():
        return t
    dx, dy = to_user(origin[0], vp, "x"), to_user(origin[1], vp, "y")
    return Affine.translate(dx, dy) @ t @ Affine.translate(-dx, -dy)
