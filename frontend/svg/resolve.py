"""The element tree into a `frontend.scene.Scene`.

Input: the normalised root element from `parse.parse_document`, the SVG's folder (for
<image> files) and a warnings list to append to. Output: `resolve_document(root, base_dir,
warnings)` -> Scene, with every guarantee listed in `frontend/scene.py`.

The walk is iterative (an explicit stack of frames), so 20,000 nested groups cost no Python
recursion. Each frame is (element, parent's computed style, output Group, viewport size,
use chain, size override); children are pushed in reverse so they are visited, and appended
to their Group, in document order. Empty groups are pruned at the end, bottom-up.
An element with clip-path, mask, mix-blend-mode or isolation is resolved into a Group that
carries them (frontend.svg.effects); unsupported elements and properties are warned
(frontend.svg.unsupported).
<use> is expanded by pushing its target with the use's style as parent; a target that is
already on the use chain, or that contains the <use>, is recursion and is skipped.
"""
from __future__ import annotations

from frontend.scene import Color, Fill, Group, Image, Scene, Shape, Stroke

from tilerast.affine import Affine

from . import context_paint, unsupported
from .context_paint import CONTEXT_KEY, Context
from .docvalues import DocumentValues
from .effects import Effects
from .filter_parse import FilterParser, Pending, resolve_pending
from .markers import MarkerPlacer, has_markers
from .paint import PaintServers
from .painting import dash_pattern, paint_order_parts, with_origin
from .pattern import PatternServer
from .pathdata import SHAPES, shape_geometry
from .prune import prune
from .style import CONTEXT, CURRENT, INITIAL, StyleSheet, UrlPaint, compute_style, declared
from .transform import fit_rect, parse_aspect, parse_view_box, view_box_transform
from .switch import passes_conditions
from .units import ABSOLUTE, Viewport, length_attr, parse_length, to_user

# Elements visited inside <use> expansions. A document's own elements are bounded by its
# size; copies are not (ten uses of ten uses of ... is exponential), so copies get a budget.
# A copied element costs about 0.3 ms from parse to pixels (50,000 copies of a rect: 11 s of
# CPU, measured), so 20,000 copies keep a hostile file to a few seconds; no seed file uses
# <use> at all, and the conformance files use a handful.
MAX_USE_NODES = 20_000
MAX_USE_DEPTH = 64         # nested <use> expansions; real files stay in single digits
CONTAINERS = {"g", "a", "switch"}
IDENTITY = Affine()   # the transform of an element without one, known to be invertible
# The attributes through which an element gets an effect (Effects.wrap: clip-path, mask,
# and the CSS-only mix-blend-mode and isolation, which need a style attribute or a sheet), a
# filter (FilterParser.text) or an unsupported property (unsupported.check). An element of a
# known tag with none of them and no sheet rule has nothing for those three to do (its
# non-inherited properties are the initial ones), so the walk skips them: 2-3 us an element.
_EFFECT_KEYS = frozenset({"style", "clip-path", "mask", "filter"} | unsupported.PROPERTIES.keys())


def intrinsic_size(root) -> tuple[float, float, tuple | None]:
    """The canvas size as resvg sees it: width/height, else the viewBox size, else 100x100
    (the same rules as the conformance harness's `intrinsic_size`), and the viewBox."""
    vb = parse_view_box(root.get("viewBox"))

    def absolute(name):
        ln = parse_length(root.get(name))
        return None if ln is None or ln[1] not in ABSOLUTE else ln[0] * ABSOLUTE[ln[1]]
    w, h = absolute("width"), absolute("height")
    if w is None and h is None:
        w, h = (vb[2], vb[3]) if vb else (100.0, 100.0)
    elif w is None:
        w = h * vb[2] / vb[3] if vb else 100.0
    elif h is None:
        h = w * vb[3] / vb[2] if vb else 100.0
    return w, h, vb


class _Resolver:
    def __init__(self, root, base_dir, warnings, fonts=None):
        self.base_dir = base_dir
        self.font_options = fonts
        self.warnings = warnings
        self.ids, self.parent = {}, {}
        self.root_transform = Affine()   # the root viewBox (run): textPath lengths use it
        sheets = []
        for el in root.iter():
            eid = el.get("id")
            if eid and eid not in self.ids:   # duplicated ids: the first one wins
                self.ids[eid] = el
            for child in el:
                self.parent[child] = el
            if el.tag == "style" and el.get("type", "text/css").strip() == "text/css":
                sheets.append("".join(el.itertext()))
        self.warned = set()
        self.sheet = StyleSheet(sheets, root, self.warn)
        self.servers = PaintServers(self.ids, self.parent, self.sheet, self.warn)
        self.filters = FilterParser(self.ids, self.parent, self.sheet, self.warn,
                                    self.fe_image_nodes, base_dir)
        self.fe_images: set = set()   # elements being resolved for feImage (recursion)
        self.images = {}
        self.use_nodes = 0
        self.contexts = context_paint.ContextTest(self.parent, self.declared)
        self.markers = MarkerPlacer(self.ids, self.children_group, self.warn,
                                    self.contexts.marker)
        self.servers.patterns = PatternServer(self.ids, self.children_group,
                                              lambda el: declared(el, self.sheet), self.warn)
        self.size = (100.0, 100.0)   # the viewport of the element being resolved
        self.effects = Effects(self, root)
        self.values = DocumentValues(root)
        self.skip = frozenset()   # run(skip=): elements passed over, with their subtrees

    def close(self) -> None:
        """Free the resolver: it and its helpers refer to each other (Effects.r, bound
        methods and lambdas handed to PaintServers, MarkerPlacer, ...), a cycle that holds
        the id and parent maps and through them the whole element tree: only the cycle
        collector would free it (10,000 elements of b_tris10k), and every collection until
        then walks them. Emptying the resolver breaks the cycle, so the tree goes now."""
        self.__dict__.clear()

    @property
    def fonts(self):
        """The font database, scanned on the first <text> (documents without text pay
        nothing)."""
        from frontend.text.fontdb import FontOptions, font_database
        return font_database(self.font_options or FontOptions())

    def glyph_document(self, data: bytes) -> Scene | None:
        """An SVG-in-OpenType colour glyph's document as a Scene (None: unreadable); the
        text code reads glyphs through this, so that it need not import the reader."""
        from .parse import SvgError, parse_document
        try:
            root, warnings = parse_document(data)
        except SvgError:
            return None
        return resolve_document(root, None, warnings, self.font_options)

    def warn(self, msg: str) -> None:
        if msg not in self.warned:
            self.warned.add(msg)
            self.warnings.append(msg)

    def declared(self, el) -> dict:
        return declared(el, self.sheet)

    def unsupported(self, key: str) -> None:
        unsupported.warn_feature(key, self.warn)

    # ------------------------------------------------------------------ paint
    def paint(self, value, style, path, vp):
        """A style's paint as a scene paint (None: nothing); url() goes to the paint servers."""
        if type(value) is Color:   # most paints: no comparison with the keywords below
            return value            # (a dataclass's __eq__ is Python code)
        if value is CURRENT:
            return style["color"]
        if value in CONTEXT:   # none without a context element, as in usvg
            ctx = style.get(CONTEXT_KEY)
            return None if ctx is None else ctx.paint(value)
        if not isinstance(value, UrlPaint):
            return value
        return self.servers.paint(value, style, path, vp)

    # ------------------------------------------------------------------ elements
    def element_transform(self, el, style, vp) -> Affine:
        if style["transform"] is None and "transform" not in el.attrib and \
                "transform-origin" not in el.attrib:
            return IDENTITY   # most elements: no Affine made, compared or tested
        if style["transform"] is not None:
            t = style["transform"]
        else:
            t = self.values.transform(el)   # parse_transform's, read for the whole document
            if t is None:
                self.warn("invalid transform '%s' ignored" % el.get("transform")[:60])
                return Affine()
        return with_origin(el.get("transform-origin"), vp, t)

    def emit(self, parent: Group, node, opacity: float) -> None:
        if opacity < 1.0:
            node = Group([node], opacity=opacity, id=getattr(node, "id", ""))
        parent.children.append(node)

    def paints(self, style, path, vp, fillable=True, strokable=True, el=None):
        """(Fill or None, Stroke or None) of a style for a path (its box for bbox units);
        `el`'s fill or stroke that refers back to its own pattern is none."""
        links = self.servers.patterns.recursive_links() if el is not None else ()
        fill_paint = None if links and (id(el), "fill") in links else \
            self.paint(style["fill"], style, path, vp)
        fill = None
        if fill_paint is not None and fillable:
            fill = Fill(fill_paint, style["fill-opacity"], style["fill-rule"])
        stroke = None
        stroke_paint = None if links and (id(el), "stroke") in links else \
            self.paint(style["stroke"], style, path, vp)
        if stroke_paint is None or not strokable:
            return fill, stroke
        width = to_user(style["stroke-width"], vp, "xy")
        if width > 0:
            dashes, offset = dash_pattern(style, vp)
            stroke = Stroke(stroke_paint, width, style["stroke-opacity"],
                            style["stroke-linecap"], style["stroke-linejoin"],
                            style["stroke-miterlimit"], dashes, offset)
        return fill, stroke

    def shape(self, el, style, vp, transform, parent) -> None:
        path, point, msg = shape_geometry(el, vp, self.values.points)
        if msg:
            self.warn("<%s id='%s'>: %s" % (el.tag, el.get("id", ""), msg))
        if path is None or style["visibility"] != "visible":
            return
        fill, stroke = self.paints(style, path, vp, el.tag != "line", not point, el)
        markers = []
        if has_markers(style) and not point:
            # the markers' context: the path's paints (a line's fill too, though not drawn)
            cfill = self.paints(style, path, vp, True, False, el)[0] if el.tag == "line" \
                else fill
            ctx = Context(cfill.paint if cfill is not None else None,
                          stroke.paint if stroke is not None else None)
            markers = self.markers.place(el, style, path, vp, ctx)
        if fill is None and stroke is None and not markers:
            return
        node = Shape(path, fill, stroke, transform, style["shape-rendering"], point,
                     el.get("id", ""))
        if not markers and style["paint-order"][0] != "stroke":
            self.emit(parent, node, style["opacity"])
            return
        node.transform = Affine()   # the group below carries it, for the markers too
        parts = paint_order_parts(node, style["paint-order"], markers)
        parent.children.append(Group(parts, transform=transform, opacity=style["opacity"],
                                     id=el.get("id", "")))

    def children_group(self, el, context: Context | None = None) -> Group:
        """A marker's or pattern's children as a Group, styled where `el` stands in the
        document (with `context` for their context paints)."""
        grp = Group()
        style = context_paint.with_context(self.servers.document_style(el), context)
        self.walk([(c, style, grp, self.size, (), None) for c in reversed(el)])
        prune(grp)
        return grp

    def image(self, el, style, vp, transform, parent) -> None:
        if style["visibility"] != "visible":
            return
        href = el.get("href") or el.get("xlink:href")
        if href not in self.images:
            from .image_source import load_image   # Pillow, imported for documents with images
            self.images[href] = load_image(href, self.base_dir)
        pixels, msg = self.images[href]
        if pixels is None:
            self.warn("<image id='%s'>: %s" % (el.get("id", ""), msg))
            return
        ih, iw = pixels.shape[:2]
        x, y = length_attr(el.get("x"), vp, "x"), length_attr(el.get("y"), vp, "y")
        w = length_attr(el.get("width"), vp, "x", None)
        h = length_attr(el.get("height"), vp, "y", None)
        if w is None and h is None:
            w, h = float(iw), float(ih)
        elif w is None:
            w = h * iw / ih
        elif h is None:
            h = w * ih / iw
        if w <= 0 or h <= 0:
            return
        aspect = parse_aspect(el.get("preserveAspectRatio"))
        rect = fit_rect((float(iw), float(ih)), (x, y, w, h), aspect)
        node = Image(pixels, rect, (x, y, w, h), transform, style["image-rendering"],
                     el.get("id", ""))
        self.emit(parent, node, style["opacity"])

    def viewport(self, el, style, vp, transform, parent, size):
        """A nested <svg> (or a used <symbol>): an outer Group that places and clips it and
        an inner Group that maps its viewBox. Returns (inner, new viewport) or None."""
        x, y = length_attr(el.get("x"), vp, "x"), length_attr(el.get("y"), vp, "y")
        w = length_attr(el.get("width"), vp, "x", None)
        h = length_attr(el.get("height"), vp, "y", None)
        if size is not None:
            w = size[0] if size[0] is not None else w
            h = size[1] if size[1] is not None else h
        w = vp.width if w is None else w    # the default width and height are 100 %
        h = vp.height if h is None else h
        if w <= 0 or h <= 0:
            return None
        vb = parse_view_box(el.get("viewBox"))
        inner_t = Affine()
        if vb is not None:
            inner_t = view_box_transform(vb, parse_aspect(el.get("preserveAspectRatio")), w, h)
        outer = Group(transform=transform @ Affine.translate(x, y), opacity=style["opacity"],
                      clip=(0.0, 0.0, w, h), id=el.get("id", ""))
        inner = Group(transform=inner_t)
        outer.children.append(inner)
        parent.children.append(outer)
        return inner, ((vb[2], vb[3]) if vb else (w, h))

    def use(self, el, style, vp, transform, parent, chain):
        """The frame for a <use>'s target, or None."""
        href = (el.get("href") or el.get("xlink:href") or "").strip()
        target = self.ids.get(href[1:]) if href.startswith("#") else None
        if target is None:
            self.warn("<use> reference '%s' not found" % href[:60])
            return None
        anc = el
        while anc is not None and anc is not target:
            anc = self.parent.get(anc)
        if anc is target or target in chain or len(chain) >= MAX_USE_DEPTH:
            self.warn("recursive <use> of '%s' skipped" % href[:60])
            return None
        x, y = length_attr(el.get("x"), vp, "x"), length_attr(el.get("y"), vp, "y")
        grp = Group(transform=transform @ Affine.translate(x, y), opacity=style["opacity"],
                    id=el.get("id", ""))
        parent.children.append(grp)
        size = None
        if target.tag in ("svg", "symbol"):
            size = (length_attr(el.get("width"), vp, "x", None),
                    length_attr(el.get("height"), vp, "y", None))
        frame = (target, style, grp, (vp.width, vp.height), chain + (target,), size)
        return (target, context_paint.use_style(self, style, vp, frame)) + frame[2:]

    # ------------------------------------------------------------------ the walk
    def run(self, root, skip=frozenset()) -> Scene:
        """The document as a Scene; the elements of `skip` and their subtrees are passed
        over where the document draws them (not in <use> copies): frontend.svg.deferred
        resolves a document in runs so, each run skipping the others'."""
        self.skip = skip
        self.values.scope(skip)
        self.values.prime_paints()
        w, h, vb = intrinsic_size(root)
        style = compute_style(root, INITIAL, self.sheet)
        root_t = Affine()
        if vb is not None:
            root_t = view_box_transform(vb, parse_aspect(root.get("preserveAspectRatio")), w, h)
        size = self.size = (vb[2], vb[3]) if vb else (w, h)
        scene_root = Group()
        wrapped = self.effects.wrap(root, style, Viewport(w, h, style["font-size"]), root_t,
                                    scene_root)
        parent, root_t = wrapped if wrapped is not None else (Group(), root_t)
        self.root_transform = root_t
        top = Group(transform=root_t, opacity=style["opacity"], id=root.get("id", ""))
        parent.children.append(top)
        if style["display"] != "none" and wrapped is not None:
            stack = [(c, style, top, size, (), None) for c in reversed(root)]
            self.walk(stack)
        resolve_pending(scene_root, self.filters)
        prune(scene_root)
        return Scene(float(w), float(h), scene_root if parent is not scene_root else top,
                     self.warnings)

    def fe_image_nodes(self, el):
        """The scene Group an <feImage> reference draws (its style inherited from its own
        ancestors), or None when it draws nothing or refers back to itself."""
        if el in self.fe_images:
            return None
        chain, anc = [], self.parent.get(el)
        while anc is not None:
            chain.append(anc)
            anc = self.parent.get(anc)
        style = INITIAL
        for anc in reversed(chain):
            style = compute_style(anc, style, self.sheet)
        grp = Group()
        self.fe_images.add(el)
        try:
            self.walk([(el, style, grp, self.size, (), None)])
            resolve_pending(grp, self.filters)
        finally:
            self.fe_images.discard(el)
        prune(grp)
        return grp if grp.children else None

    def walk(self, stack) -> None:
        known = SHAPES | CONTAINERS | {"svg", "use", "image", "symbol", "text"}
        vp_key = (None, None)
        skip = self.skip
        while stack:
            el, pstyle, parent, size, chain, override = stack.pop()
            if el in skip and not chain:
                continue
            tag = el.tag
            plain = tag in known and tag not in unsupported.ELEMENTS and \
                _EFFECT_KEYS.isdisjoint(el.attrib) and not self.sheet.matches(el)
            if not plain:
                unsupported.check(el, self.warn, self.sheet)
                if tag not in known:
                    continue
            if tag == "symbol" and override is None:
                continue
            if chain:
                self.use_nodes += 1
                if self.use_nodes > MAX_USE_NODES:
                    self.warn("<use> copies exceed %d elements; the rest is dropped"
                              % MAX_USE_NODES)
                    return
            style = compute_style(el, pstyle, self.sheet)
            if style["display"] == "none":
                continue
            if size is not vp_key[0] or style["font-size"] is not vp_key[1]:
                # the same objects as the last element's (siblings and children share
                # their parent's size tuple and inherit its font-size object): its viewport
                vp_key = (size, style["font-size"])
                vp = Viewport(size[0], size[1], style["font-size"])
            self.size = size
            # SVG 1.1 has no transform on <symbol>, and resvg's tests ignore it
            transform = self.element_transform(el, style, vp) if tag != "symbol" else IDENTITY
            if transform is not IDENTITY and not transform.is_invertible():
                continue   # a degenerate transform renders nothing, as in resvg
            style = context_paint.descend(style, transform)
            children = ftext = None
            if not plain:
                wrapped = self.effects.wrap(el, style, vp, transform, parent)
                if wrapped is None:
                    continue   # an invalid clip-path or mask reference: not rendered
                parent, transform = wrapped
                ftext = self.filters.text(el)
            if ftext is not None and ftext.strip() != "none" and tag != "svg":
                # the filtered element's own group; it takes the transform and opacity
                grp = Group(transform=transform, opacity=style["opacity"], id=el.get("id", ""),
                            filters=Pending(el, ftext, vp, style))
                parent.children.append(grp)
                parent, transform, style = grp, Affine(), style | {"opacity": 1.0}
            if tag in SHAPES:
                self.shape(el, style, vp, transform, parent)
            elif tag == "image":
                self.image(el, style, vp, transform, parent)
            elif tag == "text":
                # the text modules (fonts, shaping, layout) load only for a document with text
                from frontend.text.build import build_text
                build_text(self, el, style, pstyle, vp, transform, parent)
            elif tag in CONTAINERS:
                grp = Group(transform=transform, opacity=style["opacity"], id=el.get("id", ""))
                parent.children.append(grp)
                children = (grp, size)
            elif tag == "use":
                frame = self.use(el, style, vp, transform, parent, chain)
                if frame is not None:
                    stack.append(frame)
            else:
                children = self.viewport(el, style, vp, transform, parent, override)
            if children is not None:
                kids = list(el)
                if tag == "switch":   # a switch renders its first child that passes
                    kids = [k for k in kids if k.tag and passes_conditions(k)][:1]
                grp, csize = children
                stack.extend((k, style, grp, csize, chain, None) for k in reversed(kids))


def resolve_document(root, base_dir: str | None, warnings: list[str], fonts=None) -> Scene:
    """`fonts`: a `frontend.text.fontdb.FontOptions` (None: the defaults)."""
    resolver = document_resolver(root, base_dir, warnings, fonts)
    try:
        return resolver.run(root)
    finally:
        resolver.close()


def document_resolver(root, base_dir: str | None, warnings: list[str], fonts=None):
    """A resolver of `root` whose walk has not run (its ids, parents and style sheets are
    read): `run(root, skip)` -> Scene, `warn(msg)` (each message once), `use_nodes` (the
    <use> copies walked), `sheet`, `close()`."""
    return _Resolver(root, base_dir, warnings, fonts)
