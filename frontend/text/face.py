"""One loaded font face: metrics, shaping and glyph outlines.

Input: a `FaceInfo` (file and face index). Output: a `Face` with
- the metrics resvg uses for layout, in font units (`upem`, `ascent`, `descent`, `x_height`,
  `underline_position`, `underline_thickness`, `line_through_position`, `subscript_offset`,
  `superscript_offset`), derived as usvg's `load_font` derives them;
- `shape(codepoints, rtl, features, variations)` -> a list of `ShapedGlyph` in visual order,
  advances and offsets in font units, clusters as code point indices (HarfBuzz, through
  uharfbuzz);
- `outline(glyph, variations)` -> (verbs, points) in font units, y up, cached per face,
  glyph and variation settings: a page of text pays for each distinct glyph's outline
  once, then only for placing it. TrueType outlines at the font's default location are
  read by frontend.text.glyf; the rest (CFF, a variable font's other locations, what that
  reader leaves) are drawn by fontTools' glyph set (frontend.text.pen), the same verbs and
  points for what both read;
- `tables` (the table directory) and `tt` (the font as fontTools reads it, opened on first
  use: only colour glyphs and the outlines above need it), `glyph_order`.
The metrics and variation axes are read from the tables' bytes (struct), not through
fontTools: a document in plain TrueType fonts never imports it.
Raises `FaceError` (one line) when the file cannot be read as a font.
"""
from __future__ import annotations

import struct
from typing import NamedTuple

import numpy as np
import uharfbuzz as hb

from .glyf import GlyfReader, Unsupported
from .sfnt import table_directory


class FaceError(Exception):
    pass


class ShapedGlyph(NamedTuple):
    gid: int
    cluster: int       # index of the glyph's first code point in the shaped text
    advance: int
    dx: int
    dy: int


class Face:
    def __init__(self, info):
        self.info = info
        name = info.path.rsplit("/", 1)[-1]
        try:
            with open(info.path, "rb") as f:
                data = f.read()
            self.tables = table_directory(data, info.index)
            self._metrics(data, self.tables)
            self.axes = _axes(data, self.tables)
            self._glyf = (GlyfReader(data, self.tables, self.num_glyphs, self._loca_long,
                                     self._h_metrics)
                          if b"glyf" in self.tables and b"loca" in self.tables else None)
            self.hb_face = hb.Face(data, info.index)
            self._plain = hb.Font(self.hb_face)
        except (OSError, KeyError, ValueError, TypeError, IndexError, struct.error) as exc:
            raise FaceError(_unreadable(name, exc)) from None
        self._tt = None
        self._hb_fonts: dict = {}
        self._glyph_sets: dict = {}
        self._outlines: dict = {}
        self.color = any(t in self.tables for t in (b"SVG ", b"CBDT", b"COLR", b"sbix"))
        self.color_glyphs: dict = {}     # frontend.text.color's caches
        self.color_docs: dict = {}

    @property
    def tt(self):
        """The font as fontTools reads it (colour tables, CFF and varied outlines), opened
        on first use: plain TrueType text never needs it."""
        if self._tt is None:
            from fontTools.ttLib import TTFont
            tt = TTFont(self.info.path, fontNumber=self.info.index, lazy=True)
            if b"glyf" in self.tables:
                # glyf outlines are found by index: plain names spare decoding the post
                # table's names (a third of a font's load time)
                tt.setGlyphOrder(["g%d" % i for i in range(self.num_glyphs)])
            self._tt = tt
        return self._tt

    @property
    def glyph_order(self) -> list:
        return self.tt.getGlyphOrder()

    def _metrics(self, data: bytes, tables: dict) -> None:
        """The metrics usvg's load_font derives, from the head, hhea, maxp, OS/2 and post
        tables' fields (OpenType's offsets)."""
        def table(tag: bytes, size: int):
            if tag not in tables:
                return None
            off, length = tables[tag]
            if length < size:
                raise ValueError("%s table too short" % tag.decode("latin-1").strip())
            return off
        head, hhea, maxp = table(b"head", 54), table(b"hhea", 36), table(b"maxp", 6)
        if head is None or hhea is None or maxp is None:
            raise KeyError("no %s table" % ("head" if head is None else
                                            "hhea" if hhea is None else "maxp"))
        self.upem = struct.unpack_from(">H", data, head + 18)[0]
        if not 16 <= self.upem <= 16384:
            raise ValueError("units per em %d out of range" % self.upem)
        self._loca_long = struct.unpack_from(">h", data, head + 50)[0] == 1
        asc, desc = struct.unpack_from(">hh", data, hhea + 4)
        self._h_metrics = struct.unpack_from(">H", data, hhea + 34)[0]
        self.num_glyphs = struct.unpack_from(">H", data, maxp + 4)[0]
        os2 = table(b"OS/2", 78)
        if os2 is not None:
            (version,) = struct.unpack_from(">H", data, os2)
            sub_y, = struct.unpack_from(">h", data, os2 + 16)
            super_y, _, strike_y = struct.unpack_from(">hhh", data, os2 + 24)
            (selection,) = struct.unpack_from(">H", data, os2 + 62)
            typo_asc, typo_desc = struct.unpack_from(">hh", data, os2 + 68)
            xh = (struct.unpack_from(">h", data, os2 + 86)[0]
                  if version >= 2 and tables[b"OS/2"][1] >= 88 else 0)
            if selection & (1 << 7):   # USE_TYPO_METRICS
                asc, desc = typo_asc, typo_desc
            elif asc == 0 and desc == 0:
                asc, desc = typo_asc, typo_desc
        self.ascent, self.descent = asc, desc
        self.x_height = xh if os2 is not None and xh > 0 else round((asc - desc) * 0.45)
        self.line_through_position = strike_y if os2 is not None else self.x_height // 2
        post = table(b"post", 12)
        if post is not None:   # the header only: underlinePosition, underlineThickness
            pos, thick = struct.unpack_from(">hh", data, post + 8)
            self.underline_position = pos
            self.underline_thickness = thick or self.upem // 12
        else:
            self.underline_position, self.underline_thickness = -self.upem // 9, self.upem // 12
        if os2 is not None:
            self.subscript_offset = sub_y
            self.superscript_offset = super_y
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
        got = None
        if self._glyf is not None and not key:
            try:
                got = self._glyf.outline(gid)
            except (Unsupported, ValueError, IndexError, struct.error):
                pass   # fontTools reads it (or finds it broken)
        verbs, points = got if got is not None else self._pen_outline(gid, key)
        out = (np.array(verbs, np.uint8), np.array(points, np.float64).reshape(-1, 2))
        self._outlines[(gid, key)] = out
        return out

    def _pen_outline(self, gid: int, key: tuple) -> tuple:
        """The glyph drawn by fontTools' glyph set (CFF, varied or unusual glyf outlines)."""
        from fontTools.ttLib import TTLibError

        from .pen import OutlinePen
        pen = OutlinePen(None)
        try:
            gs = self._glyph_sets.get(key)
            if gs is None:
                gs = self.tt.getGlyphSet(location=dict(key) if key else None)
                self._glyph_sets[key] = gs
            pen = OutlinePen(gs)
            order = self.glyph_order
            name = order[gid] if 0 <= gid < len(order) else None
            if name is not None and name in gs:
                gs[name].draw(pen)
        except (TTLibError, KeyError, IndexError, TypeError, ValueError, AttributeError,
                struct.error, AssertionError):
            pen.verbs, pen.points = [], []   # no outlines (a bitmap font) or a broken glyph
        return pen.verbs, pen.points


def _unreadable(name: str, exc: Exception) -> str:
    return ("font file '%s' cannot be read (%s); another font is used"
            % (name, str(exc).split("\n")[0][:80] or type(exc).__name__))


def _axes(data: bytes, tables: dict) -> dict:
    """fvar's axes: tag -> (min, default, max), as fontTools reads them (16.16 fixed)."""
    if b"fvar" not in tables:
        return {}
    off, length = tables[b"fvar"]
    if length < 16:
        raise ValueError("fvar table too short")
    axes_at, _, count, size = struct.unpack_from(">HHHH", data, off + 4)
    if axes_at + count * size > length or size < 20:
        raise ValueError("fvar axes run past the table")
    out = {}
    for i in range(count):
        tag, lo, default, hi = struct.unpack_from(">4siii", data, off + axes_at + i * size)
        out[tag.decode("latin-1")] = (lo / 65536, default / 65536, hi / 65536)
    return out
