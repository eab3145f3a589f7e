"""Resolver helpers for static painting: a computed style's dash pattern in user units,
the parts a paint order splits a shape into, and `transform-origin`.

Input: a computed style (frontend.svg.style) and the element's viewport; for the paint
order a `frontend.scene.Shape`; for transform-origin the element and its transform.
Output: `dash_pattern(style, vp)` -> (dashes or None, offset); `paint_order_parts(shape,
order)` -> the shapes and the "markers" placeholder in paint order;
`with_origin(el, style, vp, transform)` -> the transform about the origin.
"""
from __future__ import annotations

from dataclasses import replace

from frontend.scene import Group, Shape

from .units import Viewport, to_user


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
    mk = [Group(markers)] if markers else []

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
