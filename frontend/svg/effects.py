"""clip-path, mask, mix-blend-mode and isolation: an element's effects as scene fields.

Input: the resolver (`frontend.svg.resolve._Resolver`: ids, parents, style sheet, warn and
its walk), an element, its computed style, viewport and transform. Output:
`Effects.wrap(...)` -> the Group the element is to be resolved into (a new Group carrying
the transform and the `ClipPath` / `Mask` / blend / isolate fields of `frontend.scene`,
appended to the parent; or the parent itself when the element has no effect), or None
when the element is not rendered (a reference to an element of the wrong kind, or to an
invalid clip path or mask), as resvg does; a reference to no element is ignored; a reference that closes a loop (a
clipPath or mask used inside itself) counts as `none`, as usvg's fix_recursive_links makes
it.

Rules taken from usvg: a clipPath's children are shapes, text, and `use` of a shape (not
`g`, `image`, `symbol`); they are filled opaque by their `clip-rule`, never stroked, their
opacity ignored; one may have its own clip-path; the clipPath may have a clip-path (an
intersection) and a transform (an invalid one makes it invalid); a clipPath with no valid
child is invalid. A mask's region is x/y/width/height (default -10 % / -10 % / 120 % / 120 %
of the object bounding box; maskUnits, maskContentUnits); a zero or negative size makes it
invalid, no children too; `mask-type: alpha` takes alpha instead of luminance; a mask's own
mask multiplies the masked element as well. `color-interpolation` on a mask is ignored, as
resvg ignores it (luminance is taken from sRGB values).
"""
from __future__ import annotations

from frontend.scene import ClipPath, Color, Fill, Group, Mask, Shape

from tilerast.affine import Affine
from tilerast.commands import Composite

from .pathdata import SHAPES, shape_geometry
from .prune import prune
from .style import INITIAL, compute_style, declared
from .painting import with_origin
from .transform import parse_transform
from .units import Viewport, length_attr, parse_length

BLEND_MODES = {m.name.lower().replace("_", "-"): int(m) for m in Composite
               if m < Composite.CLIP}
_BLACK = Color(0.0, 0.0, 0.0)
# clipPaths and masks that reference further ones (clip-path on a clipPath, a mask on a
# mask, a clipped child): real files nest a few; each level is a few Python frames here
MAX_REF_DEPTH = 64
DEEP = f"clip-path and mask references nested deeper than {MAX_REF_DEPTH} were ignored"
INVALID = object()


def _ref(value) -> str | None:
    """The id in `url(#id)`, '' for `none` or no value, None for anything else."""
    v = (value or "").strip()
    if v in ("none", ""):
        return ""
    if v.startswith("url(") and v.endswith(")"):
        inner = v[4:-1].strip().strip("'\"")
        return inner[1:] if inner.startswith("#") else None
    return None


class Effects:
    def __init__(self, resolver, root):
        self.r = resolver
        self.styles: dict = {}
        self.active: set = set()   # clipPath and mask ids being resolved: no loops
        self.cut = {"clip-path": set(), "mask": set()}
        for tag, name in (("clipPath", "clip-path"), ("mask", "mask")):
            self._cut_loops(root, tag, name)

    def _link(self, el, name: str):
        """The id `el` links to by property `name` ('' for none), after the loop cuts."""
        if el in self.cut[name]:
            return ""
        return _ref(declared(el, self.r.sheet).get(name))

    def _cut_loops(self, root, tag: str, name: str) -> None:
        """usvg's fix_recursive_links: a link from inside an element (or from inside what
        the element links to) back to the element counts as `none`."""
        for node in root.iter(tag):
            for child in node.iter():
                link = self._link(child, name)
                target = self.r.ids.get(link) if link else None
                if target is None:
                    continue
                if target is node:
                    self.cut[name].add(child)
                    continue
                for node2 in target.iter():
                    if self.r.ids.get(self._link(node2, name) or "") is node:
                        self.cut[name].add(node2)

    def style_of(self, el) -> dict:
        """The computed style of an element in the document tree (not of a use copy),
        its ancestors' computed on the way down (no recursion: documents nest deep)."""
        chain = []
        while el is not None and el not in self.styles:
            chain.append(el)
            el = self.r.parent.get(el)
        base = INITIAL if el is None else self.styles[el]
        for e in reversed(chain):
            base = self.styles[e] = compute_style(e, base, self.r.sheet)
        return base

    def wrap(self, el, style, vp: Viewport, transform: Affine, parent: Group):
        """(group to resolve `el` into, transform left for `el` itself), or None."""
        clip_ref = "" if el in self.cut["clip-path"] else _ref(style["clip-path"])
        mask_ref = "" if el in self.cut["mask"] else _ref(style["mask"])
        blend = BLEND_MODES.get(style["mix-blend-mode"], 0)
        isolate = style["isolation"] == "isolate"
        if clip_ref is None or mask_ref is None:   # a CSS shape or garbage: ignored, as usvg
            self.r.unsupported("clip-path-shape" if clip_ref is None else "mask-value")
            clip_ref, mask_ref = clip_ref or "", mask_ref or ""
        if not (clip_ref or mask_ref or blend or isolate):
            return parent, transform
        group = Group(transform=transform, blend=blend, isolate=isolate, id=el.get("id", ""))
        if clip_ref:
            group.clip_path = self.clip_path(clip_ref, vp)
            if group.clip_path is INVALID:
                return None
        if mask_ref:
            group.mask = self.mask(mask_ref, vp)
            if group.mask is INVALID:
                return None
        parent.children.append(group)
        return group, Affine()

    # ------------------------------------------------------------------ clipPath
    def clip_path(self, ref: str, vp: Viewport):
        el = self.r.ids.get(ref)
        if el is None:   # a link to nothing is no link (usvg), unlike one to a non-clipPath
            self.r.warn("clip-path reference '%s' not found: ignored" % ref[:60])
            return None
        if el.tag != "clipPath":
            self.r.warn("clip-path reference '%s' is not a <clipPath>: the element is not "
                        "rendered" % ref[:60])
            return INVALID
        if ref in self.active:   # the link that closes a loop counts as `none`, as in usvg
            self.r.warn("recursive clip-path '%s' ignored" % ref[:60])
            return None
        if len(self.active) >= MAX_REF_DEPTH:
            self.r.warn(DEEP)
            return None
        t = Affine() if el.get("transform") is None else parse_transform(el.get("transform"))
        if t is None or not t.is_invertible():
            return INVALID
        t = with_origin(el.get("transform-origin"), vp, t)
        style = self.style_of(el)
        self.active.add(ref)
        try:
            own = None
            own_ref = "" if el in self.cut["clip-path"] else _ref(style["clip-path"])
            if own_ref:
                own = self.clip_path(own_ref, vp)
                if own is INVALID:
                    return INVALID
            children = []
            for child in el:
                node = self._clip_child(child, style, vp)
                if node is INVALID:
                    return INVALID
                if node is not None:
                    children.append(node)
        finally:
            self.active.discard(ref)
        if not children:
            return INVALID
        return ClipPath(children, t, el.get("clipPathUnits") == "objectBoundingBox", own)

    def _clip_child(self, child, pstyle, vp):
        """A clipPath child as a scene node (None: draws nothing; INVALID: a loop)."""
        style = compute_style(child, pstyle, self.r.sheet)
        if style["display"] == "none":
            return None
        t = self.r.element_transform(child, style, vp)
        target = child
        if child.tag == "use":
            href = (child.get("href") or child.get("xlink:href") or "").strip()
            target = self.r.ids.get(href[1:]) if href.startswith("#") else None
            if target is None or target.tag not in SHAPES:
                return None   # only a shape may be used in a clipPath
            x = length_attr(child.get("x"), vp, "x")
            y = length_attr(child.get("y"), vp, "y")
            style = compute_style(target, style, self.r.sheet)
            if style["display"] == "none":
                return None
            t = t @ Affine.translate(x, y) @ self.r.element_transform(target, style, vp)
        elif child.tag == "text":   # visibility is the text's spans' own
            if not t.is_invertible():
                return None
            return self._clip_text(child, style, pstyle, vp, t)
        elif child.tag not in SHAPES:
            return None
        if style["visibility"] != "visible" or not t.is_invertible():
            return None
        path, _, msg = shape_geometry(target, vp)
        if msg:
            self.r.warn("<%s id='%s'>: %s" % (target.tag, target.get("id", ""), msg))
        if path is None:
            return None
        shape = Shape(path, Fill(_BLACK, 1.0, style["clip-rule"]), None, Affine(),
                      style["shape-rendering"])
        return self._with_own_clip(shape, child, style, vp, t)

    def _clip_text(self, child, style, pstyle, vp, t):
        """A <text> clipPath child: its glyphs (and decorations) filled opaque by the
        clip-rule, unstroked, their opacity ignored, as for a shape."""
        from frontend.text.build import build_text   # the text modules: only for text clips
        laid = Group()
        build_text(self.r, child, style, pstyle, vp, Affine(), laid)
        node = _opaque_copy(laid, style["clip-rule"])
        if node is None:
            return None
        return self._with_own_clip(node, child, style, vp, t)

    def _with_own_clip(self, node, child, style, vp, t):
        """`node` placed by `t`, under the child's own clip-path if it has one."""
        ref = "" if child in self.cut["clip-path"] else _ref(style["clip-path"])
        if ref is None:
            self.r.unsupported("clip-path-shape")
        sub = self.clip_path(ref, vp) if ref else None
        if sub is INVALID:
            return INVALID
        if sub is None:
            node.transform = t
            return node
        return Group([node], transform=t, clip_path=sub)

    # ------------------------------------------------------------------ mask
    def mask(self, ref: str, vp: Viewport):
        el = self.r.ids.get(ref)
        if el is None:
            self.r.warn("mask reference '%s' not found: ignored" % ref[:60])
            return None
        if el.tag != "mask":
            self.r.warn("mask reference '%s' is not a <mask>: the element is not rendered"
                        % ref[:60])
            return INVALID
        if ref in self.active:
            self.r.warn("recursive mask '%s' ignored" % ref[:60])
            return None
        if len(self.active) >= MAX_REF_DEPTH:
            self.r.warn(DEEP)
            return None
        bbox_units = el.get("maskUnits") != "userSpaceOnUse"
        rect = tuple(self._region(el.get(name), default, axis, bbox_units, vp)
                     for name, default, axis in (("x", -0.1, "x"), ("y", -0.1, "y"),
                                                 ("width", 1.2, "x"), ("height", 1.2, "y")))
        if not rect[2] > 0 or not rect[3] > 0:
            self.r.warn("mask '%s' has an invalid size: the element is not rendered"
                        % ref[:60])
            return INVALID
        style = self.style_of(el)
        self.active.add(ref)
        try:
            own = None
            own_ref = "" if el in self.cut["mask"] else _ref(style["mask"])
            if own_ref:
                own = self.mask(own_ref, vp)
                if own is INVALID:
                    return INVALID
            content = Group()
            self.r.walk([(c, style, content, (vp.width, vp.height), (), None)
                         for c in reversed(el)])
        finally:
            self.active.discard(ref)
        prune(content)
        if not content.children:
            return INVALID
        return Mask(content, rect, bbox_units, el.get("maskContentUnits") == "objectBoundingBox",
                    style["mask-type"] == "alpha", own)

    @staticmethod
    def _region(text, default: float, axis: str, bbox_units: bool, vp: Viewport) -> float:
        if not bbox_units:
            return length_attr(text, vp, axis, default * (vp.width if axis == "x"
                                                          else vp.height))
        ln = parse_length(text)
        if ln is None:
            return default
        return ln[0] / 100.0 if ln[1] == "%" else ln[0]


def _opaque_copy(group: Group, rule):
    """A copy of a group tree with every filled shape black, opaque, filled by `rule` and
    unstroked, and every group's opacity 1 (what a clip path takes from its content);
    None when nothing in it is filled."""
    top = Group(transform=group.transform)
    todo = [(group, top)]
    filled = False
    while todo:
        src, dst = todo.pop()
        for node in src.children:
            if isinstance(node, Group):
                sub = Group(transform=node.transform)
                dst.children.append(sub)
                todo.append((node, sub))
            elif isinstance(node, Shape) and node.fill is not None:
                dst.children.append(Shape(node.path, Fill(_BLACK, 1.0, rule), None,
                                          node.transform, node.antialias))
                filled = True
    return top if filled else None
