"""Plain fills in bulk: a run of shapes that are only filled with a colour, at once.

Input: `flush_fills(flattener, shapes, ctms, opacity)` takes the flattener (frontend.flatten
`Flattener`'s batch interface: `b`, `local_many`, `shape`), shapes that `is_plain_fill`
accepts, in draw order, under the transforms of `ctms` ([ctm, count] per stretch of them,
`add_to_run`), all under one folded group opacity, with no clip. Output: their draws
appended to the builder, exactly the draws `Flattener.shape` would append one shape at a
time (tests/test_batches.py compares the CommandLists).

Why: a scene of many small filled shapes (b_tris10k: 10,000 triangles) spent ~21 us a shape
in Python around four small kernel calls (flatten, tessellate, transform, builder); here one
kernel walks every shape, by the same code (the pieces of `curves.flatten_kernel`,
`tessellate.ring_edges`, `_fan_tree`'s test for a lone triangle, the transform's
arithmetic), writing into arrays it hands back whole, and the builder takes all the draws in
one call. Each shape has its own tolerance, keep box and transform, so a batch runs on
through groups (e_xform: 5,462 shapes, each in a group with a transform of its own, flatten
in one batch).
"""
from __future__ import annotations

import numpy as np

from tilerast.affine import apply_points_into
from tilerast.bin_path import copy_rows
from tilerast.commands import ALIASED, Op, Rule
from tilerast.jit import njit, njit_inline

from .curves import MOVE, evaluate_pieces, flatten_pieces, flatten_scratch
from .scene import Color, FillRule, Shape
from .tessellate import ring_edge_count, ring_edges_into

_PATH = np.uint8(Op.PATH)
_FILL = np.uint8(Op.FILL)
_NONE = np.uint8(255)


def is_plain_fill(s: Shape) -> bool:
    """Filled with a colour, not stroked (or with a zero width), not a point, not empty.
    (That the path starts with MOVE, flatten_path's own check, flush_fills checks for the
    whole run at once: indexing a shape's verbs took half of this test's time.)"""
    f = s.fill
    return (f is not None and type(f.paint) is Color and not s.point
            and (s.stroke is None or not s.stroke.width > 0) and not s.path.is_empty())


@njit
def fill_into(shape, starts, edges, ne, tris, nt):
    """A filled shape's draw as Flattener.shape makes it from its flattened contours (points
    `shape`, contour starts `starts`), appended to the PATH edges edges[:ne] or the FILL
    triangles tris[:nt], which grow as needed: (op, rows, edges, ne, tris, nt), op _NONE
    when there is nothing to fill."""
    n = shape.shape[0]
    if n > 3:   # a PATH draw of the contours' edges
        rows = ring_edge_count(starts)
        if rows == 0:
            return _NONE, 0, edges, ne, tris, nt
        if ne + rows > len(edges):
            edges = grown_rows(edges, ne, ne + rows)
        ring_edges_into(starts, edges[ne:ne + rows])
        return _PATH, rows, edges, ne + rows, tris, nt
    # a FILL draw of _fan_tree's triangles: at most 3 points hold one, when they are one
    # contour and enclose area
    if len(starts) != 2 or n != 3 or _area2(shape) == 0.0:
        return _NONE, 0, edges, ne, tris, nt
    if nt == len(tris):
        tris = grown_rows(tris, nt, nt + 1)
    tris[nt, 0], tris[nt, 1], tris[nt, 2] = 0, 1, 2
    return _FILL, 1, edges, ne, tris, nt + 1


@njit
def _fills(verbs, vstart, points, pstart, tol, box, xform):
    """Per shape i (flattened within tol[i], keep box box[i], transformed by the Affine
    xform[i]): its op (_NONE: nothing to draw), point and row counts; and all shapes'
    transformed points, PATH edges and FILL triangles, in shape order. Each shape is
    flattened in place into the arrays that are handed back (grown as they fill): b_tris10k's
    10,000 triangles spent most of this kernel's time allocating a dozen small arrays each."""
    k = len(vstart) - 1
    op = np.full(k, _NONE, np.uint8)
    npts = np.zeros(k, np.int64)
    nrows = np.zeros(k, np.int64)
    longest = 0
    for i in range(k):
        longest = max(longest, vstart[i + 1] - vstart[i])
    ctrl0, owner0, closed, steps0 = flatten_scratch(2 * longest + 1)
    starts = np.empty(2 * longest + 2, np.int64)
    pts = np.empty((len(points) + 16, 2))   # a polygon keeps its points; curves grow it
    edges = np.empty((len(points) + 16, 2), np.int32)
    tris = np.empty((k + 16, 3), np.int32)
    q = ne = nt = 0
    for i in range(k):
        ctrl, owner, m, nc, total, steps = flatten_pieces(verbs[vstart[i]:vstart[i + 1]],
                                                          points[pstart[i]:pstart[i + 1]], tol[i],
                                                          box[i], ctrl0, owner0, closed, steps0)
        if nc == 0:
            continue
        if q + total > len(pts):
            pts = grown_rows(pts, q, q + total)
        st = starts[:nc + 1]
        n = evaluate_pieces(ctrl, owner, closed, m, nc, steps, pts[q:], st)
        shape = pts[q:q + n]
        op[i], rows, edges, ne, tris, nt = fill_into(shape, st, edges, ne, tris, nt)
        if op[i] == _NONE:
            continue
        nrows[i] = rows
        npts[i] = n
        t = xform[i]
        apply_points_into(shape, shape, t[0], t[1], t[2], t[3], t[4], t[5])
        q += n
    return op, npts, nrows, pts[:q], edges[:ne], tris[:nt]


@njit_inline
def _area2(p):
    """Twice the signed area of the triangle p[0], p[1], p[2], as _fan_tree computes it."""
    return (p[1, 0] - p[0, 0]) * (p[2, 1] - p[0, 1]) - (p[1, 1] - p[0, 1]) * (p[2, 0] - p[0, 0])


@njit
def grown_rows(a, used, need):
    """`a` with room for at least `need` rows, its first `used` rows kept."""
    out = np.empty((max(need, 2 * a.shape[0]),) + a.shape[1:], a.dtype)
    copy_rows(out, a, used)
    return out


# Below this many shapes a batch's fixed cost (its arrays, the builder's) exceeds what it
# saves; measured when a batch took one transform only, on e_xform's groups of a few shapes,
# which took 1.5x as long batched.
MIN_BATCH = 16


def path_arrays(shapes: list) -> tuple:
    """What a batch kernel flattens the shapes' paths from: their verbs and points end to
    end, each with the shapes' first (and the total at the end)."""
    paths = [s.path for s in shapes]
    verbs = [p.verbs for p in paths]
    pts = [p.points for p in paths]
    vstart = np.zeros(len(shapes) + 1, np.int64)
    np.cumsum(np.fromiter(map(len, verbs), np.int64, len(verbs)), out=vstart[1:])
    pstart = np.zeros(len(shapes) + 1, np.int64)
    np.cumsum(np.fromiter(map(len, pts), np.int64, len(pts)), out=pstart[1:])
    return (np.concatenate(verbs).astype(np.uint8, copy=False), vstart,
            np.ascontiguousarray(np.concatenate(pts), np.float64).reshape(-1, 2), pstart)


def add_to_run(ctms: list, ctm, count: int) -> None:
    """Note `count` more shapes of a fill batch under `ctm`: `ctms` holds [ctm, count] per
    stretch of the batch under one transform."""
    if ctms and ctms[-1][0] is ctm:
        ctms[-1][1] += count
    else:
        ctms.append([ctm, count])


def _per_shape(fl, ctms: list) -> tuple:
    """Each shape's tolerance, keep box and transform (rows of 1, 4 and 6), from the
    stretches of `ctms` (Flattener.local_many, for each stretch's transform)."""
    xform = np.array([c for c, _ in ctms], np.float64).reshape(-1, 6)
    tol, box = fl.local_many(xform)
    counts = np.array([n for _, n in ctms], np.int64)
    return (np.repeat(tol, counts), np.repeat(box, counts, axis=0),
            np.repeat(xform, counts, axis=0))


def flush_fills(fl, shapes: list, ctms: list, opacity: float) -> None:
    """Draw the batch; `ctms` as add_to_run keeps it."""
    if len(shapes) >= MIN_BATCH:
        paths = path_arrays(shapes)
        verbs, vstart = paths[:2]
        if np.all(verbs[vstart[:-1]] == MOVE):   # else one by one: flatten_path raises
            _draw_fills(fl, shapes, (*paths, *_per_shape(fl, ctms)), opacity)
            return
    i = 0
    for ctm, n in ctms:
        for s in shapes[i:i + n]:
            fl.shape(s, ctm, opacity, None)
        i += n


def _draw_fills(fl, shapes: list, args: tuple, opacity: float) -> None:
    op, npts, nrows, points, edges, tris = _fills(*args)
    keep = np.flatnonzero(op != _NONE)
    kept = shapes if len(keep) == len(shapes) else [shapes[i] for i in keep.tolist()]
    fills = [s.fill for s in kept]
    # plain ints, not Rule's members: the draws' records convert an int faster
    evenodd, even, nonzero = FillRule.EVENODD, int(Rule.EVENODD), int(Rule.NONZERO)
    rules = [even if f.rule == evenodd else nonzero for f in fills]
    flags = [0 if s.antialias else ALIASED for s in kept]
    # Flattener.paint's colour: the paint's alpha times (fill opacity times group opacity)
    paints = fl.b.solid_paints([(f.paint.r, f.paint.g, f.paint.b,
                                 f.paint.a * (f.opacity * opacity)) for f in fills])
    fl.b.indexed_draws(op[keep], points, npts[keep], nrows[keep], edges, tris, rules, flags,
                       paints)
