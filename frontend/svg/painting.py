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
