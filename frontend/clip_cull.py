"""Cull a clipped or masked group's content by its clips' and masks' boxes, before flattening.

Input: a group that frontend.layers opens as a layer: its clip paths (each with the ctm and
children of the group it clips), its mask, and the children that will be drawn into the
layer with their ctm. Output:
- `bound(clips, mask, ctm, kids, margin)`: the world box (x0, y0, x1, y1) outside which the
  layer is zero (every clip path's fill geometry and every mask's region, intersected), grown
  by `margin`; None when nothing bounds it, EMPTY when it is empty (the group shows nothing);
- `cull(children, ctm, box)`: the children whose reach meets the box, in order.

A child is left out only when everything it can paint lies outside the box: its points (a
curve's control points hold the curve) under its transforms, grown by half its stroke's width
times the miter limit (what a join or a square cap reaches); a subtree holding a filter (a
blur or a flood reaches past its content) or anything of unknown reach is kept. The margin,
two device pixels, covers the fixed-point snap (1/512 px) and a hairline's reach (one pixel
beyond its centre line). So what is left out would only have been multiplied by zero: the
output is the same, byte for byte (tested), and such content is not flattened, set up or
binned at all (the Vello rule: content outside the clip's box is culled before binning).
"""
from __future__ import annotations

import math

import numpy as np

from tilerast.affine import Affine

from .scene import Group, Image, Shape

EMPTY = (math.inf, math.inf, -math.inf, -math.inf)
# the rectangle's corners, for boxes in user space
_CORNERS = np.array([[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]])


def _box_of(points: np.ndarray):
    if len(points) == 0:
        return EMPTY
    lo = points.min(axis=0)
    hi = points.max(axis=0)
    return (float(lo[0]), float(lo[1]), float(hi[0]), float(hi[1]))


def _rect_box(m: Affine, x: float, y: float, w: float, h: float):
    return _box_of(m.apply(_CORNERS * [w, h] + [x, y]))


def _meet(a, b):
    return (max(a[0], b[0]), max(a[1], b[1]), min(a[2], b[2]), min(a[3], b[3]))


def _join(a, b):
    return (min(a[0], b[0]), min(a[1], b[1]), max(a[2], b[2]), max(a[3], b[3]))


def is_empty(box) -> bool:
    return not (box[0] <= box[2] and box[1] <= box[3])


def reach(node, ctm: Affine):
    """A world box holding everything `node` paints under `ctm` (EMPTY: nothing), or None
    when that cannot be told (a filter, a node of another kind, a non-finite coordinate)."""
    box = EMPTY
    todo = [(node, ctm)]
    while todo:
        n, m = todo.pop()
        if isinstance(n, Group):
            if n.filters:
                return None
            t = m @ n.transform
            todo.extend((c, t) for c in n.children)
            continue
        if isinstance(n, Shape):
            t = m @ n.transform
            b = _box_of(t.apply(n.path.points))
            if n.stroke is not None and not is_empty(b):
                g = n.stroke.width * max(n.stroke.miter_limit, 1.5) / 2 * t.max_scale()
                b = (b[0] - g, b[1] - g, b[2] + g, b[3] + g)
        elif isinstance(n, Image):
            b = _rect_box(m @ n.transform, *n.rect)
        else:
            return None
        if not all(math.isfinite(v) for v in b) and not is_empty(b):
            return None
        box = _join(box, b)
    return box


def _clip_box(cp, m: Affine, content):
    """The world box of clip path `cp`'s fill geometry (its children under `m` and its
    transform, in the box `content()` for objectBoundingBox units), within its own
    clip-path's (whose units are its own)."""
    box = EMPTY
    t = m @ cp.transform
    if cp.bbox_units:
        got = content()
        if got is None:
            return EMPTY
        x, y, w, h = got
        t = t @ Affine(w, 0.0, 0.0, h, x, y)
    for child in cp.children:
        b = reach(child, t)
        if b is None:
            return None
        box = _join(box, b)
    if cp.clip_path is not None:
        inner = _clip_box(cp.clip_path, m, content)
        if inner is not None:
            box = _meet(box, inner)
    return box


def _mask_box(mask, m: Affine, content):
    """The world box of the mask's region (nothing is drawn outside it), within its own
    mask's (whose units are its own; `content()`: the box for objectBoundingBox units)."""
    x, y, w, h = mask.rect
    if mask.bbox_units:
        got = content()
        if got is None:
            return EMPTY
        bx, by, bw, bh = got
        x, y, w, h = bx + x * bw, by + y * bh, w * bw, h * bh
    box = _rect_box(m, x, y, w, h)
    if mask.mask is not None:
        box = _meet(box, _mask_box(mask.mask, m, content))
    return box


def bound(clips: list, mask, ctm: Affine, kids: list, margin: float, content_box):
    """The box outside which the layer of a group is zero (module docstring): `clips` are
    (ClipPath, ctm, children of the group it clips), `mask` the group's Mask (or None) under
    `ctm` for `kids`; `content_box(children)` is the objectBoundingBox of children."""
    box = None
    boxes = {}

    def content(children):
        key = id(children)
        if key not in boxes:
            boxes[key] = content_box(children)
        return boxes[key]

    for cp, m, children in clips:
        b = _clip_box(cp, m, lambda children=children: content(children))
        if b is not None:
            box = b if box is None else _meet(box, b)
    if mask is not None:
        b = _mask_box(mask, ctm, lambda: content(kids))
        box = b if box is None else _meet(box, b)
    if box is None or is_empty(box):
        return box if box is None else EMPTY
    return (box[0] - margin, box[1] - margin, box[2] + margin, box[3] + margin)


def cull(children: list, ctm: Affine, box) -> list:
    """The children whose reach under `ctm` meets `box` (those of unknown reach too)."""
    kept = []
    for child in children:
        r = reach(child, ctm)
        if r is not None and (is_empty(r) or r[0] > box[2] or r[2] < box[0] or
                              r[1] > box[3] or r[3] < box[1]):
            continue
        kept.append(child)
    return kept
