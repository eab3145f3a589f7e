"""A <text> element's subtree as usvg's svgtree sees it: text nodes, and white space.

Input: the <text> element, its computed style and the resolver (style sheet, ids, parent
map). Output: `Reader(resolver, vp).tree(text_el, style)` -> the root `Node`, whose kids are
`Node`s (<tspan>, with <a> and <tref> read as tspans, and <textPath> only directly in
<text>; other elements are skipped) and `Leaf`s (text), with the rules of
crates/usvg/src/parser/svgtree/text.rs: CR, LF and TAB become spaces, runs of spaces
collapse unless `xml:space="preserve"`, then spaces are trimmed across text nodes as Chrome
does; a <tref> holds the referenced element's character data. `Reader.own` and `prop` read
properties with usvg's inheritance.
"""
from __future__ import annotations

import re

from frontend.svg.style import compute_style, declared
from frontend.svg.units import Viewport

from .properties import NOT_INHERITED

# Nesting depth of tspans read: the subtree is walked recursively, and real files nest a
# handful; 200 keeps every walk well inside Python's recursion limit (1,000 frames).
MAX_DEPTH = 200

# the elements usvg knows (svgtree/names.rs EId): a <tref> to anything else has no text
_SVG_ELEMENTS = frozenset(
    "a circle clipPath defs ellipse feBlend feColorMatrix feComponentTransfer feComposite "
    "feConvolveMatrix feDiffuseLighting feDisplacementMap feDistantLight feDropShadow feFlood "
    "feFuncA feFuncB feFuncG feFuncR feGaussianBlur feImage feMerge feMergeNode feMorphology "
    "feOffset fePointLight feSpecularLighting feSpotLight feTile feTurbulence filter g image "
    "line linearGradient marker mask path pattern polygon polyline radialGradient rect stop "
    "style svg switch symbol text textPath tref tspan".split())


class Node:
    __slots__ = ("el", "tag", "style", "space", "kids", "parent")

    def __init__(self, el, tag, style, space, parent):
        self.el, self.tag, self.style, self.space, self.parent = el, tag, style, space, parent
        self.kids = []   # tag: "text", "tspan" (also <a> and <tref>) or "textPath"


class Leaf:
    __slots__ = ("text", "parent")

    def __init__(self, text, parent):
        self.text, self.parent = text, parent


def _trim_text(text: str, preserve: bool) -> str:
    text = text.replace("\r", " ").replace("\n", " ").replace("\t", " ")
    return text if preserve else re.sub(" {2,}", " ", text)


def _space(el, default: bool) -> bool:
    v = el.get("xml:space")
    return default if v is None else v == "preserve"


class Reader:
    def __init__(self, resolver, vp: Viewport):
        self.r = resolver
        self.vp = vp
        self._own: dict = {}

    def own(self, el, name):
        """The value `el` itself declares for a property (attribute, sheet or style)."""
        d = self._own.get(el)
        if d is None:
            d = self._own[el] = declared(el, self.r.sheet)
        v = d.get(name)
        if v is not None and v.strip() == "inherit":   # the parent's value, or none
            up = self.r.parent.get(el)
            return None if up is None else self.own(up, name)
        return v

    def prop(self, node: Node, name: str):
        """usvg's find_attribute: inherited properties from the computed style; the others
        from the node itself or its direct parent only."""
        if name not in NOT_INHERITED:
            return node.style[name]
        v = self.own(node.el, name)
        if v is None and node.parent is not None:
            v = self.own(node.parent.el, name)
        return v

    # ------------------------------------------------------------------ the tree
    def tree(self, text_el, style) -> Node:
        preserve = False
        anc = text_el
        while anc is not None:
            if anc.get("xml:space") is not None:
                preserve = anc.get("xml:space") == "preserve"
                break
            anc = self.r.parent.get(anc)
        root = Node(text_el, "text", style, preserve, None)
        self._fill(root)
        trim_nodes(root)
        return root

    def _fill(self, node: Node, depth: int = 0) -> None:
        el = node.el
        if depth > MAX_DEPTH:
            self.r.warn("<tspan>s nested deeper than %d: the deeper ones are skipped"
                        % MAX_DEPTH)
            return
        if el.text:
            node.kids.append(Leaf(_trim_text(el.text, node.space), node))
        for child in el:
            tag = "tspan" if child.tag == "a" else child.tag
            ok = tag in ("tspan", "tref") or (tag == "textPath" and node.el.tag == "text")
            if ok:
                style = compute_style(child, node.style, self.r.sheet)
                n = Node(child, "textPath" if tag == "textPath" else "tspan", style,
                          _space(child, node.space), node)
                node.kids.append(n)
                if tag == "tref":
                    text = self._tref(child)
                    if text:
                        n.kids.append(Leaf(_trim_text(text, n.space), n))
                else:
                    self._fill(n, depth + 1)
            if child.tail:
                node.kids.append(Leaf(_trim_text(child.tail, node.space), node))

    def _tref(self, el) -> str:
        href = (el.get("xlink:href") or el.get("href") or "").strip()
        target = self.r.ids.get(href[1:]) if href.startswith("#") else None
        if target is None or target.tag not in _SVG_ELEMENTS:
            return ""
        return "".join(target.itertext())


def leaves(node: Node, depth: int, out: list) -> list:
    for k in node.kids:
        if isinstance(k, Leaf):
            out.append((k, depth))
        else:
            leaves(k, depth + 1, out)
    return out


def trim_nodes(root: Node) -> None:
    """usvg's trim_text_nodes: spaces between and around text nodes, as Chrome."""
    nodes = leaves(root, 0, [])
    if len(nodes) == 1:
        leaf = nodes[0][0]
        if not root.space and leaf.text:
            if leaf.text == " ":
                leaf.text = ""
            else:
                if leaf.text[0] == " ":
                    leaf.text = leaf.text[1:]
                if leaf.text and leaf.text[-1] == " ":
                    leaf.text = leaf.text[:-1]
        return
    last_non_empty = None
    n = len(nodes) - 1
    for i in range(n):
        node1, depth1 = nodes[i]
        node2, depth2 = nodes[i + 1]
        if not node1.text and last_non_empty is not None:
            node1 = last_non_empty
        pre1, pre2 = node1.parent.space, node2.parent.space
        t1, t2 = node1.text, node2.text
        c1, c2 = t1[:1], t1[-1:]
        c3, c4 = t2[:1], t2[-1:]
        if depth1 < depth2:
            if c3 == " " and not pre2:
                node2.text = node2.text[1:]
        elif c2 == " " and c2 == c3:
            if not pre1 and not pre2:
                node1.text = node1.text[:-1]
            elif pre1 and not pre2:
                node2.text = node2.text[1:]
        is_first, is_last = i == 0, i == n - 1
        if is_first and c1 == " " and not pre1 and node1.text:
            node1.text = node1.text[1:]
        elif is_last and c4 == " " and node2.text and not pre2:
            node2.text = node2.text[:-1]
        if (is_last and c2 == " " and node1.text and not node2.text
                and node1.text.endswith(" ")):
            node1.text = node1.text[:-1]
        if node1.text.strip():
            last_non_empty = node1


def count_chars(node: Node) -> int:
    return sum(len(k.text) for k, _ in leaves(node, 0, []))


def elements(node: Node):
    """The node and its descendant nodes, in document order, with text leaves between."""
    yield node
    for k in node.kids:
        if isinstance(k, Leaf):
            yield k
        else:
            yield from elements(k)
