"""Many affine transforms at once: (n, 6) float64 rows (a, b, c, d, e, f), composed and
applied term by term as tilerast.affine.Affine composes and applies one.

Input: rows (an (n, 6) array, or one Affine broadcast against them) and points. Output:
`compose(m, o)` -> the rows of m[i] @ o[i]; `apply_rows(m, x, y)` -> (X, Y), the points
(x[i, j], y[i, j]) under m[i]. Each product and sum is the one Affine.__matmul__ and
Affine.apply_point evaluate, in the same order, so the results are the same floats, bit
for bit: text laid out a glyph at a time and laid out by rows places every point alike.

Why: a page of text composes a few transforms per glyph (placement, span, font units);
as Affine objects that is some 16,000 Python products for h_text, a third of its layout.
"""
from __future__ import annotations

from itertools import chain

import numpy as np


def rows(affines: list) -> np.ndarray:
    """Affines (or 6-tuples) as an (n, 6) float64 array (read as one flat run of numbers:
    numpy's discovery of a list of tuples costs several times more)."""
    return np.fromiter(chain.from_iterable(affines), np.float64,
                       6 * len(affines)).reshape(-1, 6)


def compose(m, o) -> np.ndarray:
    """m @ o row by row; either side may be one affine (a 6-tuple) for all rows (the
    other's rows, or both of one shape)."""
    m = np.asarray(m, np.float64)
    o = np.asarray(o, np.float64)
    a, b, c, d, e, f = (m[..., k] for k in range(6))
    oa, ob, oc, od, oe, of = (o[..., k] for k in range(6))
    out = np.empty(m.shape if m.ndim >= o.ndim else o.shape, np.float64)
    out[..., 0] = a * oa + c * ob
    out[..., 1] = b * oa + d * ob
    out[..., 2] = a * oc + c * od
    out[..., 3] = b * oc + d * od
    out[..., 4] = a * oe + c * of + e
    out[..., 5] = b * oe + d * of + f
    return out


def apply_rows(m: np.ndarray, x: np.ndarray, y: np.ndarray) -> tuple:
    """Points (n, k) under rows m (n, 6): Affine.apply_point per row and point."""
    a, b, c, d, e, f = (m[:, k:k + 1] for k in range(6))
    return a * x + c * y + e, b * x + d * y + f
