"""The XML layer: safety refusals, lenient namespaces, fatal errors."""
import pytest

from frontend.svg import SvgError, load_scene
from frontend.svg.parse import parse_document

BILLION_LAUGHS = b"""<?xml version="1.0"?>
<!DOCTYPE svg [
 <!ENTITY a "aaaaaaaaaa">
 <!ENTITY b "&a;&a;&a;&a;&a;&a;&a;&a;&a;&a;">
 <!ENTITY c "&b;&b;&b;&b;&b;&b;&b;&b;&b;&b;">
]>
<svg xmlns="http://www.w3.org/2000/svg"><text>&c;</text></svg>"""

EXTERNAL = b"""<?xml version="1.0"?>
<!DOCTYPE svg [<!ENTITY xxe SYSTEM "file:///etc/passwd">]>
<svg xmlns="http://www.w3.org/2000/svg"><title>&xxe;</title></svg>"""

PARAMETER = b"""<?xml version="1.0"?>
<!DOCTYPE svg [<!ENTITY % p SYSTEM "http://example.invalid/x.dtd"> %p;]>
<svg xmlns="http://www.w3.org/2000/svg"/>"""

DOCTYPE = b"""<?xml version="1.0" standalone="no"?>
<!DOCTYPE svg PUBLIC "-//W3C//DTD SVG 1.1//EN" "http://www.w3.org/Graphics/SVG/1.1/DTD/svg11.dtd">
<svg xmlns="http://www.w3.org/2000/svg" width="10" height="10"><rect width="5" height="5"/></svg>"""


@pytest.mark.parametrize("doc", [BILLION_LAUGHS, EXTERNAL, PARAMETER])
def test_entities_are_refused(doc):
    with pytest.raises(SvgError):
        load_scene(doc)


def test_public_doctype_is_accepted():
    s = load_scene(DOCTYPE)
    assert len(s.root.children) == 1


@pytest.mark.parametrize("doc", [b"", b"   \n", b"\x89PNG\r\n\x1a\n\x00\x00\x00", b"<svg",
                                 b"not xml at all", b"<html><body/></html>",
                                 b'<x:svg xmlns:x="urn:other"/>', b"\x1f\x8b\x08\x00"])
def test_fatal_documents(doc):
    with pytest.raises(SvgError) as info:
        load_scene(doc)
    assert "\n" not in str(info.value)


def test_missing_file_is_an_svg_error(tmp_path):
    with pytest.raises(SvgError):
        load_scene(tmp_path / "nope.svg")


def test_missing_xmlns_and_undeclared_xlink():
    doc = b"""<svg width="20" height="20"><defs><rect id="r" width="5" height="5"/></defs>
    <use xlink:href="#r" x="2"/><inkscape:foo bar="1"><rect width="9" height="9"/></inkscape:foo>
    </svg>"""
    s = load_scene(doc)
    assert s.width == 20 and len(s.root.children) == 1
    assert any("undeclared" in w for w in s.warnings)


def test_namespaces_are_stripped_and_foreign_elements_dropped():
    doc = b"""<svg xmlns="http://www.w3.org/2000/svg" xmlns:xl="http://www.w3.org/1999/xlink"
      xmlns:sodipodi="http://sodipodi.sourceforge.net/DTD/sodipodi-0.dtd">
      <sodipodi:namedview><rect width="1" height="1"/></sodipodi:namedview>
      <rect id="r" sodipodi:type="x" width="3" height="3"/><use xl:href="#r"/></svg>"""
    root, _ = parse_document(doc)
    tags = [el.tag for el in root.iter()]
    assert tags == ["svg", "", "rect", "rect", "use"]
    assert root[1].attrib == {"id": "r", "width": "3", "height": "3"}
    assert root[2].get("xlink:href") == "#r"
    assert len(load_scene(doc).root.children) == 2


def _tree(root):
    return [(el.tag, tuple(el.attrib.items()), el.text, el.tail) for el in root.iter()]


def _read_both(data: bytes):
    """(tree or error) from defusedxml's reader and from parse's own choice of reader."""
    import defusedxml.ElementTree as DET

    from frontend.svg import parse
    out = []
    for read in (lambda d: DET.fromstring(d, forbid_dtd=False, forbid_entities=True,
                                          forbid_external=True), parse._fromstring):
        try:
            out.append(_tree(read(data)))
        except Exception as exc:   # the error, type and text, is what is compared
            out.append((type(exc).__name__, str(exc)))
    return out


def test_the_c_tree_builder_reads_as_defusedxml():
    """Documents without a doctype take ElementTree's C reader: the same trees and errors."""
    from pathlib import Path
    files = sorted((Path(__file__).resolve().parents[2] / "svg").rglob("*.svg"))
    docs = [f.read_bytes() for f in files] + [
        b'<svg xmlns="http://www.w3.org/2000/svg"><g id="a" x:y="1" xmlns:x="urn:x">t</g>'
        b'<!-- c --><?pi x?><rect/> tail</svg>',
        b'<svg xmlns="http://www.w3.org/2000/svg"><g>&undefined;</g></svg>',
        b'<svg xmlns="http://www.w3.org/2000/svg"><g xlink:href="#a"/></svg>',
        b'<svg><rect width="1"></svg>', b"<?xml version='1.0' encoding='latin-1'?><svg>\xe9</svg>"]
    assert len(docs) > 40
    for data in docs:
        defused, own = _read_both(data)
        assert own == defused, data[:80]


def test_a_doctype_still_goes_to_defusedxml():
    from frontend.svg import parse
    with pytest.raises(SvgError, match="refused"):
        parse._fromstring(BILLION_LAUGHS)
    with pytest.raises(SvgError, match="refused"):   # UTF-16: its doctype's bytes are apart
        parse._fromstring(BILLION_LAUGHS.decode().replace('version="1.0"', 'version="1.0" '
                          'encoding="UTF-16"').encode("utf-16"))
