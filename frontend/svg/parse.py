"""XML bytes into an element tree of SVG local names, safely and leniently.

Input: the document bytes. Output: `parse_document(data)` -> `(root, warnings)` where root is
an `xml.etree.ElementTree.Element` whose tags are SVG local names ("svg", "rect", ...) and
whose attribute keys are local names too, with `xlink:href` kept as "xlink:href" and `xml:`
attributes as "xml:...". Elements of foreign namespaces (inkscape, sodipodi, rdf, ...) get
the tag "" so the resolver skips them with their subtrees; foreign attributes are dropped.
Raises `SvgError` when there is nothing to render: empty or binary input, malformed XML,
any entity declaration or external reference (defusedxml), or a root that is not <svg>.

Leniency, as browsers' error recovery for hand-written files: a document without the SVG
`xmlns` is read as SVG; undeclared prefixes (`xlink:href` without `xmlns:xlink`, ...) are
declared on the root tag and the parse is retried once.
"""
from __future__ import annotations

import re
from xml.etree.ElementTree import ParseError

import defusedxml.ElementTree as DET
from defusedxml import DefusedXmlException

SVG_NS = "http://www.w3.org/2000/svg"
XLINK_NS = "http://www.w3.org/1999/xlink"
XML_NS = "http://www.w3.org/XML/1998/namespace"
_UNDECLARED_NS = "urn:tilerast:undeclared:"   # stand-in namespace for undeclared prefixes


class SvgError(Exception):
    """The document cannot be rendered at all; the message is one line."""


_ROOT_TAG = re.compile(rb"<(?:[\w.-]+:)?svg\b", re.I)
_PREFIX_USE = re.compile(rb"[<\s/]([A-Za-z_][\w.-]*):[A-Za-z_][\w.-]*")
_PREFIX_DECL = re.compile(rb"xmlns:([A-Za-z_][\w.-]*)\s*=")


def _check_bytes(data: bytes) -> None:
    if not data or not data.strip():
        raise SvgError("the document is empty")
    head = data[:4096]
    if b"\x00" in head and not head.startswith((b"\xff\xfe", b"\xfe\xff")):
        raise SvgError("the document is binary, not SVG text")
    if head.startswith(b"\x1f\x8b"):
        raise SvgError("compressed SVG (svgz) is not supported")


def _declare_prefixes(data: bytes) -> bytes | None:
    """`data` with xmlns declarations for the prefixes it uses but never declares, injected
    into the root tag; None when there is nothing to add."""
    used = set(_PREFIX_USE.findall(data)) - {b"xml", b"xmlns"}
    missing = used - set(_PREFIX_DECL.findall(data))
    m = _ROOT_TAG.search(data)
    if not missing or not m:
        return None
    decls = b"".join(b' xmlns:%s="%s"' % (p, XLINK_NS.encode() if p == b"xlink"
                                          else _UNDECLARED_NS.encode() + p)
                     for p in sorted(missing))
    return data[:m.end()] + decls + data[m.end():]


def _fromstring(data: bytes):
    try:
        return DET.fromstring(data, forbid_dtd=False, forbid_entities=True,
                              forbid_external=True)
    except DefusedXmlException as exc:
        raise SvgError("refused: the document declares entities or external references "
                       "(%s)" % type(exc).__name__) from None


def _local(name: str) -> tuple[str, str]:
    if name.startswith("{"):
        ns, _, local = name[1:].partition("}")
        return ns, local
    return "", name


def _normalise(root) -> None:
    """Rewrite tags and attribute keys to local names, in place, without recursion."""
    for el in root.iter():
        ns, local = _local(el.tag) if isinstance(el.tag, str) else ("#", "")
        el.tag = local if ns in ("", SVG_NS) else ""
        if not el.attrib:
            continue
        attrs = {}
        for key, value in el.attrib.items():
            ans, alocal = _local(key)
            if ans == "":
                attrs.setdefault(alocal, value)
            elif ans == XLINK_NS or ans == _UNDECLARED_NS + "xlink":
                attrs["xlink:" + alocal] = value
            elif ans == XML_NS:
                attrs["xml:" + alocal] = value
            elif ans == SVG_NS:
                attrs.setdefault(alocal, value)
        el.attrib.clear()
        el.attrib.update(attrs)


def parse_document(data: bytes):
    """The normalised root element and the parse warnings; raises SvgError."""
    _check_bytes(data)
    warnings: list[str] = []
    try:
        root = _fromstring(data)
    except ParseError as exc:
        fixed = _declare_prefixes(data)
        if fixed is None:
            raise SvgError("not well-formed XML: %s" % exc) from None
        try:
            root = _fromstring(fixed)
        except ParseError as exc2:
            raise SvgError("not well-formed XML: %s" % exc2) from None
        warnings.append("undeclared namespace prefixes were declared to read the file")
    ns, local = _local(root.tag)
    if local != "svg" or ns not in ("", SVG_NS):
        raise SvgError("the root element is <%s>, not <svg>" % local)
    if ns == "":
        warnings.append("the root <svg> has no SVG xmlns; read as SVG anyway")
    _normalise(root)
    return root, warnings
