"""The common PNG (8-bit RGB or RGBA, not interlaced) decoded without Pillow, the inflate and
the unfiltering on two threads at once.

Input: the file's bytes (any buffer). Output: `read_header(buf)` -> a `PngHeader` (size,
bytes per pixel, the IDAT chunks' places) or None when the file is not a PNG this module
takes; `decode_pixels(buf, header)` -> the (h, w, 4) uint8 straight RGBA pixels (RGB with
alpha 255), or None when the data is not what a well-formed PNG holds. A None from either
means: decode with Pillow (frontend.svg.image_source), which also words the warning of a
broken file, so every file gives the pixels and messages Pillow gives it.

Taken: signature, IHDR first (CRC checked), bit depth 8, colour type 2 or 6, no interlace;
ancillary chunks before the pixels are skipped once their CRC checks (Pillow refuses a bad
one, so that goes to Pillow); PLTE, tRNS (Pillow keeps an RGB image's tRNS colour as an
attribute, not as alpha) and APNG's acTL go to Pillow, as do every other bit depth, colour
type, interlacing, and any other critical chunk. The IDAT chunks must be consecutive; their
CRCs are not checked (Pillow skips them too: the zlib stream has its own Adler-32), and
chunks after them are not read (Pillow reads them only for metadata). The zlib stream must
end and hold exactly the rows' bytes: a short one (a truncated file) goes to Pillow.

Why: Pillow spends about 0.21 s on a 4096^2 RGB PNG (inflate, unfilter, unpack), one step
after the other. Here the inflate (ISA-L's, else zlib-ng's, else zlib's) runs on a thread
of its own in pieces of `_PIECE` output bytes, and the calling thread unfilters each piece as it comes (frontend.svg.png_unfilter, a kernel that releases
the GIL too), so the unfiltering is hidden behind the inflate. The thread ends before this
returns.
"""
from __future__ import annotations

import queue
import struct
import threading
import zlib
from typing import NamedTuple

from .png_unfilter import UnfilterState

# The inflate: a stream has one inflated form, so each library gives the same bytes. On a
# 4096^2 photograph (16 MB of IDAT) ISA-L's took 56-77 ms, zlib-ng's 97-125, zlib's 107-184
# (CPU, this machine, 2026-12-20; bench/image_decode_profile.py), all with the GIL released.
try:
    from isal import isal_zlib as INFLATE_LIB
except ImportError:   # a dependency, but an install may lack its wheel: the next best
    try:
        from zlib_ng import zlib_ng as INFLATE_LIB
    except ImportError:
        INFLATE_LIB = zlib

SIGNATURE = b"\x89PNG\r\n\x1a\n"
_BPP = {2: 3, 6: 4}   # colour type -> bytes per pixel at bit depth 8
_TO_PILLOW = (b"PLTE", b"tRNS", b"acTL")
# At most 1 MiB of output per piece, so the unfiltering starts after ~2 ms of inflate; an
# IDAT chunk is mostly smaller (d_image8x's 248 chunks of 64 KB give ~200 KB each, a
# hand-over each, a few microseconds of CPU apiece)
_PIECE = 1 << 20


class PngHeader(NamedTuple):
    width: int
    height: int
    bpp: int
    idat: list   # (start, end) byte offsets of each IDAT chunk's data, in order


def _chunks(buf: memoryview):
    """(type, data start, data end) of each whole chunk; stops at a truncated one."""
    pos = len(SIGNATURE)
    while pos + 12 <= len(buf):
        length, ctype = struct.unpack_from(">I4s", buf, pos)
        end = pos + 8 + length
        if end + 4 > len(buf):
            return
        yield ctype, pos + 8, end
        pos = end + 4


def _crc_ok(buf: memoryview, start: int, end: int) -> bool:
    crc = zlib.crc32(buf[start - 4:end])   # the type and the data
    return crc == struct.unpack_from(">I", buf, end)[0]


def read_header(data) -> PngHeader | None:
    buf = memoryview(data).cast("B")
    if bytes(buf[:8]) != SIGNATURE:
        return None
    it = _chunks(buf)
    first = next(it, None)
    if first is None or first[0] != b"IHDR" or first[2] - first[1] != 13 \
            or not _crc_ok(buf, first[1], first[2]):
        return None
    w, h, depth, ctype, comp, filt, interlace = struct.unpack_from(">IIBBBBB", buf, first[1])
    if depth != 8 or ctype not in _BPP or (comp, filt, interlace) != (0, 0, 0) \
            or w == 0 or h == 0:
        return None
    idat: list = []
    for ctype_, start, end in it:
        if ctype_ == b"IDAT":
            idat.append((start, end))
            continue
        if idat:   # the pixel data ended: what follows is Pillow's metadata
            break
        if ctype_ in _TO_PILLOW or not (ctype_[0] & 0x20) or not _crc_ok(buf, start, end):
            return None   # a critical chunk (upper-case first letter) this module lacks
    if not idat:
        return None
    return PngHeader(w, h, _BPP[ctype], idat)


def _inflate(buf: memoryview, idat: list, total: int, pieces: queue.SimpleQueue) -> None:
    """Put the inflated stream on `pieces` in pieces of at most _PIECE bytes, then True
    when the stream ended after exactly `total` bytes, else False."""
    ok = False
    try:
        d = INFLATE_LIB.decompressobj()
        n = 0
        for start, end in idat:
            data = buf[start:end]
            while data and not d.eof and n <= total:
                piece = d.decompress(data, _PIECE)
                data = d.unconsumed_tail
                n += len(piece)
                if n <= total:
                    pieces.put(piece)
            if d.eof or n > total:   # the rows are all there, or the stream is too long
                break
        ok = d.eof and n == total
    except Exception:   # the inflate library's error, or memory: Pillow decides (and says)
        ok = False
    finally:
        pieces.put(ok)


def decode_pixels(data, header: PngHeader):
    buf = memoryview(data).cast("B")
    total = header.height * (header.width * header.bpp + 1)
    state = UnfilterState(header.width, header.height, header.bpp)
    pieces: queue.SimpleQueue = queue.SimpleQueue()
    inflater = threading.Thread(target=_inflate, args=(buf, header.idat, total, pieces),
                                name="png-inflate", daemon=True)
    inflater.start()
    good = True
    try:
        while True:
            piece = pieces.get()
            if piece is True or piece is False:
                ended = piece
                break
            good = good and state.feed(piece)
    finally:
        inflater.join()
    if not (good and ended and state.rows_done == header.height):
        return None
    out = state.out
    out.flags.writeable = False   # shared by every frame that draws it
    return out
