"""Setup: the CommandList in screen space, snapped to global fixed point.

Input: a `CommandList`, the world -> screen `Affine`, the screen size, the sample rate and
the colour space. Output: a `SetupScene` of flat arrays that the binner and the tile kernels
read (and that travels to the workers through shared memory).

Contract of a SetupScene:
- `tri_xy` (T, 6) int64: triangle vertices in 1/FIXED_ONE px, every |coordinate| below
  GUARD_PX (geometry beyond it was clipped in float64 first). Triangles are sorted by draw
  (`tri_draw`), degenerate and off-screen ones are gone, `tri_sign` is +1 / -1 by orientation
  (+1 for every triangle of a UNION draw), `tri_bbox` is the pixel box [x0, y0, x1, y1)
  clipped to the screen.
- `seg_cells` (S, 4) int64: hairlines as (gx0, gy0, gx1, gy1) on the sample grid (N cells
  per pixel), clipped to the screen; drawn half-open from the first cell; `seg_draw`,
  `seg_bbox` as for triangles.
- `draw_*`: one entry per draw of the CommandList: op, rule, flags, premultiplied blend-space
  colour (hairline weight and opacity included), the layer opacity, the pixel bbox, and for
  image paints the screen -> texel affine, the texture index and the mip level of detail.
- `tex_data` / `tex_info`: every image once, premultiplied float32 in the blend space;
  `tex_info[i] = (offset, width, height)` into `tex_data` rows.
"""
from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np

from . import color
from .affine import Affine
from .commands import CommandList, Op, PaintKind, Rule
from .jit import njit
from .limits import FIXED_ONE, GUARD_PX


class SetupScene(NamedTuple):
    tri_xy: np.ndarray
    tri_sign: np.ndarray
    tri_draw: np.ndarray
    tri_bbox: np.ndarray
    seg_cells: np.ndarray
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
    tex_data: np.ndarray
    tex_info: np.ndarray


class SetupStats(NamedTuple):
    dropped_nonfinite: int
    clipped: int


@njit
def _clip_triangle(xs, ys, bound, out_x, out_y):
    """Sutherland-Hodgman clip of one triangle to the box [-bound, bound]^2.

    An edge is always intersected with its endpoints in a canonical order, so two triangles
    that share an edge get bit-identical clip points and stay watertight."""
    px = np.empty(9)
    py = np.empty(9)
    n = 3
    for i in range(3):
        px[i] = xs[i]
        py[i] = ys[i]
    qx = np.empty(9)
    qy = np.empty(9)
    for plane in range(4):
        axis = plane >> 1
        sgn = 1.0 if (plane & 1) == 0 else -1.0
        m = 0
        for i in range(n):
            j = (i + 1) % n
            ci = (px[i] if axis == 0 else py[i]) * sgn
            cj = (px[j] if axis == 0 else py[j]) * sgn
            in_i = ci <= bound
            in_j = cj <= bound
            if in_i:
                qx[m] = px[i]
                qy[m] = py[i]
                m += 1
            if in_i != in_j:
                # canonical order: lexicographically smaller endpoint first
                ax, ay, bx, by = px[i], py[i], px[j], py[j]
                if (bx < ax) or (bx == ax and by < ay):
                    ax, ay, bx, by = bx, by, ax, ay
                ca = (ax if axis == 0 else ay) * sgn
                cb = (bx if axis == 0 else by) * sgn
                t = (bound - ca) / (cb - ca)
                if axis == 0:
                    qx[m] = bound * sgn
                    qy[m] = ay + t * (by - ay)
                else:
                    qx[m] = ax + t * (bx - ax)
                    qy[m] = bound * sgn
                m += 1
        n = m
        for i in range(n):
            px[i] = qx[i]
            py[i] = qy[i]
        if n == 0:
            break
    for i in range(n):
        out_x[i] = px[i]
        out_y[i] = py[i]
    return n


@njit
def _clip_triangles(coords, draw, bound):
    """Clip each (x0,y0,x1,y1,x2,y2) row to the guard box and fan the result."""
    nt = coords.shape[0]
    out = np.empty((nt * 5, 6))
    out_draw = np.empty(nt * 5, np.int32)
    xs = np.empty(3)
    ys = np.empty(3)
    cx = np.empty(9)
    cy = np.empty(9)
    m = 0
    for t in range(nt):
        for k in range(3):
            xs[k] = coords[t, 2 * k]
            ys[k] = coords[t, 2 * k + 1]
        n = _clip_triangle(xs, ys, bound, cx, cy)
        for k in range(1, n - 1):
            out[m, 0] = cx[0]
            out[m, 1] = cy[0]
            out[m, 2] = cx[k]
            out[m, 3] = cy[k]
            out[m, 4] = cx[k + 1]
            out[m, 5] = cy[k + 1]
            out_draw[m] = draw[t]
            m += 1
    return out[:m], out_draw[:m]


def _snap(v: np.ndarray) -> np.ndarray:
    return np.rint(v * FIXED_ONE).astype(np.int64)


def _screen_triangles(cl: CommandList, m: Affine, width: int, height: int):
    """FILL triangles in screen space: drop non-finite and off-screen, clip, snap."""
    fill = np.flatnonzero(cl.draws["op"] == Op.FILL)
    counts = cl.draws["count"][fill].astype(np.int64)
    draw = np.repeat(fill.astype(np.int32), counts)
    if len(draw) == 0:
        return np.zeros((0, 6), np.int64), draw, 0, 0
    pts = m.apply(cl.points)
    idx = np.concatenate([np.arange(f, f + c) for f, c in
                          zip(cl.draws["first"][fill], counts)])
    coords = pts[cl.triangles[idx]].reshape(-1, 6)
    finite = np.isfinite(coords).all(axis=1)
    dropped = int((~finite).sum())
    coords, draw = coords[finite], draw[finite]
    xs, ys = coords[:, 0::2], coords[:, 1::2]
    onscreen = ((xs.max(axis=1) >= 0) & (xs.min(axis=1) <= width)
                & (ys.max(axis=1) >= 0) & (ys.min(axis=1) <= height))
    coords, draw = coords[onscreen], draw[onscreen]
    far = np.abs(coords).max(axis=1) >= GUARD_PX
    clipped = int(far.sum())
    if clipped:
        cc, cd = _clip_triangles(coords[far], draw[far], float(GUARD_PX - 1))
        coords = np.concatenate([coords[~far], cc])
        draw = np.concatenate([draw[~far], cd])
    return _snap(coords), draw, dropped, clipped


def _point_triangles(cl: CommandList, m: Affine, width: int, height: int):
    """Each POINT becomes the two triangles of the screen pixel it falls in."""
    pid = np.flatnonzero(cl.draws["op"] == Op.POINT)
    if len(pid) == 0:
        return np.zeros((0, 6), np.int64), np.zeros(0, np.int32)
    counts = cl.draws["count"][pid].astype(np.int64)
    draw = np.repeat(pid.astype(np.int32), counts)
    idx = np.concatenate([np.arange(f, f + c) for f, c in zip(cl.draws["first"][pid], counts)])
    p = m.apply(cl.points[idx])
    ok = np.isfinite(p).all(axis=1)
    p, draw = np.floor(p[ok]), draw[ok]
    ok = (p[:, 0] >= 0) & (p[:, 0] < width) & (p[:, 1] >= 0) & (p[:, 1] < height)
    p, draw = p[ok].astype(np.int64) * FIXED_ONE, draw[ok]
    x0, y0, x1, y1 = p[:, 0], p[:, 1], p[:, 0] + FIXED_ONE, p[:, 1] + FIXED_ONE
    t1 = np.stack([x0, y0, x1, y0, x1, y1], axis=1)
    t2 = np.stack([x0, y0, x1, y1, x0, y1], axis=1)
    return np.concatenate([t1, t2]), np.concatenate([draw, draw])


def _clip_segments(p: np.ndarray, width: int, height: int):
    """Liang-Barsky clip of (n, 4) segments to the screen; returns the kept rows and mask."""
    x0, y0, x1, y1 = p[:, 0], p[:, 1], p[:, 2], p[:, 3]
    dx, dy = x1 - x0, y1 - y0
    t0 = np.zeros(len(p))
    t1 = np.ones(len(p))
    keep = np.ones(len(p), bool)
    with np.errstate(divide="ignore", invalid="ignore"):
        for q, r in ((-dx, x0), (dx, width - x0), (-dy, y0), (dy, height - y0)):
            parallel = q == 0
            keep &= ~(parallel & (r < 0))
            t = r / q
            t0 = np.where(~parallel & (q < 0), np.maximum(t0, t), t0)
            t1 = np.where(~parallel & (q > 0), np.minimum(t1, t), t1)
    keep &= t0 <= t1
    out = np.stack([x0 + t0 * dx, y0 + t0 * dy, x0 + t1 * dx, y0 + t1 * dy], axis=1)
    return out, keep


def _screen_segments(cl: CommandList, m: Affine, width: int, height: int, n: int):
    hid = np.flatnonzero(cl.draws["op"] == Op.HAIRLINE)
    if len(hid) == 0:
        return np.zeros((0, 4), np.int64), np.zeros(0, np.int32), 0
    counts = cl.draws["count"][hid].astype(np.int64)
    draw = np.repeat(hid.astype(np.int32), counts)
    idx = np.concatenate([np.arange(f, f + c) for f, c in zip(cl.draws["first"][hid], counts)])
    pts = m.apply(cl.points)
    p = pts[cl.segments[idx]].reshape(-1, 4)
    finite = np.isfinite(p).all(axis=1)
    dropped = int((~finite).sum())
    p, draw = p[finite], draw[finite]
    p, keep = _clip_segments(p, width, height)
    p, draw = p[keep], draw[keep]
    cells = np.floor(p * n).astype(np.int64)
    cells[:, 0::2] = np.clip(cells[:, 0::2], 0, width * n - 1)
    cells[:, 1::2] = np.clip(cells[:, 1::2], 0, height * n - 1)
    moving = (cells[:, 0] != cells[:, 2]) | (cells[:, 1] != cells[:, 3])
    return cells[moving], draw[moving], dropped


def _pixel_bbox_tri(xy: np.ndarray, width: int, height: int) -> np.ndarray:
    xs, ys = xy[:, 0::2], xy[:, 1::2]
    x0 = np.clip(xs.min(axis=1) // FIXED_ONE, 0, width)
    y0 = np.clip(ys.min(axis=1) // FIXED_ONE, 0, height)
    x1 = np.clip(xs.max(axis=1) // FIXED_ONE + 1, 0, width)
    y1 = np.clip(ys.max(axis=1) // FIXED_ONE + 1, 0, height)
    return np.stack([x0, y0, x1, y1], axis=1).astype(np.int32)


def _union_bbox(bbox: np.ndarray, owner: np.ndarray, ndraws: int, out: np.ndarray) -> None:
    if len(owner) == 0:
        return
    np.minimum.at(out[:, 0], owner, bbox[:, 0])
    np.minimum.at(out[:, 1], owner, bbox[:, 1])
    np.maximum.at(out[:, 2], owner, bbox[:, 2])
    np.maximum.at(out[:, 3], owner, bbox[:, 3])


def _layer_bboxes(op: np.ndarray, first: np.ndarray, bbox: np.ndarray) -> None:
    """A PUSH_LAYER / POP_LAYER pair gets the union box of the draws between them."""
    stack = []
    for i in np.flatnonzero((op == Op.PUSH_LAYER) | (op == Op.POP_LAYER)):
        if op[i] == Op.PUSH_LAYER:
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


def _textures(cl: CommandList, color_space: str):
    if not cl.images:
        return np.zeros((1, 4), np.float32), np.zeros((1, 3), np.int64)
    texels = [color.texels_to_blend_space(im, color_space).reshape(-1, 4) for im in cl.images]
    offsets = np.cumsum([0] + [len(t) for t in texels[:-1]])
    info = np.array([(o, im.shape[1], im.shape[0]) for o, im in zip(offsets, cl.images)],
                    np.int64)
    return np.concatenate(texels), info


def setup_commands(cl: CommandList, world_to_screen: Affine, width: int, height: int,
                   sample_rate: int, color_space: str) -> tuple[SetupScene, SetupStats]:
    color.check_color_space(color_space)
    m = world_to_screen
    nd = len(cl.draws)
    tri, tri_draw, dropped, clipped = _screen_triangles(cl, m, width, height)
    ptri, pdraw = _point_triangles(cl, m, width, height)
    tri = np.concatenate([tri, ptri])
    tri_draw = np.concatenate([tri_draw, pdraw]).astype(np.int32)
    area = ((tri[:, 2] - tri[:, 0]) * (tri[:, 5] - tri[:, 1])
            - (tri[:, 4] - tri[:, 0]) * (tri[:, 3] - tri[:, 1]))
    bbox = _pixel_bbox_tri(tri, width, height)
    keep = (area != 0) & (bbox[:, 0] < bbox[:, 2]) & (bbox[:, 1] < bbox[:, 3])
    order = np.argsort(tri_draw[keep], kind="stable")
    tri, tri_draw, area, bbox = tri[keep][order], tri_draw[keep][order], area[keep][order], \
        bbox[keep][order]
    rule = cl.draws["rule"]
    sign = np.where(area > 0, 1, -1).astype(np.int8)
    sign[rule[tri_draw] == Rule.UNION] = 1

    seg, seg_draw, seg_dropped = _screen_segments(cl, m, width, height, sample_rate)
    n = sample_rate
    seg_bbox = np.stack([np.minimum(seg[:, 0], seg[:, 2]) // n, np.minimum(seg[:, 1], seg[:, 3]) // n,
                         np.maximum(seg[:, 0], seg[:, 2]) // n + 1,
                         np.maximum(seg[:, 1], seg[:, 3]) // n + 1], axis=1).astype(np.int32)

    draw_bbox = np.zeros((nd, 4), np.int32)
    draw_bbox[:, 0:2] = np.iinfo(np.int32).max
    _union_bbox(bbox, tri_draw, nd, draw_bbox)
    _union_bbox(seg_bbox, seg_draw, nd, draw_bbox)
    empty = (draw_bbox[:, 0] >= draw_bbox[:, 2]) | (draw_bbox[:, 1] >= draw_bbox[:, 3])
    draw_bbox[empty] = 0
    op = cl.draws["op"]
    _layer_bboxes(op, cl.draws["first"], draw_bbox)

    paints = cl.paints
    pidx = np.maximum(cl.draws["paint"], 0)
    kind = paints["kind"][pidx] if len(paints) else np.zeros(nd, np.uint8)
    rgba = paints["color"][pidx].astype(np.float64) if len(paints) else np.zeros((nd, 4))
    weight = np.where(op == Op.HAIRLINE, cl.draws["alpha"], 1.0)
    rgba[:, 3] *= np.clip(weight, 0.0, 1.0)
    draw_color = color.to_blend_space(rgba, color_space)
    draw_opacity = np.where(op == Op.POP_LAYER, cl.draws["alpha"], 1.0).astype(np.float32)

    draw_inv = np.zeros((nd, 6))
    draw_inv[:, 0] = draw_inv[:, 3] = 1.0
    draw_tex = np.full(nd, -1, np.int32)
    draw_lod = np.zeros(nd, np.float32)
    for d in np.flatnonzero((kind == PaintKind.IMAGE) & (op == Op.FILL)):
        p = paints[pidx[d]]
        to_screen = m @ Affine(*p["image_to_world"])
        if not to_screen.is_invertible():
            draw_bbox[d] = 0
            continue
        draw_inv[d] = tuple(to_screen.inverse())
        draw_tex[d] = p["image"]
    tex_data, tex_info = _textures(cl, color_space)

    scene = SetupScene(
        tri_xy=np.ascontiguousarray(tri), tri_sign=sign, tri_draw=tri_draw,
        tri_bbox=np.ascontiguousarray(bbox),
        seg_cells=np.ascontiguousarray(seg), seg_draw=seg_draw.astype(np.int32),
        seg_bbox=np.ascontiguousarray(seg_bbox),
        draw_op=op.copy(), draw_rule=rule.copy(), draw_flags=cl.draws["flags"].copy(),
        draw_color=draw_color, draw_opacity=draw_opacity, draw_bbox=draw_bbox,
        draw_kind=np.ascontiguousarray(kind, dtype=np.uint8),
        draw_filter=np.ascontiguousarray(paints["filter"][pidx] if len(paints)
                                         else np.zeros(nd), dtype=np.uint8),
        draw_tex=draw_tex, draw_inv=draw_inv, draw_lod=draw_lod, tex_data=tex_data, tex_info=tex_info)
    return scene, SetupStats(dropped + seg_dropped, clipped)


def layer_depth(draw_op: np.ndarray) -> int:
    """Deepest nesting of layers (0 when the scene has none)."""
    step = np.where(draw_op == Op.PUSH_LAYER, 1, np.where(draw_op == Op.POP_LAYER, -1, 0))
    return int(np.cumsum(step).max()) if len(step) else 0


def max_canvas_check(width: int, height: int, max_pixels: int) -> None:
    if width <= 0 or height <= 0:
        raise ValueError(f"canvas size {width}x{height} is empty")
    if width * height > max_pixels:
        raise ValueError(f"canvas {width}x{height} exceeds the limit of {max_pixels} pixels "
                         f"(about {math.isqrt(max_pixels)}^2; raise it with --max-pixels)")
