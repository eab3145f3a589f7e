"""Plain fills in bulk: a run of sibling shapes that are only filled with a colour, at once.

Input: `flush_fills(flattener, shapes, ctm, opacity)` takes the flattener (frontend.flatten
`_Flattener`: its builder `b`, `_local(ctm)` and `_paint`), shapes that `is_plain_fill`
accepts, in draw order, all under the transform `ctm` and the folded group opacity, with no
clip. Output: their draws appended to the builder, exactly the draws `_Flattener.shape`
would append one shape at a time (tests/test_batches.py compares the CommandLists).

Why: a scene of many small filled shapes (b_tris10k: 10,000 triangles) spent ~21 us a shape
in Python around four small kernel calls (flatten, tessellate, transform, builder); here one
kernel walks every shape, by the same code (`curves._flatten_kernel`, `tessellate._fan_tree`,
the transform's arithmetic), and the builder takes all the draws in one call.
"""
from __future__ import annotations

import numpy as np

from tilerast.affine import _apply
from tilerast.commands import ALIASED, Op, Rule
from tilerast.jit import bind_typed_list, njit

from .curves import _MOVE, _NO_BOX, _flatten_kernel
from .scene import Color, FillRule, Shape
from .tessellate import _fan_tree, ring_edges

List = None   # numba.typed.List for the kernels, bound when numba loads
bind_typed_list(globals())


_PATH = np.uint8(Op.PATH)
_FILL = np.uint8(Op.FILL)
_NONE = np.uint8(255)


def is_plain_fill(s: Shape) -> bool:
    """Filled with a colour, not stroked (or with a zero width), not a point, a path that
    starts with MOVE (flatten_path's own check stays on the one-shape path)."""
    return (s.fill is not None and type(s.fill.paint) is Color and not s.point
            and (s.stroke is None or not s.stroke.width > 0)
            and len(s.path.verbs) > 0 and s.path.verbs[0] == _MOVE)


@njit
def fill_rows(out, starts):
    """A filled shape's draw as _Flattener.shape makes it from its flattened contours (points
    `out`, contour `starts`): (op, PATH edges, FILL triangles), the rows of the other op
    empty; op _NONE when there is nothing to fill."""
    if out.shape[0] > 3:        # a PATH draw of the contours' edges
        edges = ring_edges(starts)
        return (_PATH if edges.shape[0] > 0 else _NONE), edges, np.empty((0, 3), np.int32)
    tris = _fan_tree(out, starts)   # a lone triangle (or nothing): a FILL draw
    return (_FILL if tris.shape[0] > 0 else _NONE), np.empty((0, 2), np.int32), tris


@njit
def _fills(verbs, vstart, points, pstart, tol, box, a, b, c, d, e, f):
    """Per shape i: its op (_NONE: nothing to draw), point and row counts; and all shapes'
    transformed points, PATH edges and FILL triangles, in shape order."""
    k = len(vstart) - 1
    op = np.full(k, _NONE, np.uint8)
    npts = np.zeros(k, np.int64)
    nrows = np.zeros(k, np.int64)
    pts_parts = List()
    edge_parts = List()
    tri_parts = List()
    for i in range(k):
        out, starts, closed = _flatten_kernel(verbs[vstart[i]:vstart[i + 1]],
                                              points[pstart[i]:pstart[i + 1]], tol, box)
        if len(closed) == 0:
            continue
        op[i], edges, tris = fill_rows(out, starts)
        if op[i] == _NONE:
            continue
        if op[i] == _PATH:   # only the rows drawn go in a list (b_tris10k: 10,000 shapes)
            edge_parts.append(edges)
        else:
            tri_parts.append(tris)
        nrows[i] = edges.shape[0] + tris.shape[0]
        npts[i] = out.shape[0]
        pts_parts.append(_apply(out, a, b, c, d, e, f))
    return op, npts, nrows, _stack(pts_parts, 2, np.float64), _stack(edge_parts, 2, np.int32), \
        _stack(tri_parts, 3, np.int32)


@njit
def _stack(parts, width, dtype):
    n = 0
    for p in parts:
        n += p.shape[0]
    out = np.empty((n, width), dtype)
    flat = out.reshape(-1)   # a 1-d copy per part is a plain loop; a 2-d slice's took longer
    q = 0
    for p in parts:
        m = p.shape[0] * width
        flat[q:q + m] = p.reshape(-1)
        q += m
    return out


# Below this many shapes a batch's fixed cost (the kernel's lists, concatenations, the
# builder's arrays) exceeds what it saves; measured on e_xform (groups of a few shapes, each
# under its own transform), which took 1.5x as long batched one by one.
MIN_BATCH = 16


def flatten_args(shapes: list, tol: float, box) -> tuple:
    """What a batch kernel flattens the shapes' paths from: their verbs and points end to
    end, each with the shapes' first (and the total at the end), the tolerance and the keep
    box (_Flattener._local's, or none)."""
    verbs = [s.path.verbs for s in shapes]
    pts = [s.path.points for s in shapes]
    vstart = np.zeros(len(shapes) + 1, np.int64)
    np.cumsum([len(v) for v in verbs], out=vstart[1:])
    pstart = np.zeros(len(shapes) + 1, np.int64)
    np.cumsum([len(p) for p in pts], out=pstart[1:])
    return (np.concatenate(verbs).astype(np.uint8, copy=False), vstart,
            np.ascontiguousarray(np.concatenate(pts), np.float64).reshape(-1, 2), pstart,
            float(tol), _NO_BOX if box is None else np.asarray(box, np.float64))


def flush_fills(fl, shapes: list, ctm, opacity: float) -> None:
    if len(shapes) < MIN_BATCH:
        for s in shapes:
            fl.shape(s, ctm, opacity, None)
        return
    op, npts, nrows, points, edges, tris = _fills(*flatten_args(shapes, *fl._local(ctm)),
                                                  *ctm)
    keep = np.nonzero(op != _NONE)[0]
    rules = [Rule.EVENODD if shapes[i].fill.rule == FillRule.EVENODD else Rule.NONZERO
             for i in keep]
    flags = [0 if shapes[i].antialias else ALIASED for i in keep]
    paints = [fl._paint(shapes[i].fill.paint, shapes[i].fill.opacity * opacity, ctm)
              for i in keep]
    fl.b.indexed_draws(op[keep], points, npts[keep], nrows[keep], edges, tris, rules, flags,
                       paints)
