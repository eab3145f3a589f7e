"""TrueType outlines read straight from a font's `loca` and `glyf` tables.

Input: the font file's bytes and its table directory (`sfnt.table_directory`). Output:
`GlyfReader(data, tables)` with
- `blank(gid)` -> True when the glyph has no outline data (loca gives it zero bytes: a
  space), found without decoding anything;
- `outline(gid)` -> (verbs list, points list of (x, y)) in font units, y up: the verbs and
  points fontTools' glyph set draws into a `BasePen` (frontend.text.face's pen), in the same
  order with the same values, for the default location of the font;
- raises `Unsupported` for what this reader leaves to fontTools (cubic glyf contours,
  components placed by matching points, components nested over 8 deep) and `ValueError` or
  `struct.error` for glyph data that runs past its table; the face then reads the glyph
  with fontTools, as it did before this reader existed.

Why: fontTools decodes the whole `glyf` index and the `hmtx` table before the first glyph
(a third of a page of text's outline time) and draws through a pen's method calls per point.
This reader decodes only the glyphs a document uses, each in one pass.

What fontTools does, and this reader with it (fontTools.ttLib.tables._g_l_y_f.Glyph.draw,
fontTools.pens.basePen): a contour is rotated to end at its first on-curve point, which is
its move-to; each off-curve point is a quadratic segment ending at the next point when that
is on the curve and at the midpoint of the two otherwise; a line back to the start is left
to the close; a contour with no on-curve point starts at the midpoint of its last and first
points. A simple glyph drawn on its own is shifted by its left side bearing less its xMin
(hmtx against the glyph's box); a component glyph is drawn unshifted and placed by its
transform, point by point, before the midpoints are taken (a component of a component by
the two transforms composed, as fontTools' transform pen composes them).
"""
from __future__ import annotations

import struct

from frontend.scene import Verb

MOVE, LINE, QUAD, CLOSE = int(Verb.MOVE), int(Verb.LINE), int(Verb.QUAD), int(Verb.CLOSE)

# simple-glyph point flags (OpenType glyf table)
_ON_CURVE, _X_SHORT, _Y_SHORT, _REPEAT, _X_SAME, _Y_SAME, _CUBIC = 1, 2, 4, 8, 16, 32, 128
# composite-glyph flags
_WORDS, _XY_VALUES, _SCALE, _MORE, _XY_SCALE, _TWO_BY_TWO = 1, 2, 8, 32, 64, 128
_F2DOT14 = 1.0 / 16384
_IDENTITY = (1, 0, 0, 1, 0, 0)
# composites nest a level or two in real fonts; deeper (or a cycle) is left to fontTools
_MAX_DEPTH = 8


class Unsupported(Exception):
    """A glyph this reader leaves to fontTools."""


class GlyfReader:
    def __init__(self, data: bytes, tables: dict, num_glyphs: int, loca_long: bool,
                 num_h_metrics: int):
        self.data = data
        self.glyf = tables[b"glyf"][0]
        off, length = tables[b"loca"]
        n = num_glyphs + 1
        if loca_long:
            self.loca = struct.unpack_from(">%dI" % n, data, off) if length >= 4 * n else None
        else:
            self.loca = (tuple(2 * v for v in struct.unpack_from(">%dH" % n, data, off))
                         if length >= 2 * n else None)
        if self.loca is None:
            raise ValueError("loca table too short")
        self.hmtx = tables[b"hmtx"][0]
        self.num_h_metrics = num_h_metrics
        self.num_glyphs = num_glyphs

    def blank(self, gid: int) -> bool:
        return not 0 <= gid < self.num_glyphs or self.loca[gid] >= self.loca[gid + 1]

    def _lsb(self, gid: int) -> int:
        """The glyph's left side bearing (hmtx: long metrics, then bearings alone)."""
        if gid < self.num_h_metrics:
            return struct.unpack_from(">h", self.data, self.hmtx + 4 * gid + 2)[0]
        at = self.hmtx + 4 * self.num_h_metrics + 2 * (gid - self.num_h_metrics)
        return struct.unpack_from(">h", self.data, at)[0]

    def outline(self, gid: int) -> tuple:
        verbs: list = []
        points: list = []
        if self.blank(gid):
            return verbs, points
        at = self.glyf + self.loca[gid]
        contours, x_min = struct.unpack_from(">hh", self.data, at)
        if contours > 0:
            xs, ys, on, ends = self._simple(at, contours)
            shift = self._lsb(gid) - x_min
            if shift:
                xs = [x + shift for x in xs]
            _draw(xs, ys, on, ends, verbs, points)
        elif contours < 0:
            self._composite(at, None, 0, verbs, points)
        return verbs, points

    def _composite(self, at: int, outer, depth: int, verbs: list, points: list) -> None:
        """A composite glyph's parts drawn as fontTools' decomposing pen draws them: a part
        placed by the identity straight into the pen, any other through a transform pen,
        whose own parts' transforms are composed with its own (Transform.transform)."""
        if depth > _MAX_DEPTH:
            raise Unsupported("components nested too deep")
        for sub, m in self._components(at):
            if outer is not None:
                m = _compose(outer, m)
            if self.blank(sub):
                continue
            sat = self.glyf + self.loca[sub]
            n = struct.unpack_from(">h", self.data, sat)[0]
            place = None if m == _IDENTITY else m
            if n < 0:
                self._composite(sat, place, depth + 1, verbs, points)
                continue
            if n == 0:
                continue
            xs, ys, on, ends = self._simple(sat, n)
            if place is not None:
                xx, xy, yx, yy, dx, dy = place   # fontTools' Transform.transformPoint
                xs, ys = ([xx * x + yx * y + dx for x, y in zip(xs, ys)],
                          [xy * x + yy * y + dy for x, y in zip(xs, ys)])
            _draw(xs, ys, on, ends, verbs, points)

    def _components(self, at: int) -> list:
        """(glyph id, transform (xx, xy, yx, yy, dx, dy)) of a composite glyph's parts."""
        data, p, out = self.data, at + 10, []
        while True:
            flags, sub = struct.unpack_from(">HH", data, p)
            p += 4
            if not flags & _XY_VALUES:
                raise Unsupported("a component placed by matching points")
            if flags & _WORDS:
                dx, dy = struct.unpack_from(">hh", data, p)
                p += 4
            else:
                dx, dy = struct.unpack_from(">bb", data, p)
                p += 2
            if flags & _SCALE:
                s = struct.unpack_from(">h", data, p)[0] * _F2DOT14
                m = (s, 0, 0, s)
                p += 2
            elif flags & _XY_SCALE:
                sx, sy = struct.unpack_from(">hh", data, p)
                m = (sx * _F2DOT14, 0, 0, sy * _F2DOT14)
                p += 4
            elif flags & _TWO_BY_TWO:
                m = tuple(v * _F2DOT14 for v in struct.unpack_from(">hhhh", data, p))
                p += 8
            else:
                m = (1, 0, 0, 1)
            out.append((sub, m + (dx, dy)))
            if not flags & _MORE:
                return out

    def _simple(self, at: int, contours: int) -> tuple:
        """A simple glyph's points: x list, y list, on-curve list, contour end indices."""
        data = self.data
        p = at + 10
        ends = struct.unpack_from(">%dH" % contours, data, p)
        n = ends[-1] + 1
        p += 2 * contours
        p += 2 + struct.unpack_from(">H", data, p)[0]   # the instructions, skipped
        flags = bytearray()
        while len(flags) < n:
            f = data[p]
            p += 1
            if f & _REPEAT:
                flags += bytes((f,)) * (data[p] + 1)
                p += 1
            else:
                flags.append(f)
        if len(flags) > n:
            raise ValueError("glyph flags run past its last point")
        xs, p = _coordinates(data, p, flags, _X_SHORT, _X_SAME)
        ys, p = _coordinates(data, p, flags, _Y_SHORT, _Y_SAME)
        if p > len(data):
            raise ValueError("glyph data runs past the file")
        on = [f & _ON_CURVE for f in flags]
        if any(f & _CUBIC for f in flags):
            raise Unsupported("cubic glyf contours")
        return xs, ys, on, ends


def _compose(outer: tuple, m: tuple) -> tuple:
    """fontTools' Transform.transform: `m` applied first, then `outer`, term by term."""
    xx1, xy1, yx1, yy1, dx1, dy1 = m
    xx2, xy2, yx2, yy2, dx2, dy2 = outer
    return (xx1 * xx2 + xy1 * yx2, xx1 * xy2 + xy1 * yy2, yx1 * xx2 + yy1 * yx2,
            yx1 * xy2 + yy1 * yy2, xx2 * dx1 + yx2 * dy1 + dx2, xy2 * dx1 + yy2 * dy1 + dy2)


def _coordinates(data: bytes, p: int, flags: bytearray, short: int, same: int) -> tuple:
    """One axis's deltas summed into coordinates, and the offset after them."""
    out, v = [], 0
    for f in flags:
        if f & short:
            d = data[p]
            v += d if f & same else -d
            p += 1
        elif not f & same:
            v += (data[p] << 8 | data[p + 1]) - ((data[p] & 0x80) << 9)
            p += 2
        out.append(v)
    return out, p


def _draw(xs: list, ys: list, on: list, ends: tuple, verbs: list, points: list) -> None:
    """Contours as fontTools' Glyph.draw and BasePen emit them (the module docstring)."""
    start = 0
    for end in ends:
        end += 1
        if end <= start:
            raise ValueError("contour end points out of order")
        cx, cy, con = xs[start:end], ys[start:end], on[start:end]
        start = end
        n = len(cx)
        if 1 not in con:   # no on-curve point: implied start between the last and first
            x0, y0 = 0.5 * (cx[-1] + cx[0]), 0.5 * (cy[-1] + cy[0])
            verbs.append(MOVE)
            points.append((x0, y0))
            for i in range(n):
                j = i + 1
                verbs.append(QUAD)
                points.append((cx[i], cy[i]))
                points.append((0.5 * (cx[i] + cx[j]), 0.5 * (cy[i] + cy[j])) if j < n
                              else (x0, y0))
            verbs.append(CLOSE)
            continue
        k = con.index(1) + 1   # rotate: the contour ends at its first on-curve point
        cx, cy, con = cx[k:] + cx[:k], cy[k:] + cy[:k], con[k:] + con[:k]
        verbs.append(MOVE)
        points.append((cx[-1], cy[-1]))
        prev_on = True
        for i in range(n):
            if con[i]:
                if prev_on and i < n - 1:   # the final line is the close's
                    verbs.append(LINE)
                    points.append((cx[i], cy[i]))
                prev_on = True
                continue
            j = i + 1   # an off-curve point is never last: the contour ends on the curve
            verbs.append(QUAD)
            points.append((cx[i], cy[i]))
            points.append((cx[j], cy[j]) if con[j]
                          else (0.5 * (cx[i] + cx[j]), 0.5 * (cy[i] + cy[j])))
            prev_on = False
        verbs.append(CLOSE)
