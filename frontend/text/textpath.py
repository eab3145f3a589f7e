"""Lengths and positions along a path, for <textPath>.

Input: a `PathData` (user units). Output: `path_length(path)`, and `PathWalker(path)` whose
`at(offsets)` gives, for each distance along the path, (x, y, angle in degrees of the
tangent) or None when the distance is off the path. As in usvg, every segment is a cubic
(a line is the cubic with controls at 1/3 and 2/3, a close is the line back to the subpath's
start, a quad is raised), a move adds no length, and lengths are measured per segment.
Arc length: each cubic is sampled at `_SAMPLES` points and measured as that polyline; the
parameter of a distance is interpolated between samples, then the position and tangent are
evaluated on the curve itself.
"""
from __future__ import annotations

import math

import numpy as np

from frontend.scene import Verb

# 256 chords per cubic: the chord-sum error of a quarter circle is ~1e-5 of its length,
# well under the 0.5 user-unit accuracy usvg asks of kurbo.
_SAMPLES = 256
_T = np.linspace(0.0, 1.0, _SAMPLES + 1)


def _cubics(path) -> list[np.ndarray]:
    out = []
    pts = path.points
    k = 0
    start = cur = None
    for v in path.verbs:
        if v == Verb.MOVE:
            start = cur = pts[k]
            k += 1
            continue
        if cur is None:
            break
        if v == Verb.LINE or v == Verb.CLOSE:
            end = pts[k] if v == Verb.LINE else start
            k += 1 if v == Verb.LINE else 0
            c = np.array([cur, cur + (end - cur) * 0.33, cur + (end - cur) * 0.66, end])
        elif v == Verb.QUAD:
            q1, q2 = pts[k], pts[k + 1]
            k += 2
            c = np.array([cur, cur + (q1 - cur) * 2 / 3, q2 + (q1 - q2) * 2 / 3, q2])
        else:
            c = np.array([cur, pts[k], pts[k + 1], pts[k + 2]])
            k += 3
        out.append(c)
        cur = c[3]
    return out


def _eval(c: np.ndarray, t):
    mt = 1.0 - t
    return ((mt ** 3)[:, None] * c[0] + (3 * mt * mt * t)[:, None] * c[1]
            + (3 * mt * t * t)[:, None] * c[2] + (t ** 3)[:, None] * c[3])


def _deriv(c: np.ndarray, t: float):
    mt = 1.0 - t
    return 3 * (mt * mt * (c[1] - c[0]) + 2 * mt * t * (c[2] - c[1]) + t * t * (c[3] - c[2]))


class PathWalker:
    def __init__(self, path):
        self.curves = _cubics(path)
        self.cum = []       # per curve: cumulative chord lengths at the samples
        for c in self.curves:
            p = _eval(c, _T)
            seg = np.hypot(*np.diff(p, axis=0).T)
            self.cum.append(np.concatenate(([0.0], np.cumsum(seg))))
        self.lengths = [float(c[-1]) for c in self.cum]
        self.total = float(sum(self.lengths))

    def at(self, offsets) -> list:
        out = []
        for off in offsets:
            found = None
            if off >= 0.0:
                base = 0.0
                for c, cum, ln in zip(self.curves, self.cum, self.lengths):
                    if base <= off <= base + ln:
                        t = float(np.interp(off - base, cum, _T)) if ln > 0 else 0.0
                        x, y = _eval(c, np.array([t]))[0]
                        dx, dy = _deriv(c, t)
                        if dx == 0.0 and dy == 0.0:
                            dx, dy = c[3] - c[0]
                        found = (float(x), float(y), math.degrees(math.atan2(dy, dx)))
                        break
                    base += ln
            out.append(found)
        return out


def path_length(path) -> float:
    return PathWalker(path).total
