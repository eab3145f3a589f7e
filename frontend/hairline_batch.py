"""Thin strokes in bulk: a run of sibling shapes stroked with a colour thinner than a device
pixel (hairlines), not filled, drawn at once; and runs of shapes filled with a colour and
outlined by such a hairline (`flush_outlined`).

Input: `flush_hairlines(flattener, shapes, ctm, opacity)` takes the flattener (frontend.flatten
`Flattener`'s batch interface: `b`, `local(ctm)`, `shape`, `view_scale`), shapes that
`is_plain_hairline` accepts under `ctm`, in draw order, all under that transform and the
folded group opacity, with no clip. Output: their HAIRLINE draws appended to the builder,
exactly the draws `Flattener.shape` appends one shape at a time (tests/test_batches.py
compares the CommandLists). Also `segment_pairs`, a hairline's segments as index pairs,
which the one-shape path uses too.

Why: an icon of thin lines (svg/ and the seed set have several, one of 240 lines) spent
about 60 us a line in Python around small numpy calls: the segment pairs, the transform and
the paint of each line. Here each line's curve is still flattened alone (flatten_path, as
the one-shape path does), and the rest is done once for the run: the pairs of every line,
one transform of all the points, the paints in one call; the builder then takes each draw.
A filled and outlined shape (05_lion.svg's 244 polygons, each outlined, drawn at icon size:
25-35 ms of flatten a file, most of a batch of such icons) spent about 50 us in four kernel
calls and their Python around them: here each is flattened and tessellated (two kernel
calls), and the rest is done once for the run: the outlines' pairs, one transform of the
points for fills and outlines alike, the paints, and the builder's draws in one call
(CommandListBuilder.indexed_draws), each shape's fill before its outline.
"""
from __future__ import annotations

import numpy as np

from tilerast.commands import ALIASED, Op, Rule

from .curves import flatten_path
from .scene import Color, FillRule, PathData, Shape
from .stroke_batch import device_width
from .tessellate import fill_edges, fill_triangles

# Below this many shapes a run is drawn one shape at a time: the run's few numpy calls cost
# about what they save on two or three lines.
MIN_BATCH = 4
_PATH, _FILL, _HAIRLINE = int(Op.PATH), int(Op.FILL), int(Op.HAIRLINE)


def is_plain_hairline(s: Shape, ctm, view_scale: float) -> bool:
    """Stroked with a colour under a pixel wide on screen, not filled, not dashed, not a
    point (Flattener.shape draws such a shape as one hairline draw, or none)."""
    return s.fill is None and _hairline_stroke(s, ctm, view_scale)


def _hairline_stroke(s: Shape, ctm, view_scale: float) -> bool:
    """Stroked with a colour under a pixel wide on screen, not dashed, not a point."""
    st = s.stroke
    return (st is not None and type(st.paint) is Color and not s.point and st.width > 0
            and st.dashes is None and device_width(s, ctm, view_scale) < 1.0)


def is_outlined_fill(s: Shape, ctm, view_scale: float) -> bool:
    """Filled with a colour (as is_plain_fill, but stroked) and outlined by a hairline as
    is_plain_hairline takes it; not a glyph path (text goes to the glyph cache)."""
    f = s.fill
    return (f is not None and type(f.paint) is Color and type(s.path) is PathData
            and not s.path.is_empty() and _hairline_stroke(s, ctm, view_scale))


def segment_pairs(starts: np.ndarray, closed: np.ndarray) -> np.ndarray:
    """The segments of contours (contour i is points starts[i]:starts[i + 1], closed[i] if it
    ends where it began) as (S, 2) int64 pairs of point indices, in contour order: each point
    to the next, a closed contour's last point back to its first; a contour of one point has
    none."""
    if len(closed) == 1:   # most shapes: one contour, its pairs in three numpy calls
        s0, n = int(starts[0]), int(starts[1] - starts[0])
        m = n - 1 + bool(closed[0]) if n >= 2 else 0
        pairs = np.empty((m, 2), np.int64)
        pairs[:, 0] = np.arange(s0, s0 + m)
        pairs[:, 1] = pairs[:, 0] + 1
        if m and closed[0]:
            pairs[-1, 1] = s0
        return pairs
    n = np.diff(starts)
    lines = n >= 2
    nxt = np.arange(1, starts[-1] + 1)
    nxt[starts[:-1][n == 1]] = -1
    nxt[starts[1:][lines] - 1] = np.where(closed[lines], starts[:-1][lines], -1)
    first = np.flatnonzero(nxt >= 0)
    return np.stack([first, nxt[first]], axis=1)


def flush_hairlines(f, shapes: list, ctm, opacity: float) -> None:
    if len(shapes) < MIN_BATCH:
        for s in shapes:
            f.shape(s, ctm, opacity, None)
        return
    tol, box = f.local(ctm)
    kept, colours, weights, flags = [], [], [], []
    for s in shapes:
        c = flatten_path(s.path, tol, box)
        if len(c) == 0:
            continue
        st = s.stroke
        p = st.paint
        kept.append(c)
        # the paint's alpha as Flattener.paint folds it: the colour's times the stroke's
        # opacity times the group's
        colours.append((p.r, p.g, p.b, p.a * (st.opacity * opacity)))
        weights.append(device_width(s, ctm, f.view_scale))
        flags.append(0 if s.antialias else ALIASED)
    if not kept:
        return
    npts = np.fromiter((len(c.points) for c in kept), np.int64, len(kept))
    base = np.cumsum(npts) - npts
    starts = np.concatenate([c.starts[:-1] + b for c, b in zip(kept, base.tolist())]
                            + [npts[-1:] + base[-1:]])
    pairs = segment_pairs(starts, np.concatenate([c.closed for c in kept]))
    # a shape's pairs lie in its own points, and the pairs come in shape order
    nsegs = np.bincount(np.searchsorted(base, pairs[:, 0], side="right") - 1,
                        minlength=len(kept))
    pts = ctm.apply(np.concatenate([c.points for c in kept]))
    drawn = np.flatnonzero(nsegs).tolist()   # a shape of lone points draws nothing
    paints = f.b.solid_paints([colours[i] for i in drawn])
    first = (np.cumsum(nsegs) - nsegs).tolist()
    base, npts, nsegs = base.tolist(), npts.tolist(), nsegs.tolist()
    for i, paint in zip(drawn, paints):
        b = base[i]
        f.b.hairline(pts[b:b + npts[i]], pairs[first[i]:first[i] + nsegs[i]] - b, paint,
                     weights[i], flags[i])


def flush_outlined(f, shapes: list, ctm, opacity: float) -> None:
    """Draw a run of is_outlined_fill shapes under `ctm`: per shape its fill (PATH or FILL),
    then its hairline, the draws and paints Flattener.shape appends one shape at a time."""
    if len(shapes) < MIN_BATCH:
        for s in shapes:
            f.shape(s, ctm, opacity, None)
        return
    tol, box = f.local(ctm)
    evenodd, rule_even, rule_nonzero = FillRule.EVENODD, int(Rule.EVENODD), int(Rule.NONZERO)
    kept, fills = [], []   # per shape drawn: contours; its fill (op, rows), or None
    for s in shapes:
        c = flatten_path(s.path, tol, box)
        if len(c) == 0:
            continue
        # the fill's rows index the contours' own points, as the outline's do
        # (fill_triangles keeps the points): one transform serves both
        if len(c.points) > 3:
            rows, op = fill_edges(c), _PATH
        else:
            rows, op = fill_triangles(c)[1], _FILL
        kept.append((s, c))
        fills.append((op, rows) if len(rows) else None)
    if not kept:
        return
    npts = np.fromiter((len(c.points) for _, c in kept), np.int64, len(kept))
    base = np.cumsum(npts) - npts
    starts = np.concatenate([c.starts[:-1] + b for (_, c), b in zip(kept, base.tolist())]
                            + [npts[-1:] + base[-1:]])
    pairs = segment_pairs(starts, np.concatenate([c.closed for _, c in kept]))
    nsegs = np.bincount(np.searchsorted(base, pairs[:, 0], side="right") - 1,
                        minlength=len(kept)).tolist()
    pts = ctm.apply(np.concatenate([c.points for _, c in kept]))
    # the draws in order, each shape's fill then its outline, as builder.indexed_draws
    # takes them; a shape's points go once per draw, as the one-shape path adds them
    ops, counts, rows, part, colours, rules, flags, alphas = [], [], [], [], [], [], [], []
    edges, tris, segs = [], [], []
    first = 0
    for (s, c), fill, b, n, k in zip(kept, fills, base.tolist(), npts.tolist(), nsegs):
        flag = 0 if s.antialias else ALIASED
        if fill is not None:
            fl, p = s.fill, s.fill.paint
            (edges if fill[0] == _PATH else tris).append(fill[1])
            ops.append(fill[0])
            rows.append(len(fill[1]))
            colours.append((p.r, p.g, p.b, p.a * (fl.opacity * opacity)))
            rules.append(rule_even if fl.rule == evenodd else rule_nonzero)
            alphas.append(1.0)
            flags.append(flag)
            counts.append(n)
            part.append(pts[b:b + n])
        if k:
            st, p = s.stroke, s.stroke.paint
            segs.append(pairs[first:first + k] - b)
            ops.append(_HAIRLINE)
            rows.append(k)
            colours.append((p.r, p.g, p.b, p.a * (st.opacity * opacity)))
            rules.append(0)
            alphas.append(device_width(s, ctm, f.view_scale))
            flags.append(flag)
            counts.append(n)
            part.append(pts[b:b + n])
        first += k
    if not ops:
        return
    f.b.indexed_draws(np.array(ops, np.uint8), np.concatenate(part),
                      np.array(counts, np.int64), np.array(rows, np.int64),
                      _rows(edges), _rows(tris, 3), rules, flags, f.b.solid_paints(colours),
                      _rows(segs), alphas)


def _rows(parts: list, width: int = 2) -> np.ndarray:
    return np.concatenate(parts) if parts else np.zeros((0, width), np.int32)
