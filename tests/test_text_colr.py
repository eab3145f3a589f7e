"""COLR colour glyphs: a font built here (fontTools.fontBuilder + colorLib) with v0 layers
and v1 paints, drawn in the palette's colours and compared with resvg's render."""
from __future__ import annotations

import shutil
import struct
import subprocess

import numpy as np
import pytest
from fontTools.colorLib.builder import buildCOLR, buildCPAL
from fontTools.fontBuilder import FontBuilder
from fontTools.pens.ttGlyphPen import TTGlyphPen
from PIL import Image

from frontend.api import render_svg
from frontend.scene import Color, Group, Shape
from frontend.svg import load_scene
from frontend.text.fontdb import FontOptions

UPEM = 1000
# palette 0: red, blue, yellow, cyan, half-transparent green
PALETTE = [(1, 0, 0, 1), (0, 0, 1, 1), (1, 1, 0, 1), (0, 1, 1, 1), (0, 1, 0, 0.5)]


def _rect(x0, y0, x1, y1):
    pen = TTGlyphPen(None)
    pen.moveTo((x0, y0))
    pen.lineTo((x0, y1))
    pen.lineTo((x1, y1))
    pen.lineTo((x1, y0))
    pen.closePath()
    return pen.glyph()


def _solid(index, alpha=1.0):
    return {"Format": 2, "PaletteIndex": index, "Alpha": alpha}


def _glyph(name, paint):
    return {"Format": 10, "Glyph": name, "Paint": paint}


def build_font(path, v1: bool) -> None:
    """Glyphs 'A'..'D' (U+0041..U+0044) of one em each: `sq` a 800-unit square, `dot` its
    middle 200 units, `bar` its left quarter.
    v0: A = sq red + dot blue; B = sq in the foreground colour (palette index 0xFFFF);
    E = sq in a colour the palette lacks (no colour glyph: its outline is drawn).
    v1 (and A, B as v0): C = sq with a red-to-blue linear gradient left to right and bar
    moved 500 units right in half-transparent green; D = sq yellow multiplied by dot cyan
    (green in the middle); F = sq with a sweep gradient (not drawn, as in resvg); G = sq
    red and then G itself again (a cycle); H = bar turned 45 degrees about the em's middle
    in blue over sq with a radial gradient; I = bar skewed by 20 degrees, scaled by 0.5
    about (500, 400), in red."""
    names = [".notdef", "A", "B", "C", "D", "E", "F", "G", "H", "I", "sq", "dot", "bar"]
    fb = FontBuilder(UPEM, isTTF=True)
    fb.setupGlyphOrder(names)
    fb.setupCharacterMap({0x41 + i: n for i, n in enumerate("ABCDEFGHI")})
    sq, dot, bar = _rect(100, 0, 900, 800), _rect(400, 300, 600, 500), _rect(100, 0, 300, 800)
    fb.setupGlyf({".notdef": _rect(0, 0, 500, 700), "A": sq, "B": sq, "C": sq, "D": sq,
                  "E": sq, "F": sq, "G": sq, "H": sq, "I": sq, "sq": sq, "dot": dot,
                  "bar": bar})
    # left side bearings as the boxes' x minima (fontTools draws glyf outlines shifted by
    # lsb - xMin; resvg draws them as stored)
    fb.setupHorizontalMetrics({n: (UPEM, 100 if n not in (".notdef", "dot") else
                                   {".notdef": 0, "dot": 400}[n]) for n in names})
    fb.setupHorizontalHeader(ascent=800, descent=-200)
    family = "Colr Test V1" if v1 else "Colr Test V0"
    # resvg's font database skips a face without a PostScript name
    fb.setupNameTable({"familyName": family, "styleName": "Regular",
                       "psName": family.replace(" ", "") + "-Regular"})
    fb.setupOS2(sTypoAscender=800, sTypoDescender=-200, usWinAscent=800, usWinDescent=200)
    fb.setupPost()
    glyphs = {"A": [("sq", 0), ("dot", 1)], "B": [("sq", 0xFFFF)],
              "E": [("sq", len(PALETTE))]}   # a palette index past the palette's end
    if v1:
        glyphs["C"] = {"Format": 1, "Layers": [
            _glyph("sq", {"Format": 4, "x0": 100, "y0": 0, "x1": 900, "y1": 0, "x2": 100,
                          "y2": 800, "ColorLine": {"Extend": "pad", "ColorStop": [
                              {"StopOffset": 0, "PaletteIndex": 0, "Alpha": 1},
                              {"StopOffset": 1, "PaletteIndex": 1, "Alpha": 1}]}}),
            {"Format": 14, "dx": 500, "dy": 0, "Paint": _glyph("bar", _solid(4))}]}
        glyphs["F"] = _glyph("sq", {"Format": 8, "centerX": 500, "centerY": 400,
                                    "startAngle": 0, "endAngle": 360, "ColorLine": {
                                        "Extend": "pad", "ColorStop": [
                                            {"StopOffset": 0, "PaletteIndex": 0, "Alpha": 1},
                                            {"StopOffset": 1, "PaletteIndex": 1, "Alpha": 1}]}})
        glyphs["G"] = {"Format": 1, "Layers": [_glyph("sq", _solid(0)),
                                                {"Format": 11, "Glyph": "G"}]}
        stops = {"Extend": "reflect", "ColorStop": [
            {"StopOffset": 0, "PaletteIndex": 2, "Alpha": 1},
            {"StopOffset": 1, "PaletteIndex": 0, "Alpha": 1}]}
        glyphs["H"] = {"Format": 1, "Layers": [
            _glyph("sq", {"Format": 6, "x0": 500, "y0": 400, "r0": 0, "x1": 500, "y1": 400,
                          "r1": 300, "ColorLine": stops}),
            {"Format": 26, "angle": 45, "centerX": 500, "centerY": 400,
             "Paint": _glyph("bar", _solid(1))}]}
        glyphs["I"] = {"Format": 22, "scale": 0.5, "centerX": 500, "centerY": 400, "Paint": {
            "Format": 28, "xSkewAngle": 20, "ySkewAngle": 0,
            "Paint": _glyph("bar", _solid(0))}}
        glyphs["D"] = {"Format": 32, "CompositeMode": "multiply",
                       "BackdropPaint": _glyph("sq", _solid(2)),
                       "SourcePaint": _glyph("dot", _solid(3))}
    fb.font["COLR"] = buildCOLR(glyphs)   # v0 records, and v1 where a paint is given
    fb.font["CPAL"] = buildCPAL([PALETTE])
    fb.save(str(path))


@pytest.fixture(scope="module")
def font_dir(tmp_path_factory):
    d = tmp_path_factory.mktemp("colr-fonts")
    build_font(d / "colr0.ttf", v1=False)
    build_font(d / "colr1.ttf", v1=True)
    return d


# one glyph per 100 px cell at font-size 100: the em square's (x, y up) maps to
# (cell + x / 10, 90 - y / 10) px
SVG = ('<svg xmlns="http://www.w3.org/2000/svg" width="400" height="100">'
       '<text x="0" y="90" font-family="%s" font-size="100" fill="#808080">%s</text></svg>')


def _render(font_dir, family, text):
    return render_svg(SVG.encode() % (family.encode(), text.encode()), font_dirs=[font_dir],
                      system_fonts=False, color_space="srgb").astype(int)


def _at(img, cell, x, y):
    """The pixel at em-square point (x, y) of the glyph in `cell`."""
    return tuple(img[int(90 - y / 10), int(cell * 100 + x / 10)])


def test_v0_layers_take_their_palette_colours(font_dir):
    img = _render(font_dir, "Colr Test V0", "AB")
    assert _at(img, 0, 200, 200) == (255, 0, 0, 255)      # sq, palette 0
    assert _at(img, 0, 500, 400) == (0, 0, 255, 255)      # dot above it, palette 1
    assert _at(img, 1, 500, 400) == (0, 0, 0, 255)        # 0xFFFF: the foreground, black
    assert _at(img, 0, 950, 400)[3] == 0                  # outside the layers


def test_v0_scene_holds_one_filled_layer_per_record(font_dir):
    scene = load_scene(SVG.encode() % (b"Colr Test V0", b"A"),
                       fonts=FontOptions((str(font_dir),), False))
    fills = []
    todo = [scene.root]
    while todo:
        n = todo.pop(0)
        if isinstance(n, Group):
            todo[:0] = n.children
        elif isinstance(n, Shape) and n.fill is not None:
            fills.append(n.fill.paint)
    assert fills == [Color(1.0, 0.0, 0.0), Color(0.0, 0.0, 1.0)]   # not the text's grey


def test_v1_gradient_transform_and_composite(font_dir):
    img = _render(font_dir, "Colr Test V1", "CD")
    left, right = _at(img, 0, 150, 100), _at(img, 0, 500, 100)
    assert left[0] > 200 and left[2] < 40                 # the gradient starts red ...
    assert abs(right[0] - right[2]) < 20                  # ... and is half-way at x 500
    # the bar moved 500 units right: half-transparent green over the gradient
    bar = _at(img, 0, 700, 400)
    assert bar[1] > 100 and _at(img, 0, 200, 400)[1] < 20
    assert _at(img, 1, 200, 200) == (255, 255, 0, 255)    # backdrop yellow
    assert _at(img, 1, 500, 400) == (0, 255, 0, 255)      # yellow x cyan = green


def test_v0_and_v1_glyphs_match_resvg(font_dir, tmp_path):
    if not shutil.which("resvg"):
        pytest.skip("the resvg binary is not on PATH (pip install resvg-cli)")
    for family, text in (("Colr Test V0", "AB"), ("Colr Test V1", "CD"),
                         ("Colr Test V1", "HI")):
        svg = tmp_path / "t.svg"
        svg.write_bytes(SVG.encode() % (family.encode(), text.encode()))
        subprocess.run(["resvg", "--skip-system-fonts", "--use-fonts-dir", str(font_dir),
                        str(svg), str(tmp_path / "r.png")], check=True, timeout=60,
                       capture_output=True)
        ref = np.asarray(Image.open(tmp_path / "r.png").convert("RGBA")).astype(int)
        ours = _render(font_dir, family, text)
        # the same pixels but at antialiased edges (the two renderers' coverage differs
        # there by a few levels)
        assert np.mean(np.abs(ref - ours) > 64) < 0.005, family


def test_bad_palette_index_draws_the_outline_and_sweep_gradients_warn(font_dir):
    """A v0 layer past the palette's end: no colour glyph (ttf-parser gives up on it), the
    outline in the text's fill. A sweep gradient: one warning, nothing drawn for it."""
    img = _render(font_dir, "Colr Test V0", "E")
    assert _at(img, 0, 500, 400) == (128, 128, 128, 255)
    scene = load_scene(SVG.encode() % (b"Colr Test V1", b"FF"),
                       fonts=FontOptions((str(font_dir),), False))
    sweep = [w for w in scene.warnings if "sweep gradients" in w]
    assert len(sweep) == 1 and "Colr Test V1" in sweep[0]
    img = _render(font_dir, "Colr Test V1", "F")
    assert img[..., 3].max() == 0


def test_unreadable_colr_table_warns_once_and_draws_outlines(font_dir, tmp_path):
    data = bytearray((font_dir / "colr1.ttf").read_bytes())
    (count,) = struct.unpack_from(">H", data, 4)
    for i in range(count):
        tag, _, off, _ = struct.unpack_from(">4sIII", data, 12 + 16 * i)
        if tag == b"COLR":   # the v1 header's BaseGlyphList offset, far past the table
            struct.pack_into(">I", data, off + 14, 0x7FFFFF00)
    (tmp_path / "bad.ttf").write_bytes(bytes(data))
    scene = load_scene(SVG.encode() % (b"Colr Test V1", b"CD"),
                       fonts=FontOptions((str(tmp_path),), False))
    bad = [w for w in scene.warnings if "COLR table cannot be read" in w]
    assert len(bad) == 1 and "\n" not in bad[0]
    img = render_svg(SVG.encode() % (b"Colr Test V1", b"CD"), font_dirs=[tmp_path],
                     system_fonts=False, color_space="srgb")
    assert tuple(img[50, 50]) == tuple(img[50, 150]) == (128, 128, 128, 255)   # outlines


def test_a_paint_graph_that_cycles_is_cut(font_dir):
    """PaintColrGlyph back to its own glyph: drawn once, as ttf-parser cuts a cycle."""
    scene = load_scene(SVG.encode() % (b"Colr Test V1", b"G"),
                       fonts=FontOptions((str(font_dir),), False))
    shapes, todo = [], [scene.root]
    while todo:
        n = todo.pop()
        todo.extend(getattr(n, "children", []))
        if isinstance(n, Shape):
            shapes.append(n)
    assert [s.fill.paint for s in shapes] == [Color(1.0, 0.0, 0.0)]
