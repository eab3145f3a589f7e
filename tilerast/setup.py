"""Setup: the CommandList in screen space, snapped to global fixed point.

Input: a `CommandList`, the world -> screen `Affine`, the screen size and the colour space
(nothing here depends on the sample rate). Output: a `SetupScene` of flat arrays that the
binner and the tile kernels read (and that travels to the workers through shared memory).
The passes over triangles, PATH edges and hairline segments are kernels of their own modules
(tilerast.setup_triangles, tilerast.setup_edges); this one orders them and fills the draws.

Contract of a SetupScene:
- `tri_xy` (T, 6) int64: triangle vertices in 1/FIXED_ONE px, every |coordinate| below
  GUARD_PX (geometry beyond it was clipped in float64 first). Triangles are sorted by draw
  (`tri_draw`), degenerate and off-screen ones are gone, `tri_sign` is +1 / -1 by orientation
  (UNION draws have no triangles left: they are PATH draws of edges, see `edge_fx`),
  `tri_bbox` is the pixel box [x0, y0, x1, y1) clipped to the screen.
- `edge_fx` (E, 4) int32: PATH edges (x0, y0, x1, y1) in 1/FIXED_ONE px in their contour's
  direction, sorted by draw (`edge_draw`); |coordinate| < GUARD_PX * FIXED_ONE = 2**25, so
  int32 holds them in half the bytes of int64 (to write, bin, copy to workers and read).
  Edges wholly above, below or right of the screen are dropped; geometry beyond the guard
  box is cut at its sides and projected onto them (a piece left of it runs down its left
  side, a piece above, below or right of it is dropped): no sample row's crossings left of
  any sample change, so every winding number on screen is kept. The triangles of UNION fills
  (clipped strokes) are edges here too, and their draws PATH draws (tilerast.union_edges).
  Horizontal edges stay: they cross no sample row, but one that crosses a tile's left side
  changes the winding down that side.
- `seg_fx` (S, 4) int64: hairline segments as (x0, y0, x1, y1) in 1/FIXED_ONE px, clipped
  to the screen, zero-length ones gone; `seg_draw`, `seg_bbox` as for triangles.
- `draw_*`: one entry per draw of the CommandList: op, rule, flags, premultiplied blend-space
  colour (hairline weight and opacity included), the layer opacity, the pixel bbox, and for
  image paints the screen -> texel affine, the first texture row and the level of detail
  (see tilerast.images); for gradient paints the screen -> unit-space affine, the ramp's
  row and `draw_grad` = (cx, cy, r0, spread) (see tilerast.gradient).
- `tex_data` / `tex_info`: the mip levels and gradient ramps this frame reads, premultiplied
  uint16 in the blend space (tilerast.mipmap); `tex_info[r] = (offset, width, height,
  level)` into `tex_data`.
"""
from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np

from . import color
from .affine import Affine
from .commands import CommandList, Op, Rule
from .gradient import setup_gradients
from .images import setup_images
from .jit import njit
from .limits import GUARD_PX, MAX_CANVAS_SIDE
from .mask_bins import has_masks, layer_boxes
from .setup_edges import edge_pass, segment_pass
from .setup_triangles import clip_triangles, triangle_pass
from .threads import draw_parts, run_all
from .union_edges import merge_by_draw, union_edges


class SetupScene(NamedTuple):
    tri_xy: np.ndarray
    tri_sign: np.ndarray
    tri_draw: np.ndarray
    tri_bbox: np.ndarray
    edge_fx: np.ndarray
    edge_draw: np.ndarray
    seg_fx: np.ndarray
    seg_draw: np.ndarray
    seg_bbox: np.ndarray
    draw_op: np.ndarray
    draw_rule: np.ndarray
    draw_flags: np.ndarray
    draw_color: np.ndarray
    draw_opacity: np.ndarray
    draw_bbox: np.ndarray
    draw_kind: np.ndarray
    draw_filter: np.ndarray
    draw_tex: np.ndarray
    draw_inv: np.ndarray
    draw_lod: np.ndarray
    draw_grad: np.ndarray
    tex_data: np.ndarray
    tex_info: np.ndarray


class SetupStats(NamedTuple):
    dropped_nonfinite: int
    clipped: int


def _draw_ranges(cl: CommandList, op: int) -> tuple[np.ndarray, np.ndarray]:
    """Draw ids of `op` and, per element of their ranges, the id of its draw."""
    ids = np.flatnonzero(cl.draws["op"] == op)
    return ids, np.repeat(ids.astype(np.int32), cl.draws["count"][ids].astype(np.int64))


# triangle_pass's (xy, bbox, positive, draw) when there is no triangle
_NO_TRIANGLES = (np.zeros((0, 6), np.int64), np.zeros((0, 4), np.int32), np.zeros(0, np.bool_),
                 np.zeros(0, np.int32))
# no hairline segments: (seg_fx, seg_draw, seg_bbox), as _screen_segments makes them
_NO_SEGMENTS = (np.zeros((0, 4), np.int64), np.zeros(0, np.int32), np.zeros((0, 4), np.int32))
# the ops as plain ints: numpy compares an array with an IntEnum member 5-6x slower than
# with an int (some 12 us against 2), and a small frame's setup made a score of such tests
_FILL, _HAIRLINE, _POINT, _PATH = int(Op.FILL), int(Op.HAIRLINE), int(Op.POINT), int(Op.PATH)
_PUSH_LAYER, _POP_LAYER = int(Op.PUSH_LAYER), int(Op.POP_LAYER)
_UNION = int(Rule.UNION)
_POINT_OPS = {_FILL, _POINT, _HAIRLINE}   # the draws whose points setup maps once
_INT32_MAX = np.iinfo(np.int32).max


def _screen_triangles(cl: CommandList, pts: np.ndarray, width: int, height: int,
                      origin: tuple[int, int] = (0, 0)):
    """FILL triangles in screen space (`pts`: the canvas points, the screen from `origin`
    on): dropped, clipped and snapped by `triangle_pass`."""
    # the builder appends FILL triangles in draw order, so triangles[i] belongs to draw[i]
    _, draw = _draw_ranges(cl, _FILL)
    if len(draw) == 0:   # no kernel call, not even its load from the cache (a few ms)
        return _NO_TRIANGLES[:4] + (0, 0)
    ox, oy = origin
    xy, bbox, pos, tdraw, far, dropped = triangle_pass(pts, cl.triangles, draw, ox, oy, width,
                                                        height)
    if len(far):
        coords = pts[cl.triangles[far]].reshape(-1, 6)
        cc, cd = clip_triangles(coords, draw[far], ox, oy, float(GUARD_PX - 1))
        extra = triangle_pass(cc.reshape(-1, 2),
                               np.arange(3 * len(cc), dtype=np.int32).reshape(-1, 3), cd,
                               ox, oy, width, height)
        xy, bbox, pos, tdraw = (np.concatenate([u, v]) for u, v in
                                zip((xy, bbox, pos, tdraw), extra[:4]))
    return xy, bbox, pos, tdraw, dropped, len(far)


def _screen_edges(cl: CommandList, m: Affine, width: int, height: int,
                  draw_bbox: np.ndarray, threads: int, origin: tuple[int, int] = (0, 0)):
    """PATH edges on screen (`m`: world -> canvas, the screen from `origin` on):
    (edge_fx, edge_draw, dropped, cut); grows draw_bbox by them.
    Runs of whole draws go through the edge pass on up to `threads` threads: a draw's rows
    of draw_bbox are written by its run's pass only."""
    _, draw = _draw_ranges(cl, _PATH)
    if len(draw) == 0:
        return np.zeros((0, 4), np.int32), np.zeros(0, np.int32), 0, 0
    ma = tuple(float(v) for v in m)
    cuts = draw_parts(draw, threads)
    # numpy allocates the outputs, not the kernel: numpy asks for huge pages for big arrays
    # (madvise), so writing f_tigerlike's 45 MB of edges takes far fewer page faults
    parts = run_all([lambda a=a, b=b: edge_pass(cl.points, *ma, cl.edges[a:b], draw[a:b],
                                                *origin, width, height, draw_bbox,
                                                np.empty((b - a + 16, 4), np.int32),
                                                np.empty(b - a + 16, np.int32))
                     for a, b in zip(cuts[:-1], cuts[1:])])
    if len(parts) == 1:
        return parts[0]
    return (np.concatenate([p[0] for p in parts]), np.concatenate([p[1] for p in parts]),
            sum(p[2] for p in parts), sum(p[3] for p in parts))


def _point_triangles(cl: CommandList, pts: np.ndarray, width: int, height: int,
                     origin: tuple[int, int]):
    """Each POINT becomes the two triangles of the pixel it falls in (`pts`: canvas points,
    the screen from `origin` on)."""
    pid, draw = _draw_ranges(cl, _POINT)
    if len(pid) == 0:
        return _NO_TRIANGLES[:4]
    idx = np.concatenate([np.arange(f, f + c) for f, c in
                          zip(cl.draws["first"][pid], cl.draws["count"][pid])] + [[]])
    p = np.floor(pts[idx.astype(np.int64)])
    sq = np.stack([p, p + [1.0, 0.0], p + 1.0, p + [0.0, 1.0]], axis=1).reshape(-1, 2)
    base = 4 * np.arange(len(p))[:, None]
    tris = np.concatenate([base + [0, 1, 2], base + [0, 2, 3]]).astype(np.int32)
    return triangle_pass(sq, tris, np.concatenate([draw, draw]), *origin, width, height)[:4]


def _screen_segments(cl: CommandList, pts: np.ndarray, width: int, height: int,
                     origin: tuple[int, int]):
    """(seg_fx, seg_draw, seg_bbox, dropped): the HAIRLINE segments on screen, in draw
    order (as triangles are stored), by segment_pass."""
    hid, draw = _draw_ranges(cl, _HAIRLINE)
    if len(hid) == 0:
        return _NO_SEGMENTS + (0,)
    return segment_pass(pts, cl.segments, draw, int(origin[0]), int(origin[1]), width, height)


@njit
def union_bbox(bbox, owner, out):
    """out[d] |= the union of the bbox rows whose owner is d (tests/naive.py union_bbox is
    its twin: the same minima and maxima by numpy's reduceat)."""
    for i in range(owner.shape[0]):
        d = owner[i]
        out[d, 0] = min(out[d, 0], bbox[i, 0])
        out[d, 1] = min(out[d, 1], bbox[i, 1])
        out[d, 2] = max(out[d, 2], bbox[i, 2])
        out[d, 3] = max(out[d, 3], bbox[i, 3])


def _layer_bboxes(op: np.ndarray, first: np.ndarray, bbox: np.ndarray) -> None:
    """A PUSH_LAYER / POP_LAYER pair gets the union box of the draws between them."""
    stack = []
    for i in np.flatnonzero((op == _PUSH_LAYER) | (op == _POP_LAYER)):
        if op[i] == _PUSH_LAYER:
            stack.append(i)
            continue
        push = stack.pop()
        inner = bbox[push + 1:i]
        inner = inner[(inner[:, 0] < inner[:, 2]) & (inner[:, 1] < inner[:, 3])]
        if len(inner):
            bx = np.array([inner[:, 0].min(), inner[:, 1].min(),
                           inner[:, 2].max(), inner[:, 3].max()], np.int32)
        else:
            bx = np.array([0, 0, 0, 0], np.int32)
        bbox[push] = bbox[i] = bx


def setup_commands(cl: CommandList, world_to_screen: Affine, width: int, height: int,
                   color_space: str, threads: int = 1, paths=None,
                   origin: tuple[int, int] = (0, 0)) -> tuple[SetupScene, SetupStats]:
    """The SetupScene of `cl`; its PATH edges on up to `threads` threads (tilerast.threads),
    with the same result for any count, or taken from `paths` (a path_stream.PathSetup of
    cl made for this affine and screen). With an `origin` (whole pixels), `world_to_screen`
    maps to a larger canvas and the screen is its width x height pixels from `origin` on:
    geometry is snapped in the canvas's fixed point and moved by the origin in integers, so
    a block of a canvas has the canvas's coverage, byte for byte (frontend.blocks); paints'
    screen -> texel affines are the canvas's moved by the origin in float64."""
    color.check_color_space(color_space)
    m = world_to_screen
    ox, oy = origin = (int(origin[0]), int(origin[1]))
    # the screen's own affine, for paints (the canvas's where the screen is the canvas)
    screen_m = m if origin == (0, 0) else Affine.translate(-float(ox), -float(oy)) @ m
    nd = len(cl.draws)
    op = cl.draws["op"]
    # the ops the list holds: a stage with nothing to do is skipped, not run on empty arrays
    # (a small icon's frame is a few draws, and each numpy call costs more than its work)
    present = set(op.tolist())   # (np.unique: the same set, ten times the cost)
    # once, for triangles, points and hairlines alike; PATH edges map their own points
    others = bool(present & _POINT_OPS)
    screen = m.apply(cl.points) if others else np.zeros((0, 2))
    tri, bbox, positive, tri_draw, dropped, clipped = _screen_triangles(cl, screen, width,
                                                                        height, origin)
    points = _point_triangles(cl, screen, width, height, origin) if _POINT in present \
        else _NO_TRIANGLES[:4]
    if len(points[0]) or clipped:  # appended after the fills: restore draw order
        tri, bbox, positive, tri_draw = (np.concatenate([u, v]) for u, v in
                                         zip((tri, bbox, positive, tri_draw), points))
        order = np.argsort(tri_draw, kind="stable")
        tri, bbox, positive, tri_draw = tri[order], bbox[order], positive[order], tri_draw[order]
    rule = cl.draws["rule"]
    sign = np.where(positive, 1, -1).astype(np.int8)

    seg, seg_draw, seg_bbox, seg_dropped = _screen_segments(cl, screen, width, height, origin) \
        if _HAIRLINE in present else _NO_SEGMENTS + (0,)

    draw_bbox = np.zeros((nd, 4), np.int32)
    draw_bbox[:, 0:2] = _INT32_MAX
    if len(tri_draw):
        union_bbox(bbox, tri_draw, draw_bbox)
    if len(seg_draw):
        union_bbox(seg_bbox, seg_draw, draw_bbox)
    if paths is not None and origin == (0, 0) and \
            paths.frame[:3] == (tuple(float(v) for v in m), width, height):
        edge_fx, edge_draw, edge_dropped, edge_cut = (paths.edge_fx, paths.edge_draw,
                                                      paths.dropped, paths.cut)
        rows = np.flatnonzero(cl.draws["op"][:len(paths.bbox)] == _PATH)
        draw_bbox[rows] = paths.bbox[rows]   # a PATH draw's box grows by its edges only
    else:
        edge_fx, edge_draw, edge_dropped, edge_cut = _screen_edges(cl, m, width, height,
                                                                   draw_bbox, threads, origin)
    empty = (draw_bbox[:, 0] >= draw_bbox[:, 2]) | (draw_bbox[:, 1] >= draw_bbox[:, 3])
    draw_bbox[empty] = 0
    if _PUSH_LAYER in present:
        if has_masks(op, rule):   # clipped and masked layers: tilerast.mask_bins
            if not layer_boxes(op, rule, draw_bbox):
                raise ValueError("a mask layer must come after everything else in the layer "
                                 "it masks")
        else:
            _layer_bboxes(op, cl.draws["first"], draw_bbox)

    paints = cl.paints
    pidx = np.maximum(cl.draws["paint"], 0)
    kind = paints["kind"][pidx] if len(paints) else np.zeros(nd, np.uint8)
    rgba = paints["color"][pidx].astype(np.float64) if len(paints) else np.zeros((nd, 4))
    if _HAIRLINE in present:
        weight = np.where(op == _HAIRLINE, cl.draws["alpha"], 1.0)
        rgba[:, 3] *= np.clip(weight, 0.0, 1.0)
    draw_color = color.to_blend_space(rgba, color_space)
    draw_opacity = np.where(op == _POP_LAYER, cl.draws["alpha"], 1.0).astype(np.float32) \
        if _POP_LAYER in present else np.ones(nd, np.float32)

    im = setup_images(cl, screen_m, op, kind, pidx, draw_bbox, color_space, threads)
    grad, tex_data, tex_info = setup_gradients(cl, screen_m, op, kind, pidx, draw_bbox,
                                               color_space, im.inv, im.tex, im.tex_data,
                                               im.tex_info)

    # clipped strokes: their triangles' edges, one PATH draw each (tilerast.union_edges)
    union = (rule == _UNION) & (op == _FILL) if _FILL in present else None
    if union is not None and union.any():
        u_fx, u_draw, keep = union_edges(tri, positive, tri_draw, union)
        tri, sign, tri_draw, bbox = tri[keep], sign[keep], tri_draw[keep], bbox[keep]
        edge_fx, edge_draw = merge_by_draw(edge_fx, edge_draw.astype(np.int32), u_fx, u_draw)
        op = np.where(union, np.uint8(_PATH), op).astype(op.dtype)
    scene = SetupScene(
        tri_xy=np.ascontiguousarray(tri), tri_sign=sign, tri_draw=tri_draw,
        tri_bbox=np.ascontiguousarray(bbox),
        edge_fx=np.ascontiguousarray(edge_fx), edge_draw=edge_draw,
        seg_fx=np.ascontiguousarray(seg), seg_draw=seg_draw,
        seg_bbox=np.ascontiguousarray(seg_bbox),
        draw_op=np.array(op), draw_rule=rule.copy(), draw_flags=cl.draws["flags"].copy(),
        draw_color=draw_color, draw_opacity=draw_opacity, draw_bbox=draw_bbox,
        draw_kind=np.ascontiguousarray(kind, dtype=np.uint8),
        draw_filter=np.ascontiguousarray(paints["filter"][pidx] if len(paints)
                                         else np.zeros(nd), dtype=np.uint8),
        draw_tex=im.tex, draw_inv=im.inv, draw_lod=im.lod, draw_grad=grad, tex_data=tex_data,
        tex_info=tex_info)
    return scene, SetupStats(dropped + seg_dropped + edge_dropped, clipped + edge_cut)


def layer_depth(draw_op: np.ndarray) -> int:
    """Deepest nesting of layers (0 when the scene has none)."""
    if not (draw_op == _PUSH_LAYER).any():
        return 0
    step = np.where(draw_op == _PUSH_LAYER, 1, np.where(draw_op == _POP_LAYER, -1, 0))
    return int(np.cumsum(step).max()) if len(step) else 0


def max_canvas_check(width: int, height: int, max_pixels: int) -> None:
    if width <= 0 or height <= 0:
        raise ValueError(f"canvas size {width}x{height} is empty")
    if width * height > max_pixels:
        raise ValueError(f"canvas {width}x{height} exceeds the limit of {max_pixels} pixels "
                         f"(about {math.isqrt(max_pixels)}^2; raise it with --max-pixels)")


def max_side_check(width: int, height: int) -> None:
    """One frame's fixed point covers the guard box only: a longer side is refused (the
    frontend renders a larger canvas in blocks of at most MAX_CANVAS_SIDE, frontend.blocks)."""
    if max(width, height) > MAX_CANVAS_SIDE:
        raise ValueError(f"a frame of {width}x{height} is not supported: a side may be at most "
                         f"{MAX_CANVAS_SIDE} pixels")
