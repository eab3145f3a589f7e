"""Plain strokes in bulk: a run of sibling shapes stroked with a colour (and filled with a
colour, or not filled), at once.

Input: `flush_strokes(flattener, shapes, ctm, opacity)` takes the flattener (frontend.flatten
`Flattener`'s batch interface: `b`, `local(ctm)`, `paint`, `shape`), shapes that
`is_plain_stroke` accepts under `ctm`, in draw order, all under that transform and the folded
group opacity, with no clip. Output: their draws (each shape's fill, then its stroke) appended to the
builder, exactly the draws `Flattener.shape` would append one shape at a time
(tests/test_batches.py compares the CommandLists).

Why: c_strokes2k (2,000 stroked polylines) spent ~62 us a shape in Python around five small
kernel calls (flatten, segments, outline, edges, transform) and the builder, f_tigerlike
(1,500 filled and stroked curves) more; here two kernels walk every shape by the same code
(`curves.flatten_kernel`, `tessellate.ring_edges` and `_fan_tree`,
`stroke.stroke_segments`, `stroke_outline.emit_outline`, `affine.apply_points`), and the
builder takes all the draws in one call.
The joins' turn angles are one np.arctan2 call between the two kernels, as stroke_geometry
takes them (numpy's atan2 and numba's differ in the last bit, and round joins follow the
angle; numpy gives each element the same bits wherever it sits in the array).
"""
from __future__ import annotations

import math

import numpy as np

from tilerast.affine import apply_points, apply_points_into
from tilerast.commands import ALIASED, PATH_CHUNK, Op, Rule
from tilerast.jit import bind_typed_list, njit

from .curves import MOVE, NO_BOX, flatten_kernel
from .dash import MAX_DASHES, dash_arrays, dash_phase
from .fill_batch import MIN_BATCH, fill_into, grown_rows, path_arrays
from .scene import Color, FillRule, Shape, Stroke
from .stroke import arc_step, stroke_segments
from .stroke_outline import emit_outline
from .tessellate import ring_edges

List = None   # numba.typed.List for the kernels, bound when numba loads
bind_typed_list(globals())

_PATH = np.uint8(Op.PATH)
_NONE = np.uint8(255)
# While the builder streams PATH draws to their setup (tilerast.path_stream), a run goes to it
# in slices of about PATH_CHUNK edges, so that the setup overlaps the rest of the run's
# flatten instead of following it (f_tigerlike, 1,500 shapes in one run, at 4096^2 with two
# workers: flatten + setup + bin 566 ms in one slice); the first slice, this many shapes,
# measures the edges a shape makes.
FIRST_SLICE = 64
_NO_STROKE = Stroke(Color(0.0, 0.0, 0.0), 0.0)   # a filled shape's: h = 0 draws no stroke


def device_width(s: Shape, ctm, view_scale: float) -> float:
    """The stroke's width in pixels, as Flattener.shape reckons it (a stroke under one
    pixel is a hairline)."""
    return s.stroke.width * math.sqrt(abs(ctm.determinant)) * view_scale


def is_plain_stroke(s: Shape, ctm, view_scale: float) -> bool:
    """Stroked with a colour at a pixel or more, filled with a colour or not at all, not a
    point, a path that starts with MOVE (flatten_path's own check stays on the one-shape
    path)."""
    st = s.stroke
    return ((s.fill is None or type(s.fill.paint) is Color)
            and st is not None and type(st.paint) is Color and not s.point
            and st.width > 0 and len(s.path.verbs) > 0 and s.path.verbs[0] == MOVE
            and device_width(s, ctm, view_scale) >= 1.0)


def joins_stroke_run(s: Shape) -> bool:
    """A plain fill (fill_batch.is_plain_fill) that a run of plain strokes takes as one of
    its shapes, with nothing to stroke: a marker between dashed lines (bench/painting_scene)
    then does not cut the run into runs of one."""
    return s.stroke is None and s.path.verbs[0] == MOVE


# The two kernels take and give their arrays grouped in tuples (tuples of arrays are what a
# kernel compiled ahead of time takes and hands back, tilerast.aot):
# - paths: (verbs, vstart, points, pstart), fill_batch.path_arrays';
# - dash: (dashes, doff, dphase): shape i is dashed by dashes[doff[i]:doff[i + 1]] (none:
#   solid) from dphase[i] (entry, remainder: dash.dash_phase; entry -1: filled, not stroked);
# - xform: the Affine's (a, b, c, d, e, f) as a tuple of floats;
# - fills, per shape i: (op, npts, nrows) (op _NONE: no fill; its point and row counts) and
#   all fills' (points, PATH edges, FILL triangles), transformed, in shape order;
# - geometry: (slot, joff, soff, points, starts, closed, seg, u): each shape's slot (-1:
#   nothing to stroke), its first join (joff), per slot where its rows start (soff columns:
#   points, contour starts, contours, segments) in the slots' flattened contours and their
#   segments (stroke_geometry's arrays), end to end;
# - joins: (cross, turn, dot) of every join, in shape order;
# - styles: per shape (half width, cap, join, miter limit, arc step), as stroke_geometry
#   takes them.


@njit
def _geometry(filled, paths, dash, tol, box, xform):
    """The fills, the geometry, every join's cross and dot products as (n, 1) columns, and
    per shape whether its dash pattern was dropped for making too many dashes: (fills,
    geometry, cross, dot, solid). Arrays, not lists, so that a kernel compiled ahead of
    time (tilerast.jit) can hand them to Python."""
    verbs, vstart, points, pstart = paths
    dashes, doff, dphase = dash
    a, b, c, d, e, f = xform
    k = len(vstart) - 1
    fop = np.full(k, _NONE, np.uint8)
    fnpts = np.zeros(k, np.int64)
    fnrows = np.zeros(k, np.int64)
    fpts = np.empty((len(points) + 16, 2))
    fedges = np.empty((len(points) + 16, 2), np.int32)
    ftris = np.empty((16, 3), np.int32)
    fq = fne = fnt = 0
    slot = np.full(k, -1, np.int64)
    solid = np.zeros(k, np.bool_)
    joff = np.zeros(k + 1, np.int64)
    soff = np.zeros((k + 1, 4), np.int64)
    pts_l = List()
    starts_l = List()
    closed_l = List()
    seg_l = List()
    u_l = List()
    cross_l = List()
    dot_l = List()
    for i in range(k):
        joff[i + 1] = joff[i]
        out, starts, closed = flatten_kernel(verbs[vstart[i]:vstart[i + 1]],
                                             points[pstart[i]:pstart[i + 1]], tol, box)
        if len(closed) == 0:
            continue
        if filled[i]:
            fop[i], fnrows[i], fedges, fne, ftris, fnt = fill_into(out, starts, fedges, fne,
                                                                    ftris, fnt)
            if fop[i] != _NONE:
                fnpts[i] = n = out.shape[0]
                if fq + n > len(fpts):
                    fpts = grown_rows(fpts, fq, fq + n)
                apply_points_into(out, fpts[fq:fq + n], a, b, c, d, e, f)
                fq += n
        if out.shape[0] == 0 or dphase[i, 0] < 0:
            continue
        if doff[i + 1] > doff[i]:
            ok, out, starts, closed = dash_arrays(out, starts, closed,
                                                  dashes[doff[i]:doff[i + 1]],
                                                  int(dphase[i, 0]), dphase[i, 1])
            solid[i] = not ok
            if len(closed) == 0:
                continue
        seg, u, _, cross, dot = stroke_segments(out, starts, closed)
        j = slot[i] = len(pts_l)
        joff[i + 1] = joff[i] + len(cross)
        soff[j + 1, 0] = soff[j, 0] + out.shape[0]
        soff[j + 1, 1] = soff[j, 1] + starts.shape[0]
        soff[j + 1, 2] = soff[j, 2] + closed.shape[0]
        soff[j + 1, 3] = soff[j, 3] + seg.shape[0]
        pts_l.append(out)
        starts_l.append(starts.reshape(-1, 1))   # as columns, which _stack concatenates
        closed_l.append(closed.reshape(-1, 1))
        seg_l.append(seg)
        u_l.append(u)
        cross_l.append(cross.reshape(-1, 1))
        dot_l.append(dot.reshape(-1, 1))
    fills = (fop, fnpts, fnrows, fpts[:fq], fedges[:fne], ftris[:fnt])
    geometry = (slot, joff, soff, _stack(pts_l, 2, np.float64),
                _stack(starts_l, 1, np.int64).reshape(-1),
                _stack(closed_l, 1, np.bool_).reshape(-1), _stack(seg_l, 2, np.int64),
                _stack(u_l, 2, np.float64))
    return (fills, geometry, _stack(cross_l, 1, np.float64), _stack(dot_l, 1, np.float64),
            solid)


@njit
def _outlines(fills, geometry, joins, styles, xform):
    """Per shape i, draws 2i (its fill, from _geometry) and 2i + 1 (its stroke): op (_NONE:
    nothing to draw), point and row counts; and all draws' transformed points, PATH edges
    and FILL triangles, in draw order."""
    fop, fnpts, fnrows, fpts, fedges, ftris = fills
    slot, joff, soff, spts, sstarts, sclosed, sseg, su = geometry
    cross, turn, dot = joins
    h, cap, join, limit, step = styles
    a, b, c, d, e, f = xform
    k = len(slot)
    op = np.full(2 * k, _NONE, np.uint8)
    npts = np.zeros(2 * k, np.int64)
    nrows = np.zeros(2 * k, np.int64)
    pts_parts = List()
    edge_parts = List()
    tri_parts = List()
    fp = fe = ft = 0
    for i in range(k):
        if fop[i] != _NONE:
            op[2 * i], npts[2 * i], nrows[2 * i] = fop[i], fnpts[i], fnrows[i]
            pts_parts.append(fpts[fp:fp + fnpts[i]])
            fp += fnpts[i]
            if fop[i] == _PATH:
                edge_parts.append(fedges[fe:fe + fnrows[i]])
                fe += fnrows[i]
            else:
                tri_parts.append(ftris[ft:ft + fnrows[i]])
                ft += fnrows[i]
        j = slot[i]
        if j < 0 or not h[i] > 0:
            continue
        j0, j1 = joff[i], joff[i + 1]
        p, q = soff[j], soff[j + 1]
        out, loops = emit_outline(spts[p[0]:q[0]], sstarts[p[1]:q[1]], sclosed[p[2]:q[2]],
                           sseg[p[3]:q[3]], su[p[3]:q[3]], cross[j0:j1], turn[j0:j1],
                           dot[j0:j1], h[i], cap[i], join[i], limit[i], step[i])
        edges = ring_edges(loops)
        if edges.shape[0] == 0:
            continue
        op[2 * i + 1] = _PATH
        npts[2 * i + 1] = out.shape[0]
        nrows[2 * i + 1] = edges.shape[0]
        edge_parts.append(edges)
        pts_parts.append(apply_points(out, a, b, c, d, e, f))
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


def flush_strokes(fl, shapes: list, ctm, opacity: float) -> None:
    tol, box = fl.local(ctm)
    if len(shapes) < MIN_BATCH or not tol > 0:   # the one-shape path raises on a bad tolerance
        for s in shapes:
            fl.shape(s, ctm, opacity, None)
        return
    if not fl.b.streaming:
        _draw(fl, shapes, ctm, opacity, tol, box)
        return
    i, n = 0, FIRST_SLICE
    while i < len(shapes):
        part = shapes[i:i + n]
        i += len(part)
        edges = _draw(fl, part, ctm, opacity, tol, box)
        n = max(MIN_BATCH, int(PATH_CHUNK * len(part) / max(edges, 1)))


def _dash_arrays(shapes: list) -> tuple:
    """The shapes' dash patterns for _geometry: all lengths end to end, each shape's first
    in them (and the total at the end), and its phase (dash.dash_phase) as (entry,
    remainder; entry -1: not stroked)."""
    lengths, doff, phase = [], [0], []
    known: dict = {}   # (dashes, offset) -> (lengths, phase): a sheet repeats a few patterns
    for s in shapes:
        st = s.stroke
        if st is not None and st.dashes is not None:
            key = (st.dashes, st.dash_offset)
            got = known.get(key)
            if got is None:
                d = np.asarray(st.dashes, np.float64)
                got = known[key] = (d, dash_phase(d, st.dash_offset))
            lengths.append(got[0])
            phase.append(got[1])
            doff.append(doff[-1] + len(got[0]))
        else:   # solid, or (entry -1) not stroked at all
            phase.append((0 if st is not None else -1, 0.0))
            doff.append(doff[-1])
    return (np.concatenate(lengths) if lengths else np.zeros(0, np.float64),
            np.array(doff, np.int64), np.array(phase, np.float64).reshape(-1, 2))


def _draw(fl, shapes: list, ctm, opacity: float, tol: float, box) -> int:
    """Draw the shapes into fl's builder; the PATH edges they made."""
    keep_box = NO_BOX if box is None else np.asarray(box, np.float64)
    xform = tuple(float(v) for v in ctm)
    fills, geometry, cross_column, dot_column, solid = _geometry(
        np.array([s.fill is not None for s in shapes], np.bool_), path_arrays(shapes),
        _dash_arrays(shapes), float(tol), keep_box, xform)
    if solid.any():
        fl.warnings.append("a dash pattern of more than %d dashes was drawn solid"
                           % MAX_DASHES)
    cross, dot = cross_column[:, 0], dot_column[:, 0]   # contiguous: a column of width 1
    strokes = [s.stroke or _NO_STROKE for s in shapes]
    # as stroke_geometry: half the width, a miter limit of at least 1, the round arcs' step
    h = np.array([0.5 * st.width for st in strokes], np.float64)
    steps: dict = {}   # half width -> its step: a run repeats a few widths
    step = np.array([steps[hi] if hi in steps
                     else steps.setdefault(hi, arc_step(hi, tol) if hi > 0 else 1.0)
                     for hi in h.tolist()], np.float64)
    styles = (h, np.array([int(st.cap) for st in strokes], np.int64),
              np.array([int(st.join) for st in strokes], np.int64),
              np.array([max(st.miter_limit, 1.0) for st in strokes], np.float64), step)
    op, npts, nrows, points, edges, tris = _outlines(
        fills, geometry, (cross, np.arctan2(cross, dot), dot), styles, xform)
    keep = np.nonzero(op != _NONE)[0]
    rules, flags, paints = [], [], []
    for q in keep.tolist():   # draw 2i: shape i's fill, 2i + 1: its stroke (paints in order)
        s = shapes[q >> 1]
        flags.append(0 if s.antialias else ALIASED)
        if q & 1:
            rules.append(Rule.NONZERO)
            paints.append(fl.paint(s.stroke.paint, s.stroke.opacity * opacity, ctm))
        else:
            rules.append(Rule.EVENODD if s.fill.rule == FillRule.EVENODD else Rule.NONZERO)
            paints.append(fl.paint(s.fill.paint, s.fill.opacity * opacity, ctm))
    fl.b.indexed_draws(op[keep], points, npts[keep], nrows[keep], edges, tris, rules, flags,
                       paints)
    return len(edges)
