"""The `filter` property into `frontend.filters.model.Filter`s, with usvg's rules.

Input: the element that carries `filter`, its property text, a callable giving the
filtered group's object bounding box (x, y, w, h, or None when the content has no area;
called only where objectBoundingBox units or a filter function need it) and the viewport.
Output: `FilterParser.parse(...)` -> a tuple of Filters (empty: draw the element unfiltered)
or None (the element is not rendered at all).

The rules, as usvg applies them (crates/usvg/src/parser/filter.rs):
- a list of url(#id) and CSS filter functions, each a Filter; a list that does not parse is
  ignored whole (the element renders unfiltered); `none` is no filter;
- an url() to a missing element or to a filter that cannot be used counts as invalid; when
  no filter of the list is valid and one url() was invalid, the element is not rendered;
- filterUnits (default objectBoundingBox) and the region x/y/width/height (default -10 %,
  -10 %, 120 %, 120 %) follow `href` to other filters; a region without area is invalid, as
  is an objectBoundingBox filter on content without area;
- the primitives are those of the first filter along the `href` chain that has children;
  none is invalid, and a primitive whose subregion has no area ends the list;
- primitive subregions, inputs and results: `frontend.svg.filter_primitives`.
During the walk a filtered group holds a `Pending`; `resolve_pending` parses them all once
the groups' contents (and so their bounding boxes) are known.
"""
from __future__ import annotations

import functools
import re
from functools import partial
from typing import NamedTuple

from frontend.scene import Group, Image, Shape

from .paint import path_bbox
from .prune import groups_bottom_up
from .units import Viewport, parse_length, to_user

OBB, USER = "objectBoundingBox", "userSpaceOnUse"
_URL = re.compile(r"url\(\s*['\"]?#([^)'\"\s]+)['\"]?\s*\)\Z")


def href_chain(el, ids: dict) -> list:
    """`el` and the elements its href chain reaches, each once (a loop ends the chain)."""
    chain = [el]
    while True:
        h = (chain[-1].get("href") or chain[-1].get("xlink:href") or "").strip()
        nxt = ids.get(h[1:]) if h.startswith("#") else None
        if nxt is None or nxt in chain:
            return chain
        chain.append(nxt)


def obb_length(text: str | None, vp: Viewport) -> float | None:
    """A length in objectBoundingBox units: a fraction, a percentage / 100, or an absolute
    length as it is (usvg's convert_length)."""
    ln = parse_length(text)
    if ln is None:
        return None
    return ln[0] / 100.0 if ln[1] == "%" else to_user(ln, vp)


def bbox_map(r, box):
    """usvg's Rect::bbox_transform: `r` in units of `box` (x, y, w, h) into user units."""
    return (r[0] * box[2] + box[0], r[1] * box[3] + box[1], r[2] * box[2], r[3] * box[3])


class FilterParser:
    """`element_nodes(el)` resolves an element feImage references into a scene Group (or
    None); `base_dir` is where image files are looked for."""

    def __init__(self, ids: dict, parent: dict, sheet, warn, element_nodes, base_dir):
        self.ids, self.parent, self.sheet, self.warn = ids, parent, sheet, warn
        self._primitive_args = (ids, parent, sheet, warn, element_nodes, base_dir)
        self._primitives = None
        self.cut = self._fe_image_loops()

    def _fe_image_loops(self) -> set:
        """usvg's fix_recursive_fe_image: an element that an feImage draws and whose own
        filter is that feImage's filter loses its filter."""
        cut = set()
        for fe in self.parent:
            if fe.tag != "feImage":
                continue
            from .filter_functions import split_functions   # see parse
            h = (fe.get("href") or fe.get("xlink:href") or "").strip()
            target = self.ids.get(h[1:]) if h.startswith("#") else None
            fid = self.parent[fe].get("id")
            text = filter_text(target, self.sheet) if target is not None else None
            if text and fid and any(n == "url" and a == fid
                                    for n, a in split_functions(text) or ()):
                cut.add(target)
        return cut

    @property
    def primitives(self):
        """The <fe*> parser, made at the first <filter> element (a document without filters
        does not load frontend.svg.filter_primitives)."""
        if self._primitives is None:
            from .filter_primitives import PrimitiveParser
            self._primitives = PrimitiveParser(*self._primitive_args)
        return self._primitives

    def text(self, el) -> str | None:
        """The element's filter property text, None when it has none (or lost it)."""
        return None if el in self.cut else filter_text(el, self.sheet)

    def parse(self, el, text: str, bbox, vp: Viewport, style) -> tuple | None:
        """`bbox()` gives the content's box (x, y, w, h) or None; it is asked for only
        when a unit or a function needs it (most exported filters are in user space)."""
        text = text.strip()
        if text == "none" or not text:
            return ()
        # the filter syntax modules load only for a document that names a filter
        from .filter_functions import function_filter, split_functions
        items = split_functions(text)
        if items is None:
            self.warn("filter '%s' does not parse; ignored" % text[:60])
            return ()
        filters, invalid_url = [], False
        for name, args in items:
            if name == "url":
                target = self.ids.get(args)
                f = self.element(target, bbox, vp) if target is not None else None
                if f is None:
                    if target is None:
                        self.warn("filter reference '#%s' not found" % args[:60])
                    invalid_url = True
                else:
                    filters.append(f)
                continue
            box = bbox()
            if box is None:
                self.warn("filter function %s() on an element without area skipped" % name)
                continue
            f = function_filter(name, args, box, vp, style)
            if f is None:
                self.warn("filter '%s' does not parse; ignored" % text[:60])
                return ()
            filters.append(f)
        if not filters and invalid_url:
            return None
        return tuple(filters)

    def _attr(self, chain, name):
        for link in chain:
            if link.tag != "filter":
                break
            if link.get(name) is not None:
                return link.get(name)
        return None

    def element(self, el, bbox, vp: Viewport):
        """A <filter> element as a Filter; None when it is invalid."""
        fid = el.get("id", "")
        if el.tag != "filter":
            self.warn("filter reference '#%s' is not a filter" % fid)
            return None
        chain = href_chain(el, self.ids)
        units = USER if self._attr(chain, "filterUnits") == USER else OBB
        prim_units = OBB if self._attr(chain, "primitiveUnits") == OBB else USER
        defaults = {"x": -0.1, "y": -0.1, "width": 1.2, "height": 1.2}
        rect = []
        for name, axis in (("x", "x"), ("y", "y"), ("width", "x"), ("height", "y")):
            t = self._attr(chain, name)
            if units == OBB:
                v = obb_length(t, vp)
                rect.append(defaults[name] if v is None else v)
            else:
                ln = parse_length(t)
                ln = ln if ln is not None else (defaults[name] * 100.0, "%")
                rect.append(to_user(ln, vp, axis))
        if not (rect[2] > 0 and rect[3] > 0):
            self.warn("filter '%s' has an invalid region; skipped" % fid)
            return None
        if units == OBB:
            if bbox() is None:
                self.warn("filter '%s' on an element without area skipped" % fid)
                return None
            rect = bbox_map(rect, bbox())
        holder = None
        for link in chain:
            if link.tag != "filter":
                self.warn("filter '%s' cannot reference '%s' via href" % (fid, link.tag))
                return None
            if len(link):
                holder = link
                break
        if holder is None:
            return None
        prims = self.primitives.collect(holder, prim_units, bbox() if prim_units == OBB
                                        else None, tuple(rect), vp)
        if not prims:
            return None
        from frontend.filters.model import Filter   # see parse
        return Filter(tuple(rect), tuple(prims))


class Pending(NamedTuple):
    """A filter property met during the walk; parsed once the group's content is known."""
    el: object
    text: str
    vp: Viewport
    style: dict


_FILTER = frozenset({"filter"})


def filter_text(el, sheet) -> str | None:
    """The element's `filter` property text (style attribute, sheet, attribute), or None
    when it has none (`filter` is not inherited)."""
    if "style" not in el.attrib and not sheet.declares(el, _FILTER):
        return el.get("filter")   # the attribute alone: the cascade of most elements
    return sheet.cascade(el, _FILTER, _FILTER).get("filter")


def _box_of(node):
    """A scene node's object bounding box (x0, y0, x1, y1) in its parent's units, or None."""
    if isinstance(node, Group) and node.bbox is not None:
        box = node.bbox
    elif isinstance(node, Group):
        boxes = [b for b in (_box_of(c) for c in node.children) if b is not None]
        if not boxes:
            return None
        box = (min(b[0] for b in boxes), min(b[1] for b in boxes),
               max(b[2] for b in boxes), max(b[3] for b in boxes))
    elif isinstance(node, Shape):
        box = path_bbox(node.path)
    elif isinstance(node, Image):
        x, y, w, h = node.clip
        box = (x, y, x + w, y + h)
    else:
        return None
    if box is None:
        return None
    # the filter chain (blur, lighting, turbulence...) loads only for a document with filters
    from frontend.filters.chain import device_rect
    x, y, w, h = device_rect((box[0], box[1], box[2] - box[0], box[3] - box[1]),
                             node.transform)
    return x, y, x + w, y + h


def content_bbox(group: Group):
    """usvg's object bounding box of a group: its children's, in the group's own units, as
    (x, y, w, h); None when it has no area."""
    boxes = [b for b in (_box_of(c) for c in group.children) if b is not None]
    if not boxes:
        return None
    x0, y0 = min(b[0] for b in boxes), min(b[1] for b in boxes)
    x1, y1 = max(b[2] for b in boxes), max(b[3] for b in boxes)
    return (x0, y0, x1 - x0, y1 - y0) if x1 > x0 and y1 > y0 else None


def resolve_pending(top: Group, parser: FilterParser) -> None:
    """Parse every Pending filter below `top`, children before parents; a group whose
    filter makes the element unrenderable is emptied (the prune then drops it)."""
    for g in groups_bottom_up(top):
        if isinstance(g.filters, Pending):
            p = g.filters
            got = parser.parse(p.el, p.text, functools.cache(partial(content_bbox, g)),
                               p.vp, p.style)
            g.filters = () if got is None else got
            if got is None:
                g.children = []
