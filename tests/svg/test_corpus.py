"""Every seed file and every conformance SVG loads; odd conformance cases resolve as resvg's
reference PNGs show. Read in place from ../shared; skipped when the folder is absent."""
import glob
import os

import pytest

from frontend.scene import Color, Image, Shape
from frontend.svg import load_scene

from .helpers import leaves

HERE = os.path.dirname(os.path.abspath(__file__))
SHARED = os.path.normpath(os.path.join(HERE, "..", "..", "..", "shared"))
SEEDS = sorted(glob.glob(os.path.join(SHARED, "seed-svg", "**", "*.svg"), recursive=True))
TESTS = os.path.join(SHARED, "conformance", "resvg", "tests")
CONFORMANCE = sorted(glob.glob(os.path.join(TESTS, "**", "*.svg"), recursive=True))


def conf(name):
    path = os.path.join(TESTS, name + ".svg")
    if not os.path.exists(path):
        pytest.skip("conformance folder absent: %s" % TESTS)
    return load_scene(path)


def drawn(scene):
    """The leaves other than the black image frame every resvg test carries."""
    return [row for row in leaves(scene) if row[0].id != "frame"]


@pytest.mark.skipif(not SEEDS, reason="no seed files under %s" % SHARED)
def test_all_seed_files_load():
    for path in SEEDS:
        s = load_scene(path)
        assert s.width > 0 and s.height > 0, path
    assert len(SEEDS) >= 89


@pytest.mark.skipif(not CONFORMANCE, reason="no conformance tests under %s" % TESTS)
def test_all_conformance_files_load():
    for path in CONFORMANCE:
        s = load_scene(path)
        assert s.width > 0, path


def test_point_cloud_seed():
    path = os.path.join(SHARED, "seed-svg", "cmu462", "basic", "test1.svg")
    if not os.path.exists(path):
        pytest.skip("seed folder absent")
    rows = leaves(load_scene(path))
    assert len(rows) > 10_000 and all(n.point for n, _, _ in rows)


@pytest.mark.parametrize("name", [
    "painting/fill/funcIRI-to-an-unsupported-element",
    "painting/stroke/funcIRI-to-unsupported-element",
    "painting/fill/funcIRI-to-a-missing-element-with-a-none-fallback",
    "shapes/rect/zero-width-attribute-processing", "shapes/rect/vw-and-vh-values",
    "shapes/rect/vmin-and-vmax-values", "structure/style-attribute/non-presentational-attribute",
    "structure/use/recursive", "structure/use/nested-recursive-1",
    "structure/use/nested-recursive-2",
    "structure/defs/ignore-shapes-inside-defs",
])
def test_cases_that_draw_nothing(name):
    assert drawn(conf(name)) == []


@pytest.mark.parametrize("name,rgba", [
    ("painting/fill/random-value", (0, 0, 0, 1)), ("painting/fill/invalid-#RRGGBB-2", (0, 0, 0, 1)),
    ("painting/fill/rgba-0-127-0--1", (0, 127 / 255, 0, 0)),
    ("painting/color/inherit", (0, 128 / 255, 0, 1)),
    ("structure/use/with-currentColor", (0, 128 / 255, 0, 1)),
    ("structure/style-attribute/comments", (0, 128 / 255, 0, 1)),
    ("painting/fill/hsl-120-200percent-25percent", (0, 0.5, 0, 1)),
])
def test_fill_colours(name, rgba):
    shape = drawn(conf(name))[-1][0]
    assert shape.fill.paint == pytest.approx(Color(*rgba), abs=1e-3) or \
        (shape.fill.paint.r, shape.fill.paint.g, shape.fill.paint.b, shape.fill.paint.a) == \
        pytest.approx(rgba, abs=1e-3)


def test_invalid_values_fall_back():
    (node, _, op), = [r for r in drawn(conf("painting/opacity/invalid-value-2")) if r[0].id == "rect1"]
    assert op == 1.0
    node = drawn(conf("painting/stroke-miterlimit/value-with-mm"))[0][0]
    assert node.stroke.miter_limit == 4.0
    rows = drawn(conf("shapes/rect/invalid-length"))
    assert [n.id for n, _, _ in rows] == ["rect1"]
    node, _, _ = drawn(conf("shapes/rect/invalid-coordinates"))[0]
    assert node.path.points[0].tolist() == [0, 0]


def test_style_transform_and_recursion_cases():
    _, t, _ = drawn(conf("structure/style-attribute/transform"))[0]
    assert t.apply_point(10, 10) == pytest.approx((20, 20))     # the style scale(2) applies
    rows = drawn(conf("structure/use/indirect-recursive-2"))
    assert [n.id for n, _, _ in rows] == ["rect1"] and rows[0][2] == 0.5
    rows = drawn(conf("structure/use/duplicated-IDs"))
    assert rows[0][0].fill.paint == Color(0, 128 / 255, 0)


def test_images_and_nested_svg_cases():
    img = drawn(conf("structure/image/no-height-non-square"))[0][0]
    assert isinstance(img, Image) and img.rect == pytest.approx((25, 62.5, 150, 75))
    img = drawn(conf("structure/image/external-png"))[0][0]
    assert isinstance(img, Image)
    rows = drawn(conf("structure/svg/nested-svg-with-rect-and-viewBox-1"))
    assert rows and all(isinstance(n, Shape) for n, _, _ in rows)
    s = conf("structure/svg/preserveAspectRatio=xMidYMid-slice")
    assert (s.width, s.height) != (0, 0)


def test_hidden_shape_is_dropped():
    assert [n.id for n, _, _ in drawn(conf("painting/visibility/hidden-on-shape"))] == ["rect1"]
