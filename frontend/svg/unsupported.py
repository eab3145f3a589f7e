"""What tilerast does not draw yet, in one table: each entry is warned once per document.

Input: an element (from `parse`) and a warn callback. Output: `check(el, warn)` warns, in
one line each, for an element tag in ELEMENTS or a property in PROPERTIES the element sets
(as an attribute or in `style`, to anything but `none` or `auto`), so that nothing is dropped
silently. An entry goes when its feature is drawn.
"""
from __future__ import annotations

from .css import parse_declarations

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


def check(el, warn) -> None:
    msg = ELEMENTS.get(el.tag)
    if msg:
        warn(msg)
    names = PROPERTIES.keys() & el.attrib.keys()
    style = el.get("style")
    # most elements' style names none of PROPERTIES: parse only those that may (a substring)
    decls = {n: v for n, v, _ in parse_declarations(style)} \
        if style and any(name in style for name in PROPERTIES) else {}
    for name in sorted(names | (PROPERTIES.keys() & decls.keys())):
        value = decls.get(name, el.get(name)) or ""
        if value.strip() not in ("none", "auto"):
            warn(PROPERTIES[name])


def warn_feature(key: str, warn) -> None:
    """Warn for a table entry met outside the walk (e.g. <text> inside a <clipPath>)."""
    msg = ELEMENTS.get(key) or PROPERTIES.get(key) or VALUES.get(key)
    if msg:
        warn(msg)
