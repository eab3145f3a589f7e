"""Gzip-compressed SVG (.svgz): the document inside, its size bounded.

Input: a document's bytes. Output: the bytes themselves, or, when they start with gzip's magic
number (as usvg and Inkscape recognise .svgz, whatever the file's name), the decompressed
document. One that decompresses to more than MAX_SVG_BYTES is refused with an SvgError
before more of it is inflated (a gzip bomb inflates about 1000x), as is a broken stream.
"""
from __future__ import annotations

import zlib

from .parse import SvgError

GZIP_MAGIC = b"\x1f\x8b"
# A document larger than this is refused: 256 MiB is some 5 million path elements, far past
# the largest drawings the bench renders, and bounds what a few KiB of gzip can make us hold.
MAX_SVG_BYTES = 256 << 20
_CHUNK = 1 << 20   # inflated a MiB at a time, so a bomb is stopped a MiB past the limit


def gunzipped(data: bytes, limit: int | None = None) -> bytes:
    """data, inflated if it is gzip; limit: the most bytes it may inflate to (MAX_SVG_BYTES)."""
    if not data.startswith(GZIP_MAGIC):
        return data
    limit = MAX_SVG_BYTES if limit is None else limit
    parts, size, rest = [], 0, data
    try:
        while rest.startswith(GZIP_MAGIC):   # a .svgz may hold several gzip members
            d = zlib.decompressobj(wbits=31)
            chunk = d.decompress(rest, _CHUNK)
            while True:
                size += len(chunk)
                if size > limit:
                    raise SvgError(f"the gzip-compressed document inflates to more than "
                                   f"{limit >> 20} MiB; refused")
                parts.append(chunk)
                if d.eof or not (d.unconsumed_tail or chunk):
                    break
                chunk = d.decompress(d.unconsumed_tail, _CHUNK)
            if not d.eof:
                raise SvgError("the gzip-compressed document is cut short")
            rest = d.unused_data
    except zlib.error as e:
        raise SvgError(f"the gzip-compressed document is broken ({e})") from None
    return b"".join(parts)
