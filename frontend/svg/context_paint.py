"""`context-fill` and `context-stroke` (SVG 2): the paint of the element a marker or a
<use> copy is drawn for, as usvg resolves them.

Input: the context element's resolved paints (scene paints, in the context element's user
space), the transforms the resolver walks through below it, and a computed style.
Output: a `Context` stored in the computed style under `CONTEXT_KEY` (compute_style copies
the parent's dict, so it is inherited like a property); `Context.paint(value)` -> the
scene paint for `context-fill` / `context-stroke` in the current element's user space;
`descend(style, transform)` -> the style of an element with that transform;
`mentions_context(elements, declared)` says whether context paints are used at all.

The rules (crates/usvg/src/parser/style.rs convert_paint, converter.rs convert_path,
use_node.rs and paint_server.rs process_context_paint):
- a marker's context is the path it is placed on: its fill and stroke paints as the path
  draws them (objectBoundingBox already applied with the path's box); a <use>'s context is
  the use: its own fill and stroke, objectBoundingBox units taken from the box of what it
  copies, in the space inside its transform and x / y;
- only the paint is taken: opacity is the element's own fill-opacity / stroke-opacity;
- a gradient or pattern keeps its place in the context element's space: its transform is
  multiplied by the inverse of the transforms between there and the element
  (usvg: C^-1 A T);
- with no context element (or a context that paints nothing) the paint is none.
"""
from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np

from frontend.scene import Color, Group, PathData, Verb

from tilerast.affine import Affine

from .paint import group_bounds
from .style import UrlPaint

CONTEXT_KEY = "-context"        # not a CSS name, so no sheet or attribute can set it
_NAMES = ("context-fill", "context-stroke")
_PLACEHOLDER = Color(0.0, 0.0, 0.0)   # stands in for paints while only geometry matters


@dataclass(frozen=True)
class Context:
    fill: object = None          # a scene paint in the context element's space, or None
    stroke: object = None
    to_context: Affine = Affine()   # the current user space -> the context element's

    def placed(self) -> bool:
        """True when a paint depends on where it is drawn (a gradient or pattern)."""
        return any(p is not None and not isinstance(p, Color) for p in (self.fill, self.stroke))

    def under(self, t: Affine) -> "Context":
        """The context seen from inside a transform `t`."""
        if t == Affine() or not self.placed():
            return self
        return replace(self, to_context=self.to_context @ t)

    def paint(self, value: str):
        p = self.fill if value == "context-fill" else self.stroke
        if p is None or isinstance(p, Color) or self.to_context == Affine():
            return p
        return replace(p, transform=self.to_context.inverse() @ p.transform)

    def key(self):
        """A cache key: equal keys give equal paints everywhere below."""
        if not self.placed():
            return (self.fill, self.stroke)
        return (id(self.fill), id(self.stroke), self.to_context)


PLACEHOLDER = Context(_PLACEHOLDER, _PLACEHOLDER)


def descend(style: dict, t: Affine) -> dict:
    """`style` with its context seen from inside the element's transform `t`."""
    ctx = style.get(CONTEXT_KEY)
    if ctx is None:
        return style
    under = ctx.under(t)
    return style if under is ctx else style | {CONTEXT_KEY: under}


def with_context(style: dict, ctx: Context | None) -> dict:
    return style if ctx is None else style | {CONTEXT_KEY: ctx}


def mentions_context(elements, declared) -> bool:
    """Whether any of `elements` declares a context paint for fill or stroke (attribute,
    sheet or style); `declared(el)` -> its declared properties."""
    for el in elements:
        if not isinstance(el.tag, str):
            continue
        decls = declared(el)
        for name in ("fill", "stroke"):
            text = decls.get(name)
            if text and any(n in text for n in _NAMES):
                return True
    return False


class ContextTest:
    """Whether context paints are used at all below an element, cached per element (a
    document may <use> one subtree thousands of times): `subtree(el)` for a <use>'s target,
    `marker(m)` for a marker's content and what it inherits from the marker's ancestors
    (frontend.svg.markers resolves only such content once per context)."""

    def __init__(self, parent: dict, declared):
        self.parent, self.declared = parent, declared
        self._subtree: dict = {}
        self._marker: dict = {}

    def subtree(self, el) -> bool:
        if id(el) not in self._subtree:
            self._subtree[id(el)] = (el, mentions_context(el.iter(), self.declared))
        return self._subtree[id(el)][1]

    def marker(self, marker) -> bool:
        if id(marker) not in self._marker:
            ancestors, anc = [], self.parent.get(marker)
            while anc is not None:
                ancestors.append(anc)
                anc = self.parent.get(anc)
            self._marker[id(marker)] = (marker, self.subtree(marker) or mentions_context(
                ancestors, self.declared))
        return self._marker[id(marker)][1]


def use_style(resolver, style: dict, vp, frame: tuple) -> dict:
    """The style a <use>'s target inherits, with the use as its context element when the
    target's subtree paints with context paints (else `style` unchanged). `frame` is the
    resolver's walk frame for the target. objectBoundingBox paints take the box of what the
    use draws, found by resolving the target once more with stand-in paints."""
    target = frame[0]
    if not resolver.contexts.subtree(target):
        return style
    box = None
    if isinstance(style["fill"], UrlPaint) or isinstance(style["stroke"], UrlPaint):
        probe = Group()
        resolver.walk([(target, with_context(style, PLACEHOLDER), probe) + frame[3:]])
        box = group_bounds(probe)   # usvg's Group.bounding_box: fills only
    fill, stroke = resolver.paints(style, box_path(box) if box else PathData.empty(), vp)
    return with_context(style, Context(fill.paint if fill is not None else None,
                                       stroke.paint if stroke is not None else None))


def box_path(box) -> PathData:
    """A rectangle path whose tight box is `box` (for paint servers that read a box)."""
    x0, y0, x1, y1 = box
    return PathData(np.array([Verb.MOVE, Verb.LINE, Verb.LINE, Verb.LINE, Verb.CLOSE],
                             np.uint8),
                    np.array([[x0, y0], [x1, y0], [x1, y1], [x0, y1]], np.float64))
