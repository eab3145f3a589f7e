"""Numerical hard cases through the real pipeline (SVG -> Scene -> CommandList -> pixels):
watertight meshes, slivers, degenerate triangles, huge and tiny coordinates, NaN and
infinity, extreme zoom, singular transforms, deep nesting and huge polygons."""
from __future__ import annotations

import numpy as np
import pytest

from frontend.svg.transform import parse_transform
from tilerast.commands import CommandListBuilder, Rule
from tilerast.limits import FIXED_ONE, GUARD_PX
from tilerast.render import RenderSettings, render_commands
from tilerast.viewport import Viewport

from ..naive import inside_samples, naive_render, sample_lattice
from .helpers import commands_and_setup, doc, render, render_view

W = 40
MESH_XF = "translate(3.37 2.11) rotate(17.3 20 20) scale(0.97 1.03)"


def _grid(g: int) -> np.ndarray:
    return np.linspace(4.0, 36.0, g + 1) + np.sin(np.arange(g + 1)) * 0.3   # uneven spacing


def _mesh_svg(g: int, one_draw: bool) -> bytes:
    """A g x g grid of quads split into triangles over 4..36 px, each triangle its own
    translucent path (one_draw=False) or all of them one path (one_draw=True)."""
    xs = _grid(g)
    tris = []
    for j in range(g):
        for i in range(g):
            a, b = (xs[i], xs[j]), (xs[i + 1], xs[j])
            c, d = (xs[i], xs[j + 1]), (xs[i + 1], xs[j + 1])
            tris += [(a, b, d), (a, d, c)] if (i + j) % 2 else [(a, b, c), (b, d, c)]
    ds = ["M%r %r L%r %r L%r %r Z" % tuple(float(v) for v in (*p, *q, *r)) for p, q, r in tris]
    if one_draw:
        body = '<path d="%s" fill="#2050c0" fill-opacity="0.5"/>' % " ".join(ds)
    else:
        body = "".join('<path d="%s" fill="#2050c0" fill-opacity="0.5"/>' % d for d in ds)
    return doc('<g transform="%s">%s</g>' % (MESH_XF, body))


@pytest.mark.parametrize("n", range(1, 9))
def test_watertight_mesh_every_sample_blended_once(n):
    """Per sample, the triangles of the mesh cover it at most once (no double blend on a
    shared edge) and at least once inside the mesh (no gap), at every sample rate."""
    _, _, sc, _ = commands_and_setup(_mesh_svg(6, one_draw=False), W, W, n)
    px, py = sample_lattice(W, W, n)
    count = np.zeros(px.shape, np.int64)
    for xy in sc.tri_xy:
        count += inside_samples(xy, n, px, py)
    assert count.max() == 1
    # inside: the samples of the mesh's outline shrunk by a pixel (its boundary vertices are
    # snapped one by one, so the outline is only straight to 1/256 px)
    lo, hi = _grid(6)[[0, -1]]
    corners = parse_transform(MESH_XF).apply(np.array([[lo, lo], [hi, lo], [hi, hi], [lo, hi]]))
    centre = corners.mean(axis=0)
    inner = centre + (corners - centre) * 0.9
    sx, sy = px / (FIXED_ONE * n), py / (FIXED_ONE * n)
    inside = np.ones(px.shape, bool)
    for k in range(4):
        (ax, ay), (bx, by) = inner[k], inner[(k + 1) % 4]
        inside &= (bx - ax) * (sy - ay) - (by - ay) * (sx - ax) > 0
    assert inside.sum() > 0.5 * px.size
    assert (count[inside] == 1).all()


@pytest.mark.parametrize("n", [1, 3, 4, 8])
def test_watertight_mesh_separate_draws_equal_one_draw(n):
    """Each triangle a separate translucent draw renders exactly like the whole mesh as one
    nonzero fill: a sample covered twice would blend twice and differ."""
    sep, _ = render(_mesh_svg(6, one_draw=False), sample_rate=n)
    one, _ = render(_mesh_svg(6, one_draw=True), sample_rate=n)
    assert np.array_equal(sep, one)
    assert (sep[20, 20] == sep[18, 22]).all() and sep[20, 20, 3] == 128


def test_mesh_is_identical_for_every_worker_count_and_tile_size():
    svg = _mesh_svg(10, one_draw=False)
    ref, _ = render(svg, sample_rate=4, workers=1, tile_size=64, width=300)
    for workers, tile in [(2, 8), (2, 64), (1, 16), (3, 512)]:
        img, _ = render(svg, sample_rate=4, workers=workers, tile_size=tile, width=300)
        assert np.array_equal(ref, img), (workers, tile)


def _matches_naive(svg: bytes, n: int = 4, w: int = W, h: int = W) -> np.ndarray:
    cl, vp, sc, _ = commands_and_setup(svg, w, h, n)
    fast = render_commands(cl, vp, RenderSettings(sample_rate=n, workers=1, tile_size=8)).image
    assert np.array_equal(fast, naive_render(sc, w, h, n, "linear"))
    return fast


def test_slivers_a_millionth_of_a_pixel_wide():
    img = _matches_naive(doc('<path d="M2 2 L2.000001 2 L2 38 Z"/>'
                             '<path d="M5 5 L35 35.000001 L35 35 Z" fill="red"/>'
                             '<path d="M10 1 L10.000001 1 L10.000001 39 L10 39 Z"/>'))
    assert img[..., 3].max() <= 255 // 16 + 1   # at most one sample in a pixel, if any


def test_zero_area_collinear_and_repeated_points():
    base = '<path d="M1 1 L30 3 L20 30 Z" fill="#0a0"/>'
    degenerate = ('<path d="M1 1 L5 5 L9 9 Z"/>'                 # collinear
                  '<polygon points="3,3 3,3 3,3"/>'              # one point thrice
                  '<path d="M4 4 L4 4 Z"/>'                      # zero length
                  '<path d="M0 0 L40 0 L40 0 L0 0 Z"/>')         # a folded line
    clean = _matches_naive(doc(base))
    assert np.array_equal(_matches_naive(doc(base + degenerate)), clean)
    repeated = '<path d="M1 1 L1 1 L30 3 L30 3 L30 3 L20 30 L1 1 Z" fill="#0a0"/>'
    assert np.array_equal(_matches_naive(doc(repeated)), clean)


def test_coordinates_of_1e30_are_clipped_before_fixed_point():
    svg = doc('<path d="M-1e30 -1e30 L1e30 -1e30 L0 1e30 Z" fill="#0f0"/>'
              '<path d="M-1e30 20 L1e30 20.5 L1e30 21 Z" fill="#f00"/>')
    _, _, sc, stats = commands_and_setup(svg, W, W, 8)
    assert stats.clipped >= 2 and len(sc.tri_xy) + len(sc.edge_fx)
    for fixed in (sc.tri_xy, sc.edge_fx):   # int64 edge functions cannot overflow
        assert len(fixed) == 0 or np.abs(fixed).max() < GUARD_PX * FIXED_ONE
    img = _matches_naive(svg, n=8)
    assert (img[..., 3] == 255).all()


def test_tiny_triangles_offset_by_1e15():
    """1e15 + k/8 is exact in float64, so the shape lands where the same shape at the origin
    does; a 0.3 px triangle at 1e15 rounds to the float grid and renders without overflow."""
    far = doc('<g transform="translate(-1e15 -1e15)"><path d="M1000000000000010 '
              '1000000000000010 l20 0 l0 20 z"/><path d="M1e15 1e15 l0.3 0 l0 0.3 z"/></g>')
    near = doc('<path d="M10 10 l20 0 l0 20 z"/><path d="M0 0 l0.25 0 l0 0.25 z"/>')
    assert np.array_equal(_matches_naive(far), _matches_naive(near))


@pytest.mark.parametrize("bad", [np.nan, np.inf, -np.inf])
def test_non_finite_geometry_is_skipped_with_a_warning(bad):
    b = CommandListBuilder()
    p = b.solid_paint((0.1, 0.6, 0.2, 1.0))
    b.fill([[bad, 0], [30, 5], [5, 30]], [[0, 1, 2]], Rule.NONZERO, p)
    b.hairline([[0, 20], [bad, 21]], [[0, 1]], p, 0.5)
    b.fill([[2, 2], [30, 4], [4, 30]], [[0, 1, 2]], Rule.NONZERO, p)
    r = render_commands(b.build(), Viewport.fit(W, W, W, W), RenderSettings(workers=1))
    assert r.image[10, 10, 3] == 255 and r.image[38, 38, 3] == 0
    assert any("non-finite" in w for w in r.warnings)


def test_svg_overflowing_to_infinity_renders_the_rest_and_warns():
    # each scale alone is invertible; their product overflows to infinity in flatten
    svg = doc('<g transform="scale(1e120)"><g transform="scale(1e120)"><g transform="scale(1e120)">'
              '<rect width="5" height="5"/></g></g></g><rect x="10" y="10" width="20" height="20"/>')
    img, warnings = render(svg)
    assert img[20, 20, 3] == 255 and img[2, 2, 3] == 0
    assert any("non-finite" in w for w in warnings)


def test_a_scale_of_1e100_along_one_axis_renders_the_rest():
    # the transform's stretch squared overflows: once an OverflowError from Affine.max_scale
    svg = doc('<g transform="scale(1e100, 1)"><rect width="1e-99" height="5"/></g>'
              '<rect x="10" y="10" width="20" height="20"/>')
    img, _ = render(svg)
    assert img[20, 20, 3] == 255


CIRCLE = doc('<circle cx="50" cy="50" r="40" fill="#000"/>', 'width="100" height="100"')


def test_zoom_1e6_about_an_edge_is_a_straight_half_plane():
    vp = Viewport.fit(100, 100, 64, 64).zoom(1e6, 0, 0)
    wx, wy = 90.0, 50.0   # the circle's rightmost point, to the centre of the screen
    vp = Viewport(wx, wy, vp.span, 64, 64)
    img = render_view(CIRCLE, vp)
    a = img[..., 3].astype(int)
    assert (a[:, :31] == 255).all() and (a[:, 33:] == 0).all()


def test_zoom_1e_minus_6_shrinks_the_drawing_below_a_sample():
    vp = Viewport.fit(100, 100, 64, 64).zoom(1e-6, 32, 32)
    img = render_view(CIRCLE, vp)
    assert img[..., 3].sum() <= 255 // 16 + 1


def test_image_under_singular_and_near_singular_transforms():
    import base64
    import io

    from PIL import Image as PILImage
    buf = io.BytesIO()
    PILImage.new("RGBA", (4, 4), (255, 0, 0, 255)).save(buf, "PNG")
    href = "data:image/png;base64," + base64.b64encode(buf.getvalue()).decode()
    im = '<image href="%s" width="30" height="30" transform="%%s"/>' % href
    for xf in ["scale(0)", "scale(0 1)", "matrix(1 1 1 1 0 0)", "scale(1e-300)"]:
        img, _ = render(doc(im % xf))
        assert img[..., 3].max() == 0, xf
    # near-singular but invertible: a thin sliver of image, shaded without overflow (the
    # naive twin shades every pixel, also those far outside where texel indices overflow)
    with np.errstate(invalid="ignore"):
        _matches_naive(doc(im % "matrix(1 1 1 1.000001 0 0)"))
        _matches_naive(doc(im % "scale(1e-150)"))


def test_twenty_thousand_nested_groups_render():
    n = 20_000
    svg = doc('<g transform="translate(0.0001 0)">' * n + '<rect width="20" height="20"/>'
              + "</g>" * n)
    img, _ = render(svg)
    assert img[10, 10, 3] == 255 and img[30, 30, 3] == 0


def test_twenty_thousand_nested_translucent_groups_render():
    n = 20_000
    body = '<g opacity="0.99">' * n + '<rect width="20" height="20"/><rect x="20" y="20" ' \
        'width="20" height="20"/>' + "</g>" * n
    img, warnings = render(doc(body))
    assert img[10, 10, 3] == img[30, 30, 3] and img[30, 10, 3] == 0
    assert any("deeper than" in w for w in warnings)


def test_polygon_of_200000_vertices():
    rng = np.random.default_rng(7)
    k = 200_000
    ang = np.sort(rng.uniform(0, 2 * np.pi, k))
    rad = 15 + rng.uniform(-0.5, 0.5, k)   # a star-shaped, jagged ring around (20, 20)
    pts = np.stack([20 + rad * np.cos(ang), 20 + rad * np.sin(ang)], axis=1)
    svg = doc('<polygon points="%s"/>' % " ".join("%.4f,%.4f" % tuple(p) for p in pts))
    img, _ = render(svg)
    assert img[20, 20, 3] == 255 and img[1, 1, 3] == 0 and img[20, 39, 3] == 0
