"""frontend.text.glyf (TrueType outlines read from loca and glyf) against its naive twin,
fontTools' glyph set drawn into frontend.text.pen's pen, glyph by glyph and value by value;
and the face's metrics and axes, read with struct, against fontTools' tables."""
from __future__ import annotations

import numpy as np
import pytest
from fontTools.ttLib import TTFont

from frontend.text.face import Face
from frontend.text.glyf import GlyfReader, Unsupported
from frontend.text.pen import OutlinePen
from frontend.text.sfnt import read_faces, table_directory

from .shared_data import FONTS, require

# every glyph of these: plain Latin, composites with scaled components (Noto Sans, Source
# Sans Pro), Arabic (Amiri), Devanagari, a CJK font's first glyphs and a variable font
WHOLE = ["NotoMono-Regular.ttf", "NotoSans-Regular.ttf", "SourceSansPro-Regular.ttf",
         "Amiri-Regular.ttf", "NotoSansDevanagari-Regular.ttf", "RobotoFlex.subset.ttf",
         "Yellowtail-Regular.ttf"]


def _fonttools(path: str):
    tt = TTFont(path, lazy=True)
    tt.setGlyphOrder(["g%d" % i for i in range(tt["maxp"].numGlyphs)])
    return tt, tt.getGlyphSet()


def _pen(gs, gid: int) -> tuple:
    pen = OutlinePen(gs)
    gs["g%d" % gid].draw(pen)
    return (np.array(pen.verbs, np.uint8), np.array(pen.points, np.float64).reshape(-1, 2))


@pytest.mark.parametrize("font", WHOLE)
def test_glyf_reader_matches_fonttools_pen_for_every_glyph(font):
    require(FONTS)
    path = str(FONTS / font)
    data = open(path, "rb").read()
    tt, gs = _fonttools(path)
    n = tt["maxp"].numGlyphs
    reader = GlyfReader(data, table_directory(data, 0), n, tt["head"].indexToLocFormat == 1,
                        tt["hhea"].numberOfHMetrics)
    read = left = 0
    for gid in range(min(n, 4000)):
        want_v, want_p = _pen(gs, gid)
        try:
            verbs, points = reader.outline(gid)
        except Unsupported:
            left += 1
            continue
        got_v = np.array(verbs, np.uint8)
        got_p = np.array(points, np.float64).reshape(-1, 2)
        assert np.array_equal(got_v, want_v), (font, gid)
        assert np.array_equal(got_p, want_p), (font, gid)
        assert not reader.blank(gid) or len(want_v) == 0, (font, gid)
        read += 1
    assert left == 0


@pytest.mark.parametrize("font", ["NotoSans-Regular.ttf", "SourceSansPro-Regular.ttf",
                                  "CFF-and-SBIX.otf", "RobotoFlex.subset.ttf"])
def test_face_outlines_are_fonttools_outlines(font):
    """Through the face: the reader where it can, fontTools for the rest (components of
    components, CFF, variations), the same outlines either way."""
    require(FONTS)
    path = str(FONTS / font)
    face = Face(read_faces(path)[0])
    tt, gs = _fonttools(path) if "glyf" in TTFont(path, lazy=True) else (None, None)
    if gs is None:
        tt = TTFont(path, lazy=True)
        gs = tt.getGlyphSet()
    order = tt.getGlyphOrder()
    for gid in range(min(len(order), 1500)):
        pen = OutlinePen(gs)
        gs[order[gid]].draw(pen)
        verbs, points = face.outline(gid)
        assert np.array_equal(verbs, np.array(pen.verbs, np.uint8)), (font, gid)
        assert np.array_equal(points, np.array(pen.points, np.float64).reshape(-1, 2))
    if face.axes:   # a varied location: fontTools' glyph set at that location
        tag, (lo, _, hi) = next(iter(face.axes.items()))
        at = ((tag, (lo + hi) / 2),)
        gs = tt.getGlyphSet(location=dict(at))
        for gid in range(1, min(len(order), 60)):
            pen = OutlinePen(gs)
            gs[order[gid]].draw(pen)
            assert np.array_equal(face.outline(gid, at)[1],
                                  np.array(pen.points, np.float64).reshape(-1, 2))


@pytest.mark.parametrize("font", ["NotoSans-Regular.ttf", "NotoMono-Regular.ttf",
                                  "CFF-and-SBIX.otf", "RobotoFlex.subset.ttf",
                                  "NotoColorEmojiCBDT.subset.ttf", "Amiri-Regular.ttf"])
def test_face_metrics_and_axes_are_the_tables_fields(font):
    require(FONTS)
    path = str(FONTS / font)
    face = Face(read_faces(path)[0])
    tt = TTFont(path, lazy=True)
    os2, hhea = tt["OS/2"], tt["hhea"]
    assert face.upem == tt["head"].unitsPerEm
    assert face.num_glyphs == tt["maxp"].numGlyphs
    typo = bool(os2.fsSelection & (1 << 7)) or (hhea.ascent == 0 and hhea.descent == 0)
    assert (face.ascent, face.descent) == ((os2.sTypoAscender, os2.sTypoDescender) if typo
                                           else (hhea.ascent, hhea.descent))
    xh = getattr(os2, "sxHeight", 0)
    assert face.x_height == (xh if xh > 0 else round((face.ascent - face.descent) * 0.45))
    assert face.line_through_position == os2.yStrikeoutPosition
    assert face.underline_position == tt["post"].underlinePosition
    assert face.underline_thickness == (tt["post"].underlineThickness or face.upem // 12)
    assert (face.subscript_offset, face.superscript_offset) == (os2.ySubscriptYOffset,
                                                                 os2.ySuperscriptYOffset)
    want = ({a.axisTag: (a.minValue, a.defaultValue, a.maxValue) for a in tt["fvar"].axes}
            if "fvar" in tt else {})
    assert face.axes == want
    assert face.color == any(t in tt for t in ("SVG ", "CBDT", "COLR", "sbix"))


def test_a_glyph_cut_short_is_left_to_fonttools_and_does_not_raise(tmp_path):
    """glyf data that ends inside a glyph: the reader raises, the face falls back (fontTools
    finds the glyph broken too: an empty outline), no traceback."""
    require(FONTS)
    src = FONTS / "NotoMono-Regular.ttf"
    data = bytearray(src.read_bytes())
    tt = TTFont(str(src), lazy=True)
    loca = tt["loca"]
    gid = next(g for g in range(1, len(loca) - 1) if loca[g + 1] - loca[g] > 40)
    glyf_at = tt.reader.tables["glyf"].offset
    # the glyph's point count (its last contour end) made far larger than its data
    at = glyf_at + loca[gid] + 10
    n = int.from_bytes(data[at - 10:at - 8], "big", signed=True)
    data[at + 2 * (n - 1):at + 2 * n] = (60000).to_bytes(2, "big")
    bad = tmp_path / "bad.ttf"
    bad.write_bytes(bytes(data))
    reader = GlyfReader(bytes(data), table_directory(bytes(data), 0), tt["maxp"].numGlyphs,
                        tt["head"].indexToLocFormat == 1, tt["hhea"].numberOfHMetrics)
    with pytest.raises((ValueError, IndexError)):
        reader.outline(gid)
    face = Face(read_faces(str(bad))[0])
    verbs, points = face.outline(gid)
    assert verbs.dtype == np.uint8 and points.shape[1] == 2


def test_plain_truetype_text_never_imports_fonttools():
    """Shaping, metrics and outlines of a TrueType font need no fontTools (a fresh process
    renders a line of text and reports what it imported)."""
    import subprocess
    import sys
    require(FONTS)
    code = (
        "import sys\n"
        "from frontend.api import render_svg\n"
        "svg = (b'<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"120\" height=\"40\">'\n"
        "       b'<text x=\"4\" y=\"30\" font-family=\"Noto Sans\" font-size=\"20\">'\n"
        "       b'Kerning \\xc3\\xa9t\\xc3\\xa9</text></svg>')\n"
        "img = render_svg(svg, font_dirs=[sys.argv[1]], system_fonts=False)\n"
        "assert img[..., 3].max() > 0\n"
        "print(sorted(m for m in sys.modules if m.split('.')[0] == 'fontTools'))\n")
    out = subprocess.run([sys.executable, "-c", code, str(FONTS)], capture_output=True,
                         text=True, timeout=600)
    assert out.returncode == 0, out.stderr[-2000:]
    assert out.stdout.strip().splitlines()[-1] == "[]"
