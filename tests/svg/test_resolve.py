"""Element tree -> Scene: shapes, styles, use, nested svg, images, robustness."""
import base64
import io

import numpy as np
import pytest
from PIL import Image as PILImage

from frontend.scene import Color, FillRule, Group, Image, LineJoin, Shape, Verb
from frontend.svg import load_scene, resolve

from .helpers import leaves, svg


def only(scene):
    (node, t, op), = leaves(scene)
    return node, t, op


def test_root_size_and_view_box_transform():
    s = svg("<rect width='10' height='10'/>", 'width="300" height="150" viewBox="0 0 200 200"')
    assert (s.width, s.height) == (300, 150)
    assert s.root.transform.apply_point(0, 0) == pytest.approx((75, 0))
    assert s.root.transform.apply_point(200, 200) == pytest.approx((225, 150))
    assert (svg("", 'viewBox="0 0 40 20"').width, svg("", "").height) == (40, 100)
    s = svg("", 'width="2in" viewBox="0 0 40 20"')
    assert (s.width, s.height) == (192, 96)
    assert svg("", 'width="50%" height="10mm"').height == pytest.approx(37.795, abs=1e-3)


def test_rect_corner_radii():
    def radii(attrs):
        node, _, _ = only(svg("<rect x='0' y='0' width='100' height='40' %s/>" % attrs))
        return len(node.path.verbs), node.path.points[0].tolist()
    assert radii("") == (5, [0, 0])
    assert radii("rx='10'")[1] == [10, 0]             # ry auto = rx
    assert radii("ry='10'")[1] == [10, 0]             # rx auto = ry
    assert radii("rx='80' ry='5'")[1] == [50, 0]      # clamped to half the width
    assert radii("rx='-5' ry='8'")[1] == [8, 0]       # negative is auto
    assert radii("rx='0' ry='8'") == (5, [0, 0])      # zero: square corners
    node, _, _ = only(svg("<rect width='100' height='40' rx='30' ry='30'/>"))
    assert node.path.points[:, 1].max() == 40 and node.path.points[2].tolist()[1] == 0
    assert 20 in node.path.points[:, 1].tolist()      # ry clamped to half the height


@pytest.mark.parametrize("attrs", ["width='0' height='10'", "width='-1' height='10'",
                                   "height='10'", "width='44mmx' height='10'",
                                   "width='10vw' height='10'"])
def test_rect_that_draws_nothing(attrs):
    assert leaves(svg("<rect %s/>" % attrs)) == []


def test_zero_size_rect_is_a_point():
    node, _, _ = only(svg("<rect x='3' y='4' width='0' height='0' fill='#1b1f8a'/>"))
    assert node.point and node.stroke is None
    assert [int(v) for v in node.path.verbs] == [Verb.MOVE]
    assert node.path.points.tolist() == [[3, 4]]
    assert node.fill.paint == Color(0x1b / 255, 0x1f / 255, 0x8a / 255)


def test_basic_shapes():
    c, _, _ = only(svg("<circle cx='50' cy='50' r='10'/>"))
    assert c.path.points[:, 0].max() == pytest.approx(60)
    e, _, _ = only(svg("<ellipse cx='50' cy='50' rx='10'/>"))     # ry auto = rx
    assert e.path.points[:, 1].max() == pytest.approx(60)
    assert leaves(svg("<circle r='-1'/><ellipse/><polygon points='1 2'/><path d='M 1 1'/>")) == []
    ln, _, _ = only(svg("<line x1='1' y1='2' x2='3' y2='4' stroke='red'/>"))
    assert ln.fill is None and ln.path.points.tolist() == [[1, 2], [3, 4]]
    pg, _, _ = only(svg("<polygon points='0,0 10,0 10,10 5'/>"))
    assert [int(v) for v in pg.path.verbs] == [Verb.MOVE, Verb.LINE, Verb.LINE, Verb.CLOSE]
    pl, _, _ = only(svg("<polyline points='0,0 10,0 10,10' fill='none' stroke='red'/>"))
    assert int(pl.path.verbs[-1]) == Verb.LINE


def test_percentages_use_the_right_viewport_dimension():
    s = svg("<rect width='50%' height='50%' stroke='red' stroke-width='10%'/>",
            'viewBox="0 0 200 100"')
    node, _, _ = only(s)
    assert node.path.points[2].tolist() == [100, 50]
    assert node.stroke.width == pytest.approx(np.sqrt((200 ** 2 + 100 ** 2) / 2) / 10)
    node, _, _ = only(svg("<rect width='2em' height='1ex' style='font-size:10px'/>"))
    assert node.path.points[2].tolist() == [20, 5]


def test_paint_and_style_cascade():
    s = svg("""<style>rect { fill: blue } .a { fill: lime } #x { fill-opacity: 50% }</style>
      <g fill="red" stroke="green" stroke-width="3" stroke-linejoin="miter-clip"
         stroke-miterlimit="0.5" fill-rule="evenodd" color="#010203">
        <rect id="x" class="a b" width="1" height="1" style="/*c*/stroke-opacity:2"/>
        <rect id="y" width="1" height="1" fill="inherit" stroke="currentColor"/>
        <rect id="z" width="1" height="1" fill="qwe" stroke="none" style="fill:url(#nope) #0f0"/>
      </g>""")
    (x, _, _), (y, _, _), (z, _, _) = leaves(s)
    assert x.fill.paint == Color(0, 1, 0) and x.fill.opacity == 0.5
    assert x.fill.rule == FillRule.EVENODD and x.stroke.opacity == 1.0
    assert x.stroke.width == 3 and x.stroke.join == LineJoin.MITER_CLIP
    assert x.stroke.miter_limit == 4.0                 # < 1 is invalid: the default stays
    assert y.fill.paint == Color(0, 0, 1)              # the sheet beats the inherited red
    assert y.stroke.paint == Color(1 / 255, 2 / 255, 3 / 255)
    assert z.fill.paint == Color(0, 1, 0) and z.stroke is None


def test_unsupported_paint_reference_is_none():
    s = svg("<defs><rect id='r'/></defs><rect width='5' height='5' fill='url(#r)'/>")
    assert leaves(s) == [] and s.warnings


def test_opacity_becomes_a_group_and_hidden_children():
    s = svg("""<g opacity="0.5" visibility="hidden"><rect id="a" width="1" height="1"/>
       <rect id="b" width="1" height="1" visibility="visible" opacity="50%"/></g>
       <rect id="c" width="1" height="1" display="none"/><defs><rect width="1" height="1"/></defs>
       <rect id="d" width="1" height="1" shape-rendering="crispEdges" opacity="0.1mm"/>""")
    rows = leaves(s)
    assert [n.id for n, _, _ in rows] == ["b", "d"]
    assert rows[0][2] == 0.25 and rows[1][2] == 1.0 and rows[1][0].antialias is False
    g = s.root.children[0]
    assert isinstance(g, Group) and g.opacity == 0.5


def test_transforms_compose():
    s = svg("<g transform='translate(10 20)'><rect transform='scale(2)' width='1' height='1'"
            " style='transform:rotate(90)'/></g><rect transform='bogus' width='1' height='1'/>"
            "<rect transform='scale(0)' width='1' height='1'/>", "")
    (a, ta, _), (b, tb, _) = leaves(s)
    assert ta.apply_point(1, 0) == pytest.approx((10, 21))   # style transform wins
    assert tb == (1, 0, 0, 1, 0, 0) and any("transform" in w for w in s.warnings)


def test_use_expansion_recursion_and_duplicates():
    s = svg("""<defs><rect id="r" width="10" height="10" fill="currentColor"/>
      <rect id="r" width="10" height="10" fill="red"/></defs>
      <use href="#r" x="5" y="6" color="lime" transform="translate(1)"/>
      <g id="g1"><use xlink:href="#g1"/><rect id="keep" width="1" height="1"/></g>
      <use id="u1" href="#u2"/><use id="u2" href="#u1"/><use href="#missing"/>""", "")
    rows = leaves(s)
    assert [n.id for n, _, _ in rows] == ["r", "keep"]
    assert rows[0][0].fill.paint == Color(0, 1, 0)
    assert rows[0][1].apply_point(0, 0) == pytest.approx((6, 6))
    assert sum("recursive" in w for w in s.warnings) >= 2


def test_use_bomb_is_bounded(monkeypatch):
    monkeypatch.setattr(resolve, "MAX_USE_NODES", 5000)
    body = "<defs><rect id='l0' width='1' height='1'/>"
    for i in range(1, 12):
        body += "<g id='l%d'>%s</g>" % (i, "<use href='#l%d'/>" % (i - 1) * 10)
    s = svg(body + "</defs><use href='#l11'/>", "")
    assert s.warnings    # stopped at the node budget instead of 10**11 rectangles


def test_nested_svg_clip_and_view_box():
    s = svg("""<svg x="10" y="20" width="100" height="50" viewBox="0 0 10 10">
      <rect width="10" height="10"/></svg>""", 'width="200" height="200"')
    outer = s.root.children[0]
    assert outer.clip == (0, 0, 100, 50)
    node, t, _ = only(s)
    assert t.apply_point(0, 0) == pytest.approx((35, 20))    # xMidYMid meet: scale 5
    assert t.apply_point(10, 10) == pytest.approx((85, 70))
    s = svg("<svg x='25%' width='50%' height='50%'><rect width='100%' height='100%'/></svg>")
    node, t, _ = only(s)
    assert s.root.children[0].clip == (0, 0, 100, 100) and node.path.points[2].tolist() == [100, 100]


def test_use_of_svg_takes_the_use_size():
    s = svg("""<defs><svg id="s" viewBox="0 0 10 10" width="10" height="10">
      <rect width="10" height="10"/></svg></defs><use href="#s" width="100" height="100"/>""")
    _, t, _ = only(s)
    assert t.apply_point(10, 10) == pytest.approx((100, 100))


def test_twenty_thousand_nested_groups():
    n = 20_000
    s = svg("<g>" * n + "<rect width='1' height='1'/>" + "</g>" * n, "")
    node, _, _ = only(s)
    assert isinstance(node, Shape)


def test_nan_and_inf_attributes_do_not_crash():
    s = svg("<rect x='nan' y='inf' width='1e999' height='10'/><circle r='NaN'/>"
            "<rect width='5' height='5' stroke='red' stroke-width='inf' opacity='nan'/>", "")
    (node, _, op), = leaves(s)
    assert node.stroke.width == 1.0 and op == 1.0


def png_bytes(w, h, mode="RGBA", fmt="PNG"):
    im = PILImage.new(mode, (w, h), (255, 0, 0, 128) if mode == "RGBA" else 128)
    buf = io.BytesIO()
    im.save(buf, fmt)
    return buf.getvalue()


def test_data_uri_images_and_aspect():
    b64 = base64.b64encode(png_bytes(4, 2)).decode()
    s = svg("<image href='data:image/png;base64,%s' x='0' y='0' width='100' height='100' "
            "image-rendering='pixelated'/>" % b64, "")
    img, _, _ = only(s)
    assert isinstance(img, Image) and img.pixels.shape == (2, 4, 4) and img.smooth is False
    assert img.rect == pytest.approx((0, 25, 100, 50)) and img.clip == (0, 0, 100, 100)
    assert tuple(img.pixels[0, 0]) == (255, 0, 0, 128)
    s = svg("<image xlink:href='data:image/jpeg;base64,%s' width='20'/>"
            % base64.b64encode(png_bytes(4, 2, "L", "JPEG")).decode(), "")
    img, _, _ = only(s)
    assert img.rect == pytest.approx((0, 0, 20, 10)) and img.pixels.shape == (2, 4, 4)
    s = svg("<image href='data:image/png;base64,%s' width='100' height='100' "
            "preserveAspectRatio='xMinYMin slice'/>" % b64, "")
    img, _, _ = only(s)
    assert img.rect == pytest.approx((0, 0, 200, 100)) and img.clip == (0, 0, 100, 100)


def test_percent_encoded_data_uri():
    from urllib.parse import quote
    s = svg("<image href='data:image/png,%s'/>" % quote(png_bytes(3, 3)), "")
    assert only(s)[0].rect == (0, 0, 3, 3)


def test_bad_images_are_warnings(tmp_path):
    good = png_bytes(2, 2)
    (tmp_path / "sub").mkdir()
    (tmp_path / "sub" / "ok.png").write_bytes(good)
    (tmp_path / "secret.png").write_bytes(good)
    header = good[:16] + (70000).to_bytes(4, "big") + (70000).to_bytes(4, "big")
    cases = ["data:image/png;base64,%s" % base64.b64encode(good[:40]).decode(),
             "data:image/png;base64,%s" % base64.b64encode(header + good[24:]).decode(),
             "../secret.png", "/etc/passwd", "http://example.com/a.png", "file:///a.png",
             "missing.png", "data:image/svg+xml;utf8,%3Csvg/%3E"]
    body = "".join("<image href='%s' width='1' height='1'/>" % h for h in cases)
    doc = tmp_path / "sub" / "a.svg"
    doc.write_text("<svg xmlns='http://www.w3.org/2000/svg'>%s<image href='ok.png'/></svg>" % body)
    s = load_scene(doc)
    (img, _, _), = leaves(s)
    assert img.pixels.shape == (2, 2, 4)
    assert len(s.warnings) >= len(cases) - 1


def _groups(scene):
    out, todo = [], [scene.root]
    while todo:
        g = todo.pop()
        out.append(g)
        todo.extend(c for c in g.children if isinstance(c, Group))
    return out


@pytest.mark.parametrize("how", ['style="clip-path: url(#c)"', 'clip-path="url(#c)"',
                                 'class="k"'])
def test_effects_from_any_source_are_applied(how):
    """The walk skips the effect, filter and unsupported checks only for elements with none
    of their attributes and no sheet rule: a clip path from a style attribute, an attribute
    or a sheet rule is still applied, and a sheet's unsupported property still warned."""
    scene = svg('<style>.k { clip-path: url(#c); clip: rect(0 0 1 1) }</style>'
                '<clipPath id="c"><rect width="5" height="5"/></clipPath>'
                '<rect %s width="50" height="50"/><rect x="60" width="9" height="9"/>' % how)
    clipped = [g for g in _groups(scene) if g.clip_path is not None]
    assert len(clipped) == 1 and len(leaves(scene)) == 2
    assert any("'clip' property" in w for w in scene.warnings) == (how == 'class="k"')


def test_resolving_leaves_no_cycle():
    """The resolver and its helpers refer to each other; resolve_document breaks that cycle,
    so the element tree and the resolver go by reference counting (the cycle collector,
    run right after, finds nothing of theirs)."""
    import gc
    doc = ('<svg xmlns="http://www.w3.org/2000/svg" width="50" height="50"><defs>'
           '<clipPath id="c"><rect width="9" height="9"/></clipPath><marker id="m">'
           '<circle r="2"/></marker><linearGradient id="g"><stop offset="0"/>'
           '<stop offset="1" stop-color="red"/></linearGradient></defs>'
           '<g transform="rotate(3)"><rect width="20" height="20" clip-path="url(#c)" '
           'fill="url(#g)"/><path d="M0 0 L9 9 L20 0" stroke="red" marker-mid="url(#m)"/>'
           '<use href="#c"/></g></svg>').encode()
    load_scene(doc)   # modules and caches
    gc.collect()
    enabled = gc.isenabled()
    gc.disable()
    try:
        scene = load_scene(doc)
        assert gc.collect() == 0
    finally:
        if enabled:
            gc.enable()
    assert len(leaves(scene)) == 3
