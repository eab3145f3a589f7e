"""A fontTools pen that records a glyph's outline as scene verbs and points.

Input: the glyph set a glyph is drawn from (for its components). Output: `OutlinePen`'s
`verbs` (MOVE/LINE/QUAD/CUBIC/CLOSE) and `points` ((x, y) tuples, as the pen receives them)
after `glyph.draw(pen)`. frontend.text.face draws with it what frontend.text.glyf does not
read itself (CFF and varied outlines), and the tests draw every glyph with it to check
that reader.
"""
from __future__ import annotations

from fontTools.pens.basePen import BasePen

from frontend.scene import Verb


class OutlinePen(BasePen):
    """fontTools pen -> MOVE/LINE/QUAD/CUBIC/CLOSE verbs and points."""

    def __init__(self, glyph_set):
        super().__init__(glyph_set)
        self.verbs, self.points = [], []

    def _moveTo(self, p):
        self.verbs.append(Verb.MOVE)
        self.points.append(p)

    def _lineTo(self, p):
        self.verbs.append(Verb.LINE)
        self.points.append(p)

    def _qCurveToOne(self, p1, p2):
        self.verbs.append(Verb.QUAD)
        self.points += [p1, p2]

    def _curveToOne(self, p1, p2, p3):
        self.verbs.append(Verb.CUBIC)
        self.points += [p1, p2, p3]

    def _closePath(self):
        self.verbs.append(Verb.CLOSE)

    def _endPath(self):
        self.verbs.append(Verb.CLOSE)   # an open contour is filled as if closed
