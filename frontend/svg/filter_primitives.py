"""A <filter>'s children into `frontend.filters.model.Primitive`s, with usvg's rules.

Input: the <filter> element that holds the primitives, primitiveUnits, the filtered
content's bounding box, the filter region (user units) and the viewport. Output:
`PrimitiveParser.collect(...)` -> a list of Primitives (see frontend/filters/model.py for
what they guarantee; frontend/filters/chain.py for each kind's params).

usvg's rules (crates/usvg/src/parser/filter.rs), kept as they are:
- subregion: x/y/width/height default to the filter region's; with objectBoundingBox
  primitive units the region is mapped through the subregion box (usvg's own "TODO:
  wrong" arithmetic, kept so that the pictures agree), except for feFlood and feImage,
  whose subregion is the box mapped through the content's bounding box;
- `in` missing: the previous result (SourceGraphic for the first); `in` naming no earlier
  result: the previous result as well; BackgroundImage, BackgroundAlpha, FillPaint and
  StrokePaint are read as SourceGraphic (with a warning);
- `result` missing: "resultN", N counting primitives from 1, skipping names in use;
- lengths (stdDeviation, dx, dy, radius, scale) scale with the bounding box's size under
  objectBoundingBox primitive units;
- an element that is not a primitive is skipped with a warning; an invalid feConvolveMatrix
  or lighting primitive is a transparent flood.
"""
from __future__ import annotations

import math

from frontend.filters.model import SOURCE_ALPHA, SOURCE_GRAPHIC, Primitive
from frontend.scene import Group, Image

from .color import parse_color
from .style import PIXELATED
from .transform import fit_rect, parse_aspect
from .units import Viewport, parse_length, parse_number, parse_number_list, parse_opacity, \
    to_user

OBB = "objectBoundingBox"
BLACK, WHITE = (0.0, 0.0, 0.0, 1.0), (1.0, 1.0, 1.0, 1.0)
_UNSUPPORTED_INPUTS = ("BackgroundImage", "BackgroundAlpha", "FillPaint", "StrokePaint")
BLEND_MODES = ("normal", "multiply", "screen", "overlay", "darken", "lighten", "color-dodge",
               "color-burn", "hard-light", "soft-light", "difference", "exclusion", "hue",
               "saturation", "color", "luminosity")
LIGHTS = ("feDistantLight", "fePointLight", "feSpotLight")


def _num(el, name, default):
    v = parse_number(el.get(name))
    return default if v is None else v


def _dummy():
    """usvg's stand-in for a malformed primitive: a transparent black flood."""
    return "flood", {"color": (0.0, 0.0, 0.0, 0.0)}


class PrimitiveParser:
    def __init__(self, ids: dict, parent: dict, sheet, warn, element_nodes, base_dir):
        self.ids, self.parent, self.sheet, self.warn = ids, parent, sheet, warn
        self.element_nodes, self.base_dir = element_nodes, base_dir

    # ------------------------------------------------------------------ properties
    def prop(self, el, name: str):
        """A presentation property's declared text on `el` (style, sheet, attribute), with
        `inherit` taken from the parent; None when not declared."""
        while el is not None:
            names = frozenset((name,))
            value = self.sheet.cascade(el, names, names).get(name)
            if value is None or value.strip() != "inherit":
                return value
            el = self.parent.get(el)
        return None

    def inherited(self, el, name: str):
        while el is not None:
            v = self.prop(el, name)
            if v is not None:
                return v
            el = self.parent.get(el)
        return None

    def color(self, el, name: str, default):
        """A colour property as straight (r, g, b, a); currentColor is the `color` in force."""
        text = self.prop(el, name)
        if text is not None and text.strip() == "currentColor":
            text = self.inherited(el, "color")
            if text is None:
                return BLACK
        c = parse_color(text) if text is not None else None
        return default if c is None else (c.r, c.g, c.b, c.a)

    # ------------------------------------------------------------------ the list
    def collect(self, holder, units: str, bbox, region, vp: Viewport) -> list:
        prims: list[Primitive] = []
        names, idx = set(), 1
        scale = (bbox[2], bbox[3]) if units == OBB and bbox is not None else (1.0, 1.0)
        if units == OBB and bbox is None:
            return prims
        for child in holder:
            tag = child.tag
            parse = getattr(self, "_" + tag, None) if tag.startswith("fe") else None
            rect = self.subregion(child, tag, units, bbox, region, vp)
            if parse is None:
                if tag:
                    self.warn("'%s' is not a filter primitive; skipped" % tag)
                continue
            if rect is None:
                break
            kind, params, inputs = parse(child, scale, prims, rect, vp)
            linear = (self.inherited(child, "color-interpolation-filters") or "").strip() \
                != "sRGB"
            result = child.get("result")
            if result is not None:
                names.add(result)
                idx += 1
            else:
                while "result%d" % idx in names:
                    idx += 1
                result = "result%d" % idx
                idx += 1
            prims.append(Primitive(kind, rect, tuple(inputs), result, linear, params))
        return prims

    def subregion(self, fe, tag, units, bbox, region, vp):
        if units == OBB:
            def get(name, axis):
                ln = parse_length(fe.get(name))
                return None if ln is None else (ln[0] / 100.0 if ln[1] == "%" else ln[0])
        else:
            def get(name, axis):
                ln = parse_length(fe.get(name))
                return None if ln is None else to_user(ln, vp, axis)
        x, y, w, h = get("x", "x"), get("y", "y"), get("width", "x"), get("height", "y")
        if units == OBB:
            sub = (0.0 if x is None else x, 0.0 if y is None else y,
                   1.0 if w is None else w, 1.0 if h is None else h)
            if not (sub[2] > 0 and sub[3] > 0):
                return None
            if tag in ("feFlood", "feImage"):
                return (sub[0] * bbox[2] + bbox[0], sub[1] * bbox[3] + bbox[1],
                        sub[2] * bbox[2], sub[3] * bbox[3])
            r = region
            return (r[0] * sub[2] + sub[0], r[1] * sub[3] + sub[1], r[2] * sub[2],
                    r[3] * sub[3])
        out = (region[0] if x is None else x, region[1] if y is None else y,
               region[2] if w is None else w, region[3] if h is None else h)
        return out if out[2] > 0 and out[3] > 0 else None

    def input(self, fe, name: str, prims) -> str:
        text = fe.get(name)
        prev = prims[-1].result if prims else SOURCE_GRAPHIC
        if text is None:
            return prev
        text = text.strip()
        if text in (SOURCE_GRAPHIC, SOURCE_ALPHA):
            return text
        if text in _UNSUPPORTED_INPUTS:
            self.warn("filter input %s is not supported; SourceGraphic is used" % text)
            return SOURCE_GRAPHIC
        return text if any(p.result == text for p in prims) else prev

    # ------------------------------------------------------------------ primitives
    def _std_dev(self, fe, scale, default):
        vals = parse_number_list(fe.get("stdDeviation", default)) or []
        if len(vals) == 1:
            sx = sy = vals[0]
        elif len(vals) == 2:
            sx, sy = vals
        else:
            sx = sy = 0.0
        return max(sx * scale[0], 0.0), max(sy * scale[1], 0.0)

    def _feGaussianBlur(self, fe, scale, prims, rect, vp):
        sx, sy = self._std_dev(fe, scale, "0 0")
        return "blur", {"sx": sx, "sy": sy}, [self.input(fe, "in", prims)]

    def _feOffset(self, fe, scale, prims, rect, vp):
        return "offset", {"dx": _num(fe, "dx", 0.0) * scale[0],
                          "dy": _num(fe, "dy", 0.0) * scale[1]}, [self.input(fe, "in", prims)]

    def _flood_color(self, fe):
        r, g, b, a = self.color(fe, "flood-color", BLACK)
        op = parse_opacity(self.prop(fe, "flood-opacity"))
        return (r, g, b, a * (1.0 if op is None else op))

    def _feFlood(self, fe, scale, prims, rect, vp):
        return "flood", {"color": self._flood_color(fe)}, []

    def _feDropShadow(self, fe, scale, prims, rect, vp):
        sx, sy = self._std_dev(fe, scale, "2 2")
        return "drop_shadow", {"sx": sx, "sy": sy, "dx": _num(fe, "dx", 2.0) * scale[0],
                               "dy": _num(fe, "dy", 2.0) * scale[1],
                               "color": self._flood_color(fe)}, [self.input(fe, "in", prims)]

    def _feBlend(self, fe, scale, prims, rect, vp):
        mode = (fe.get("mode") or "normal").strip()
        return "blend", {"mode": mode if mode in BLEND_MODES else "normal"}, \
            [self.input(fe, "in", prims), self.input(fe, "in2", prims)]

    def _feComposite(self, fe, scale, prims, rect, vp):
        op = (fe.get("operator") or "over").strip()
        op = op if op in ("over", "in", "out", "atop", "xor", "arithmetic") else "over"
        params = {"op": op, "k": tuple(_num(fe, k, 0.0) for k in ("k1", "k2", "k3", "k4"))}
        return "composite", params, [self.input(fe, "in", prims), self.input(fe, "in2", prims)]

    def _feMerge(self, fe, scale, prims, rect, vp):
        return "merge", {}, [self.input(node, "in", prims) for node in fe]

    def _feTile(self, fe, scale, prims, rect, vp):
        return "tile", {}, [self.input(fe, "in", prims)]

    def _feColorMatrix(self, fe, scale, prims, rect, vp):
        kind = (fe.get("type") or "matrix").strip()
        vals = parse_number_list(fe.get("values"))
        params = {"type": "matrix", "values": (1, 0, 0, 0, 0, 0, 1, 0, 0, 0, 0, 0, 1, 0, 0,
                                               0, 0, 0, 1, 0)}
        if kind == "saturate" and vals is not None:
            params = {"type": "saturate", "value": min(max(vals[0], 0.0), 1.0) if vals else 1.0}
        elif kind == "hueRotate" and vals is not None:
            params = {"type": "hueRotate", "value": vals[0] if vals else 0.0}
        elif kind == "luminanceToAlpha":
            params = {"type": "luminanceToAlpha"}
        elif kind not in ("saturate", "hueRotate") and vals is not None and len(vals) == 20:
            params = {"type": "matrix", "values": tuple(vals)}
        return "color_matrix", params, [self.input(fe, "in", prims)]

    def _feComponentTransfer(self, fe, scale, prims, rect, vp):
        funcs = {"feFuncR": 0, "feFuncG": 1, "feFuncB": 2, "feFuncA": 3}
        out = [("identity", ())] * 4
        for node in fe:
            kind = (node.get("type") or "").strip()
            if node.tag not in funcs:
                continue
            if kind in ("table", "discrete"):
                out[funcs[node.tag]] = (kind, tuple(parse_number_list(
                    node.get("tableValues")) or ()))
            elif kind == "linear":
                out[funcs[node.tag]] = (kind, (_num(node, "slope", 1.0),
                                               _num(node, "intercept", 0.0)))
            elif kind == "gamma":
                out[funcs[node.tag]] = (kind, (_num(node, "amplitude", 1.0),
                                               _num(node, "exponent", 1.0),
                                               _num(node, "offset", 0.0)))
            elif kind == "identity":
                out[funcs[node.tag]] = ("identity", ())
        return "component_transfer", {"funcs": tuple(out)}, [self.input(fe, "in", prims)]

    def _feMorphology(self, fe, scale, prims, rect, vp):
        op = "dilate" if (fe.get("operator") or "").strip() == "dilate" else "erode"
        rx, ry = scale
        vals = parse_number_list(fe.get("radius"))
        if vals is not None:
            a, b = (vals[0], vals[1]) if len(vals) == 2 else (vals[0], vals[0]) \
                if len(vals) == 1 else (0.0, 0.0)
            if a == 0 and b == 0:
                a = b = 1.0
            a = 1.0 if a == 0 else a
            b = 1.0 if b == 0 else b
            if a >= 0 and b >= 0:   # usvg keeps the default radius for a negative one
                rx, ry = a * scale[0], b * scale[1]
        return "morphology", {"op": op, "rx": rx, "ry": ry}, [self.input(fe, "in", prims)]

    def _feConvolveMatrix(self, fe, scale, prims, rect, vp):
        from .filter_convolve import convolve_params
        params = convolve_params(fe)
        if params is None:
            return _dummy() + ([],)
        return "convolve", params, [self.input(fe, "in", prims)]

    def _feDisplacementMap(self, fe, scale, prims, rect, vp):
        def channel(name):
            return "RGBA".index(fe.get(name)) if fe.get(name) in ("R", "G", "B") else 3
        return "displacement", {"scale": _num(fe, "scale", 0.0) * (scale[0] + scale[1]) / 2,
                                "x": channel("xChannelSelector"),
                                "y": channel("yChannelSelector")}, \
            [self.input(fe, "in", prims), self.input(fe, "in2", prims)]

    def _feTurbulence(self, fe, scale, prims, rect, vp):
        fx = fy = 0.0
        vals = parse_number_list(fe.get("baseFrequency"))
        if vals and len(vals) <= 2:
            a, b = (vals[0], vals[-1])
            if a >= 0 and b >= 0:
                fx, fy = a, b
        octaves = max(_num(fe, "numOctaves", 1.0), 0.0)
        seed = _num(fe, "seed", 0.0)
        return "turbulence", {"fx": fx, "fy": fy, "octaves": int(math.floor(octaves + 0.5)),
                              "seed": int(math.trunc(seed)),
                              "stitch": fe.get("stitchTiles") == "stitch",
                              "fractal": fe.get("type") == "fractalNoise"}, []

    def _lighting_color(self, fe):
        text = self.prop(fe, "lighting-color")
        if text is None:
            return WHITE[:3]
        if text.strip() == "currentColor":
            c = parse_color(self.inherited(fe, "color") or "black")
        else:
            c = parse_color(text)
            if c is None:
                self.warn("lighting-color '%s' does not parse; white is used" % text[:40])
                return WHITE[:3]
        return (c.r, c.g, c.b) if c is not None else BLACK[:3]

    def _light(self, fe):
        node = next((n for n in fe if n.tag in LIGHTS), None)
        if node is None:
            return None
        if node.tag == "feDistantLight":
            return ("distant", _num(node, "azimuth", 0.0), _num(node, "elevation", 0.0))
        xyz = tuple(_num(node, k, 0.0) for k in ("x", "y", "z"))
        if node.tag == "fePointLight":
            return ("point",) + xyz
        exp = _num(node, "specularExponent", 1.0)
        cone = parse_number(node.get("limitingConeAngle"))
        return ("spot",) + xyz + tuple(_num(node, k, 0.0) for k in
                                       ("pointsAtX", "pointsAtY", "pointsAtZ")) + \
            (exp if exp > 0 else 1.0, cone)

    def _feDiffuseLighting(self, fe, scale, prims, rect, vp):
        light = self._light(fe)
        if light is None:
            return _dummy() + ([],)
        return "diffuse", {"surface": _num(fe, "surfaceScale", 1.0),
                           "constant": _num(fe, "diffuseConstant", 1.0),
                           "color": self._lighting_color(fe), "light": light}, \
            [self.input(fe, "in", prims)]

    def _feSpecularLighting(self, fe, scale, prims, rect, vp):
        light = self._light(fe)
        exponent = _num(fe, "specularExponent", 1.0)
        if light is None or not 1.0 <= exponent <= 128.0:
            return _dummy() + ([],)
        return "specular", {"surface": _num(fe, "surfaceScale", 1.0),
                            "constant": _num(fe, "specularConstant", 1.0),
                            "exponent": exponent, "color": self._lighting_color(fe),
                            "light": light}, [self.input(fe, "in", prims)]

    def _feImage(self, fe, scale, prims, rect, vp):
        """What feImage draws, as scene nodes placed from the subregion's corner in user
        units: the referenced element (its own transform kept), or the image file fitted
        into the subregion's size by preserveAspectRatio. Nothing drawable: a dummy."""
        href = (fe.get("href") or fe.get("xlink:href") or "").strip()
        if href.startswith("#"):
            target = self.ids.get(href[1:])
            nodes = self.element_nodes(target) if target is not None else None
            if nodes is None:
                self.warn("feImage reference '%s' draws nothing" % href[:60])
                return _dummy() + ([],)
            return "image", {"nodes": nodes}, []
        if not href:
            self.warn("feImage without href skipped")
            return _dummy() + ([],)
        from .image_source import load_image
        pixels, msg = load_image(href, self.base_dir)
        if pixels is None:
            self.warn("feImage: %s" % msg)
            return _dummy() + ([],)
        ih, iw = pixels.shape[:2]
        box = (0.0, 0.0, rect[2], rect[3])
        place = fit_rect((float(iw), float(ih)), box, parse_aspect(fe.get("preserveAspectRatio")))
        smooth = (self.prop(fe, "image-rendering") or "").strip().lower() not in PIXELATED
        return "image", {"nodes": Group([Image(pixels, place, box, smooth=smooth)])}, []
