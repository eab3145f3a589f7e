"""2D affine transforms, the one representation every stage shares.

An `Affine(a, b, c, d, e, f)` is SVG's matrix(a b c d e f):

    | a c e |   x' = a*x + c*y + e
    | b d f |   y' = b*x + d*y + f
    | 0 0 1 |

`A @ B` applies B first, then A (the order of a transform stack: parent @ child).
"""
from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np

from .jit import njit


@njit
def apply_points(p, a, b, c, d, e, f):
    # one loop instead of eight numpy calls: shapes are small and many
    out = np.empty_like(p)
    apply_points_into(p, out, a, b, c, d, e, f)
    return out


@njit
def apply_points_into(p, out, a, b, c, d, e, f):
    """apply_points's points written into `out`, which may be `p` itself."""
    for i in range(p.shape[0]):
        x = p[i, 0]
        y = p[i, 1]
        out[i, 0] = a * x + c * y + e
        out[i, 1] = b * x + d * y + f


class Affine(NamedTuple):
    a: float = 1.0
    b: float = 0.0
    c: float = 0.0
    d: float = 1.0
    e: float = 0.0
    f: float = 0.0

    @staticmethod
    def identity() -> "Affine":
        return Affine()

    @staticmethod
    def translate(tx: float, ty: float = 0.0) -> "Affine":
        return Affine(1.0, 0.0, 0.0, 1.0, tx, ty)

    @staticmethod
    def scale(sx: float, sy: float | None = None) -> "Affine":
        return Affine(sx, 0.0, 0.0, sx if sy is None else sy, 0.0, 0.0)

    @staticmethod
    def rotate(degrees: float, cx: float = 0.0, cy: float = 0.0) -> "Affine":
        r = math.radians(degrees)
        cs, sn = math.cos(r), math.sin(r)
        rot = Affine(cs, sn, -sn, cs, 0.0, 0.0)
        if cx == 0.0 and cy == 0.0:
            return rot
        return Affine.translate(cx, cy) @ rot @ Affine.translate(-cx, -cy)

    @staticmethod
    def skew_x(degrees: float) -> "Affine":
        return Affine(1.0, 0.0, math.tan(math.radians(degrees)), 1.0, 0.0, 0.0)

    @staticmethod
    def skew_y(degrees: float) -> "Affine":
        return Affine(1.0, math.tan(math.radians(degrees)), 0.0, 1.0, 0.0, 0.0)

    def __matmul__(self, o: "Affine") -> "Affine":  # type: ignore[override]
        a, b, c, d, e, f = self
        return Affine(a * o.a + c * o.b, b * o.a + d * o.b,
                      a * o.c + c * o.d, b * o.c + d * o.d,
                      a * o.e + c * o.f + e, b * o.e + d * o.f + f)

    @property
    def determinant(self) -> float:
        return self.a * self.d - self.b * self.c

    def is_invertible(self) -> bool:
        det = self.determinant
        return math.isfinite(det) and det != 0.0 and all(map(math.isfinite, self))

    def inverse(self) -> "Affine":
        det = self.determinant
        if not self.is_invertible():
            raise ValueError("transform is not invertible")
        a, b, c, d, e, f = self
        ia, ib, ic, id_ = d / det, -b / det, -c / det, a / det
        return Affine(ia, ib, ic, id_, -(ia * e + ic * f), -(ib * e + id_ * f))

    def apply(self, points: np.ndarray) -> np.ndarray:
        """Transform an (n, 2) float64 array of points (a new array)."""
        p = np.ascontiguousarray(points, dtype=np.float64).reshape(-1, 2)
        return apply_points(p, *self)

    def apply_point(self, x: float, y: float) -> tuple[float, float]:
        return (self.a * x + self.c * y + self.e, self.b * x + self.d * y + self.f)

    def max_scale(self) -> float:
        """Largest factor by which the linear part stretches a vector (its top singular value)."""
        a, b, c, d = self.a, self.b, self.c, self.d
        s = (a * a + b * b + c * c + d * d) / 2.0
        h = (a * a + b * b - c * c - d * d) / 2.0
        g = a * c + b * d
        # h * h, not h ** 2: the same value, but infinity where ** raises OverflowError
        q = math.sqrt(max(h * h + g * g, 0.0))
        return math.sqrt(s + q)

    def min_scale(self) -> float:
        """Smallest stretch factor (the lower singular value); 0 for a singular transform."""
        smax = self.max_scale()
        return abs(self.determinant) / smax if smax > 0 else 0.0
