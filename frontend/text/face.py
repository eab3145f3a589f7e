"""One loaded font face: metrics, shaping and glyph outlines.

Input: a `FaceInfo` (file and face index). Output: a `Face` with
- the metrics resvg uses for layout, in font units (`upem`, `ascent`, `descent`, `x_height`,
  `underline_position`, `underline_thickness`, `line_through_position`, `subscript_offset`,
  `superscript_offset`), derived as usvg's `load_font` derives them;
- `shape(codepoints, rtl, features, variations)` -> a list of `ShapedGlyph` in visual order,
  advances and offsets in font units, clusters as code point indices (HarfBuzz, through
  uharfbuzz);
- `outline(glyph, variations)` -> (verbs, points) in font units, y up, read with fontTools'
  pens and cached per face, glyph and variation settings: a page of text pays for each
  distinct glyph's outline once, then only for placing it.
Raises `FaceError` (one line) when the file cannot be read as a font.
"""
from __future__ import annotations

import struct
from typing import NamedTuple

import numpy as np
import uharfbuzz as hb
from fontTools.pens.basePen import BasePen
from fontTools.ttLib import TTFont, TTLibError

from frontend.scene import Verb


class FaceError(Exception):
    pass


class ShapedGlyph(NamedTuple):
    gid: int
    cluster: int       # index of the glyph's first code point in the shaped text
    advance: int
    dx: int
    dy: int


class _OutlinePen(BasePen):
    """fontTools pen -> MOVE/LINE/QUAD/CUBIC/CLOSE verbs and points."""

    def __init__(self, glyph_set):
        super().__init__(glyph_set)
        self.verbs, self.points = [], []

    def _moveTo(self, p):
        self.verbs.append(Verb.MOVE)
        self.points.append(p)

    def _lineTo(self, p):
        self.verbs.append(Verb.LINE)
        self.points.append(p)

    def _qCurveToOne(self, p1, p2):
        self.verbs.append(Verb.QUAD)
        self.points += [p1, p2]

    def _curveToOne(self, p1, p2, p3):
        self.verbs.append(Verb.CUBIC)
        self.points += [p1, p2, p3]

    def _closePath(self):
        self.verbs.append(Verb.CLOSE)

    def _endPath(self):
        self.verbs.append(Verb.CLOSE)   # an open contour is filled as if closed


class Face:
    def __init__(self, info):
        self.info = info
        name = info.path.rsplit("/", 1)[-1]
        try:
            with open(info.path, "rb") as f:
                data = f.read()
            self.tt = TTFont(info.path, fontNumber=info.index, lazy=True)
            if "glyf" in self.tt:
                # glyf outlines are found by index: plain names spare decoding the post
                # table's names (a third of a font's load time)
                self.tt.setGlyphOrder(["g%d" % i for i in range(self.tt["maxp"].numGlyphs)])
            self.glyph_order = self.tt.getGlyphOrder()
            self._metrics(self.tt)
            self.hb_face = hb.Face(data, info.index)
            self._plain = hb.Font(self.hb_face)
        except (OSError, TTLibError, KeyError, AssertionError, ValueError, TypeError,
                IndexError, AttributeError) as exc:
            raise FaceError("font file '%s' cannot be read (%s); another font is used"
                            % (name, str(exc).split("\n")[0][:80] or type(exc).__name__)
                            ) from None
        self.axes = {a.axisTag: (a.minValue, a.defaultValue, a.maxValue)
                     for a in self.tt["fvar"].axes} if "fvar" in self.tt else {}
        self._hb_fonts: dict = {}
        self._glyph_sets: dict = {}
        self._outlines: dict = {}
        self.color = any(t in self.tt for t in ("SVG ", "CBDT", "COLR", "sbix"))
        self.color_glyphs: dict = {}     # frontend.text.color's caches
        self.color_docs: dict = {}

    def _metrics(self, tt) -> None:
        head, hhea = tt["head"], tt["hhea"]
        self.upem = head.unitsPerEm
        if not 16 <= self.upem <= 16384:
            raise ValueError("units per em %d out of range" % self.upem)
        os2 = tt["OS/2"] if "OS/2" in tt else None
        asc, desc = hhea.ascent, hhea.descent
        if os2 is not None and os2.fsSelection & (1 << 7):   # USE_TYPO_METRICS
            asc, desc = os2.sTypoAscender, os2.sTypoDescender
        elif asc == 0 and desc == 0 and os2 is not None:
            asc, desc = os2.sTypoAscender, os2.sTypoDescender
        self.ascent, self.descent = asc, desc
        xh = getattr(os2, "sxHeight", 0) if os2 is not None else 0
        self.x_height = xh if xh > 0 else round((asc - desc) * 0.45)
        self.line_through_position = (os2.yStrikeoutPosition if os2 is not None
                                      else self.x_height // 2)
        if "post" in tt:   # the header only: underlinePosition, underlineThickness
            pos, thick = struct.unpack_from(">hh", tt.reader["post"], 8)
            self.underline_position = pos
            self.underline_thickness = thick or self.upem // 12
        else:
            self.underline_position, self.underline_thickness = -self.upem // 9, self.upem // 12
        if os2 is not None:
            self.subscript_offset = os2.ySubscriptYOffset
            self.superscript_offset = os2.ySuperscriptYOffset
        else:   # usvg's defaults
            self.subscript_offset = round(self.upem / 0.2)
            self.superscript_offset = round(self.upem / 0.4)

    def has_char(self, char: str) -> bool:
        return self._plain.get_nominal_glyph(ord(char)) is not None

    def _axes_key(self, variations: tuple) -> tuple:
        """Only the axes this face has, clamped to their ranges."""
        out = []
        for tag, value in variations:
            if tag in self.axes:
                lo, _, hi = self.axes[tag]
                out.append((tag, min(max(value, lo), hi)))
        return tuple(sorted(dict(out).items()))

    def _hb_font(self, key: tuple):
        font = self._hb_fonts.get(key)
        if font is None:
            font = hb.Font(self.hb_face)
            if key:
                font.set_variations(dict(key))
            self._hb_fonts[key] = font
        return font

    def shape(self, codepoints: list[int], rtl: bool, features: dict,
              variations: tuple = ()) -> list[ShapedGlyph]:
        buf = hb.Buffer()
        buf.add_codepoints(codepoints)
        buf.guess_segment_properties()
        buf.direction = "rtl" if rtl else "ltr"
        hb.shape(self._hb_font(self._axes_key(variations)), buf, features)
        return [ShapedGlyph(i.codepoint, i.cluster, p.x_advance, p.x_offset, p.y_offset)
                for i, p in zip(buf.glyph_infos, buf.glyph_positions)]

    def outline(self, gid: int, variations: tuple = ()):
        """(verbs uint8, points (n, 2) float64) in font units, y up; empty for a blank."""
        key = self._axes_key(variations)
        hit = self._outlines.get((gid, key))
        if hit is not None:
            return hit
        pen = _OutlinePen(None)
        try:
            gs = self._glyph_sets.get(key)
            if gs is None:
                gs = self.tt.getGlyphSet(location=dict(key) if key else None)
                self._glyph_sets[key] = gs
            pen = _OutlinePen(gs)
            name = self.glyph_order[gid] if 0 <= gid < len(self.glyph_order) else None
            if name is not None and name in gs:
                gs[name].draw(pen)
        except (TTLibError, KeyError, IndexError, TypeError, ValueError, AttributeError,
                struct.error, AssertionError):
            pen.verbs, pen.points = [], []   # no outlines (a bitmap font) or a broken glyph
        out = (np.array(pen.verbs, np.uint8),
               np.array(pen.points, np.float64).reshape(-1, 2))
        self._outlines[(gid, key)] = out
        return out

