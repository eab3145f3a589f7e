"""Lengths and positions along a path, for <textPath>.

Input: a `PathData` (user units). Output: `path_length(path)`, and `PathWalker(path)` whose
`at(offsets)` gives, for each distance along the path, (x, y, angle in degrees of the
tangent) or None when the distance is off the path. As in usvg, every segment is a cubic
(a line is the cubic with controls at 1/3 and 2/3, a close is the line back to the subpath's
start, a quad is raised), a move adds no length, and lengths are measured per segment.
Arc length and its inverse are kurbo 0.11's (CubicBez::arclen, ParamCurveArclen::
inv_arclen with its ITP solver), to the accuracy usvg asks: both are approximations that
stop within that accuracy, and matching resvg's glyph positions on a curve to a fraction of
a pixel needs the same approximations, not exact lengths. Position and tangent are then
evaluated on the curve itself.
"""
from __future__ import annotations

import math

import numpy as np

from frontend.scene import Verb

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


def _gauss(n: int, half: bool) -> tuple:
    x, w = np.polynomial.legendre.leggauss(n)
    keep = x > 0 if half else slice(None)
    return tuple(zip(w[keep].tolist(), x[keep].tolist()))


_GL8, _GL8H, _GL16H, _GL24H = _gauss(8, False), _gauss(8, True), _gauss(16, True), \
    _gauss(24, True)


def _quadrature(coeffs, dm, dm1, dm2) -> float:
    total = 0.0
    for wi, xi in coeffs:
        d = dm + dm2 * (xi * xi)
        total += (1.5 * wi) * (math.hypot(*(d + dm1 * xi)) + math.hypot(*(d - dm1 * xi)))
    return total


def arclen(c, accuracy: float, depth: int = 0) -> float:
    """kurbo 0.11's CubicBez::arclen: Gauss-Legendre quadrature of 8, 16 or 24 points by
    an error estimate against `accuracy`, else the halves."""
    d03, d01, d12, d23 = c[3] - c[0], c[1] - c[0], c[2] - c[1], c[3] - c[2]
    lp_lc = (math.hypot(*d01) + math.hypot(*d12) + math.hypot(*d23) - math.hypot(*d03))
    dd1, dd2 = d12 - d01, d23 - d12
    dm = 0.25 * (d01 + d23) + 0.5 * d12
    dm1 = 0.5 * (dd2 + dd1)
    dm2 = 0.25 * (dd2 - dd1)
    est = 0.0
    for wi, xi in _GL8:
        dv = dm + dm1 * xi + dm2 * (xi * xi)
        ddv = dm1 + dm2 * (2.0 * xi)
        d_norm2 = float(dv @ dv)
        est += wi * (float(ddv @ ddv) / d_norm2 if d_norm2 else math.inf)
    if min(est ** 3 * 2.5e-6, 3e-2) * lp_lc < accuracy:
        return _quadrature(_GL8H, dm, dm1, dm2)
    if min(est ** 6 * 1.5e-11, 9e-3) * lp_lc < accuracy:
        return _quadrature(_GL16H, dm, dm1, dm2)
    if min(est ** 9 * 3.5e-16, 3.5e-3) * lp_lc < accuracy or depth >= 20:
        return _quadrature(_GL24H, dm, dm1, dm2)
    pm = _eval(c, np.array([0.5]))[0]
    left = np.array([c[0], (c[0] + c[1]) * 0.5, (c[0] + 2 * c[1] + c[2]) * 0.25, pm])
    right = np.array([pm, (c[1] + 2 * c[2] + c[3]) * 0.25, (c[2] + c[3]) * 0.5, c[3]])
    return arclen(left, accuracy * 0.5, depth + 1) + arclen(right, accuracy * 0.5, depth + 1)


def _subsegment(c, t0: float, t1: float):
    p0, p3 = _eval(c, np.array([t0, t1]))
    scale = (t1 - t0) * (1.0 / 3.0)
    return np.array([p0, p0 + scale * _deriv(c, t0), p3 - scale * _deriv(c, t1), p3])


def inv_arclen(c, length: float, accuracy: float) -> float:
    """kurbo 0.11's ParamCurveArclen::inv_arclen: the parameter at `length`, solved by
    ITP (interpolate, truncate, project) to accuracy / total in t, as usvg asks it."""
    if length <= 0.0:
        return 0.0
    total = arclen(c, accuracy)
    if length >= total:
        return 1.0
    state = [0.0, 0.0]   # t_last, arclen_last
    epsilon = accuracy / total
    n = 1.0 - min(math.ceil(math.log2(epsilon)), 0.0)
    inner = accuracy / n

    def f(t):
        t_last = state[0]
        if t > t_last:
            state[1] += arclen(_subsegment(c, t_last, t), inner)
        else:
            state[1] -= arclen(_subsegment(c, t, t_last), inner)
        state[0] = t
        return state[1] - length

    return _solve_itp(f, 0.0, 1.0, epsilon, 1, 0.2, -length, total - length)


def _solve_itp(f, a, b, epsilon, n0, k1, ya, yb) -> float:
    n1_2 = int(max(math.ceil(math.log2((b - a) / epsilon)) - 1.0, 0.0))
    scaled = epsilon * float(1 << (n0 + n1_2))
    while b - a > 2.0 * epsilon:
        x1_2 = 0.5 * (a + b)
        r = scaled - 0.5 * (b - a)
        xf = (yb * a - ya * b) / (yb - ya)
        sigma = x1_2 - xf
        delta = k1 * (b - a) ** 2
        xt = xf + math.copysign(delta, sigma) if delta <= abs(x1_2 - xf) else x1_2
        xitp = xt if abs(xt - x1_2) <= r else x1_2 - math.copysign(r, sigma)
        y = f(xitp)
        if y > 0.0:
            b, yb = xitp, y
        elif y < 0.0:
            a, ya = xitp, y
        else:
            return xitp
        scaled *= 0.5
    return 0.5 * (a + b)


class PathWalker:
    """Positions along a path, measured as usvg measures them: kurbo's arc lengths to
    `accuracy` user units (usvg: 0.5 over the text's scale, at least 1) per cubic."""

    def __init__(self, path, accuracy: float = 0.5):
        self.curves = _cubics(path)
        self.accuracy = accuracy
        self.lengths = [arclen(c, accuracy) for c in self.curves]
        self.total = float(sum(self.lengths))

    def at(self, offsets) -> list:
        out = []
        for off in offsets:
            found = None
            if off >= 0.0:
                base = 0.0
                for c, ln in zip(self.curves, self.lengths):
                    if base <= off <= base + ln:
                        t = min(max(inv_arclen(c, off - base, self.accuracy), 0.0), 1.0)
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
    """usvg's path_length (for a percentage startOffset): arc lengths to 0.5 units."""
    return PathWalker(path).total
