"""CSS colour values for SVG paint.

Input: one attribute or property value string (`#rgb`, `#rgba`, `#rrggbb`, `#rrggbbaa`,
`rgb()` / `rgba()` with integers, floats or percentages, `hsl()` / `hsla()`, `hwb()`, in
the comma form or CSS Color 4's space-and-slash form (`rgb(0 127 0 / 50%)`), hues in deg,
grad, rad or turn, `transparent`, the CSS named colours and CSS Color 4's system colours,
case-insensitive). Output: `parse_color(text)` returns a
`frontend.scene.Color` (straight sRGB floats in 0..1, the colour's own alpha in `a`) or None
when the text is not a colour. `currentColor` is not a colour here; the style layer handles it.
"""
from __future__ import annotations

import math
import re
from functools import lru_cache

from frontend.scene import Color

# The CSS Color 4 named colours, as 0xRRGGBB.
NAMED = {
    "aliceblue": 0xF0F8FF, "antiquewhite": 0xFAEBD7, "aqua": 0x00FFFF, "aquamarine": 0x7FFFD4,
    "azure": 0xF0FFFF, "beige": 0xF5F5DC, "bisque": 0xFFE4C4, "black": 0x000000,
    "blanchedalmond": 0xFFEBCD, "blue": 0x0000FF, "blueviolet": 0x8A2BE2, "brown": 0xA52A2A,
    "burlywood": 0xDEB887, "cadetblue": 0x5F9EA0, "chartreuse": 0x7FFF00,
    "chocolate": 0xD2691E, "coral": 0xFF7F50, "cornflowerblue": 0x6495ED,
    "cornsilk": 0xFFF8DC, "crimson": 0xDC143C, "cyan": 0x00FFFF, "darkblue": 0x00008B,
    "darkcyan": 0x008B8B, "darkgoldenrod": 0xB8860B, "darkgray": 0xA9A9A9,
    "darkgreen": 0x006400, "darkgrey": 0xA9A9A9, "darkkhaki": 0xBDB76B,
    "darkmagenta": 0x8B008B, "darkolivegreen": 0x556B2F, "darkorange": 0xFF8C00,
    "darkorchid": 0x9932CC, "darkred": 0x8B0000, "darksalmon": 0xE9967A,
    "darkseagreen": 0x8FBC8F, "darkslateblue": 0x483D8B, "darkslategray": 0x2F4F4F,
    "darkslategrey": 0x2F4F4F, "darkturquoise": 0x00CED1, "darkviolet": 0x9400D3,
    "deeppink": 0xFF1493, "deepskyblue": 0x00BFFF, "dimgray": 0x696969, "dimgrey": 0x696969,
    "dodgerblue": 0x1E90FF, "firebrick": 0xB22222, "floralwhite": 0xFFFAF0,
    "forestgreen": 0x228B22, "fuchsia": 0xFF00FF, "gainsboro": 0xDCDCDC,
    "ghostwhite": 0xF8F8FF, "gold": 0xFFD700, "goldenrod": 0xDAA520, "gray": 0x808080,
    "grey": 0x808080, "green": 0x008000, "greenyellow": 0xADFF2F, "honeydew": 0xF0FFF0,
    "hotpink": 0xFF69B4, "indianred": 0xCD5C5C, "indigo": 0x4B0082, "ivory": 0xFFFFF0,
    "khaki": 0xF0E68C, "lavender": 0xE6E6FA, "lavenderblush": 0xFFF0F5,
    "lawngreen": 0x7CFC00, "lemonchiffon": 0xFFFACD, "lightblue": 0xADD8E6,
    "lightcoral": 0xF08080, "lightcyan": 0xE0FFFF, "lightgoldenrodyellow": 0xFAFAD2,
    "lightgray": 0xD3D3D3, "lightgreen": 0x90EE90, "lightgrey": 0xD3D3D3,
    "lightpink": 0xFFB6C1, "lightsalmon": 0xFFA07A, "lightseagreen": 0x20B2AA,
    "lightskyblue": 0x87CEFA, "lightslategray": 0x778899, "lightslategrey": 0x778899,
    "lightsteelblue": 0xB0C4DE, "lightyellow": 0xFFFFE0, "lime": 0x00FF00,
    "limegreen": 0x32CD32, "linen": 0xFAF0E6, "magenta": 0xFF00FF, "maroon": 0x800000,
    "mediumaquamarine": 0x66CDAA, "mediumblue": 0x0000CD, "mediumorchid": 0xBA55D3,
    "mediumpurple": 0x9370DB, "mediumseagreen": 0x3CB371, "mediumslateblue": 0x7B68EE,
    "mediumspringgreen": 0x00FA9A, "mediumturquoise": 0x48D1CC,
    "mediumvioletred": 0xC71585, "midnightblue": 0x191970, "mintcream": 0xF5FFFA,
    "mistyrose": 0xFFE4E1, "moccasin": 0xFFE4B5, "navajowhite": 0xFFDEAD, "navy": 0x000080,
    "oldlace": 0xFDF5E6, "olive": 0x808000, "olivedrab": 0x6B8E23, "orange": 0xFFA500,
    "orangered": 0xFF4500, "orchid": 0xDA70D6, "palegoldenrod": 0xEEE8AA,
    "palegreen": 0x98FB98, "paleturquoise": 0xAFEEEE, "palevioletred": 0xDB7093,
    "papayawhip": 0xFFEFD5, "peachpuff": 0xFFDAB9, "peru": 0xCD853F, "pink": 0xFFC0CB,
    "plum": 0xDDA0DD, "powderblue": 0xB0E0E6, "purple": 0x800080,
    "rebeccapurple": 0x663399, "red": 0xFF0000, "rosybrown": 0xBC8F8F,
    "royalblue": 0x4169E1, "saddlebrown": 0x8B4513, "salmon": 0xFA8072,
    "sandybrown": 0xF4A460, "seagreen": 0x2E8B57, "seashell": 0xFFF5EE, "sienna": 0xA0522D,
    "silver": 0xC0C0C0, "skyblue": 0x87CEEB, "slateblue": 0x6A5ACD, "slategray": 0x708090,
    "slategrey": 0x708090, "snow": 0xFFFAFA, "springgreen": 0x00FF7F,
    "steelblue": 0x4682B4, "tan": 0xD2B48C, "teal": 0x008080, "thistle": 0xD8BFD8,
    "tomato": 0xFF6347, "turquoise": 0x40E0D0, "violet": 0xEE82EE, "wheat": 0xF5DEB3,
    "white": 0xFFFFFF, "whitesmoke": 0xF5F5F5, "yellow": 0xFFFF00,
    "yellowgreen": 0x9ACD32,
}

# CSS Color 4's system colours, with the values of a browser's light scheme (Chromium's),
# the deprecated ones mapped as the spec's appendix says (ActiveBorder -> ButtonBorder, ...)
SYSTEM = {
    "canvas": 0xFFFFFF, "canvastext": 0x000000, "linktext": 0x0000EE,
    "visitedtext": 0x551A8B, "activetext": 0xFF0000, "buttonface": 0xEFEFEF,
    "buttontext": 0x000000, "buttonborder": 0x767676, "field": 0xFFFFFF,
    "fieldtext": 0x000000, "highlight": 0x3399FF, "highlighttext": 0xFFFFFF,
    "selecteditem": 0x3399FF, "selecteditemtext": 0xFFFFFF, "mark": 0xFFFF00,
    "marktext": 0x000000, "graytext": 0x6D6D6D, "accentcolor": 0x0075FF,
    "accentcolortext": 0xFFFFFF,
}
SYSTEM.update({old: SYSTEM[new] for old, new in (
    ("activeborder", "buttonborder"), ("activecaption", "canvas"),
    ("appworkspace", "canvas"), ("background", "canvas"), ("buttonhighlight", "buttonface"),
    ("buttonshadow", "buttonface"), ("captiontext", "canvastext"),
    ("inactiveborder", "buttonborder"), ("inactivecaption", "canvas"),
    ("inactivecaptiontext", "graytext"), ("infobackground", "canvas"),
    ("infotext", "canvastext"), ("menu", "canvas"), ("menutext", "canvastext"),
    ("scrollbar", "canvas"), ("threeddarkshadow", "buttonborder"),
    ("threedface", "buttonface"), ("threedhighlight", "buttonborder"),
    ("threedlightshadow", "buttonborder"), ("threedshadow", "buttonborder"),
    ("window", "canvas"), ("windowframe", "buttonborder"), ("windowtext", "canvastext"))})
_HUE = {"": 1.0, "deg": 1.0, "grad": 0.9, "rad": 180.0 / math.pi, "turn": 360.0}

_HEX = re.compile(r"#([0-9a-fA-F]+)")
_FUNC = re.compile(r"(rgba?|hsla?|hwb)\(\s*([^()]*?)\s*\)", re.I)
_NUM = r"[+-]?(?:\d+\.?\d*|\.\d+)(?:[eE][+-]?\d+)?"
_ARG = re.compile(r"(%s)(%%|deg|grad|rad|turn)?" % _NUM, re.I)


def _clamp01(v: float) -> float:
    return 0.0 if v < 0.0 else 1.0 if v > 1.0 else v


def _hex(digits: str) -> Color | None:
    n = len(digits)
    if n not in (3, 4, 6, 8):
        return None
    v = int(digits, 16)
    if n == 6:   # the common #rrggbb, without the general case's lists
        return Color((v >> 16) / 255.0, ((v >> 8) & 255) / 255.0, (v & 255) / 255.0, 1.0)
    if n < 6:   # #rgb(a): each digit doubled, 0xf -> 0xff
        vals = [((v >> (4 * i)) & 15) * 17 for i in range(n - 1, -1, -1)]
    else:
        vals = [(v >> (8 * i)) & 255 for i in range(n // 2 - 1, -1, -1)]
    a = vals[3] / 255.0 if len(vals) == 4 else 1.0
    return Color(vals[0] / 255.0, vals[1] / 255.0, vals[2] / 255.0, a)


def _split_args(body: str) -> list[tuple[float, str]] | None:
    """Split `a, b, c[, d]` or the CSS 4 `a b c [/ d]` form into (number, unit) pairs."""
    parts = [p for p in re.split(r"\s*[,/]\s*|\s+", body) if p]
    out = []
    for p in parts:
        m = _ARG.fullmatch(p)
        if not m:
            return None
        v = float(m.group(1))
        if not math.isfinite(v):
            return None
        out.append((v, (m.group(2) or "").lower()))
    return out if len(out) in (3, 4) else None


def _alpha(arg: tuple[float, str]) -> float:
    v, unit = arg
    return _clamp01(v / 100.0 if unit == "%" else v)


def _hsl_to_rgb(h: float, s: float, lum: float) -> tuple[float, float, float]:
    """CSS Color 4's hsl-to-rgb: h in degrees, s and l in 0..1."""
    h = (h % 360.0) / 30.0   # 30 degrees per step of the 12-step wheel used below

    def f(n: float) -> float:
        k = (n + h) % 12.0
        a = s * min(lum, 1.0 - lum)
        return lum - a * max(-1.0, min(k - 3.0, 9.0 - k, 1.0))
    return f(0.0), f(8.0), f(4.0)


def _func(name: str, body: str) -> Color | None:
    args = _split_args(body)
    if args is None:
        return None
    a = _alpha(args[3]) if len(args) == 4 else 1.0
    if name.startswith("rgb"):
        # A percentage is of 255; plain numbers are 0..255 (floats allowed, then clamped).
        rgb = [_clamp01(v / 100.0 if u == "%" else v / 255.0) for v, u in args[:3]]
        if any(u not in ("", "%") for _, u in args[:3]):
            return None
        return Color(rgb[0], rgb[1], rgb[2], a)
    (h, hu), (s, su), (lum, lu) = args[:3]
    if hu == "%" or su not in ("", "%") or lu not in ("", "%"):
        return None
    h *= _HUE[hu]
    # S and L (W and B) are percentages; resvg also accepts bare numbers as percentages.
    s, lum = _clamp01(s / 100.0), _clamp01(lum / 100.0)
    if name == "hwb":   # CSS Color 4: the pure hue scaled by 1 - W - B, plus W
        if s + lum >= 1.0:
            grey = s / (s + lum)
            return Color(grey, grey, grey, a)
        r, g, b = (c * (1.0 - s - lum) + s for c in _hsl_to_rgb(h, 1.0, 0.5))
        return Color(_clamp01(r), _clamp01(g), _clamp01(b), a)
    r, g, b = _hsl_to_rgb(h, s, lum)
    return Color(_clamp01(r), _clamp01(g), _clamp01(b), a)


@lru_cache(maxsize=4096)   # documents repeat a few colours thousands of times
def parse_color(text: str) -> Color | None:
    """A CSS colour, or None when `text` is not one."""
    t = text.strip()
    if not t:
        return None
    m = _HEX.fullmatch(t)
    if m:
        return _hex(m.group(1))
    m = _FUNC.fullmatch(t)
    if m:
        return _func(m.group(1).lower(), m.group(2))
    low = t.lower()
    if low == "transparent":
        return Color(0.0, 0.0, 0.0, 0.0)
    rgb = NAMED.get(low, SYSTEM.get(low))
    if rgb is None:
        return None
    return Color(((rgb >> 16) & 255) / 255.0, ((rgb >> 8) & 255) / 255.0, (rgb & 255) / 255.0)
