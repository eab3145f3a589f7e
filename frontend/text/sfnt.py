"""What a font file holds, read from its table directory without loading the font.

Input: a file path. Output: `read_faces(path)` -> a list of `FaceInfo` (one per face; a .ttc
or .otc collection has several), or raises `ValueError` with a one-line reason when the file
is not a font; and for a font already read into memory, `table_directory(data, index)` ->
{tag: (offset, length)} of face `index` (the same checks). Only the `name`, `OS/2` and `head` tables are read, with `struct`: scanning a
few hundred system fonts this way costs milliseconds (a few seeks and reads a file), where
loading each one with fontTools would cost seconds.

The fields are the ones fontdb (the font database resvg uses) derives: `families` from the
typographic family names (name id 16), else the family names (id 1); `weight` from
usWeightClass; `stretch` from usWidthClass (1..9); `style` "italic" when fsSelection bit 0
is set, "oblique" for bit 9, else "normal".
"""
from __future__ import annotations

import os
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


class _File:
    """Byte ranges of a font file, read with seeks: a 20 MB CJK font costs a few reads."""

    def __init__(self, f, size: int):
        self.f, self.size = f, size

    def read(self, off: int, n: int) -> bytes:
        if off < 0 or off + n > self.size:
            raise ValueError("truncated font file")
        self.f.seek(off)
        data = self.f.read(n)
        if len(data) != n:
            raise ValueError("truncated font file")
        return data


def _tables(src: _File, offset: int) -> dict:
    num = struct.unpack(">H", src.read(offset + 4, 2))[0]
    directory = src.read(offset + 12, 16 * num)
    out = {}
    for i in range(num):
        tag, _, off, length = struct.unpack_from(">4sIII", directory, 16 * i)
        if off + length > src.size:
            raise ValueError("table %r runs past the end of the file" % tag.decode("latin-1"))
        out[tag] = (off, length)
    return out


def _names(data: bytes, name_id: int) -> list[str]:
    """The strings of one name id in a name table's bytes."""
    off, length = 0, len(data)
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


def _face(path: str, src: _File, offset: int, index: int) -> FaceInfo:
    tables = _tables(src, offset)
    if b"name" not in tables:
        raise ValueError("no name table")
    names = src.read(*tables[b"name"])
    families = _names(names, 16) or _names(names, 1)
    if not families:
        raise ValueError("no family name")
    weight, stretch, style = 400, 5, "normal"
    if b"OS/2" in tables and tables[b"OS/2"][1] >= 64:
        os2 = src.read(tables[b"OS/2"][0], 64)
        weight, stretch = struct.unpack_from(">HH", os2, 4)
        selection = struct.unpack_from(">H", os2, 62)[0]
        style = "italic" if selection & 1 else "oblique" if selection & 0x200 else "normal"
    return FaceInfo(path, index, tuple(families), weight or 400, min(max(stretch, 1), 9), style)


class _Bytes(_File):
    """A font file already in memory, read as `_File` reads one on disk."""

    def __init__(self, data: bytes):
        self.data, self.size = data, len(data)

    def read(self, off: int, n: int) -> bytes:
        if off < 0 or off + n > self.size:
            raise ValueError("truncated font file")
        return self.data[off:off + n]


def _face_offsets(src: _File) -> tuple:
    """Where each face's table directory starts: a collection's offsets, else (0,)."""
    tag = src.read(0, 4)
    if tag == b"ttcf":
        count = struct.unpack(">I", src.read(8, 4))[0]
        return struct.unpack(">%dI" % count, src.read(12, 4 * count))
    if tag not in (b"\x00\x01\x00\x00", b"OTTO", b"true"):
        raise ValueError("not a TrueType or OpenType font")
    return (0,)


def table_directory(data: bytes, index: int) -> dict:
    src = _Bytes(data)
    offsets = _face_offsets(src)
    if not 0 <= index < len(offsets):
        raise ValueError("no face %d in the font file" % index)
    return _tables(src, offsets[index])


def read_faces(path: str) -> list[FaceInfo]:
    with open(path, "rb") as f:
        src = _File(f, os.fstat(f.fileno()).st_size)
        return [_face(path, src, off, i) for i, off in enumerate(_face_offsets(src))]
