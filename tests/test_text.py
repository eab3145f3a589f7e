"""Text: shaping against HarfBuzz's own output, outlines against fontTools' pens, white
space and positions by usvg's rules, scripts that need a fallback font, and what happens
when a family is missing, a font file is corrupt or there are no fonts at all."""
from __future__ import annotations

import math
import shutil
import subprocess

import numpy as np
import pytest
import uharfbuzz as hb
from fontTools.pens.areaPen import AreaPen
from fontTools.ttLib import TTFont

from frontend.api import font_options, render_svg
from frontend.scene import Group, Shape, Verb
from frontend.svg import load_scene
from frontend.text.bidi import visual_runs
from frontend.text.fontdb import FontDB, FontOptions, best_match
from frontend.text.sfnt import FaceInfo

from .shared_data import FONTS, REFERENCE_FONTS, require

SANS = "NotoSans-Regular.ttf"


def _options(**kw) -> FontOptions:
    require(FONTS)
    return font_options(**{**REFERENCE_FONTS, **kw})


def _db() -> FontDB:
    return FontDB(_options())


def _shapes(node) -> list[Shape]:
    out, todo = [], [node]
    while todo:
        n = todo.pop()
        if isinstance(n, Group):
            todo.extend(reversed(n.children))
        elif isinstance(n, Shape):
            out.append(n)
    return out


def _scene(body: str, **kw):
    svg = ('<svg xmlns="http://www.w3.org/2000/svg" width="400" height="100">%s</svg>'
           % body).encode()
    return load_scene(svg, fonts=_options(**kw))


def _hb_shape(path: str, text: str, features=None):
    blob = hb.Blob.from_file_path(path)
    font = hb.Font(hb.Face(blob))
    buf = hb.Buffer()
    buf.add_str(text)
    buf.guess_segment_properties()
    hb.shape(font, buf, features or {})
    return [(i.codepoint, p.x_advance) for i, p in zip(buf.glyph_infos, buf.glyph_positions)]


def test_shaping_matches_harfbuzz_ids_and_advances():
    face = _db().query(["Noto Sans"], 400, "normal", 5)
    text = "AVAffi Tokyo"
    ours = face.shape([ord(c) for c in text], False, {})
    theirs = _hb_shape(str(FONTS / SANS), text)
    assert [(g.gid, g.advance) for g in ours] == theirs
    no_kern = face.shape([ord(c) for c in "AVA"], False, {"kern": False})
    assert [(g.gid, g.advance) for g in no_kern] == _hb_shape(str(FONTS / SANS), "AVA",
                                                              {"kern": False})
    assert sum(g.advance for g in no_kern) > sum(g.advance for g in ours[:3])  # kerning


def test_laid_out_glyphs_sit_at_harfbuzz_advances():
    scene = _scene('<text x="10" y="50" font-family="Noto Sans" font-size="20">AVAWaY</text>')
    (shape,) = _shapes(scene.root)
    theirs = _hb_shape(str(FONTS / SANS), "AVAWaY")
    upem = TTFont(str(FONTS / SANS))["head"].unitsPerEm
    # the glyphs' left edges: each glyph's outline starts at its pen position plus its lsb
    tt = TTFont(str(FONTS / SANS))
    order = tt.getGlyphOrder()
    hmtx = tt["hmtx"]
    pen_x = 10.0
    moves = shape.path.points[np.flatnonzero(shape.path.verbs == Verb.MOVE)]
    assert len(moves) >= len(theirs)
    xs = []
    for gid, adv in theirs:
        xs.append(pen_x + hmtx[order[gid]][1] * 20.0 / upem)
        pen_x += adv * 20.0 / upem
    # each glyph's leftmost point is its pen position plus the left side bearing
    starts = _glyph_min_x(shape)
    assert np.allclose(starts, xs, atol=1e-6)


def _glyph_min_x(shape) -> list[float]:
    """The smallest x of each glyph's points (glyphs are separated by where a MOVE follows
    a CLOSE and the new contour starts right of the previous glyph's pen)."""
    verbs, pts = shape.path.verbs, shape.path.points
    counts = {Verb.MOVE: 1, Verb.LINE: 1, Verb.QUAD: 2, Verb.CUBIC: 3, Verb.CLOSE: 0}
    contours, k, cur = [], 0, None
    for v in verbs:
        n = counts[Verb(v)]
        if v == Verb.MOVE:
            cur = []
            contours.append(cur)
        cur.extend(pts[k:k + n])
        k += n
    # glyph by glyph: A, V, A, W, a, Y are one contour each except A (2) and a (2)
    per_glyph = [2, 1, 2, 1, 2, 1]
    out, i = [], 0
    for n in per_glyph:
        out.append(min(min(p[0] for p in c) for c in contours[i:i + n]))
        i += n
    return out


def _area(verbs, pts) -> float:
    """Signed area of a path by Green's theorem, curves sampled finely."""
    total, k, start, cur = 0.0, 0, None, None
    t = np.linspace(0.0, 1.0, 401)[:, None]
    for v in verbs:
        if v == Verb.MOVE:
            start = cur = pts[k]
            k += 1
            continue
        if v == Verb.CLOSE:
            seg = np.array([cur, start])
        elif v == Verb.LINE:
            seg = np.array([cur, pts[k]])
            k += 1
        elif v == Verb.QUAD:
            p1, p2 = pts[k], pts[k + 1]
            seg = (1 - t) ** 2 * cur + 2 * (1 - t) * t * p1 + t ** 2 * p2
            k += 2
        else:
            p1, p2, p3 = pts[k], pts[k + 1], pts[k + 2]
            seg = ((1 - t) ** 3 * cur + 3 * (1 - t) ** 2 * t * p1 + 3 * (1 - t) * t ** 2 * p2
                   + t ** 3 * p3)
            k += 3
        x, y = seg[:, 0], seg[:, 1]
        total += 0.5 * float(np.sum(x[:-1] * y[1:] - x[1:] * y[:-1]))
        cur = seg[-1]
    return total


@pytest.mark.parametrize("font,chars", [(SANS, "a@ß8"), ("CFF-and-SBIX.otf", None),
                                        ("NotoSansDevanagari-Regular.ttf", "कष")])
def test_outlines_match_fonttools_pens(font, chars):
    db = _db()
    info = next(f for f in db.faces if f.path.endswith(font))
    face = db.load(info)
    tt = TTFont(str(FONTS / font))
    gs = tt.getGlyphSet()
    order = tt.getGlyphOrder()
    cmap = tt.getBestCmap()
    gids = ([order.index(cmap[ord(c)]) for c in chars] if chars
            else [g for g in range(1, min(len(order), 40))])
    checked = 0
    for gid in gids:
        verbs, pts = face.outline(gid)
        pen = AreaPen(gs)
        gs[order[gid]].draw(pen)
        if len(verbs) == 0:
            assert pen.value == 0.0
            continue
        # fontTools' AreaPen: exact for quadratic and cubic segments
        assert _area(verbs, pts) == pytest.approx(pen.value, rel=1e-4, abs=1e-3)
        xs = pts[:, 0]
        bounds = gs[order[gid]]
        checked += 1
        assert np.isfinite(xs).all() and bounds is not None
    assert checked > 0


def test_outline_is_cached_per_glyph():
    face = _db().query(["Noto Sans"], 400, "normal", 5)
    a = face.outline(36)
    assert face.outline(36) is a


def test_white_space_collapses_and_trims_as_usvg():
    from frontend.text.chunks import collect_chunks
    from frontend.svg.parse import parse_document
    from frontend.svg.resolve import _Resolver
    from frontend.svg.style import INITIAL, compute_style
    from frontend.svg.units import Viewport
    svg = (b'<svg xmlns="http://www.w3.org/2000/svg"><text>  a \n\t b  <tspan> c </tspan>'
           b' d <tspan xml:space="preserve">  e  </tspan></text></svg>')
    root, _ = parse_document(svg)
    r = _Resolver(root, None, [], _options())
    text = root[0]
    st = compute_style(text, INITIAL, r.sheet)
    info = collect_chunks(r, text, st, INITIAL, Viewport(100, 100))
    assert "".join(info.chunks[0].text) == "a b c d   e  "


def test_positions_split_chunks_and_apply_per_character():
    scene = _scene('<text x="10 50" y="40" dx="0 0 5" font-family="Noto Sans" '
                   'font-size="20">abc<tspan x="200">d</tspan></text>')
    shapes = _shapes(scene.root)
    assert len(shapes) == 3     # one per span of each chunk: "a", "bc", "d"
    moves = np.concatenate([s.path.points[np.flatnonzero(s.path.verbs == Verb.MOVE)]
                            for s in shapes])
    assert moves[:, 0].min() >= 10.0 and moves[:, 0].max() > 200.0
    # "b" starts a new chunk at x = 50: some contour starts between 50 and 60
    assert ((moves[:, 0] > 50) & (moves[:, 0] < 60)).any()


def test_three_scripts_fall_back_per_character():
    scene = _scene('<text x="10" y="50" font-family="Noto Sans" font-size="20">'
                   'Hello \u0645\u0631\u062d\u0628\u0627 \u0928\u092e\u0938\u094d\u0924\u0947'
                   '</text>')
    assert not [w for w in scene.warnings if "character" in w], scene.warnings
    (shape,) = _shapes(scene.root)
    assert len(shape.path.verbs) > 50


def test_missing_family_warns_once_and_falls_back():
    scene = _scene('<text x="10" y="50" font-family="No Such Font" font-size="20">Hi</text>'
                   '<text x="10" y="90" font-family="No Such Font" font-size="20">Ho</text>')
    msgs = [w for w in scene.warnings if "No Such Font" in w]
    assert len(msgs) == 1 and "Noto Serif" in msgs[0]
    assert len(_shapes(scene.root)) == 2


def test_corrupt_font_file_warns_and_falls_back(tmp_path):
    require(FONTS)
    (tmp_path / "garbage.ttf").write_bytes(b"\x00\x01\x00\x00" + b"\xff" * 100)
    data = (FONTS / "Yellowtail-Regular.ttf").read_bytes()
    # the table directory and names stay whole, the glyph data is cut: the scan accepts
    # the file, loading it fails
    tt = TTFont(str(FONTS / "Yellowtail-Regular.ttf"))
    cut = tt.reader.tables["glyf"].offset + 16
    (tmp_path / "broken.ttf").write_bytes(data[:cut])
    shutil.copy(FONTS / SANS, tmp_path / SANS)
    opts = FontOptions((str(tmp_path),), False, "Yellowtail")
    svg = (b'<svg xmlns="http://www.w3.org/2000/svg" width="200" height="100">'
           b'<text x="10" y="50" font-size="20">Hi</text></svg>')
    scene = load_scene(svg, fonts=opts)
    assert any("garbage.ttf" in w for w in scene.warnings), scene.warnings
    assert any("broken.ttf" in w for w in scene.warnings), scene.warnings
    assert all("\n" not in w for w in scene.warnings)
    assert len(_shapes(scene.root)) == 1


def test_no_fonts_at_all_renders_the_rest_with_one_warning(tmp_path):
    svg = (b'<svg xmlns="http://www.w3.org/2000/svg" width="20" height="20">'
           b'<rect width="10" height="10" fill="red"/><text y="15">Hi</text>'
           b'<text y="18">Ho</text></svg>')
    scene = load_scene(svg, fonts=FontOptions((str(tmp_path),), False))
    assert [w for w in scene.warnings if "font" in w] == ["no fonts found: text is not rendered"]
    img = render_svg(svg, font_dirs=[str(tmp_path)], system_fonts=False)
    assert tuple(img[2, 2]) == (255, 0, 0, 255)


def test_generic_families_map_to_the_given_fonts():
    db = _db()
    for generic, family in (("serif", "Noto Serif"), ("monospace", "Noto Mono"),
                            ("cursive", "Yellowtail"), ("fantasy", "Sedgwick Ave Display")):
        assert db.query([generic], 400, "normal", 5).info.families[0] == family


def test_css_font_matching_order():
    faces = [FaceInfo("x", i, ("F",), w, 5, s) for i, (w, s) in
             enumerate([(100, "normal"), (300, "normal"), (400, "normal"), (700, "normal"),
                        (900, "normal"), (400, "italic")])]
    pick = lambda w, s="normal": (best_match(faces, w, s, 5).weight,  # noqa: E731
                                  best_match(faces, w, s, 5).style)
    assert pick(500) == (400, "normal")       # 500 tries 400 first
    assert pick(600) == (700, "normal")       # heavier first above 500
    assert pick(200) == (100, "normal")       # lighter first below 400
    assert pick(700, "italic") == (400, "italic")
    assert pick(400, "oblique") == (400, "italic")


def test_bidi_runs_in_visual_order():
    chars = list("ab \u05d0\u05d1 12 \u05d2 cd")
    runs = visual_runs(chars)
    # LTR "ab ", then the RTL block (Hebrew, digits, Hebrew) reversed, then " cd"
    assert runs[0] == (0, 3, False) and runs[-1][1] == len(chars)
    rtl = [r for r in runs if r[2]]
    assert rtl and rtl[0][0] > rtl[-1][0]     # right-to-left runs come last-first


def _nodes(node, kind):
    out, todo = [], [node]
    while todo:
        n = todo.pop()
        if isinstance(n, kind):
            out.append(n)
        todo.extend(getattr(n, "children", []))
    return out


def test_svg_colour_glyph_is_drawn_from_its_document():
    from frontend.scene import Color
    scene = _scene('<text x="10" y="60" font-family="Twitter Color Emoji" font-size="40">'
                   '\U0001F600</text>')
    colours = {s.fill.paint for s in _shapes(scene.root)
               if s.fill is not None and isinstance(s.fill.paint, Color)}
    assert len(colours) >= 2 and Color(0.0, 0.0, 0.0) not in colours   # not the text fill


def test_cbdt_colour_glyph_is_an_image_at_its_bearings():
    from frontend.scene import Image
    scene = _scene('<text x="10" y="60" font-family="Noto Color Emoji" font-size="40">'
                   '\U0001F600</text>')
    (img,) = _nodes(scene.root, Image)
    assert img.pixels.shape[2] == 4 and img.pixels[..., 3].max() == 255


def test_system_fonts_are_found_in_the_user_font_folder(tmp_path, monkeypatch):
    require(FONTS)
    (tmp_path / ".fonts" / "sub").mkdir(parents=True)
    shutil.copy(FONTS / "Yellowtail-Regular.ttf", tmp_path / ".fonts" / "sub")
    monkeypatch.setenv("HOME", str(tmp_path))
    monkeypatch.delenv("XDG_DATA_HOME", raising=False)
    db = FontDB(FontOptions(system_fonts=True))
    assert any(f.families == ("Yellowtail",) for f in db.faces)
    assert not any(f.families == ("Yellowtail",) for f in
                   FontDB(FontOptions(system_fonts=False)).faces)


def test_cli_takes_the_font_options(tmp_path):
    from frontend.cli import main
    require(FONTS)
    svg = tmp_path / "t.svg"
    svg.write_text('<svg xmlns="http://www.w3.org/2000/svg" width="60" height="30">'
                   '<text x="2" y="20" font-family="cursive" font-size="16">Hi</text></svg>')
    out = tmp_path / "t.png"
    argv = ["render", str(svg), "-o", str(out), "--workers", "1", "--font-dir", str(FONTS),
            "--no-system-fonts", "--font-family", "Noto Sans", "--serif-family", "Noto Serif",
            "--sans-serif-family", "Noto Sans", "--cursive-family", "Yellowtail",
            "--fantasy-family", "Sedgwick Ave Display", "--monospace-family", "Noto Mono"]
    assert main(argv) == 0 and out.stat().st_size > 0
    from PIL import Image
    assert np.asarray(Image.open(out))[..., 3].max() == 255   # the text was drawn


def test_hostile_text_renders_what_it_can_with_warnings():
    deep = "<tspan>a" * 3000 + "</tspan>" * 3000
    scene = _scene('<text x="10" y="50" font-family="Noto Sans">%s</text>'
                   '<text x="nan" y="1e400" font-size="1e30">b</text>'
                   '<text><textPath href="#nothing">c</textPath></text>'
                   '<text x="5" y="20" font-size="-5">d</text>' % deep)
    assert any("nested deeper" in w for w in scene.warnings)
    assert len(_shapes(scene.root)) >= 1


def test_quoted_generic_name_is_a_family_not_the_generic():
    from frontend.text.chunks import parse_families
    assert parse_families("'Noto Sans', serif, \"monospace\"") == (
        "Noto Sans", "serif", '"monospace"')


def test_unsupported_textpath_options_warn():
    scene = _scene('<path id="p" d="M10 50 L390 50"/><text font-family="Noto Sans">'
                   '<textPath href="#p" side="right" method="stretch">abc</textPath></text>')
    assert any("side='right'" in w for w in scene.warnings)
    assert any("method='stretch'" in w for w in scene.warnings)
    assert len(_shapes(scene.root)) >= 2   # the path, and the text along it


def test_sbix_colour_glyph_is_the_largest_strike_as_an_image():
    from frontend.scene import Image
    scene = _scene('<text x="10" y="60" font-family="CFF Outlines and SBIX" font-size="40">'
                   'A</text>')
    (img,) = _nodes(scene.root, Image)
    assert img.pixels.shape[1] >= 512 * 0.9     # the 512 ppem strike, not a smaller one


def test_decorations_declared_on_every_ancestor_apply():
    scene = _scene('<g text-decoration="underline"><g text-decoration="overline">'
                   '<text x="10" y="50" font-family="Noto Sans" font-size="20" '
                   'text-decoration="line-through">Text</text></g></g>')
    assert len(_shapes(scene.root)) == 4    # overline, underline, glyphs, line-through


def test_directory_mode_passes_the_font_options(tmp_path):
    from PIL import Image

    from frontend.cli import main
    require(FONTS)
    src = tmp_path / "in"
    src.mkdir()
    for name in ("a", "b"):
        (src / f"{name}.svg").write_text(
            '<svg xmlns="http://www.w3.org/2000/svg" width="60" height="30">'
            '<text x="2" y="20" font-family="Noto Sans" font-size="16">Hi</text></svg>')
    empty = tmp_path / "nofonts"
    empty.mkdir()
    inks = []
    for fonts in (FONTS, empty):
        out = tmp_path / f"out-{fonts.name}"
        assert main(["render", str(src), "-o", str(out), "--workers", "1", "--quiet",
                     "--font-dir", str(fonts), "--no-system-fonts"]) == 0
        inks.append([np.asarray(Image.open(out / f"{n}.png"))[..., 3].max() for n in "ab"])
    assert inks == [[255, 255], [0, 0]]    # drawn with the fonts given, not without


@pytest.mark.parametrize("size", [3, 4, 6])
def test_small_glyphs_keep_their_weight(size, tmp_path):
    """No hinting and no stem darkening, as resvg: a line of text a few pixels high covers
    its outlines' exact area (fontTools' AreaPen, scaled to pixels) from 4 px up, and as
    much as resvg's render at every size (at 3 px both cover ~5.5 % less than the area,
    the same pixels: measured 17.25 and 17.30 px^2 of 18.33)."""
    require(FONTS)
    text = "Illegible minimum 1il|"
    tt = TTFont(str(FONTS / SANS))
    gs, order = tt.getGlyphSet(), tt.getGlyphOrder()
    scale = size / tt["head"].unitsPerEm
    exact = 0.0
    for gid, _ in _hb_shape(str(FONTS / SANS), text):
        pen = AreaPen(gs)
        gs[order[gid]].draw(pen)
        exact += abs(pen.value) * scale * scale   # glyph areas in px^2; none overlap here
    svg = ('<svg xmlns="http://www.w3.org/2000/svg" width="%d" height="%d"><text x="2" '
           'y="%d" font-family="Noto Sans" font-size="%d">%s</text></svg>'
           % (size * 16, size * 2, int(size * 1.5), size, text)).encode()
    ink = render_svg(svg, color_space="srgb", **REFERENCE_FONTS)[..., 3].sum() / 255.0
    if size >= 4:
        assert ink == pytest.approx(exact, rel=0.03)
    if not shutil.which("resvg"):
        pytest.skip("the resvg binary is not on PATH (pip install resvg-cli)")
    from PIL import Image
    (tmp_path / "t.svg").write_bytes(svg)
    subprocess.run(["resvg", "--skip-system-fonts", "--use-fonts-dir", str(FONTS),
                    str(tmp_path / "t.svg"), str(tmp_path / "t.png")], check=True,
                   timeout=60, capture_output=True)
    ref = np.asarray(Image.open(tmp_path / "t.png").convert("RGBA"))[..., 3].sum() / 255.0
    assert ink == pytest.approx(ref, rel=0.03)


def test_lengths_along_a_path_are_kurbos_to_their_accuracy():
    """textpath's arc length and its inverse (kurbo's, as usvg measures): within the
    accuracy asked of them, and exact where quadrature is (a straight cubic)."""
    from frontend.text.textpath import _subsegment, arclen, inv_arclen
    line = np.array([[0.0, 0.0], [10.0, 40 / 3], [20.0, 80 / 3], [30.0, 40.0]])
    assert arclen(line, 0.5) == pytest.approx(50.0, abs=1e-9)
    k = 0.5522847498 * 100   # a quarter circle of radius 100 as one cubic
    quarter = np.array([[100.0, 0.0], [100.0, k], [k, 100.0], [0.0, 100.0]])
    total = arclen(quarter, 1e-6)
    assert total == pytest.approx(math.pi * 50, rel=1e-3)
    for accuracy in (0.5, 0.05):
        for want in (10.0, total / 2, 150.0):
            t = inv_arclen(quarter, want, accuracy)
            assert arclen(_subsegment(quarter, 0.0, t), 1e-9) == pytest.approx(
                want, abs=accuracy)
    assert inv_arclen(quarter, total / 2, 1e-6) == pytest.approx(0.5, abs=1e-6)   # symmetry


def test_ascii_text_is_one_left_to_right_run():
    """visual_runs takes ASCII text as one run without the algorithm: the algorithm gives
    every ASCII character (letters, digits, neutrals, controls) level 0."""
    from frontend.text.bidi import levels
    chars = [chr(c) for c in range(128)]
    assert not any(levels(chars))
    assert visual_runs(chars) == [(0, 128, False)]
    assert visual_runs(list("abc \u05d0\u05d1 12")) != [(0, 9, False)]
