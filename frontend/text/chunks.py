"""A <text> element into text chunks: resvg's reading of the element tree.

Input: the <text> element, its computed style, the viewport and the resolver (for the style
sheet, ids, the parent map and warnings). Output: `collect_chunks(...)` -> `TextInfo` with
the chunks (each a run of characters laid out from one absolute position, or along one
<textPath>), the per-character dx, dy and rotate lists and the writing mode.

The rules are usvg's (crates/usvg/src/parser/text.rs), over the subtree `tree` reads:
- a character is a Unicode code point; x, y, dx, dy lists of a <text> or <tspan> apply to
  its own characters (and its descendants'), rotate's last value repeats.
- a new chunk starts at the first character, at every character with an x or y, and at the
  first character in and after a <textPath>.
"""
from __future__ import annotations

import re
from dataclasses import dataclass, field

from frontend.svg.units import Viewport, parse_length, parse_number, to_user
from tilerast.affine import Affine

from .fontdb import GENERICS
from .tree import Leaf, Node, Reader, count_chars, elements

_STRETCH = {"ultra-condensed": 1, "extra-condensed": 2, "condensed": 3, "narrower": 3,
            "semi-condensed": 4, "semi-expanded": 6, "expanded": 7, "wider": 7,
            "extra-expanded": 8, "ultra-expanded": 9}
# CSS font-stretch in percent, per usWidthClass 1..9 (for the `wdth` axis)
WIDTH_PERCENT = {1: 50.0, 2: 62.5, 3: 75.0, 4: 87.5, 5: 100.0, 6: 112.5, 7: 125.0,
                 8: 150.0, 9: 200.0}
_WEIGHTS = {"normal": 400, "bold": 700, **{str(w): w for w in range(100, 1000, 100)}}


@dataclass
class Span:
    start: int                    # code point range of the chunk's text
    end: int
    style: dict                   # computed style of the element holding the characters
    families: tuple
    weight: int
    font_style: str
    stretch: int
    variations: tuple             # ((tag, value), ...)
    font_size: float
    small_caps: bool
    kerning: bool
    decoration: dict              # "underline"/"overline"/"line-through" -> a style dict
    visible: bool
    dominant_baseline: str
    alignment_baseline: str
    baseline_shift: list          # "sub" | "super" | float, innermost element first
    letter_spacing: float
    word_spacing: float
    text_length: float | None
    length_adjust: str

    @property
    def font_key(self) -> tuple:
        return (self.families, self.weight, self.font_style, self.stretch, self.variations)


@dataclass
class TextPath:
    start_offset: float
    path: object                  # PathData in the text's user space


@dataclass
class Chunk:
    x: float | None
    y: float | None
    anchor: str
    path: TextPath | None
    spans: list = field(default_factory=list)
    text: list = field(default_factory=list)   # characters
    owner: list = field(default_factory=list)  # per character: the index of its span


@dataclass
class TextInfo:
    chunks: list
    dx: list
    dy: list
    rotate: list
    vertical: bool
    # how closely lengths along a <textPath> are measured (user units): usvg's 0.5 over
    # the text's scale in the document (layout.place_on_path)
    arc_accuracy: float = 0.5


def parse_families(text: str | None) -> tuple:
    """A font-family list as names; a quoted generic keyword ('serif') is a family of that
    name, not the generic: it keeps its quotes, so it matches no installed family."""
    if not text:
        return ()
    out = []
    for part in re.findall(r"""\s*("[^"]*"|'[^']*'|[^,]+)\s*(?:,|$)""", text):
        part = part.strip()
        if part[:1] in "\"'":
            name = part[1:-1]
            out.append('"%s"' % name if name in GENERICS else name)
        elif part:
            out.append(" ".join(part.split()))
    return tuple(f for f in out if f)


def _length_list(text, vp: Viewport, axis: str) -> list | None:
    if text is None:
        return None
    out = []
    for part in re.split(r"[\s,]+", text.strip()):
        if not part:
            continue
        ln = parse_length(part)
        if ln is None:
            return None
        out.append(to_user(ln, vp, axis))
    return out


def _number_list(text) -> list | None:
    if text is None:
        return None
    out = []
    for part in re.split(r"[\s,]+", text.strip()):
        if part:
            v = parse_number(part)
            if v is None:
                return None
            out.append(v)
    return out


def _font_weight(values: list) -> int:
    """usvg's resolve_font_weight over the declared values, outermost first."""
    weight = 400
    for v in values:
        if v in _WEIGHTS:
            weight = _WEIGHTS[v]
        elif v == "bolder":
            weight = min(900, weight + (300 if weight == 400 else 100))
        elif v == "lighter":
            weight = max(100, weight - (200 if weight == 400 else 100))
    return weight


def _variations(text: str | None, weight: int, stretch: int, style: str) -> tuple:
    out = {}
    if text and text.strip() != "normal":
        for item in text.split(","):
            m = re.fullmatch(r"""\s*["']([^"']{4})["']\s*([+-]?[\d.]+(?:[eE][+-]?\d+)?)\s*""",
                             item)
            if m:
                out[m.group(1)] = float(m.group(2))
    out.setdefault("wght", float(weight))
    if "wdth" not in out and stretch != 5:
        out["wdth"] = WIDTH_PERCENT[stretch]
    if "ital" not in out and style == "italic":
        out["ital"] = 1.0
    if "slnt" not in out and style == "oblique":
        out["slnt"] = -12.0
    return tuple(sorted(out.items()))


class _Collector(Reader):
    def __init__(self, resolver, vp, text_el, style, outside: dict):
        super().__init__(resolver, vp)
        self.outside = outside      # the computed style around the <text> element
        self.root = self.tree(text_el, style)
        self.text_el = text_el
        self._outside_kinds = None
        self.total = count_chars(self.root)

    def vp_of(self, node: Node) -> Viewport:
        return Viewport(self.vp.width, self.vp.height, node.style["font-size"])

    def positions(self):
        n = self.total
        lists = {a: [None] * n for a in ("x", "y", "dx", "dy")}
        rotate = [0.0] * n
        offset, last = 0, 0.0
        for item in elements(self.root):
            if isinstance(item, Leaf):
                offset += len(item.text)
                continue
            count = count_chars(item)
            if item.tag in ("text", "tspan"):
                for a in ("x", "y", "dx", "dy"):
                    vals = _length_list(item.el.get(a), self.vp_of(item), a[-1])
                    if vals:
                        for i in range(min(len(vals), count)):
                            lists[a][offset + i] = vals[i]
            rot = _number_list(item.el.get("rotate"))
            if rot is not None:
                for i in range(count):
                    if i < len(rot):
                        last = rot[i]
                    rotate[offset + i] = last
        return lists, rotate

    # ------------------------------------------------------------------ spans
    def outside_decorations(self) -> set:
        """Every decoration declared on an element around the <text> (usvg looks through
        all ancestors: underline on a <g> and overline on the <g> inside it both apply)."""
        if self._outside_kinds is None:
            kinds: set = set()
            el = self.r.parent.get(self.text_el)
            while el is not None:
                kinds.update((self.own(el, "text-decoration") or "").split())
                el = self.r.parent.get(el)
            self._outside_kinds = kinds
        return self._outside_kinds

    def decoration(self, node: Node) -> dict:
        out = {}
        chain = []
        n = node
        while n is not None:
            chain.append(n)
            n = n.parent
        outside = self.outside_decorations()
        for kind in ("underline", "overline", "line-through"):
            declared_in = [n for n in chain
                           if kind in (self.own(n.el, "text-decoration") or "").split()]
            if not declared_in and kind not in outside:
                continue
            src = declared_in[0] if declared_in else self.root
            out[kind] = src.style
        return out

    def baseline_shift(self, node: Node) -> list:
        shifts = []
        n = node
        while n is not None and n.tag != "text":
            v = self.own(n.el, "baseline-shift")
            if v is not None:
                v = v.strip()
                ln = parse_length(v)
                if ln is not None:
                    fs = n.style["font-size"]
                    shifts.append(ln[0] * fs / 100.0 if ln[1] == "%"
                                  else to_user(ln, self.vp_of(n), "xy"))
                elif v in ("sub", "super"):
                    shifts.append(v)
                else:
                    shifts.append(0.0)
            n = n.parent
        return [] if all(s == 0.0 for s in shifts) else shifts

    def spacing(self, node: Node, name: str) -> float:
        v = node.style[name]
        ln = parse_length(v) if v else None
        return 0.0 if ln is None else to_user(ln, self.vp_of(node), "x")

    def span(self, node: Node) -> Span | None:
        st = node.style
        fs = st["font-size"]
        if not fs > 0:
            return None
        weights, n = [], node
        while n is not None:
            w = self.own(n.el, "font-weight")
            if w is not None:
                weights.append(w.strip())
            n = n.parent
        outer = self.outside["font-weight"]
        weight = _font_weight(([outer] if outer else []) + weights[::-1])
        fstyle = (st["font-style"] or "normal")
        fstyle = fstyle if fstyle in ("normal", "italic", "oblique") else "normal"
        stretch = _STRETCH.get(st["font-stretch"] or "", 5)
        families = parse_families(st["font-family"]) or (self.r.fonts.options.font_family,)
        kerning = not ((st["kerning"] or "").strip() in ("0", "0px")
                       or st["font-kerning"] == "none")
        dom = self.prop(node, "dominant-baseline") or "auto"
        if dom == "no-change" and node.parent is not None:
            dom = self.prop(node.parent, "dominant-baseline") or "auto"
        tl = parse_length(node.el.get("textLength"))
        text_length = None
        if tl is not None:
            text_length = to_user(tl, self.vp_of(node), "x")
            text_length = text_length if text_length >= 0 else None
        adjust = node.el.get("lengthAdjust")
        if adjust is None and node.parent is not None:
            adjust = node.parent.el.get("lengthAdjust")
        return Span(0, 0, st, families, weight, fstyle, stretch,
                    _variations(st["font-variation-settings"], weight, stretch, fstyle),
                    fs, st["font-variant"] == "small-caps", kerning, self.decoration(node),
                    st["visibility"] == "visible", dom,
                    self.prop(node, "alignment-baseline") or "auto",
                    self.baseline_shift(node), self.spacing(node, "letter-spacing"),
                    self.spacing(node, "word-spacing"), text_length,
                    "spacingAndGlyphs" if adjust == "spacingAndGlyphs" else "spacing")

    # ------------------------------------------------------------------ chunks
    def text_path(self, node: Node) -> TextPath | None:
        from frontend.svg.pathdata import SHAPES, shape_geometry
        from frontend.svg.transform import parse_transform

        from .textpath import path_length
        href = (node.el.get("xlink:href") or node.el.get("href") or "").strip()
        target = self.r.ids.get(href[1:]) if href.startswith("#") else None
        if target is None or target.tag not in SHAPES:
            return None
        # SVG 2's side and method, which resvg ignores too
        if (node.el.get("side") or "left").strip() != "left":
            self.r.warn("textPath side='%s' is not supported: the text runs on the left side"
                        % node.el.get("side").strip()[:20])
        if (node.el.get("method") or "align").strip() != "align":
            self.r.warn("textPath method='%s' is not supported: glyphs are placed unstretched"
                        % node.el.get("method").strip()[:20])
        path, _, _ = shape_geometry(target, self.vp)
        if path is None:
            return None
        t = parse_transform(target.get("transform")) or Affine()
        if t != Affine():
            path = type(path)(path.verbs, t.apply(path.points))
        so = parse_length(node.el.get("startOffset")) or (0.0, "")
        if so[1] == "%":
            offset = path_length(path) * so[0] / 100.0
        else:
            offset = to_user(so, self.vp_of(node), "x")
        return TextPath(offset, path)

    def collect(self) -> TextInfo:
        pos, rotate = self.positions()
        self.pos = pos
        self.count = 0
        self.split = False
        self.flow = None
        self.chunks: list = []
        self._walk(self.root)
        wm = self.root.style["writing-mode"] or ""
        vertical = wm in ("tb", "tb-rl", "vertical-rl", "vertical-lr")
        return TextInfo(self.chunks, [d or 0.0 for d in pos["dx"]],
                        [d or 0.0 for d in pos["dy"]], rotate, vertical)

    def _walk(self, parent: Node) -> None:
        for child in parent.kids:
            if isinstance(child, Node):
                if child.tag == "textPath":
                    flow = self.text_path(child)
                    if flow is None:
                        self.count += count_chars(child)
                        continue
                    self.flow = flow
                    self.split = True
                self._walk(child)
                self.flow = None
                if child.tag == "textPath":
                    self.split = True
                continue
            text = child.text
            if parent.style["display"] == "none":
                self.count += len(text)
                continue
            span = self.span(parent)
            if span is None:
                self.count += len(text)
                continue
            anchor = parent.style["text-anchor"] or "start"
            new_span = True
            for c in text:
                p = self.count
                if (self.pos["x"][p] is not None or self.pos["y"][p] is not None
                        or self.split or not self.chunks):
                    chunk = Chunk(self.pos["x"][p], self.pos["y"][p], anchor, self.flow)
                    self.chunks.append(chunk)
                    s = _copy(span, 0)
                    chunk.spans.append(s)
                elif new_span:
                    chunk = self.chunks[-1]
                    s = _copy(span, len(chunk.text))
                    chunk.spans.append(s)
                chunk = self.chunks[-1]
                chunk.text.append(c)
                chunk.owner.append(len(chunk.spans) - 1)
                chunk.spans[-1].end = len(chunk.text)
                self.split = False
                new_span = False
                self.count += 1


def _copy(span: Span, start: int) -> Span:
    from dataclasses import replace
    return replace(span, start=start, end=start)


def collect_chunks(resolver, text_el, style, outside: dict, vp: Viewport) -> TextInfo:
    return _Collector(resolver, vp, text_el, style, outside).collect()
