"""What a font file holds, read from its table directory without loading the font.

Input: a file path. Output: `read_faces(path)` -> a list of `FaceInfo` (one per face; a .ttc
or .otc collection has several), or raises `ValueError` with a one-line reason when the file
is not a font. Only the `name`, `OS/2` and `head` tables are read, with `struct`: scanning a
few hundred system fonts this way costs milliseconds, where loading each one with fontTools
would cost seconds.

The fields are the ones fontdb (the font database resvg uses) derives: `families` from the
typographic family names (name id 16), else the family names (id 1); `weight` from
usWeightClass; `stretch` from usWidthClass (1..9); `style` "italic" when fsSelection bit 0
is set, "oblique" for bit 9, else "normal".
"""
from __future__ import annotations

import struct
from dataclasses import dataclass

# name-table platform ids: Unicode and Windows names are UTF-16BE, Macintosh names Roman
_UTF16_PLATFORMS = (0, 3)
_MAC = 1
_ENGLISH_US = 0x409


@dataclass(frozen=True)
class FaceInfo:
    path: str
    index: int
    families: tuple     # family names, English (United States) first
    weight: int
    stretch: int
    style: str


def _tables(data: bytes, offset: int) -> dict:
    if offset + 12 > len(data):
        raise ValueError("truncated font header")
    num = struct.unpack_from(">H", data, offset + 4)[0]
    out = {}
    for i in range(num):
        rec = offset + 12 + 16 * i
        if rec + 16 > len(data):
            raise ValueError("truncated table directory")
        tag, _, off, length = struct.unpack_from(">4sIII", data, rec)
        if off + length > len(data):
            raise ValueError("table %r runs past the end of the file" % tag.decode("latin-1"))
        out[tag] = (off, length)
    return out


def _names(data: bytes, off: int, length: int, name_id: int) -> list[str]:
    if length < 6:
        return []
    count, string_off = struct.unpack_from(">xxHH", data, off)
    found = []
    for i in range(count):
        rec = off + 6 + 12 * i
        if rec + 12 > off + length:
            break
        pid, eid, lang, nid, ln, so = struct.unpack_from(">HHHHHH", data, rec)
        if nid != name_id:
            continue
        raw = data[off + string_off + so: off + string_off + so + ln]
        if pid in _UTF16_PLATFORMS:
            text = raw.decode("utf-16-be", "replace")
        elif pid == _MAC and eid == 0:
            text = raw.decode("mac_roman", "replace")
        else:
            continue
        english = pid == 3 and lang == _ENGLISH_US
        if text and text not in [t for _, t in found]:
            found.append((0 if english else 1, text))
    found.sort(key=lambda t: t[0])
    return [t for _, t in found]


def _face(path: str, data: bytes, offset: int, index: int) -> FaceInfo:
    tables = _tables(data, offset)
    if b"name" not in tables:
        raise ValueError("no name table")
    families = _names(data, *tables[b"name"], 16) or _names(data, *tables[b"name"], 1)
    if not families:
        raise ValueError("no family name")
    weight, stretch, style = 400, 5, "normal"
    if b"OS/2" in tables and tables[b"OS/2"][1] >= 64:
        o = tables[b"OS/2"][0]
        weight, stretch = struct.unpack_from(">HH", data, o + 4)
        selection = struct.unpack_from(">H", data, o + 62)[0]
        style = "italic" if selection & 1 else "oblique" if selection & 0x200 else "normal"
    return FaceInfo(path, index, tuple(families), weight or 400, min(max(stretch, 1), 9), style)


def read_faces(path: str) -> list[FaceInfo]:
    with open(path, "rb") as f:
        data = f.read()
    tag = data[:4]
    if tag == b"ttcf":
        if len(data) < 12:
            raise ValueError("truncated collection header")
        count = struct.unpack_from(">I", data, 8)[0]
        offsets = struct.unpack_from(">%dI" % count, data, 12)
        return [_face(path, data, off, i) for i, off in enumerate(offsets)]
    if tag not in (b"\x00\x01\x00\x00", b"OTTO", b"true"):
        raise ValueError("not a TrueType or OpenType font")
    return [_face(path, data, 0, 0)]
