"""<switch>'s conditions: which child an SVG 1.1 viewer renders.

Input: an element. Output: `passes_conditions(el)` is True when the element's conditional
attributes all hold for this renderer, as resvg decides (crates/usvg/src/parser/switch.rs):
- `requiredExtensions` present (any value): false, no extension is supported;
- `requiredFeatures`: every feature string must be one of SVG 1.1's static features that
  are implemented (FEATURES);
- `systemLanguage`: a comma-separated list; true when one entry equals the user language
  (LANGUAGES, English as in resvg's default options) or has it as a prefix before `-`.
"""
from __future__ import annotations

LANGUAGES = ("en",)
_F = "http://www.w3.org/TR/SVG11/feature#"
FEATURES = frozenset(_F + f for f in (
    "SVGDOM-static", "SVG-static", "CoreAttribute", "Structure", "BasicStructure",
    "ContainerAttribute", "ConditionalProcessing", "Image", "Style", "Shape", "Text",
    "BasicText", "PaintAttribute", "BasicPaintAttribute", "OpacityAttribute",
    "GraphicsAttribute", "BasicGraphicsAttribute", "Marker", "Gradient", "Pattern", "Clip",
    "BasicClip", "Mask", "Filter", "BasicFilter", "XlinkAttribute"))


def passes_conditions(el) -> bool:
    if el.get("requiredExtensions") is not None:
        return False
    features = el.get("requiredFeatures")
    if features is not None and not all(f in FEATURES for f in features.split(" ")):
        return False
    langs = el.get("systemLanguage")
    if langs is None:
        return True
    for lang in (v.strip() for v in langs.split(",")):
        if lang in LANGUAGES or lang.partition("-")[0] in LANGUAGES and "-" in lang:
            return True
    return False
