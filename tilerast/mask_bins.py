"""Mask layers in setup and binning: where a clipped or masked group exists at all, and what
each tile of it costs (the sparse-strip rule of Vello's coarse rasterizer).

Input: the draws' ops, `rule`s (a layer's `Composite`) and pixel boxes; after binning, the
`Bins` and the `SetupScene`. Output:
- `layer_boxes(op, rule, bbox)` (setup, in place; False if a mask layer is not last in the
  layer it masks, the CommandList's rule): a layer's box is the union of what it
  draws (its draws and its ordinary sublayers' boxes), intersected with the content box of
  each mask layer directly inside it (outside its mask a layer is zero); a mask layer's
  box is then the box of the layer it masks, so that every tile the masked layer opens in
  applies the mask.
- `cull_bins(bins, sc, tile_size, width, clear)`: the Bins without the entries that cannot
  change a pixel. An entry of a draw outside the box of a layer around it goes (culled
  before any rasterization); then per tile, for each mask layer M of a layer L there:
  * M draws nothing in the tile: L is zero there, so L and all inside it go;
  * a CLIP M has an opaque solid PATH entry that covers the tile whole (no edge, its
    backdrop inside by its rule): M is all ones there, so M and its draws go;
  * a LUMINANCE M whose last entry in the tile is such a PATH entry painted opaque white all
    over the tile (a PAD gradient whose ramp is white over every entry the tile's pixel
    centres read, tilerast.mask_white: a vignette's plateau), or solid opaque white, which
    is a factor of exactly 1: M and its draws go too;
  * otherwise (partly covered) everything stays: only such tiles carry the mask layer.
  Then per tile, for each other layer L there:
  * L draws nothing in the tile (its masks aside): L is zero, so L and its masks go (a
    mask renders only in the tiles its content touches);
  * L kept no mask there, has opacity 1 and normal blending, and either the layer below is
    still zero where L opens (nothing before it there; at the top, a transparent frame) or
    L's draws there are solid fills, all opaque but the first: L's push and pop go and its
    draws go straight into the layer below, the same bits (`_clear_below`, `_direct`).
    Source-over is associative only in exact arithmetic: a translucent fill over another
    rounds differently in a layer than over the backdrop, so there the layer stays.
  Each dropped computation gives exactly the bits it would have (x * 1 = x, 0 over d = d),
  so the output stays byte-identical for every tile size.
"""
from __future__ import annotations

import numpy as np

from .commands import Composite, Op, PaintKind, Rule
from .jit import njit, njit_inline
from .mask_white import white_spans, white_tile

# the enums as plain ints: numba folds module-level ints into the kernels as constants
OP_PUSH = int(Op.PUSH_LAYER)
OP_POP = int(Op.POP_LAYER)
OP_PATH = int(Op.PATH)
CLIP = int(Composite.CLIP)
LINEAR = int(PaintKind.LINEAR)
RADIAL = int(PaintKind.RADIAL)
EVENODD = int(Rule.EVENODD)
PAINT_SOLID = int(PaintKind.SOLID)
_CLIP = int(Composite.CLIP)
BIG = np.int32(2**31 - 1)


def has_masks(op: np.ndarray, rule: np.ndarray) -> bool:
    return bool(((op == OP_PUSH) & (rule >= _CLIP)).any())


@njit_inline
def _union(box, b):
    if b[0] >= b[2] or b[1] >= b[3]:
        return
    box[0] = min(box[0], b[0])
    box[1] = min(box[1], b[1])
    box[2] = max(box[2], b[2])
    box[3] = max(box[3], b[3])


@njit
def layer_boxes(op, rule, bbox):
    nd = op.shape[0]
    content = np.empty((nd, 4), np.int32)   # per open layer (by its push), what it draws
    clipbox = np.empty((nd, 4), np.int32)   # ... and the intersection of its masks' boxes
    masks = np.full(nd, -1, np.int64)       # a chain of a layer's mask pushes
    nxt = np.full(nd, -1, np.int64)
    stack = np.empty(nd + 1, np.int64)
    top = 0
    for d in range(nd):
        if op[d] == OP_PUSH:
            content[d, 0] = content[d, 1] = BIG
            content[d, 2] = content[d, 3] = -BIG
            clipbox[d, 0] = clipbox[d, 1] = -BIG
            clipbox[d, 2] = clipbox[d, 3] = BIG
            stack[top] = d
            top += 1
            continue
        if op[d] != OP_POP:
            if top > 0:
                if masks[stack[top - 1]] >= 0:
                    return False   # drawn after a mask of its layer
                _union(content[stack[top - 1]], bbox[d])
            continue
        top -= 1
        p = stack[top]
        box = content[p].copy()
        for k in range(2):
            box[k] = max(box[k], clipbox[p, k])
            box[k + 2] = min(box[k + 2], clipbox[p, k + 2])
        if box[0] >= box[2] or box[1] >= box[3]:
            box[:] = 0
        bbox[p] = box
        m = masks[p]
        while m >= 0:   # the masks take this layer's box
            bbox[m] = box
            m = nxt[m]
        if top == 0:
            continue
        parent = stack[top - 1]
        if rule[p] >= CLIP:
            for k in range(2):
                clipbox[parent, k] = max(clipbox[parent, k], box[k])
                clipbox[parent, k + 2] = min(clipbox[parent, k + 2], box[k + 2])
            nxt[p] = masks[parent]
            masks[parent] = p
        else:
            if masks[parent] >= 0:
                return False
            _union(content[parent], box)
    _nest_boxes(op, bbox)
    return True


@njit_inline
def _nest_boxes(op, bbox):
    """Each layer's box within its parent's (so that culling by the innermost layer around
    a draw culls by all of them), and each pop's box its push's."""
    stack = np.empty(op.shape[0] + 1, np.int64)
    top = 0
    for d in range(op.shape[0]):
        if op[d] == OP_PUSH:
            if top > 0:
                q = stack[top - 1]
                for k in range(2):
                    bbox[d, k] = max(bbox[d, k], bbox[q, k])
                    bbox[d, k + 2] = min(bbox[d, k + 2], bbox[q, k + 2])
                if bbox[d, 0] >= bbox[d, 2] or bbox[d, 1] >= bbox[d, 3]:
                    bbox[d, :] = 0
            stack[top] = d
            top += 1
        elif op[d] == OP_POP:
            top -= 1
            bbox[d] = bbox[stack[top]]


@njit
def _structure(op):
    """partner (push <-> pop) and parent (the push of the innermost layer around each draw,
    -1 at the top: the layer whose box bounds it)."""
    nd = op.shape[0]
    partner = np.full(nd, -1, np.int64)
    parent = np.full(nd, -1, np.int64)
    stack = np.empty(nd + 1, np.int64)
    top = 0
    for d in range(nd):
        if op[d] == OP_POP:
            top -= 1
            partner[d] = stack[top]
            partner[stack[top]] = d
        parent[d] = stack[top - 1] if top > 0 else -1
        if op[d] == OP_PUSH:
            stack[top] = d
            top += 1
    return partner, parent


@njit
def _first_masks(op, rule, partner):
    """Per layer push, its first mask layer's push (they come last in it), else its pop."""
    first = partner.copy()
    stack = np.empty(op.shape[0] + 1, np.int64)
    top = 0
    for d in range(op.shape[0]):
        if op[d] == OP_PUSH:
            if top > 0 and rule[d] >= CLIP:
                first[stack[top - 1]] = min(first[stack[top - 1]], d)
            stack[top] = d
            top += 1
        elif op[d] == OP_POP:
            top -= 1
    return first


@njit_inline
def _inside(bbox, d, tx, ty, tile_size):
    """Whether tile (tx, ty) meets the pixel box of draw d."""
    x0 = tx * tile_size
    y0 = ty * tile_size
    return bbox[d, 0] < x0 + tile_size and x0 < bbox[d, 2] and \
        bbox[d, 1] < y0 + tile_size and y0 < bbox[d, 3]


@njit_inline
def _covered(w, rule):
    return (w & 1) != 0 if rule == EVENODD else w != 0


@njit
def _count_in(draws, keep, a, b, m, e):
    """Kept entries of draws m < d < e among entries [a, b) (sorted by draw), and where
    they start: a binary search, then only the range."""
    i = a + np.searchsorted(draws[a:b], m, side="right")
    j = i
    count = 0
    while j < b and draws[j] < e:
        count += keep[j]
        j += 1
    return count, i, j


@njit
def _kept(draws, keep, off, t, m, e, lo, hi, nr):
    """The kept entries of draws m < d < e in tile t, outside the ranges dropped so far:
    their count per list (triangles, segments, layers, paths) and the last draw among them."""
    counts = np.zeros(4, np.int64)
    last = np.int64(-1)
    for k in range(4):
        _, i, j = _count_in(draws[k], keep[k], off[k][t], off[k][t + 1], m, e)
        for q in range(i, j):
            if keep[k][q] and not _dropped(draws[k][q], lo, hi, nr):
                counts[k] += 1
                last = max(last, draws[k][q])
    return counts, last


@njit_inline
def _full_entry(d, m, t, draws, keep, off, op, rule, parent, path_ent, ent_eoff,
                ent_backdrop):
    """Whether draw d is a PATH of layer m whose entry in tile t covers it whole."""
    if parent[d] != m or op[d] != OP_PATH:
        return False
    _, j0, j1 = _count_in(draws[3], keep[3], off[3][t], off[3][t + 1], d - 1, d + 1)
    for j in range(j0, j1):
        q = path_ent[j]
        if keep[3][j] and ent_eoff[q] == ent_eoff[q + 1] and _covered(ent_backdrop[q], rule[d]):
            return True
    return False


@njit_inline
def _direct(m, e, t, draws, keep, off, kind, color, lo, hi, nr):
    """Whether layer m's draws in tile t (its masks all dropped) give the same bits drawn
    straight into the layer below: only fills with a solid paint, no hairline, no layer, all
    but the first opaque. Per sample, then, either the last draw covering it is opaque (its
    colour, either way), or one draw covers it, src + dst (1 - a) either way: src over the
    empty layer is src, and the layer's composite is that same source-over."""
    counts, _ = _kept(draws, keep, off, t, m, e, lo, hi, nr)
    if counts[1] != 0 or counts[2] != 0:
        return False
    first = np.int64(-1)
    for k in (0, 3):
        _, i, j = _count_in(draws[k], keep[k], off[k][t], off[k][t + 1], m, e)
        for q in range(i, j):
            d = draws[k][q]
            if keep[k][q] and not _dropped(d, lo, hi, nr) and (first < 0 or d < first):
                first = d
    for k in (0, 3):
        _, i, j = _count_in(draws[k], keep[k], off[k][t], off[k][t + 1], m, e)
        for q in range(i, j):
            d = draws[k][q]
            if not keep[k][q] or _dropped(d, lo, hi, nr):
                continue
            if kind[d] != PAINT_SOLID or (d != first and color[d, 3] != 1.0):
                return False
    return True


@njit_inline
def _clear_below(m, t, draws, keep, off, parent, lo, hi, nr, clear):
    """Whether the layer below layer m is still all zero where m opens in tile t: nothing
    drawn in it before m (below the top, only with a `clear` background). Then m's draws
    give the same bits straight into it: over zero is the source, and m's composite over
    zero is the source again (src + 0 (1 - a))."""
    p = parent[m]
    if p < 0 and not clear:
        return False
    counts, _ = _kept(draws, keep, off, t, p, m, lo, hi, nr)
    return counts[0] + counts[1] + counts[2] + counts[3] == 0


@njit
def _keep_masks(off, draws, keep, op, rule, kind, color, opacity, bbox, partner, parent,
                first_mask, path_ent, ent_eoff, ent_backdrop, grads, clear, tile_size, tiles_x):
    """keep[k][i]: entry i of list k (triangles, segments, layers, paths; `off` and `draws`
    its CSR offsets and each entry's draw) changes a pixel (module docstring); `grads` the
    gradient draws' (inverse affine, parameters, white_spans); `clear`: the frame starts
    transparent."""
    inv, grad, span, cum, white_one = grads
    ntiles = off[0].shape[0] - 1
    lo = np.empty(op.shape[0] + 1, np.int64)   # a tile's dropped draw ranges
    hi = np.empty(op.shape[0] + 1, np.int64)
    solo = np.empty(op.shape[0] + 1, np.int64)   # layer entries dropped on their own
    partial = np.full(op.shape[0], -1, np.int64)   # tile where a layer keeps a mask
    for t in range(ntiles):
        tx = t % tiles_x
        ty = t // tiles_x
        # 1. an entry outside the box of the innermost layer around its draw
        for k in range(4):
            for i in range(off[k][t], off[k][t + 1]):
                d = parent[draws[k][i]]
                keep[k][i] = d < 0 or _inside(bbox, d, tx, ty, tile_size)
        # 2. each mask layer opened in the tile: empty, whole or partial here
        nr = 0
        for i in range(off[2][t], off[2][t + 1]):
            m = draws[2][i]
            if not keep[2][i] or op[m] != OP_PUSH or rule[m] < CLIP:
                continue
            e = partner[m]
            counts, last = _kept(draws, keep, off, t, m, e, lo, hi, 0)
            whole = False
            if rule[m] == CLIP:   # an opaque solid fill over the whole tile, anywhere in it
                _, j0, j1 = _count_in(draws[3], keep[3], off[3][t], off[3][t + 1], m, e)
                for j in range(j0, j1):
                    d = draws[3][j]
                    if kind[d] == PAINT_SOLID and color[d, 3] == 1.0 and _full_entry(
                            d, m, t, draws, keep, off, op, rule, parent, path_ent, ent_eoff,
                            ent_backdrop):
                        whole = True
                        break
            elif last >= 0 and _full_entry(last, m, t, draws, keep, off, op, rule, parent,
                                           path_ent, ent_eoff, ent_backdrop):
                # the last paint is opaque white all over: a factor of exactly 1
                if kind[last] == PAINT_SOLID:
                    whole = white_one and color[last, 0] == 1.0 and \
                        color[last, 1] == 1.0 and color[last, 2] == 1.0 and color[last, 3] == 1.0
                else:
                    whole = (kind[last] == LINEAR or kind[last] == RADIAL) and \
                        color[last, 3] == 1.0 and \
                        white_tile(last, tx, ty, tile_size, kind, grad, inv, span, cum)
            if counts[0] + counts[1] + counts[2] + counts[3] == 0:
                lo[nr] = parent[m]
                hi[nr] = partner[parent[m]]
                nr += 1
            elif whole:
                lo[nr] = m
                hi[nr] = e
                nr += 1
            else:
                partial[parent[m]] = t
        # 3. each other layer: with nothing drawn in it here it is zero (a no-op); with its
        # masks gone and draws that give the same bits straight below, it needs no layer
        ns = 0
        for i in range(off[2][t], off[2][t + 1]):
            m = draws[2][i]
            if not keep[2][i] or op[m] != OP_PUSH or rule[m] >= CLIP or _dropped(m, lo, hi, nr):
                continue
            counts, _ = _kept(draws, keep, off, t, m, first_mask[m], lo, hi, nr)
            if counts[0] + counts[1] + counts[3] == 0:
                lo[nr] = m
                hi[nr] = partner[m]
                nr += 1
            elif rule[m] == 0 and opacity[partner[m]] == 1.0 and partial[m] != t and (
                    _clear_below(m, t, draws, keep, off, parent, lo, hi, nr, clear) or
                    _direct(m, partner[m], t, draws, keep, off, kind, color, lo, hi, nr)):
                solo[ns] = m
                solo[ns + 1] = partner[m]
                ns += 2
        if nr == 0 and ns == 0:
            continue
        for k in range(4):
            for i in range(off[k][t], off[k][t + 1]):
                keep[k][i] = keep[k][i] and not _dropped(draws[k][i], lo, hi, nr)
        for i in range(off[2][t], off[2][t + 1]):
            for r in range(ns):
                if draws[2][i] == solo[r]:
                    keep[2][i] = False


@njit
def _dropped(d, lo, hi, nr):
    for r in range(nr):
        if lo[r] <= d <= hi[r]:
            return True
    return False


def _compact(off: np.ndarray, ids: np.ndarray, keep: np.ndarray):
    tile_of = np.repeat(np.arange(len(off) - 1), np.diff(off))
    counts = np.bincount(tile_of[keep], minlength=len(off) - 1)
    new_off = np.zeros(len(off), off.dtype)
    np.cumsum(counts, out=new_off[1:])
    return new_off, ids[keep]


def cull_bins(bins, sc, tile_size: int, width: int, clear: bool = False):
    """`bins` without what the scene's mask layers make invisible (module docstring);
    `clear`: the frame's background is transparent (zero in every channel)."""
    partner, parent = _structure(sc.draw_op)
    first_mask = _first_masks(sc.draw_op, sc.draw_rule, partner)
    off = (bins.tri_off, bins.seg_off, bins.layer_off, bins.path_off)
    off64 = tuple(o.astype(np.int64) for o in off)   # one type: the kernel indexes the tuple
    ids = (bins.tri_ids, bins.seg_ids, bins.layer_ids, bins.path_ent)
    draws = (sc.tri_draw[bins.tri_ids >> 1].astype(np.int64),
             sc.seg_draw[bins.seg_ids].astype(np.int64), bins.layer_ids.astype(np.int64),
             bins.ent_draw[bins.path_ent].astype(np.int64))
    keep = tuple(np.ones(len(a), np.bool_) for a in ids)
    tiles_x = (width + tile_size - 1) // tile_size
    grads = (np.ascontiguousarray(sc.draw_inv, np.float64),
             np.ascontiguousarray(sc.draw_grad, np.float64), *white_spans(sc, parent))
    _keep_masks(off64, draws, keep, sc.draw_op, sc.draw_rule, sc.draw_kind, sc.draw_color,
                sc.draw_opacity, sc.draw_bbox, partner, parent, first_mask, bins.path_ent,
                bins.ent_eoff, bins.ent_backdrop, grads, bool(clear), tile_size, tiles_x)
    (tri_off, tri_ids), (seg_off, seg_ids), (layer_off, layer_ids), (path_off, path_ent) = (
        _compact(o, i, k) for o, i, k in zip(off, ids, keep))
    return bins._replace(tri_off=tri_off, tri_ids=tri_ids, seg_off=seg_off, seg_ids=seg_ids,
                         layer_off=layer_off, layer_ids=layer_ids, path_off=path_off,
                         path_ent=path_ent)
