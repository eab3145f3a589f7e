"""Thin strokes keep their weight: the ink across a horizontal line equals its width, at every
sample rate, instead of vanishing (too thin for a sample) or jumping to a whole pixel."""
from __future__ import annotations

import numpy as np
import pytest

from frontend.api import render_svg


@pytest.mark.parametrize("n", [1, 2, 4, 8])
@pytest.mark.parametrize("width", [0.05, 0.1, 0.3, 0.7, 1.0, 2.5])
def test_ink_across_a_line_equals_its_width(width, n):
    svg = (f'<svg xmlns="http://www.w3.org/2000/svg" width="64" height="16">'
           f'<path d="M0,7.3 L64,7.3" stroke="#000" stroke-width="{width}"/></svg>').encode()
    img = render_svg(svg, sample_rate=n, color_space="linear")
    ink = img[..., 3].astype(np.float64).sum(axis=0) / 255.0   # alpha summed down each column
    # a stroke thinner than a pixel is a hairline: one pixel of coverage per column, with the
    # width as alpha, at every N (exact up to 8-bit rounding of its two rows); a wider stroke
    # covers floor or ceil of w*N sample rows
    tolerance = 0.01 if width < 1 else 1.0 / n
    assert abs(np.median(ink) - width) < tolerance, (np.median(ink), width)


@pytest.mark.parametrize("n", [1, 4])
def test_crisp_thin_stroke_is_a_bresenham_line(n):
    """shape-rendering="crispEdges" on a stroke thinner than a pixel: one pixel per column
    (Bresenham's line), its width as alpha, nothing anti-aliased."""
    svg = ('<svg xmlns="http://www.w3.org/2000/svg" width="40" height="16">'
           '<path d="M0.5,2.5 L39.5,13.5" stroke="#000" stroke-width="0.5" '
           'shape-rendering="crispEdges"/></svg>').encode()
    alpha = render_svg(svg, sample_rate=n, color_space="linear")[..., 3]
    assert set(np.unique(alpha)) == {0, 128}   # 0.5 * 255, rounded
    per_column = (alpha > 0).sum(axis=0)
    assert (per_column[:39] == 1).all() and per_column[39] == 0   # the end is not drawn
    rows = np.argmax(alpha > 0, axis=0)[:39]
    assert rows[0] == 2 and rows[-1] == 13 and (np.diff(rows) >= 0).all()
