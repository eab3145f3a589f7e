"""PNG scanline unfiltering, fed the inflated stream piece by piece, into RGBA rows.

Input: `UnfilterState(width, height, bpp)` (bpp 3 for 8-bit RGB, 4 for 8-bit RGBA), then
`feed(piece)` with consecutive pieces of the inflated image data (any sizes: a row may
span pieces). Output: `state.out`, the (height, width, 4) uint8 straight RGBA pixels (RGB
gets alpha 255), complete when `state.rows_done == height`; `feed` returns False on a
filter type outside 0..4, after which the state is unusable.

The filters are PNG's (ISO 15948, 9.2): each row starts with its filter byte, and byte x of
the row is stored as x minus a predictor from a = the byte bpp to the left, b = the byte
above, c = the byte above a: none, Sub (a), Up (b), Average ((a + b) >> 1) and Paeth (of a,
b, c the nearest to a + b - c, ties to a, then b). Bytes left of the row and the row above
the first are 0. The row being rebuilt and the row above are kept packed (bpp bytes a pixel)
in `rows`, so that each filter is one loop over bytes (Up vectorises), and a finished row is
spread into `out` with its alpha.

Why its own kernel: Pillow unfilters and then unpacks into its four-byte pixels in two
passes (about 55 ms of a 4096^2 RGB image), and it cannot take the stream a piece at a time
from another thread: fed while the inflate runs (frontend.svg.png_decode), this pass is
hidden behind it.
"""
from __future__ import annotations

import numpy as np

from tilerast.jit import njit

# state: [row being built, bytes of it filled (-1: its filter byte comes next), its filter,
# which of the two `rows` holds it]
_ROW, _FILLED, _FILTER, _CUR = range(4)


@njit
def _paeth(a, b, c):
    pa = abs(b - c)   # |p - a| with p = a + b - c
    pb = abs(a - c)
    pc = abs(a + b - 2 * c)
    if pa <= pb and pa <= pc:
        return a
    if pb <= pc:
        return b
    return c


@njit
def _unfilter_span(f, src, s0, cur, prev, k0, k1, bpp):
    """cur[k0:k1] rebuilt from src[s0:s0 + k1 - k0] under filter f; cur[:k0] already done."""
    d = s0 - k0   # src index of row byte k
    if f == 0:
        # a loop, not a slice assignment: that compiles numba's shape-mismatch error, whose
        # message formatting was a fifth of this kernel's compile (LLVM makes both a memcpy)
        for k in range(k0, k1):
            cur[k] = src[d + k]
    elif f == 2:
        # on slices, which LLVM vectorises (indexed as the other filters are, it did not:
        # 2x slower; Up is the filter of most rows of a photograph)
        s = src[s0:s0 + k1 - k0]
        c = cur[k0:k1]
        p = prev[k0:k1]
        for k in range(k1 - k0):
            c[k] = s[k] + p[k]
    elif f == 1:
        for k in range(k0, min(k1, bpp)):
            cur[k] = src[d + k]
        for k in range(max(k0, bpp), k1):
            cur[k] = src[d + k] + cur[k - bpp]
    elif f == 3:
        for k in range(k0, min(k1, bpp)):
            cur[k] = src[d + k] + (prev[k] >> 1)
        for k in range(max(k0, bpp), k1):
            cur[k] = src[d + k] + ((np.int32(cur[k - bpp]) + np.int32(prev[k])) >> 1)
    else:
        for k in range(k0, min(k1, bpp)):
            cur[k] = src[d + k] + prev[k]   # a = c = 0: Paeth is b
        for k in range(max(k0, bpp), k1):
            cur[k] = src[d + k] + _paeth(np.int32(cur[k - bpp]), np.int32(prev[k]),
                                         np.int32(prev[k - bpp]))


@njit
def _spread_row(cur, bpp, o):
    """A packed row into its (width, 4) RGBA row of `out`."""
    w = o.shape[0]
    if bpp == 3:
        for i in range(w):
            o[i, 0] = cur[3 * i]
            o[i, 1] = cur[3 * i + 1]
            o[i, 2] = cur[3 * i + 2]
            o[i, 3] = 255
    else:
        for i in range(w):
            for c in range(4):
                o[i, c] = cur[4 * i + c]


@njit
def _unfilter_feed(src, state, rows, bpp, out):
    """Consume src into rows of out; False on an unknown filter type. Bytes past the last
    row are ignored (the caller checks the stream's length)."""
    h = out.shape[0]
    n = rows.shape[1]
    pos = 0
    m = src.shape[0]
    while pos < m and state[_ROW] < h:
        if state[_FILLED] < 0:
            f = src[pos]
            pos += 1
            if f > 4:
                return False
            state[_FILTER] = f
            state[_FILLED] = 0
            continue
        k0 = state[_FILLED]
        k1 = min(n, k0 + (m - pos))
        cur = rows[state[_CUR]]
        prev = rows[1 - state[_CUR]]
        _unfilter_span(state[_FILTER], src, pos, cur, prev, k0, k1, bpp)
        pos += k1 - k0
        state[_FILLED] = k1
        if k1 == n:
            _spread_row(cur, bpp, out[state[_ROW]])
            state[_ROW] += 1
            state[_FILLED] = -1
            state[_CUR] = 1 - state[_CUR]
    return True


class UnfilterState:
    """One image's unfiltering in progress (see the module docstring)."""

    def __init__(self, width: int, height: int, bpp: int):
        self.bpp = bpp
        self.out = np.empty((height, width, 4), np.uint8)
        self.rows = np.zeros((2, width * bpp), np.uint8)   # the row above row 0 is zeros
        self.state = np.array([0, -1, 0, 0], np.int64)

    @property
    def rows_done(self) -> int:
        return int(self.state[_ROW])

    def feed(self, piece) -> bool:
        return bool(_unfilter_feed(np.frombuffer(piece, np.uint8), self.state, self.rows,
                                   self.bpp, self.out))
