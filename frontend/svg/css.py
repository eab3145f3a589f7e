"""CSS for SVG: <style> sheets (tinycss2 parses, cssselect2 matches) and the cascade.

Input: the texts of the document's <style> elements, the normalised root element (from
`parse`) and a warning callback. Output: `StyleSheet(texts, root, warn)`, whose
`cascade(el, attributes, names)` gives the declared value of each property in `names` for one element
as a dict of raw strings, the cascade applied, lowest first:
  presentation attribute < sheet rule < `style` attribute
  < sheet rule with !important < `style` attribute with !important,
rules among themselves by specificity, then source order (CSS 2.1, 6.4.1; resvg the same).

Selectors are whatever cssselect2 compiles (type, class, id, attribute, universal,
descendant, child, sibling, :first-child, :not(), ...); a selector it cannot compile is
skipped with a warning, and so are pseudo-elements. At-rules are skipped with a warning
naming them: `@import` is refused (nothing is fetched), @media and the rest are not
applied. Matching runs once per document for every element, when the sheet is built; a
document without <style> costs nothing here. A sheet of type, class, id and universal
selectors with descendant and child combinators only (the common case) is matched once
per distinct (tag, class, id, parent's key) and shared by the elements of a key.

The `font` shorthand becomes its longhands where it is declared.
`style=""` attributes go through `parse_declarations`: a plain `a: b; c: d` (the common
case, thousands per file) is split directly; anything with quotes, escapes, comments,
braces or a `/` goes through tinycss2.
"""
from __future__ import annotations

import re

from frontend.text.properties import expand_font_shorthand

_PLAIN = re.compile(r"[^\"'\\/{}]*\Z")
_IMPORTANT = re.compile(r"!\s*important\s*\Z", re.I)


def _longhands(decls: list[tuple[str, str, bool]]) -> list[tuple[str, str, bool]]:
    """The `font` shorthand as its longhands, in its place (a later longhand still wins)."""
    if not any(name == "font" for name, _, _ in decls):
        return decls
    out = []
    for name, value, important in decls:
        if name == "font":
            out.extend((k, v, important) for k, v in (expand_font_shorthand(value) or {}).items())
        else:
            out.append((name, value, important))
    return out


def _tinycss_declarations(tokens) -> list[tuple[str, str, bool]]:
    import tinycss2
    out = []
    for d in tinycss2.parse_blocks_contents(tokens, skip_comments=True,
                                            skip_whitespace=True):
        if d.type != "declaration":
            continue
        value = tinycss2.serialize(d.value).strip()
        if value:
            out.append((d.lower_name, value, bool(d.important)))
    return _longhands(out)


def parse_declarations(text: str) -> list[tuple[str, str, bool]]:
    """`a: b; c: d !important` -> [(name, value, important), ...] in source order."""
    if not _PLAIN.match(text):
        return _tinycss_declarations(text)
    out = []
    for decl in text.split(";"):
        name, sep, value = decl.partition(":")
        if not sep:
            continue
        value = value.strip()
        important = False
        m = _IMPORTANT.search(value)
        if m:
            value, important = value[:m.start()].strip(), True
        if value:
            out.append((name.strip().lower(), value, important))
    return _longhands(out)


def _simple(prelude) -> bool:
    """Whether a selector list uses only type, class, id and universal selectors and the
    descendant and child combinators (no attributes, pseudo-classes or siblings)."""
    return all(t.type in ("ident", "hash", "whitespace", "comment")
               or (t.type == "literal" and t.value in (".", ">", ",", "*"))
               for t in prelude)


def _declarations(hits):
    """(normal, !important) declarations of cssselect2 matches (sorted by specificity,
    then order), each a dict in cascade order; None for no match."""
    if not hits:
        return None
    normal, important = {}, {}
    for _spec, _order, _pseudo, decls in hits:
        for name, value, imp in decls:
            (important if imp else normal)[name] = value
    return normal, important


class StyleSheet:
    """The rules of every <style> element, matched against every element of `root`."""

    def __init__(self, texts: list[str], root=None, warn=None):
        # element -> (normal declarations, !important ones), each a dict in cascade order
        self._matched: dict = {}
        self._cut: dict = {}   # see _only
        self._declares: dict = {}
        if not texts or root is None:
            return
        import cssselect2
        import tinycss2
        warn = warn or (lambda msg: None)
        matcher = cssselect2.Matcher()
        rules = 0
        simple = True   # every selector `_simple`: matched once per key (_match_by_key)
        for text in texts:
            for rule in tinycss2.parse_stylesheet(text, skip_comments=True,
                                                  skip_whitespace=True):
                if rule.type == "at-rule":
                    if rule.lower_at_keyword == "import":
                        warn("CSS @import is refused: nothing is fetched")
                    else:
                        warn("CSS @%s rules are not supported; skipped" % rule.lower_at_keyword)
                    continue
                if rule.type != "qualified-rule":
                    warn("CSS syntax error skipped: %s" % getattr(rule, "message", rule.type))
                    continue
                decls = _tinycss_declarations(rule.content)
                try:
                    selectors = cssselect2.compile_selector_list(rule.prelude)
                except cssselect2.SelectorError as exc:
                    warn("CSS selector '%s' is not supported (%s); its rule is skipped"
                         % (tinycss2.serialize(rule.prelude).strip()[:60], exc))
                    continue
                simple = simple and _simple(rule.prelude)
                for sel in selectors:
                    if sel.pseudo_element is not None:
                        warn("CSS pseudo-elements are not supported; skipped")
                        continue
                    matcher.add_selector(sel, decls)
                    rules += 1
        if not rules:
            return
        if simple:
            self._match_by_key(matcher, root)
            return
        for wrapper in cssselect2.ElementWrapper.from_xml_root(root).iter_subtree():
            got = _declarations(matcher.match(wrapper))
            if got is not None:
                self._matched[wrapper.etree_element] = got

    def _match_by_key(self, matcher, root) -> None:
        """Match a sheet of `_simple` selectors once per distinct (tag, class, id, parent's
        key): such selectors see nothing else of an element and its ancestors, so the
        first element of a key stands for all of them (5,000 classed polylines match
        five times, not 5,000). The stand-in's wrapper hangs under its parent key's
        stand-in, whose ancestors have the same keys as the element's own."""
        from cssselect2 import ElementWrapper
        wrapper = ElementWrapper.from_xml_root(root)
        got = _declarations(matcher.match(wrapper))
        if got is not None:
            self._matched[root] = got
        keys: dict = {}   # key -> (its number, the stand-in's wrapper, its declarations)
        stack = [(root, -1, wrapper)]
        while stack:
            el, parent_key, parent_wrapper = stack.pop()
            for child in el:
                if not isinstance(child.tag, str):   # comments, processing instructions
                    continue
                key = (child.tag, child.get("class"), child.get("id"), parent_key)
                entry = keys.get(key)
                if entry is None:
                    w = ElementWrapper(child, parent=parent_wrapper, index=0, previous=None,
                                       in_html_document=False)
                    entry = keys[key] = (len(keys), w, _declarations(matcher.match(w)))
                if entry[2] is not None:
                    self._matched[child] = entry[2]
                if len(child):
                    stack.append((child, entry[0], entry[1]))

    def matches(self, el) -> bool:
        """Whether a rule of the sheet matches `el` (declaring anything)."""
        return el in self._matched

    def declares(self, el, names) -> bool:
        """Whether a rule of the sheet that matches `el` declares a property of `names`."""
        sheet = self._matched.get(el)
        if sheet is None:
            return False
        key = (id(sheet), id(names))
        got = self._declares.get(key)
        if got is None or got[0] is not names:   # `names` held: its id is not reused
            got = self._declares[key] = (names, any(k in names for part in sheet
                                                    for k in part))
        return got[1]

    def cascade(self, el, attributes, names) -> dict[str, str]:
        """The declared value of each property of `names` (a set) on `el`, raw strings;
        only those in `attributes` count as presentation attributes."""
        out = {k: v for k, v in el.attrib.items() if k in attributes}
        sheet = self._matched.get(el)
        style = el.get("style")
        if sheet is not None:
            sheet = self._only(sheet, names)
            out.update(sheet[0])
        if style:
            important = {}
            for name, value, imp in parse_declarations(style):
                if name in names:
                    (important if imp else out)[name] = value
        if sheet is not None:
            out.update(sheet[1])
        if style:
            out.update(important)
        return out

    def _only(self, sheet: tuple, names) -> tuple:
        """A matched (normal, important) pair cut to `names`; cached for a frozenset of
        names (elements of one key share their pair)."""
        if type(names) is not frozenset:
            return tuple({k: v for k, v in part.items() if k in names} for part in sheet)
        key = (id(sheet), names)   # `sheet` lives in self._matched: its id is not reused
        got = self._cut.get(key)
        if got is None:
            got = self._cut[key] = tuple({k: v for k, v in part.items() if k in names}
                                         for part in sheet)
        return got
