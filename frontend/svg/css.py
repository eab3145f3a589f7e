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
document without <style> costs nothing here.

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


class StyleSheet:
    """The rules of every <style> element, matched against every element of `root`."""

    def __init__(self, texts: list[str], root=None, warn=None):
        # element -> (normal declarations, !important ones), each a dict in cascade order
        self._matched: dict = {}
        if not texts or root is None:
            return
        import cssselect2
        import tinycss2
        warn = warn or (lambda msg: None)
        matcher = cssselect2.Matcher()
        rules = 0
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
                for sel in selectors:
                    if sel.pseudo_element is not None:
                        warn("CSS pseudo-elements are not supported; skipped")
                        continue
                    matcher.add_selector(sel, decls)
                    rules += 1
        if not rules:
            return
        for wrapper in cssselect2.ElementWrapper.from_xml_root(root).iter_subtree():
            hits = matcher.match(wrapper)   # sorted by specificity, then order
            if not hits:
                continue
            normal, important = {}, {}
            for _spec, _order, _pseudo, decls in hits:
                for name, value, imp in decls:
                    (important if imp else normal)[name] = value
            self._matched[wrapper.etree_element] = (normal, important)

    def declares(self, el, names) -> bool:
        """Whether a rule of the sheet that matches `el` declares a property of `names`."""
        sheet = self._matched.get(el)
        return sheet is not None and any(k in names for part in sheet for k in part)

    def cascade(self, el, attributes, names) -> dict[str, str]:
        """The declared value of each property of `names` (a set) on `el`, raw strings;
        only those in `attributes` count as presentation attributes."""
        out = {k: v for k, v in el.attrib.items() if k in attributes}
        sheet = self._matched.get(el)
        style = el.get("style")
        decls = parse_declarations(style) if style else ()
        if sheet is not None:
            out.update((k, v) for k, v in sheet[0].items() if k in names)
        important = {}
        for name, value, imp in decls:
            if name in names:
                (important if imp else out)[name] = value
        if sheet is not None:
            out.update((k, v) for k, v in sheet[1].items() if k in names)
        out.update(important)
        return out
