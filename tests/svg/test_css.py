"""The CSS cascade (frontend.svg.css) against what a browser computes, and CSS Color 4.

Each case writes down the fill a browser gives the element with id `t`, and why (CSS 2.1
section 6.4: origin and importance, then specificity (ids, classes / attributes /
pseudo-classes, types), then source order; presentation attributes are author rules of
specificity 0 that come before every sheet)."""
import pytest

from frontend.scene import Color
from frontend.svg.color import parse_color

from .helpers import leaves, svg

RED, GREEN, BLUE = Color(1, 0, 0), Color(0, 128 / 255, 0), Color(0, 0, 1)


def fill_of(body):
    scene = svg(body)
    shapes = {n.id: n for n, _, _ in leaves(scene)}
    return shapes["t"].fill.paint, scene.warnings


CASES = [
    # (sheet, element, expected, why)
    ("rect { fill: green }", '<rect id="t" fill="red" width="9" height="9"/>', GREEN,
     "any sheet rule beats a presentation attribute"),
    ("#t { fill: green } .c { fill: red }", '<rect id="t" class="c" width="9" height="9"/>',
     GREEN, "an id (1,0,0) beats a class (0,1,0) whatever the order"),
    (".c { fill: green } rect { fill: red }", '<rect id="t" class="c" width="9" height="9"/>',
     GREEN, "a class beats a type selector declared later"),
    ("rect { fill: red } rect { fill: green }", '<rect id="t" width="9" height="9"/>',
     GREEN, "equal specificity: the later rule wins"),
    ("#t { fill: green !important } #t { fill: red }", '<rect id="t" width="9" height="9"/>',
     GREEN, "!important beats a later normal rule of the same specificity"),
    ("rect { fill: green !important }",
     '<rect id="t" style="fill: red" width="9" height="9"/>', GREEN,
     "an important sheet rule beats a normal style attribute"),
    ("rect { fill: red !important }",
     '<rect id="t" style="fill: green !important" width="9" height="9"/>', GREEN,
     "an important style attribute beats an important sheet rule"),
    ("#t { fill: red }", '<rect id="t" style="fill: green" width="9" height="9"/>', GREEN,
     "the style attribute beats every normal rule, even an id"),
    ("g > rect { fill: green } svg > rect { fill: red }",
     '<g><rect id="t" width="9" height="9"/></g>', GREEN,
     "the child combinator matches the parent only"),
    ("svg rect { fill: green }", '<g><g><rect id="t" width="9" height="9"/></g></g>', GREEN,
     "the descendant combinator matches any ancestor"),
    ("rect + rect { fill: green }",
     '<rect width="9" height="9"/><rect id="t" fill="red" width="9" height="9"/>', GREEN,
     "the adjacent sibling combinator"),
    ("rect ~ circle { fill: green }",
     '<rect width="9" height="9"/><g/><circle id="t" fill="red" r="5"/>', GREEN,
     "the general sibling combinator skips elements in between"),
    ("rect:first-child { fill: red }",
     '<g><circle r="1"/><rect id="t" fill="green" width="9" height="9"/></g>', GREEN,
     ":first-child does not match a second child, so the attribute stays"),
    ("[data-k='v'] { fill: green }", '<rect id="t" data-k="v" width="9" height="9"/>',
     GREEN, "an attribute selector with a value"),
    ("* { fill: green }", '<rect id="t" width="9" height="9"/>', GREEN,
     "the universal selector"),
    ("g { fill: green }", '<g><rect id="t" width="9" height="9"/></g>', GREEN,
     "fill inherits from a group the sheet styled"),
    ("g { fill: red } rect { fill: inherit }",
     '<g style="fill: green"><rect id="t" width="9" height="9"/></g>', GREEN,
     "inherit takes the parent's computed value (its style attribute beat the sheet)"),
    ("@media print { rect { fill: red } } rect { fill: green }",
     '<rect id="t" width="9" height="9"/>', GREEN,
     "an unknown at-rule is skipped with its block; the next rule still applies"),
    ("rect { fill: rgb(0 128 0 / 100%) }", '<rect id="t" width="9" height="9"/>', GREEN,
     "CSS Color 4's space-and-slash form in a sheet"),
]


@pytest.mark.parametrize("sheet,element,expected,why", CASES, ids=[c[3] for c in CASES])
def test_cascade_as_a_browser_computes(sheet, element, expected, why):
    paint, _ = fill_of("<style>%s</style>%s" % (sheet, element))
    assert paint == expected, why


def test_import_is_refused_with_a_warning():
    paint, warnings = fill_of('<style>@import url(http://example.com/a.css); '
                              'rect { fill: green }</style><rect id="t" width="9" height="9"/>')
    assert paint == GREEN
    assert any("@import" in w for w in warnings)


def test_cdata_sheet_and_unknown_type():
    paint, _ = fill_of('<style><![CDATA[ rect > x, #t { fill: green } ]]></style>'
                       '<style type="text/other">#t { fill: red }</style>'
                       '<rect id="t" width="9" height="9"/>')
    assert paint == GREEN


def test_bad_selector_skips_its_rule_only():
    paint, warnings = fill_of('<style>rect::before { fill: red } :unknown-thing { fill: red }'
                              ' rect { fill: green }</style><rect id="t" width="9" height="9"/>')
    assert paint == GREEN
    assert warnings


def test_marker_shorthand_only_from_css():
    from frontend.svg.style import INITIAL, compute_style
    from frontend.svg.css import StyleSheet
    from frontend.svg.parse import parse_document
    root, _ = parse_document(b'<svg xmlns="http://www.w3.org/2000/svg"><style>'
                             b'.m { marker: url(#a) }</style><path class="m"/>'
                             b'<path marker="url(#a)"/></svg>')
    sheet = StyleSheet(["".join(root[0].itertext())], root)
    by_css = compute_style(root[1], INITIAL, sheet)
    by_attr = compute_style(root[2], INITIAL, sheet)
    assert by_css["marker-start"] == by_css["marker-end"] == "a"
    assert by_attr["marker-start"] is None


@pytest.mark.parametrize("text,rgba", [
    ("rgba(0, 127, 0, 50%)", (0, 127, 0, 0.5)),
    ("rgb(0 127 0 / 0.5)", (0, 127, 0, 0.5)),
    ("rgb(0% 50% 100%)", (0, 127.5, 255, 1)),
    ("hsl(120deg 100% 25% / 25%)", (0, 127.5, 0, 0.25)),
    ("hsl(0.5turn, 100%, 50%)", (0, 255, 255, 1)),
    ("hwb(120 0% 50%)", (0, 127.5, 0, 1)),          # pure green scaled by 1 - 0 - 0.5
    ("hwb(0 60% 60%)", (127.5, 127.5, 127.5, 1)),   # W + B >= 1: grey W / (W + B)
    ("hwb(240 20% 0%)", (51, 51, 255, 1)),          # blue, W lifts the other channels
    ("Canvas", (255, 255, 255, 1)),
    ("CanvasText", (0, 0, 0, 1)),
])
def test_css_color_4(text, rgba):
    c = parse_color(text)
    assert c is not None
    assert (c.r * 255, c.g * 255, c.b * 255, c.a) == pytest.approx(rgba)


@pytest.mark.parametrize("text", ["rgb(1, 2)", "rgb(1deg, 2, 3)", "hwb(1 2 3 4 5)",
                                  "notacolour", "hsl(10% 20% 30%)"])
def test_invalid_colours(text):
    assert parse_color(text) is None


KEYED_DOC = (b'<svg xmlns="http://www.w3.org/2000/svg"><style>%s</style>'
             b'<g class="a"><g id="k"><rect class="c"/><rect class="c d"/><circle/></g>'
             b'<rect class="c"/><g class="b"><rect class="c" style="fill: blue"/></g></g>'
             b'<rect class="c"/><g class="b"><rect class="d"/><rect class="c"/></g></svg>')
KEYED_SHEET = (b".c { fill: red } .a .c { fill: green } .a > .c { stroke: blue } "
               b"#k * { opacity: 0.5 } g.b > rect.c { fill: navy !important } "
               b".d, circle { stroke-width: 3 }")


@pytest.mark.parametrize("extra,why", [
    (b"", "the same sheet, matched once per (tag, class, id, parent chain)"),
    (b"rect:first-child { stroke: black }", "a pseudo-class: every element matched alone"),
    (b"[class~=d] { fill: yellow }", "an attribute selector: every element matched alone"),
])
def test_keyed_matching_equals_per_element_matching(extra, why):
    """A sheet of type, class, id, universal, descendant and child selectors is matched
    once per element key; the cascade of every element must equal cssselect2's matching
    of that element alone (the same sheet with an attribute rule that matches nothing
    forces the per-element walk)."""
    from frontend.svg.css import StyleSheet
    from frontend.svg.parse import parse_document
    from frontend.svg.style import PRESENTATION
    names = PRESENTATION | {"marker"}
    sheet_text = KEYED_SHEET + b" " + extra
    root, _ = parse_document(KEYED_DOC % sheet_text)
    forced, _ = parse_document(KEYED_DOC % (sheet_text + b" [data-none] { fill: red }"))
    keyed = StyleSheet(["".join(root[0].itertext())], root)
    alone = StyleSheet(["".join(forced[0].itertext())], forced)
    got = [keyed.cascade(el, PRESENTATION, names) for el in root.iter()]
    want = [alone.cascade(el, PRESENTATION, names) for el in forced.iter()]
    assert got == want, why
    assert any(g.get("fill") == "green" for g in got) and \
        any(g.get("fill") == "navy" for g in got), "the sheet matched nothing"
