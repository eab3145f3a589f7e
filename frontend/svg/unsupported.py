"""What tilerast does not draw yet, in one table: each entry is warned once per document.

Input: an element (from `parse`), a warn callback and the document's StyleSheet. Output:
`check(el, warn, sheet)` warns, in one line each, for an element tag in ELEMENTS or a
property in PROPERTIES the element sets (as an attribute, in `style` or from a stylesheet,
to anything but `none` or `auto`), so that nothing is dropped silently. An entry goes when
its feature is drawn.
"""
from __future__ import annotations

# tag -> what is not drawn
ELEMENTS = {
    "foreignObject": "<foreignObject> is not supported: it is not drawn",
}
# property -> what is not applied
PROPERTIES = {
    # CSS 2's clip: rect(...) on a viewport element; resvg ignores it as well
    "clip": "the 'clip' property is not supported: viewports clip to their own size only",
}
# values of a property
VALUES = {
    "clip-path-shape": "clip-path values other than url(#id) (CSS shapes) are not supported: "
                       "the element is drawn unclipped",
    "mask-value": "mask values other than url(#id) are not supported: the element is drawn "
                  "unmasked",
}


def check(el, warn, sheet) -> None:
    """Warn for `el`'s tag and for each PROPERTIES entry its cascade (attributes, `style`,
    the document's StyleSheet `sheet`) sets to anything but none or auto."""
    msg = ELEMENTS.get(el.tag)
    if msg:
        warn(msg)
    style = el.get("style")
    # most elements set none of PROPERTIES: cascade only those that may (a substring test)
    if not (PROPERTIES.keys() & el.attrib.keys()
            or style and any(name in style for name in PROPERTIES)
            or sheet.declares(el, PROPERTIES)):
        return
    decls = sheet.cascade(el, PROPERTIES, PROPERTIES)
    for name in sorted(decls):
        if decls[name].strip() not in ("none", "auto"):
            warn(PROPERTIES[name])


def warn_feature(key: str, warn) -> None:
    """Warn for a table entry met outside the walk (e.g. <text> inside a <clipPath>)."""
    msg = ELEMENTS.get(key) or PROPERTIES.get(key) or VALUES.get(key)
    if msg:
        warn(msg)
