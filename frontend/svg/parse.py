"""XML bytes into an element tree of SVG local names, safely and leniently.

Input: the document bytes. Output: `parse_document(data)` -> `(root, warnings)` where root is
an `xml.etree.ElementTree.Element` whose tags are SVG local names ("svg", "rect", ...) and
whose attribute keys are local names too, with `xlink:href` kept as "xlink:href" and `xml:`
attributes as "xml:...". Elements of foreign namespaces (inkscape, sodipodi, rdf, ...) get
the tag "" so the resolver skips them with their subtrees; foreign attributes are dropped.
Raises `SvgError` when there is nothing to render: empty or binary input, malformed XML,
any entity declaration or external reference (defusedxml), or a root that is not <svg>.
A document with no `<!DOCTYPE` (so no entity declarations and no external references, the
usual SVG) is read by ElementTree's C tree builder, which gives the same tree and the same
errors; one with a doctype, or NUL bytes (UTF-16), is read by defusedxml.

Leniency, as browsers' error recovery for hand-written files: a document without the SVG
`xmlns` is read as SVG; undeclared prefixes (`xlink:href` without `xmlns:xlink`, ...) are
declared on the root tag and the parse is retried once.

Huge attribute values: expat reads a 21 MB `href="data:..."` at about 30-90 ns a byte (0.7 to
1.9 s), ten times slower than the same bytes as text. So before parsing, every attribute value
that starts with `data:`, is at least `_LIFT_BYTES` long and holds only plain ASCII (no `<`,
`>`, `&`: nothing expat would decode or that could end markup) is cut out and replaced by a
short placeholder with a per-parse random nonce; after the parse each placeholder must be
found as the whole value of one attribute and gets its text back, with the whitespace
normalisation expat would have applied. A placeholder found anywhere else (the bytes were in
a comment or CDATA after all) makes the document parse again as it is. defusedxml still
reads every byte of markup, so the entity and DTD rules are unchanged.
"""
from __future__ import annotations

import os
import re
from xml.etree import ElementTree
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
    if not data or data.isspace():   # stops at the first mark; strip() would copy 21 MB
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
    if b"<!DOCTYPE" not in data and b"\x00" not in data:
        # No document type declaration, so nothing can declare an entity or reference an
        # external one, and the C tree builder reads it (defusedxml's tree builder is Python
        # code per element: 10,000 elements cost it 20-40 ms more). Its trees and errors are
        # defusedxml's (every SVG of the repository and ../shared compared). UTF-16 text,
        # whose "<!DOCTYPE" has NUL bytes between its letters, goes to defusedxml.
        return ElementTree.fromstring(data)
    try:
        return DET.fromstring(data, forbid_dtd=False, forbid_entities=True,
                              forbid_external=True)
    except DefusedXmlException as exc:
        raise SvgError("refused: the document declares entities or external references "
                       "(%s)" % type(exc).__name__) from None


_LIFT_BYTES = 1 << 16   # shorter values cost expat under a millisecond: not worth a lift
_LIFT_BAD = (b"<", b">", b"&")
# expat's attribute-value normalisation: line ends become one LF, then LF and TAB a space
_ATTR_WS = bytes.maketrans(b"\r\n\t", b"   ")


def _closed_before(data: bytes, start: int, end: int, opener: bytes, closer: bytes) -> bool:
    """True when the last `opener` before `end` (if any) is closed before `start`."""
    o = data.rfind(opener, 0, end)
    return o < 0 or 0 <= data.find(closer, o + len(opener), start) < start


def _lift_values(data: bytes) -> tuple[bytes, dict, str]:
    """`data` with its huge plain `data:` attribute values replaced by placeholders, the
    placeholder -> value map (empty when nothing was lifted; `data` is then returned as is)
    and the placeholders' common prefix."""
    lifted: dict = {}
    parts = []
    # secrets.token_hex's bytes, without importing secrets (hmac, hashlib: OpenSSL) to start
    prefix = "data:tilerast-lifted-%s-" % os.urandom(8).hex()
    pos = done = 0
    while True:
        at = data.find(b"data:", pos)
        if at < 0:
            break
        pos = at + 5
        q = at - 1
        if q < 0 or data[q] not in b"\"'":
            continue
        k = q - 1
        while k >= 0 and data[k] in b" \t\r\n":
            k -= 1
        end = data.find(data[q:q + 1], pos)
        if k < 0 or data[k] != 0x3D or end - at < _LIFT_BYTES:   # 0x3D: "="
            continue
        run = data[at:end]
        lt = data.rfind(b"<", 0, at)
        if (not run.isascii() or any(b in run for b in _LIFT_BAD) or lt < 0
                or b">" in data[lt:at] or not (data[lt + 1:lt + 2].isalpha()
                                               or data[lt + 1:lt + 2] in (b"_", b":"))
                or not _closed_before(data, lt, at, b"<!--", b"-->")
                or not _closed_before(data, lt, at, b"<![CDATA[", b"]]>")):
            continue
        key = prefix + str(len(lifted))
        if b"\r" in run or b"\n" in run or b"\t" in run:   # most payloads are one line
            run = run.replace(b"\r\n", b"\n").translate(_ATTR_WS)
        lifted[key] = run.decode("ascii")
        parts += [data[done:at], key.encode("ascii")]
        done = pos = end
    if not lifted:
        return data, lifted, prefix
    parts.append(data[done:])
    return b"".join(parts), lifted, prefix


def _restore_values(root, lifted: dict, prefix: str) -> bool:
    """Put the lifted values back; False if a placeholder is not exactly one whole value."""
    found = 0
    for el in root.iter():
        for key, value in el.attrib.items():
            if value.startswith(prefix):
                if value not in lifted:
                    return False
                el.attrib[key] = lifted[value]
                found += 1
    return found == len(lifted)


def _parse_lifted(data: bytes):
    """`_fromstring(data)`, with huge data: values lifted out of expat's way."""
    small, lifted, prefix = _lift_values(data)
    if not lifted:
        return _fromstring(data)
    try:
        root = _fromstring(small)
    except ParseError:
        return _fromstring(data)   # the original's own error, or its recovery, decides
    return root if _restore_values(root, lifted, prefix) else _fromstring(data)


def _local(name: str) -> tuple[str, str]:
    if name.startswith("{"):
        ns, _, local = name[1:].partition("}")
        return ns, local
    return "", name


def _normalise(root) -> None:
    """Rewrite tags and attribute keys to local names, in place, without recursion."""
    tags: dict = {}   # "{ns}rect" -> "rect": a document has a few dozen distinct tags
    for el in root.iter():
        tag = el.tag
        local = tags.get(tag)
        if local is None:
            ns, local = _local(tag) if isinstance(tag, str) else ("#", "")
            local = tags[tag] = local if ns in ("", SVG_NS) else ""
        el.tag = local
        attrib = el.attrib
        # "{" sorts after every ASCII letter, so no key starts with it when the largest is
        # below it (a non-ASCII name goes the long way, which is right for any key)
        if not attrib or max(attrib) < "{":
            continue   # local names already (most elements)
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
        root = _parse_lifted(data)
    except ParseError as exc:
        fixed = _declare_prefixes(data)
        if fixed is None:
            raise SvgError("not well-formed XML: %s" % exc) from None
        try:
            root = _parse_lifted(fixed)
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
