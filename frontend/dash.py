"""Dashing: `stroke-dasharray` / `stroke-dashoffset` cut a path's polylines into dashes.

Input: `dash_contours(contours, dashes, offset)` takes the flattened path (a
`frontend.curves.Contours` in user space, before the shape's transform: dashing in device
space would be wrong under a non-uniform scale), the dash lengths (user units, an even
count: the resolver repeats an odd list) and the offset. Output: a `Contours` of open
polylines, one per dash, which the stroker strokes as it would any open subpath; or None
when the pattern would make more than MAX_DASHES dashes (the caller strokes solid and
warns).

The rules (SVG 1.1 / 2, as resvg and Skia apply them):
- the pattern starts `offset` into itself (a negative offset counts back from its end) at
  the start of every subpath, and runs on across the vertices of a subpath;
- a closed subpath whose pattern is on at its start has its first dash joined to its last
  one (drawn as one dash through the start point, with a join there): the first dash is
  held back and walked again after the closing segment; a closed subpath shorter than its
  first dash stays closed and solid;
- a zero-length dash is a piece of length ZERO_DASH along the path, so round and square
  caps draw it (oriented along the path) and butt caps draw nothing;
- a 1-point subpath (a dot) is kept when the pattern is on at its start.
One numba kernel walks every contour; its twin in exact arithmetic is tests/test_dash.py.
"""
from __future__ import annotations

import numpy as np

from tilerast.jit import njit, njit_inline

from .curves import Contours

# Beyond this many dashes in one path the stroke is drawn solid (with a warning): 10^6
# dashes are already ~100 MB of stroke outline, and a hostile `0.0001` pattern on a long
# path must not turn one element into billions of pieces.
MAX_DASHES = 1_000_000

# The length of a zero-length dash's stand-in piece, relative to the coordinates' size:
# far below the 1/256 px grid at any zoom the guard box allows, far above float64 rounding.
ZERO_DASH = 1e-9


@njit_inline
def _dash_kernel(pts, starts, closed, dashes, i0, rem0, out, ostarts, oclosed):
    """Walk every contour; returns (points written, contours written)."""
    n_d = len(dashes)
    np_ = 0
    nc = 0
    for c in range(len(closed)):
        a0, a1 = starts[c], starts[c + 1]
        n = a1 - a0
        if n == 0:
            continue
        i, rem = i0, rem0
        on = i % 2 == 0
        if n == 1:
            if on:   # points copied by coordinate: see tilerast.bin_path.copy_rows
                out[np_, 0], out[np_, 1] = pts[a0, 0], pts[a0, 1]
                np_ += 1
                ostarts[nc + 1] = np_
                oclosed[nc] = False
                nc += 1
            continue
        is_closed = closed[c]
        hold = is_closed and on     # the first dash, held back to join the last one
        first_len = rem0
        cur = 0                     # points in the dash being written (0: none open)
        if on and not hold:
            out[np_, 0], out[np_, 1] = pts[a0, 0], pts[a0, 1]
            np_ += 1
            cur = 1
        m = n if is_closed else n - 1
        ux, uy = 1.0, 0.0
        ended_last = False          # the last dash ended exactly at the contour's end
        for s in range(m):
            ax, ay = pts[a0 + s, 0], pts[a0 + s, 1]
            e = a0 + s + 1 if s + 1 < n else a0
            bx, by = pts[e, 0], pts[e, 1]
            seg = np.hypot(bx - ax, by - ay)
            if not seg > 0.0:
                continue
            ux, uy = (bx - ax) / seg, (by - ay) / seg
            t = 0.0
            while rem <= seg - t:
                t += rem
                px, py = ax + ux * t, ay + uy * t
                if on:
                    if hold:
                        hold = False
                    else:
                        if dashes[i] == 0.0:   # zero-length: a tiny piece along the path
                            k = ZERO_DASH * max(1.0, abs(px), abs(py))
                            px, py = px + ux * k, py + uy * k
                        out[np_, 0], out[np_, 1] = px, py
                        np_ += 1
                        ostarts[nc + 1] = np_
                        oclosed[nc] = False
                        nc += 1
                        cur = 0
                        ended_last = s == m - 1 and t == seg
                else:
                    out[np_, 0], out[np_, 1] = px, py
                    np_ += 1
                    cur = 1
                    ended_last = False
                i = (i + 1) % n_d
                rem = dashes[i]
                on = i % 2 == 0
            left = seg - t
            rem -= left
            if on and left > 0.0 and not hold:
                out[np_, 0], out[np_, 1] = bx, by
                np_ += 1
                cur += 1
        if is_closed and hold:       # never left the first dash: the contour is solid
            for k in range(n):
                out[np_ + k, 0], out[np_ + k, 1] = pts[a0 + k, 0], pts[a0 + k, 1]
            np_ += n
            ostarts[nc + 1] = np_
            oclosed[nc] = True
            nc += 1
            continue
        if is_closed and i0 % 2 == 0:   # walk the held-back first dash after the end
            if ended_last:   # it reached the start point: it joins the first dash (Skia)
                nc -= 1
                cur = np_ - ostarts[nc]
            if cur == 0:
                out[np_, 0], out[np_, 1] = pts[a0, 0], pts[a0, 1]
                np_ += 1
                cur = 1
            left = first_len
            for s in range(n):
                ax, ay = pts[a0 + s, 0], pts[a0 + s, 1]
                e = a0 + s + 1 if s + 1 < n else a0
                bx, by = pts[e, 0], pts[e, 1]
                seg = np.hypot(bx - ax, by - ay)
                if not seg > 0.0:
                    continue
                ux, uy = (bx - ax) / seg, (by - ay) / seg
                if left > seg:
                    out[np_, 0], out[np_, 1] = bx, by
                    np_ += 1
                    cur += 1
                    left -= seg
                    continue
                if left > 0.0 or cur == 1:
                    if left == 0.0:
                        left = ZERO_DASH * max(1.0, abs(ax), abs(ay))
                    out[np_, 0], out[np_, 1] = ax + ux * left, ay + uy * left
                    np_ += 1
                    cur += 1
                break
        if cur >= 2:
            ostarts[nc + 1] = np_
            oclosed[nc] = False
            nc += 1
        else:
            np_ -= cur   # a dash that began exactly at an open path's end
    return np_, nc


@njit
def _sizes(pts, starts, closed, total, n_d):
    """(total length, dash count estimate, crossings bound): a first pass over the
    contours, their closing segments included."""
    length = 0.0
    crossings = 0
    for c in range(len(closed)):
        a0, a1 = starts[c], starts[c + 1]
        lc = 0.0
        for k in range(a0, a1 - 1):
            lc += np.hypot(pts[k + 1, 0] - pts[k, 0], pts[k + 1, 1] - pts[k, 1])
        if closed[c] and a1 - a0 > 1:
            lc += np.hypot(pts[a0, 0] - pts[a1 - 1, 0], pts[a0, 1] - pts[a1 - 1, 1])
        length += lc
        # each pattern entry passed cuts once; +2 periods for the phase and the wrap
        crossings += (int(min(lc / total, 4e18)) + 2) * n_d
    return length, length / total * (n_d / 2) + len(closed), crossings


def dash_count(contours: Contours, dashes) -> float:
    """About how many dashes the pattern makes on these contours."""
    d = np.asarray(dashes, np.float64)
    return _sizes(contours.points, contours.starts, contours.closed, float(d.sum()),
                  len(d))[1]


def dash_phase(d: np.ndarray, offset: float) -> tuple[int, float]:
    """(the pattern entry the dashing starts in, what is left of it) for `offset`."""
    phase = offset % float(d.sum())
    i = 0
    while phase >= d[i] and not (d[i] == 0.0 and phase == 0.0):
        phase -= d[i]
        i = (i + 1) % len(d)
        if phase < 0.0:   # float rounding at an entry's end
            phase = 0.0
    return i, float(d[i] - phase)


@njit
def dash_arrays(pts, starts, closed, d, i0, rem0):
    """The dashes of the contours (pts, starts, closed) as (True, points, starts, closed),
    or (False, the contours) when the pattern makes more than MAX_DASHES; `i0`, `rem0`
    from dash_phase. One shape's dashing, for dash_contours and the batched strokes of
    frontend.stroke_batch alike."""
    _, count, splits = _sizes(pts, starts, closed, d.sum(), len(d))
    if not count <= MAX_DASHES:
        return False, pts, starts, closed
    nc0 = len(closed)
    out = np.empty((2 * len(pts) + 2 * splits + 4 * nc0 + 4, 2), np.float64)
    ostarts = np.zeros(splits + 2 * nc0 + 2, np.int64)
    oclosed = np.zeros(len(ostarts) - 1, np.bool_)
    np_, nc = _dash_kernel(pts, starts, closed, d, i0, rem0, out, ostarts, oclosed)
    return True, out[:np_].copy(), ostarts[:nc + 1].copy(), oclosed[:nc].copy()


def dash_contours(contours: Contours, dashes, offset: float) -> Contours | None:
    d = np.asarray(dashes, np.float64)
    if len(contours) == 0:
        return contours
    i, rem = dash_phase(d, offset)
    ok, pts, starts, closed = dash_arrays(contours.points, contours.starts, contours.closed,
                                          d, i, rem)
    return Contours(pts, starts, closed) if ok else None
