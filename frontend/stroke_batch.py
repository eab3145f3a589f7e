"""Plain strokes in bulk: a run of sibling shapes that are only stroked with a colour, at once.

Input: `flush_strokes(flattener, shapes, ctm, opacity)` takes the flattener (frontend.flatten
`_Flattener`: its builder `b`, `_local(ctm)` and `_paint`), shapes that `is_plain_stroke`
accepts under `ctm`, in draw order, all under that transform and the folded group opacity,
with no clip. Output: their draws appended to the builder, exactly the draws
`_Flattener.shape` would append one shape at a time (tests/test_stroke_batch.py compares the
CommandLists).

Why: c_strokes2k (2,000 stroked polylines) spent ~62 us a shape in Python around five small
kernel calls (flatten, segments, outline, edges, transform) and the builder; here two kernels
walk every shape by the same code (`curves._flatten_kernel`, `stroke._segments`,
`stroke_outline._emit`, `tessellate.ring_edges`, `affine._apply`), and the builder takes all
the draws in one call. The joins' turn angles are one np.arctan2 call between the two
kernels, as stroke_geometry takes them (numpy's atan2 and numba's differ in the last bit,
and round joins follow the angle; numpy gives each element the same bits wherever it sits
in the array).
"""
from __future__ import annotations

import math

import numpy as np
from numba.typed import List

from tilerast.affine import _apply
from tilerast.commands import ALIASED, Op, Rule
from tilerast.jit import njit

from .curves import _MOVE, _NO_BOX, _flatten_kernel
from .fill_batch import MIN_BATCH, _stack
from .scene import Color, Shape
from .stroke import _segments, arc_step
from .stroke_outline import _emit
from .tessellate import ring_edges

_PATH = np.uint8(Op.PATH)
_NONE = np.uint8(255)


def device_width(s: Shape, ctm, view_scale: float) -> float:
    """The stroke's width in pixels, as _Flattener.shape reckons it (a stroke under one
    pixel is a hairline)."""
    return s.stroke.width * math.sqrt(abs(ctm.determinant)) * view_scale


def is_plain_stroke(s: Shape, ctm, view_scale: float) -> bool:
    """Stroked with a colour at a pixel or more, not filled, not a point, a path that starts
    with MOVE (flatten_path's own check stays on the one-shape path)."""
    st = s.stroke
    return (s.fill is None and st is not None and type(st.paint) is Color and not s.point
            and st.width > 0 and len(s.path.verbs) > 0 and s.path.verbs[0] == _MOVE
            and device_width(s, ctm, view_scale) >= 1.0)


@njit
def _cat(parts):
    n = 0
    for p in parts:
        n += p.shape[0]
    out = np.empty(n)
    q = 0
    for p in parts:
        out[q:q + p.shape[0]] = p
        q += p.shape[0]
    return out


@njit
def _geometry(verbs, vstart, points, pstart, tol, box):
    """Per shape i: its slot in the lists (-1: nothing to stroke); the flattened contours
    and their segments (stroke_geometry's arrays), with every join's cross and dot products
    concatenated in shape order and the shapes' first join in them."""
    k = len(vstart) - 1
    slot = np.full(k, -1, np.int64)
    joff = np.zeros(k + 1, np.int64)
    pts_l = List()
    starts_l = List()
    closed_l = List()
    seg_l = List()
    u_l = List()
    cross_l = List()
    dot_l = List()
    for i in range(k):
        joff[i + 1] = joff[i]
        out, starts, closed = _flatten_kernel(verbs[vstart[i]:vstart[i + 1]],
                                              points[pstart[i]:pstart[i + 1]], tol, box)
        if len(closed) == 0 or out.shape[0] == 0:
            continue
        seg, u, _, cross, dot = _segments(out, starts, closed)
        slot[i] = len(pts_l)
        joff[i + 1] = joff[i] + len(cross)
        pts_l.append(out)
        starts_l.append(starts)
        closed_l.append(closed)
        seg_l.append(seg)
        u_l.append(u)
        cross_l.append(cross)
        dot_l.append(dot)
    return slot, joff, pts_l, starts_l, closed_l, seg_l, u_l, _cat(cross_l), _cat(dot_l)


@njit
def _outlines(slot, joff, pts_l, starts_l, closed_l, seg_l, u_l, cross, dot, turn, h, cap,
              join, limit, step, a, b, c, d, e, f):
    """Per shape i: its op (_NONE: nothing to draw), point and edge counts; and all shapes'
    transformed outline points and PATH edges, in shape order."""
    k = len(slot)
    op = np.full(k, _NONE, np.uint8)
    npts = np.zeros(k, np.int64)
    nrows = np.zeros(k, np.int64)
    pts_parts = List()
    edge_parts = List()
    for i in range(k):
        j = slot[i]
        if j < 0 or not h[i] > 0:
            continue
        j0, j1 = joff[i], joff[i + 1]
        out, loops = _emit(pts_l[j], starts_l[j], closed_l[j], seg_l[j], u_l[j], cross[j0:j1],
                           turn[j0:j1], dot[j0:j1], h[i], cap[i], join[i], limit[i], step[i])
        edges = ring_edges(loops)
        if edges.shape[0] == 0:
            continue
        op[i] = _PATH
        npts[i] = out.shape[0]
        nrows[i] = edges.shape[0]
        edge_parts.append(edges)
        pts_parts.append(_apply(out, a, b, c, d, e, f))
    return op, npts, nrows, _stack(pts_parts, 2, np.float64), _stack(edge_parts, 2, np.int32)


def flush_strokes(fl, shapes: list, ctm, opacity: float) -> None:
    tol, box = fl._local(ctm)
    if len(shapes) < MIN_BATCH or not tol > 0:   # the one-shape path raises on a bad tolerance
        for s in shapes:
            fl.shape(s, ctm, opacity, None)
        return
    verbs = [s.path.verbs for s in shapes]
    pts = [s.path.points for s in shapes]
    vstart = np.zeros(len(shapes) + 1, np.int64)
    np.cumsum([len(v) for v in verbs], out=vstart[1:])
    pstart = np.zeros(len(shapes) + 1, np.int64)
    np.cumsum([len(p) for p in pts], out=pstart[1:])
    slot, joff, *geometry, cross, dot = _geometry(
        np.concatenate(verbs).astype(np.uint8, copy=False),
        vstart, np.ascontiguousarray(np.concatenate(pts), np.float64).reshape(-1, 2), pstart,
        float(tol), _NO_BOX if box is None else np.asarray(box, np.float64))
    strokes = [s.stroke for s in shapes]
    # as stroke_geometry: half the width, a miter limit of at least 1, the round arcs' step
    h = np.array([0.5 * st.width for st in strokes], np.float64)
    step = np.array([arc_step(hi, tol) if hi > 0 else 1.0 for hi in h.tolist()], np.float64)
    op, npts, nrows, points, edges = _outlines(
        slot, joff, *geometry, cross, dot, np.arctan2(cross, dot), h,
        np.array([int(st.cap) for st in strokes], np.int64),
        np.array([int(st.join) for st in strokes], np.int64),
        np.array([max(st.miter_limit, 1.0) for st in strokes], np.float64), step, *ctm)
    keep = np.nonzero(op != _NONE)[0]
    flags = [0 if shapes[i].antialias else ALIASED for i in keep]
    paints = [fl._paint(strokes[i].paint, strokes[i].opacity * opacity, ctm) for i in keep]
    fl.b.indexed_draws(op[keep], points, npts[keep], nrows[keep], edges,
                       np.zeros((0, 3), np.int32), [Rule.NONZERO] * len(keep), flags, paints)
