"""Base64 text of a data: URI into bytes, in one pass over the text.

Input: the payload as bytes (ASCII), or any buffer of them. Output: `decode_plain(text)` -> the
decoded bytes (as a memoryview: a 16 MB image is not copied again), or None when the text is
not plain base64, and the caller decodes it the lenient way (binascii).

Plain base64 here: the alphabet A-Z a-z 0-9 + / and whitespace (" \\t\\n\\r\\f\\v", which SVG
files wrap long payloads with), then at most the padding the length calls for ('=' after 2 or
3 characters of the last group, or none); the bytes are exactly what the lenient way gives for
such text: whitespace dropped, missing padding tolerated. Anything else (other characters, '='
inside, a length binascii refuses) returns None.

Why a kernel: a 16 MB image is 21 MB of text; translate (to drop whitespace) and
binascii.a2b_base64 took 0.07-0.11 s of a 0.7 s render, this pass takes 0.02-0.03 s.
"""
from __future__ import annotations

import numpy as np

from tilerast.jit import njit

_ALPHABET = b"ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/"
_SPACE = -2
_PAD = -3
_OTHER = -1
_TABLE = np.full(256, _OTHER, np.int8)
_TABLE[np.frombuffer(_ALPHABET, np.uint8)] = np.arange(64, dtype=np.int8)
_TABLE[np.frombuffer(b" \t\n\r\f\v", np.uint8)] = _SPACE
_TABLE[ord("=")] = _PAD


@njit
def _decode(text, table, out):
    """Bytes written to `out`, or -1 when `text` is not plain base64."""
    acc = 0
    q = 0   # characters of the current group of four
    o = 0
    pads = 0
    n = text.shape[0]
    i = 0
    while i < n:
        v = table[text[i]]
        i += 1
        if v >= 0:
            acc = (acc << 6) | v
            q += 1
            if q == 4:
                out[o] = (acc >> 16) & 255
                out[o + 1] = (acc >> 8) & 255
                out[o + 2] = acc & 255
                o += 3
                q = 0
                acc = 0
        elif v == _PAD:
            pads = 1
            break
        elif v != _SPACE:
            return -1
    while i < n:   # after the first '=': only padding and whitespace
        v = table[text[i]]
        i += 1
        if v == _PAD:
            pads += 1
        elif v != _SPACE:
            return -1
    if q == 2 and pads <= 2:
        out[o] = (acc >> 4) & 255
        return o + 1
    if q == 3 and pads <= 1:
        out[o] = (acc >> 10) & 255
        out[o + 1] = (acc >> 2) & 255
        return o + 2
    if q == 0 and pads == 0:
        return o
    return -1


def decode_plain(text) -> memoryview | None:
    out = np.empty(len(text) // 4 * 3 + 3, np.uint8)
    n = _decode(np.frombuffer(text, np.uint8), _TABLE, out)
    return memoryview(out)[:n] if n >= 0 else None
