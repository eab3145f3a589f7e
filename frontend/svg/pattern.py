"""<pattern> paint servers into `frontend.scene.Pattern`s, as usvg builds them.

Input: the document's id table, a callback that resolves an element's children into a
`Group` (the resolver's walk, styled where that element stands in the document), the
style-declaration function, the referencing shape's tight bounding box (or None) and its
viewport. Output: `PatternServer.pattern(el, bbox, vp)` -> a Pattern, or None when the
pattern draws nothing (the caller then uses the paint's fallback).

The rules (crates/usvg/src/parser/paint_server.rs and svgtree's fix_recursive_patterns):
- x, y, width, height, patternUnits (default objectBoundingBox), patternContentUnits
  (default userSpaceOnUse), patternTransform (with transform-origin), viewBox and
  preserveAspectRatio are each taken from the first pattern along the href chain that has
  it; the children from the first pattern in the chain that has any; an href to something
  that is not a pattern makes the whole pattern invalid (warned);
- a zero or negative width or height, or no children, draw nothing; objectBoundingBox
  units need a shape with a box of non-zero width and height;
- objectBoundingBox patternUnits place the tile in the box; the content is scaled by the
  box for objectBoundingBox content units without a viewBox, and a viewBox maps onto the
  tile (no offset by the box: the tile's origin is already its corner);
- a fill or stroke inside a pattern that refers back to the pattern, directly or through
  one other pattern, is `none` (resvg's recursion rule): `recursive_links()` names them.
The content is resolved once per pattern element and shared by every use.
"""
from __future__ import annotations

from frontend.scene import Group, Pattern

from tilerast.affine import Affine

from .painting import with_origin
from .style import UrlPaint, parse_paint
from .transform import parse_aspect, parse_transform, parse_view_box, view_box_transform
from .units import parse_length, to_user


def _href(el) -> str:
    h = (el.get("href") or el.get("xlink:href") or "").strip()
    return h[1:] if h.startswith("#") else ""


class PatternServer:
    def __init__(self, ids: dict, resolve_children, declared, warn):
        self.ids, self.resolve_children, self.warn = ids, resolve_children, warn
        self._declared = declared          # el -> raw declared properties
        self._content: dict = {}
        self._busy: set = set()
        self._recursive: set | None = None

    # ------------------------------------------------------------------ recursion
    def _link(self, el, prop):
        text = self._declared(el).get(prop)
        paint = parse_paint(text) if text else None
        return paint.ref if isinstance(paint, UrlPaint) else None

    def recursive_links(self) -> set:
        """The (id(element), prop) pairs whose `prop` (fill or stroke) must be none
        (fix_recursive_patterns); empty in a document whose patterns do not refer back to
        themselves (nearly all)."""
        if self._recursive is None:
            self._recursive = self._find_recursive()
        return self._recursive

    def _find_recursive(self) -> set:
        patterns = [el for el in self.ids.values() if el.tag == "pattern"]
        marked: set = set()
        for prop in ("fill", "stroke"):
            for pat in patterns:
                pid = pat.get("id")
                for node in pat.iter():
                    if node is pat or (id(node), prop) in marked:
                        continue
                    link = self._link(node, prop)
                    if link is None:
                        continue
                    if link == pid:
                        marked.add((id(node), prop))
                        continue
                    linked = self.ids.get(link)
                    for node2 in (linked.iter() if linked is not None else ()):
                        if (id(node2), prop) not in marked and self._link(node2, prop) == pid:
                            marked.add((id(node2), prop))
        return marked

    # ------------------------------------------------------------------ attributes
    def _chain(self, el):
        chain, seen = [], set()
        while el is not None and id(el) not in seen:
            seen.add(id(el))
            if el.tag != "pattern":
                self.warn("pattern '#%s' refers to a <%s>; skipped" % (chain[-1].get("id", ""),
                                                                       el.tag))
                return None
            chain.append(el)
            el = self.ids.get(_href(el))
        return chain

    @staticmethod
    def _attr(chain, name):
        for el in chain:
            if el.get(name) is not None:
                return el
        return chain[0]

    def content(self, holder) -> Group | None:
        """The holder's children as a Group; None while they are being resolved (a longer
        loop of patterns than resvg's rule catches)."""
        got = self._content.get(id(holder))
        if got is None:
            if id(holder) in self._busy:
                self.warn("recursive pattern '#%s' skipped" % holder.get("id", ""))
                return None
            self._busy.add(id(holder))
            try:
                got = self._content[id(holder)] = self.resolve_children(holder)
            finally:
                self._busy.discard(id(holder))
        return got

    def pattern(self, el, bbox, vp):
        """The Pattern for a shape with tight box `bbox` (x0, y0, x1, y1) or None."""
        chain = self._chain(el)
        if chain is None:
            return None
        holder = next((p for p in chain if len(p)), None)
        if holder is None:
            return None
        units = (self._attr(chain, "patternUnits").get("patternUnits") or "").strip()
        obb = units != "userSpaceOnUse"
        cunits = self._attr(chain, "patternContentUnits").get("patternContentUnits") or ""
        content_obb = cunits.strip() == "objectBoundingBox"
        t_el = self._attr(chain, "patternTransform")
        t = parse_transform(t_el.get("patternTransform")) or Affine()
        t = with_origin(el.get("transform-origin"), vp, t)

        def number(name, axis):
            ln = parse_length(self._attr(chain, name).get(name))
            if ln is None:
                return 0.0
            if obb:
                return ln[0] / 100.0 if ln[1] == "%" else ln[0]
            return to_user(ln, vp, axis)

        x, y = number("x", "x"), number("y", "y")
        w, h = number("width", "x"), number("height", "y")
        if not (w > 0 and h > 0):
            if w or h:
                self.warn("pattern '#%s' has an invalid size; skipped" % el.get("id", ""))
            return None
        has_box = bbox is not None and bbox[2] > bbox[0] and bbox[3] > bbox[1]
        if (obb or content_obb) and not has_box:
            return None
        if obb:
            bw, bh = bbox[2] - bbox[0], bbox[3] - bbox[1]
            x, y, w, h = bbox[0] + x * bw, bbox[1] + y * bh, w * bw, h * bh
        content = self.content(holder)
        if content is None or not content.children:
            return None
        vb_el = self._attr(chain, "viewBox")
        vb = parse_view_box(vb_el.get("viewBox"))
        inner = Affine()
        if vb is not None:
            aspect = self._attr(chain, "preserveAspectRatio").get("preserveAspectRatio")
            inner = view_box_transform(vb, parse_aspect(aspect), w, h)
        elif content_obb:
            inner = Affine.scale(bbox[2] - bbox[0], bbox[3] - bbox[1])
        root = Group([content], transform=inner) if inner != Affine() else content
        return Pattern(root, (x, y, w, h), t)
