"""Images: sampling (nearest / bilinear / trilinear, bicubic where trilinear magnifies) against
the naive twin under any affine transform, the level of detail, bicubic against resvg, exactness of bilinear on a ramp, and the image sources
(data URIs, files inside the SVG's folder, corrupt data, decompression bombs)."""
from __future__ import annotations

import base64
import gc
import io
import struct
import zlib
from urllib.parse import quote_from_bytes

import numpy as np
import pytest
from PIL import Image

from frontend.api import render_svg
from frontend.cli import build_parser
from frontend.svg import pillow_pixels
from frontend.svg.b64decode import decode_plain
from frontend.svg.image_source import MAX_PIXELS, load_image
from tilerast import render as render_mod
from tilerast.affine import Affine
from tilerast.bin import bin_commands, tile_costs
from tilerast.commands import CommandListBuilder, ImageFilter, Rule
from tilerast.images import level_of_detail
from tilerast.mipmap import TEXEL_ONE
from tilerast.pool import TilePool
from tilerast.render import RenderSettings, render_commands
from tilerast.setup import setup_commands
from tilerast.texture import sample_image, sample_image_row
from tilerast.viewport import Viewport

from .naive import naive_render, plain_base64

TRANSFORMS = {
    "rotated": Affine.translate(12.3, 3.1) @ Affine.rotate(31) @ Affine.scale(0.61, 0.43),
    "skewed": Affine.translate(2.2, 4.7) @ Affine.skew_x(35) @ Affine.scale(0.37, 0.52),
    "mirrored": Affine.translate(30.6, 1.4) @ Affine.scale(-0.21, 0.29),
    "magnified": Affine.translate(-3.3, 2.1) @ Affine.rotate(-12) @ Affine.scale(1.9, 2.6),
    "tiny": Affine.translate(5.5, 5.5) @ Affine.scale(0.03, 0.05),
    # bicubic: 7x larger, mirrored and skewed, so that its 4x4 taps clamp at every edge
    "zoomed": Affine.translate(37.0, -20.0) @ Affine.skew_y(-15) @ Affine.scale(-7.1, 5.3),
    # on the pixel grid, 1:1 and 2:1: every pixel centre is a texel centre of the level read
    "aligned": Affine.translate(-5.0, -4.0),
    "aligned half": Affine.translate(3.0, 2.0) @ Affine.scale(0.5),
}


def _image_scene(tex, to_world, filt, opacity=0.8):
    b = CommandListBuilder()
    b.fill([[0, 0], [40, 0], [40, 30], [0, 30]], [[0, 1, 2], [0, 2, 3]], Rule.NONZERO,
           b.solid_paint((0.1, 0.3, 0.9, 1.0)))
    p = b.image_paint(tex, to_world, opacity, filt)
    h, w = tex.shape[:2]
    quad = to_world.apply(np.array([[0, 0], [w, 0], [w, h], [0, h]], float))
    b.fill(quad, [[0, 1, 2], [0, 2, 3]], Rule.NONZERO, p)
    return b.build()


def _both(cl, w, h, n, tile, cs, pool=None):
    vp = Viewport.fit(w, h, w, h)
    fast = render_commands(cl, vp, RenderSettings(sample_rate=n, tile_size=tile, color_space=cs),
                           pool=pool).image
    sc, _ = setup_commands(cl, vp.get_matrix(), w, h, cs)
    return fast, naive_render(sc, w, h, n, cs), sc


@pytest.mark.parametrize("filt", list(ImageFilter))
@pytest.mark.parametrize("name", list(TRANSFORMS))
def test_image_filters_match_brute_force(filt, name):
    rng = np.random.default_rng(len(name) * 7 + int(filt))
    tex = rng.integers(0, 256, (37, 51, 4), dtype=np.uint8)
    fast, slow, sc = _both(_image_scene(tex, TRANSFORMS[name], filt), 40, 30, 4, 8,
                           "linear" if len(name) % 2 else "srgb")
    assert np.array_equal(fast, slow)
    assert fast[..., 3].all()   # the backdrop covers the canvas; nothing was dropped


def test_trilinear_mixes_two_levels_and_pool_agrees(monkeypatch):
    monkeypatch.setattr(render_mod, "IN_PROCESS_COST", 0.0)
    tex = np.random.default_rng(5).integers(0, 256, (64, 48, 4), dtype=np.uint8)
    cl = _image_scene(tex, Affine.translate(3, 2) @ Affine.rotate(8) @ Affine.scale(0.3), 2)
    with TilePool(2) as pool:
        fast, slow, sc = _both(cl, 40, 30, 2, 16, "linear", pool=pool)
    assert np.array_equal(fast, slow)
    d = int(np.flatnonzero(sc.draw_tex >= 0)[0])
    lod = float(sc.draw_lod[d])
    assert 1 < lod < 2 and sc.tex_info[sc.draw_tex[d], 3] == 1   # levels 1 and 2 are read
    assert sc.tex_info[sc.draw_tex[d] + 1, 3] == 2


@pytest.mark.parametrize("filt", list(ImageFilter))
@pytest.mark.parametrize("name", list(TRANSFORMS) + ["exact level"])
def test_row_sampler_is_the_point_sampler_bit_for_bit(filt, name):
    """sample_image_row (whole tiles under an image) gives each pixel exactly what
    sample_image gives at its centre: every filter, one and two mip levels, magnified."""
    to_world = TRANSFORMS.get(name, Affine.translate(3.0, 2.0) @ Affine.scale(0.25))
    tex = np.random.default_rng(int(filt)).integers(0, 256, (37, 51, 4), dtype=np.uint8)
    sc, _ = setup_commands(_image_scene(tex, to_world, filt), Affine(), 40, 30, "linear")
    d = int(np.flatnonzero(sc.draw_tex >= 0)[0])
    args = (sc.tex_data, sc.tex_info, sc.draw_tex[d], sc.draw_inv[d], sc.draw_filter[d],
            sc.draw_lod[d], np.float32(0.8))
    if name == "exact level":
        assert filt != ImageFilter.TRILINEAR or sc.draw_lod[d] == 2.0
    row = np.zeros((4, 45), np.float32)
    point = np.zeros(4, np.float32)
    for y in range(-2, 33, 3):
        sample_image_row(*args, -3, y, 45, row)
        for i in range(45):
            sample_image(*args, (i - 3) + 0.5, y + 0.5, point)
            assert np.array_equal(row[:, i], point)


def test_tile_costs_weigh_the_pixels_an_image_shades():
    """Each tile an image draw meets costs its pixels once (not once per triangle)."""
    tex = np.full((64, 64, 4), 200, np.uint8)
    cl = _image_scene(tex, Affine.translate(3, 2) @ Affine.scale(0.5), ImageFilter.TRILINEAR)
    sc, _ = setup_commands(cl, Affine(), 40, 30, "srgb")
    bins = bin_commands(sc, 40, 30, 16, 1)
    solid = sc._replace(draw_kind=np.zeros_like(sc.draw_kind))
    extra = tile_costs(bins, sc, 16) - tile_costs(bins, solid, 16)
    image_draw = int(np.flatnonzero(sc.draw_tex >= 0)[0])
    meets = [image_draw in sc.tri_draw[bins.tri_ids[bins.tri_off[t]:bins.tri_off[t + 1]] >> 1]
             for t in range(len(extra))]
    assert any(meets) and np.allclose(extra, np.where(meets, 16 * 16 / 90, 0.0))


def test_level_of_detail_from_the_jacobian():
    assert level_of_detail(Affine.scale(4.0)) == pytest.approx(2.0)
    assert level_of_detail(Affine.scale(0.5)) == pytest.approx(-1.0)
    assert level_of_detail(Affine.rotate(37) @ Affine.scale(8.0)) == pytest.approx(3.0)
    # anisotropic: the longer axis of the footprint decides (no aliasing along it)
    assert level_of_detail(Affine.scale(2.0, 16.0)) == pytest.approx(4.0)
    # a mirror changes nothing
    assert level_of_detail(Affine.scale(-4.0, 4.0)) == pytest.approx(2.0)


def test_lod_is_clamped_to_the_chain_and_exact_levels_read_one_level():
    """Minifying clamps to the last level; magnifying keeps its negative LOD (bicubic) and,
    like a 1:1 draw, reads level 0 only."""
    tex = np.full((16, 16, 4), 128, np.uint8)
    for scale, lod, rows in ((1 / 16, 4.0, 1), (1 / 1000, 4.0, 1), (0.5, 1.0, 1),
                             (1.0, 0.0, 1), (3.0, -np.log2(3.0), 1)):
        cl = _image_scene(tex, Affine.scale(scale), ImageFilter.TRILINEAR)
        sc, _ = setup_commands(cl, Affine(), 40, 30, "srgb")
        d = int(np.flatnonzero(sc.draw_tex >= 0)[0])
        assert sc.draw_lod[d] == pytest.approx(lod) and len(sc.tex_info) == rows


def _ramp_scene_sample(filt, inv, x, y, tex, lod=0.0):
    h, w = tex.shape[:2]
    info = np.array([[0, w, h, 0]], np.int64)
    out = np.zeros(4, np.float32)
    sample_image(tex.reshape(-1, 4), info, 0, np.array(inv, float), filt, np.float32(lod),
                 np.float32(1.0), x, y, out)
    return out


def test_bilinear_magnification_of_a_linear_ramp_is_exact():
    """Between the first and last texel centres bilinear reproduces a ramp exactly."""
    w, h = 9, 5
    i = np.arange(w)[None, :]
    j = np.arange(h)[:, None]
    val = (1000 + 6000 * i + 2500 * j).astype(np.uint16)          # linear in i and j
    tex = np.repeat(val[..., None], 4, axis=2)
    to_screen = Affine.translate(3.25, 1.5) @ Affine.rotate(20) @ Affine.scale(4.37, 3.11)
    inv = tuple(to_screen.inverse())
    rng = np.random.default_rng(0)
    checked = 0
    for _ in range(400):
        x, y = rng.random(2) * 40
        u, v = to_screen.inverse().apply_point(x, y)
        if not (0.5 <= u <= w - 0.5 and 0.5 <= v <= h - 0.5):
            continue
        got = _ramp_scene_sample(ImageFilter.BILINEAR, inv, x, y, tex)
        expect = (1000 + 6000 * (u - 0.5) + 2500 * (v - 0.5)) / TEXEL_ONE
        assert got[0] == pytest.approx(expect, rel=1e-6, abs=0)   # float32 output rounding
        checked += 1
    assert checked > 50


def test_bicubic_magnification_keeps_constants_and_ramps_and_clamps_its_overshoot():
    """Trilinear magnifying (lod < 0) is the Mitchell bicubic: its weights sum to one and
    reproduce a linear ramp away from the edges; its negative lobes are clamped so that
    colour never exceeds alpha and nothing goes below zero."""
    w, h = 12, 10
    i = np.arange(w)[None, :]
    j = np.arange(h)[:, None]
    ramp = np.repeat((3000 + 4000 * i + 1500 * j).astype(np.uint16)[..., None], 4, axis=2)
    inv = tuple((Affine.rotate(17) @ Affine.scale(3.3, 2.7)).inverse())
    rng = np.random.default_rng(3)
    for x, y in rng.random((300, 2)) * 6 + 5:
        u, v = Affine(*inv).apply_point(x, y)
        if not (2.5 <= u <= w - 2.5 and 2.5 <= v <= h - 2.5):
            continue
        got = _ramp_scene_sample(ImageFilter.TRILINEAR, inv, x, y, ramp, lod=-1.0)
        expect = (3000 + 4000 * (u - 0.5) + 1500 * (v - 0.5)) / TEXEL_ONE
        assert got[0] == pytest.approx(expect, rel=1e-5, abs=0)
    flat = np.full((5, 5, 4), 40000, np.uint16)
    got = _ramp_scene_sample(ImageFilter.TRILINEAR, inv, 2.3, 1.9, flat, lod=-1.0)
    assert got * TEXEL_ONE == pytest.approx([40000] * 4, rel=1e-6)
    checker = np.zeros((8, 8, 4), np.uint16)
    checker[(i[:, :8] + j[:8]) % 2 == 0] = (30000, 0, 65535, 65535)   # colour > alpha nowhere
    for x, y in rng.random((200, 2)) * 20:
        got = _ramp_scene_sample(ImageFilter.TRILINEAR, tuple(Affine.scale(0.4).inverse()), x, y,
                                 checker, lod=-1.3)
        assert (got >= 0).all() and got[3] <= 1.0 and (got[:3] <= got[3]).all()


def test_bicubic_magnification_matches_resvg():
    """resvg magnifies a smooth image with the same Mitchell filter: a noisy 12x9 image drawn
    5.3x larger matches it (mean difference 0.0 when measured), where bilinear is off by
    about 3 codes a channel."""
    resvg_py = pytest.importorskip("resvg_py")
    tex = np.random.default_rng(11).integers(0, 256, (9, 12, 4), dtype=np.uint8)
    tex[..., 3] = 255
    buf = io.BytesIO()
    Image.fromarray(tex, "RGBA").save(buf, format="PNG")
    svg = ('<svg xmlns="http://www.w3.org/2000/svg" width="64" height="48">'
           '<image x="0" y="0" width="63.6" height="47.7" preserveAspectRatio="none" '
           'href="data:image/png;base64,%s"/></svg>' % base64.b64encode(buf.getvalue()).decode())
    ref = np.array(Image.open(io.BytesIO(resvg_py.svg_to_bytes(svg_string=svg))).convert("RGBA"),
                   float)
    interior = (slice(2, 45), slice(2, 61))   # the image's own anti-aliased edge aside
    mad = {}
    for filt in (ImageFilter.TRILINEAR, ImageFilter.BILINEAR):
        ours = render_svg(svg.encode(), sample_rate=4, color_space="srgb", image_filter=filt)
        mad[filt] = np.abs(ours.astype(float) - ref)[interior].mean()
    assert mad[ImageFilter.TRILINEAR] < 0.1 < 2.0 < mad[ImageFilter.BILINEAR]   # 0.0 and 2.9


def test_clamp_to_edge_far_outside():
    tex = np.arange(3 * 2 * 4, dtype=np.uint16).reshape(2, 3, 4) * 1000
    for filt in (ImageFilter.NEAREST, ImageFilter.BILINEAR):
        far = _ramp_scene_sample(filt, (1, 0, 0, 1, 0, 0), 1e300, -1e300, tex)
        assert np.array_equal(far * TEXEL_ONE, tex[0, 2].astype(np.float32))


# ----------------------------------------------------------------------------- sources

def _tree(root):
    return [(e.tag, dict(e.attrib), e.text, e.tail) for e in root.iter()]


def _plain_parse(doc: bytes):
    """parse_document's result without lifting: defusedxml reads every byte."""
    from frontend.svg import parse as parse_mod
    root = parse_mod._fromstring(doc)
    parse_mod._normalise(root)
    return root


@pytest.mark.parametrize("where", ["attribute", "comment", "cdata", "text", "entity-ref",
                                   "gt", "forged", "two", "undeclared-xlink"])
def test_huge_data_uri_attributes_parse_as_expat_reads_them(where):
    """Huge data: values are lifted out of expat's way and put back with expat's whitespace
    normalisation; anywhere else, or with bytes expat would decode, the tree is unchanged."""
    from frontend.svg.parse import _LIFT_BYTES, _lift_values, parse_document
    b64 = base64.b64encode(np.random.default_rng(1).bytes(_LIFT_BYTES)).decode()
    body = "data:image/png;base64,\r\n  " + b64[:5000] + "\r" + b64[5000:9000] + "\n\t" + b64[9000:]
    image = '<image width="2" height="2" xlink:href="%s"/>'
    inner = {"attribute": image % body, "comment": "<!-- %s -->" % (image % body),
             "cdata": "<style><![CDATA[ %s ]]></style>" % (image % body),
             "text": '<desc>x="%s"</desc>' % body, "entity-ref": image % (body + "&amp;"),
             "gt": image % (body + ">"), "forged": image % "data:tilerast-lifted-00-0",
             "two": image % body + image % body[::-1].replace(":atad", "xdata"),
             "undeclared-xlink": image % body}[where]
    xlink = "" if where == "undeclared-xlink" else ' xmlns:xlink="http://www.w3.org/1999/xlink"'
    doc = ('<svg xmlns="http://www.w3.org/2000/svg"%s>%s<rect width="1" height="1"/></svg>'
           % (xlink, inner)).encode()
    lifted = len(_lift_values(doc)[1])
    assert lifted == (1 if where in ("attribute", "two", "undeclared-xlink") else 0)
    root, _ = parse_document(doc)
    if where != "undeclared-xlink":
        assert _tree(root) == _tree(_plain_parse(doc))
    hrefs = [e.attrib["xlink:href"] for e in root.iter() if "xlink:href" in e.attrib]
    if where in ("attribute", "undeclared-xlink"):
        assert hrefs == [body.replace("\r\n", " ").replace("\r", " ").replace("\n", " ")
                         .replace("\t", " ")]
        assert load_image(hrefs[0], None)[1] == "image: cannot decode (not a known image format)"


def test_huge_data_uri_does_not_let_entities_through():
    from frontend.svg.parse import _LIFT_BYTES, SvgError, parse_document
    doc = ('<?xml version="1.0"?><!DOCTYPE svg [<!ENTITY e "x">]><svg xmlns="http://www.w3.org/'
           '2000/svg"><image href="data:image/png;base64,%s"/><desc>&e;</desc></svg>'
           % ("A" * _LIFT_BYTES)).encode()
    with pytest.raises(SvgError, match="entities"):
        parse_document(doc)



def _png(w=3, h=2, mode="RGBA"):
    buf = io.BytesIO()
    Image.new(mode, (w, h), (10, 200, 30, 255)[:len(mode)]).save(buf, format="PNG")
    return buf.getvalue()


def _jpeg():
    buf = io.BytesIO()
    Image.new("RGB", (8, 4), (200, 40, 40)).save(buf, format="JPEG", quality=95)
    return buf.getvalue()


def _lenient_base64(text: bytes) -> bytes | None:
    """What image_source does with text that is not plain base64."""
    text = text.translate(None, b" \t\n\r\f\v")
    try:
        return base64.b64decode(text + b"=" * (-len(text) % 4), validate=False)
    except ValueError:
        return None


def test_base64_kernel_against_its_twin_and_the_lenient_decoder():
    rng = np.random.default_rng(6)
    texts = [b"", b"=", b"QQ", b"QQ=", b"QQ==", b"QQ===", b"QUI", b"QUI=", b"QUI==", b"Q",
             b"QUJD", b"QUJD=", b"QQ==QQ==", b"Q Q\n=\t=", b"QU=I", b"QUJD!", b"\xffQUJD"]
    for _ in range(300):
        raw = rng.integers(0, 256, int(rng.integers(0, 40)), np.uint8).tobytes()
        t = bytearray(base64.b64encode(raw))
        for _ in range(int(rng.integers(0, 4))):   # wrap it in whitespace
            t.insert(int(rng.integers(0, len(t) + 1)), b" \t\n\r\f\v"[int(rng.integers(6))])
        if rng.random() < 0.3:
            t = t.rstrip(b"=")
        if rng.random() < 0.2:   # a stray character: not plain any more
            t.insert(int(rng.integers(0, len(t) + 1)), b"=-*_."[int(rng.integers(5))])
        texts.append(bytes(t))
    plain = 0
    for t in texts:
        got = decode_plain(t)
        assert got == plain_base64(t), t
        if got is not None:
            assert got == _lenient_base64(t), t
            plain += 1
    assert 200 < plain < len(texts)


def test_data_uri_base64_and_percent_encoded_png_and_jpeg():
    for raw, mime in ((_png(), "image/png"), (_jpeg(), "image/jpeg")):
        b64 = base64.b64encode(raw).decode()
        spaced = "\n  ".join(b64[i:i + 40] for i in range(0, len(b64), 40)).rstrip("=")
        for href in ("data:%s;base64,%s" % (mime, b64), "data:;base64," + spaced,
                     "data:%s,%s" % (mime, quote_from_bytes(raw))):
            px, msg = load_image(href, None)
            assert msg is None and px.dtype == np.uint8 and px.shape[2] == 4
            assert px[..., 3].min() == 255


@pytest.mark.parametrize("view", [True, False])
@pytest.mark.parametrize("mode", ["RGB", "RGBA", "L", "LA", "P", "I;16", "CMYK"])
def test_decoded_pixels_are_pillows_rgba_for_every_mode(mode, view, monkeypatch):
    """Pillow's storage seen without a copy (RGB as RGBX), and the copies where a Pillow
    cannot export it, give what convert gives."""
    if not view:
        monkeypatch.setattr(pillow_pixels, "pixels_view", lambda im: None)
    src = Image.fromarray(np.random.default_rng(2).integers(0, 256, (7, 9, 4), np.uint8), "RGBA")
    buf = io.BytesIO()
    src.convert(mode).save(buf, format="TIFF" if mode == "CMYK" else "PNG")
    px, msg = load_image("data:;base64," + base64.b64encode(buf.getvalue()).decode(), None)
    with Image.open(io.BytesIO(buf.getvalue())) as im:
        assert msg is None and np.array_equal(px, np.array(im.convert("RGBA")))
    assert px.shape == (7, 9, 4) and not px.flags.writeable


def test_pixels_view_outlives_its_image_and_restores_pillows_allocator():
    rgb = np.random.default_rng(4).integers(0, 256, (300, 200, 3), np.uint8)
    buf = io.BytesIO()
    Image.fromarray(rgb, "RGB").save(buf, format="PNG")
    before = Image.core.get_use_block_allocator() if pillow_pixels._SUPPORTED else None
    px, msg = load_image("data:;base64," + base64.b64encode(buf.getvalue()).decode(), None)
    gc.collect()
    churn = [np.full(1 << 20, i, np.uint8) for i in range(32)]   # reuse any freed memory
    assert msg is None and np.array_equal(px[..., :3], rgb) and (px[..., 3] == 255).all()
    del churn
    if pillow_pixels._SUPPORTED:
        assert Image.core.get_use_block_allocator() == before
        with pillow_pixels.one_block(), Image.open(buf) as im:
            im.load()
            assert pillow_pixels.pixels_view(im) is not None   # the no-copy path is taken


def test_corrupt_and_truncated_images_are_warnings():
    raw = _png(40, 40)
    for bad in (raw[: len(raw) // 2], b"\x89PNG garbage", _jpeg()[:60]):
        px, msg = load_image("data:image/png;base64," + base64.b64encode(bad).decode(), None)
        assert px is None and msg.startswith("image:")


def test_decompression_bomb_is_refused_before_decoding():
    side = int(MAX_PIXELS ** 0.5) + 1
    ihdr = struct.pack(">IIBBBBB", side, side, 8, 6, 0, 0, 0)
    chunk = lambda t, d: (struct.pack(">I", len(d)) + t + d  # noqa: E731
                          + struct.pack(">I", zlib.crc32(t + d)))
    # the data stream is a few bytes: decoding it would fail, refusing it must come first
    png = b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", ihdr) + chunk(b"IDAT", zlib.compress(b"\0" * 8))
    px, msg = load_image("data:image/png;base64," + base64.b64encode(png).decode(), None)
    assert px is None and "pixel limit" in msg


def test_files_only_inside_the_svg_folder(tmp_path):
    inner = tmp_path / "art"
    (inner / "sub").mkdir(parents=True)
    (inner / "sub" / "a.png").write_bytes(_png())
    (tmp_path / "secret.png").write_bytes(_png())
    (inner / "link.png").symlink_to(tmp_path / "secret.png")
    assert load_image("sub/a.png", str(inner))[0] is not None
    assert load_image("sub/a%2Epng", str(inner))[0] is not None
    for href in ("../secret.png", str(tmp_path / "secret.png"), "link.png",
                 "sub/../../secret.png", "file:///etc/passwd", "http://example.com/a.png",
                 "//example.com/a.png"):
        px, msg = load_image(href, str(inner))
        assert px is None and msg.startswith("image:"), href


def test_broken_image_is_skipped_and_the_rest_renders():
    svg = (b'<svg xmlns="http://www.w3.org/2000/svg" width="20" height="10">'
           b'<rect width="20" height="10" fill="#00f"/>'
           b'<image width="10" height="10" href="data:image/png;base64,iVBORw0KGgoAAAAN"/>'
           b'</svg>')
    rgba = render_svg(svg, sample_rate=2, color_space="srgb")
    assert (rgba[..., 2] == 255).all() and (rgba[..., 3] == 255).all()


def test_pixelated_images_use_nearest_and_others_the_chosen_filter():
    b64 = base64.b64encode(_png(2, 1)).decode()
    svg = ('<svg xmlns="http://www.w3.org/2000/svg" width="8" height="4">'
           '<image width="8" height="4" style="image-rendering:%s" href="data:image/png;base64,'
           + b64 + '"/></svg>')
    from frontend.flatten import flatten_scene
    from frontend.svg import load_scene
    for rendering, expect in (("pixelated", ImageFilter.NEAREST),
                              ("optimizeSpeed", ImageFilter.NEAREST),
                              ("auto", ImageFilter.TRILINEAR)):
        cl = flatten_scene(load_scene((svg % rendering).encode()))
        assert cl.paints["filter"][cl.paints["kind"] == 1].tolist() == [expect]


def test_cli_filter_option_defaults_to_trilinear():
    p = build_parser()
    assert p.parse_args(["render", "a.svg", "-o", "b.png"]).filter == "trilinear"
    assert p.parse_args(["render", "a.svg", "-o", "b.png", "--filter", "nearest"]).filter \
        == "nearest"
