"""Flatten a Group's clip-path, mask, mix-blend-mode and isolation into layers.

Input: the flattener (`frontend.flatten.Flattener`), a scene `Group` that `has_effects`,
its transform to world space, the opacity folded from above and the flattener's stack.
Output: `open_group` appends to the CommandList, in the order SVG and CSS compose them
(content, then clip, then mask, then opacity and blending):

    PUSH_LAYER(blend)  the group's content ... [then, when its children are done:]
      PUSH_LAYER(CLIP)      the clip path's children, opaque      POP_LAYER   (per clip)
      PUSH_LAYER(LUMINANCE | CLIP)  the mask's content, clipped to the mask's region  POP
    POP_LAYER(opacity)

A clip or mask layer multiplies the group's layer per sample (tilerast.composite); the
backend opens them only in the tiles where they change something (tilerast.mask_bins).
A chain of groups that only clip, fade or pass a transform on, each the single child of
the one before (1,000 nested clips; `<g clip-path opacity>`), shares one content layer,
its clips applied one after another (an intersection) and its opacities multiplied.
objectBoundingBox units take the box of the group's content in its user space
(`content_box`: fill geometry, curve extrema, no stroke), as usvg does; where that box is
empty, an objectBoundingBox clip or mask hides the group.
"""
from __future__ import annotations

import numpy as np

from tilerast.affine import Affine
from tilerast.commands import Composite
from tilerast.limits import MAX_LAYER_DEPTH

from . import clip_cull
from .scene import Group, Image, PathData, Shape
from .svg.paint import path_bbox

# content farther than this outside its clips' and masks' box is not drawn (frontend.clip_cull):
# a hairline reaches one device pixel past its line, the fixed-point snap 1/512 px
CULL_MARGIN_PX = 2.0
DEEP = (f"clip paths and masks nested deeper than {MAX_LAYER_DEPTH} layers were ignored")


def has_effects(g: Group) -> bool:
    return g.clip_path is not None or g.mask is not None or g.blend != 0 or g.isolate


def _foldable(g) -> bool:
    """A group whose clips and opacity can go on the layer of the group it is the single
    child of: it has no mask, blend, isolation, viewport clip or filter of its own (a clip
    and an opacity multiply a layer per sample, in any order)."""
    return isinstance(g, Group) and g.mask is None and g.blend == 0 and not g.isolate \
        and g.clip is None and not g.filters


def content_box(nodes: list, ctm: Affine = Affine(), strokes: bool = False):
    """The (x, y, w, h) box of the nodes' fill geometry under `ctm`, None if empty; with
    `strokes`, a box that holds their strokes too (grown by half a stroke's width times
    its miter limit: the farthest a miter reaches)."""
    boxes = []
    todo = [(n, ctm) for n in nodes]
    while todo:
        n, m = todo.pop()
        if isinstance(n, Group):
            todo.extend((c, m @ n.transform) for c in n.children)
        elif isinstance(n, Shape):
            t = m @ n.transform
            b = path_bbox(PathData(n.path.verbs, t.apply(n.path.points)))
            if b is not None and strokes and n.stroke is not None:
                g = n.stroke.width * max(n.stroke.miter_limit, 1.5) / 2 * t.max_scale()
                b = (b[0] - g, b[1] - g, b[2] + g, b[3] + g)
            if b is not None:
                boxes.append(b)
        elif isinstance(n, Image):
            x, y, w, h = n.rect
            p = (m @ n.transform).apply(np.array([[x, y], [x + w, y], [x + w, y + h],
                                                  [x, y + h]], np.float64))
            boxes.append((*p.min(axis=0), *p.max(axis=0)))
    if not boxes:
        return None
    b = np.array(boxes)
    x0, y0 = b[:, 0].min(), b[:, 1].min()
    w, h = b[:, 2].max() - x0, b[:, 3].max() - y0
    return (float(x0), float(y0), float(w), float(h)) if w > 0 and h > 0 else None


def _box_space(box) -> Affine:
    x, y, w, h = box
    return Affine(w, 0.0, 0.0, h, x, y)


def open_group(f, node: Group, ctm: Affine, opacity: float, clip, depth: int, stack: list,
               pop_marker) -> None:
    """Open `node`'s layer and push its children onto `stack`, then what closes it: a
    callable under `pop_marker` that draws its clips and mask and pops the layer."""
    if depth + 3 > MAX_LAYER_DEPTH:
        f.warnings.append(DEEP)
        stack.append((Group(node.children, node.transform, node.opacity), ctm, opacity, clip,
                      depth))
        return
    clips = []   # (ClipPath, its group's ctm, that group's children)
    inner, inner_ctm = node, ctm
    if node.clip_path is not None:
        clips.append((node.clip_path, ctm, node.children))
    fade = node.opacity
    # down through single children that only clip, fade or pass a transform on: their
    # clips and opacities multiply this same layer
    while len(inner.children) == 1 and _foldable(inner.children[0]):
        inner = inner.children[0]
        inner_ctm = inner_ctm @ inner.transform
        fade *= inner.opacity
        if inner.clip_path is not None:
            clips.append((inner.clip_path, inner_ctm, inner.children))
    children = inner.children
    margin = CULL_MARGIN_PX / f.view_scale if f.view_scale > 0 else np.inf
    box = clip_cull.bound(clips, node.mask, ctm, node.children, margin, content_box)
    if box is not None:
        if clip_cull.is_empty(box):
            return   # an empty clip or mask region: the group shows nothing
        children = clip_cull.cull(children, inner_ctm, box)
    f.b.push_layer(Composite(node.blend))
    child_depth = depth + 1

    def close():
        for cp, m, kids in clips:
            _draw_clip(f, cp, m, kids, child_depth)
        if node.mask is not None:
            _draw_mask(f, node.mask, ctm, node.children, child_depth)
        f.b.pop_layer(opacity * fade)

    stack.append(close)
    stack.append(pop_marker)
    for child in reversed(children):
        stack.append((child, inner_ctm, 1.0, clip, child_depth))


def _draw_clip(f, cp, ctm: Affine, kids: list, depth: int) -> None:
    """A CLIP layer of the clip path `cp` of a group (its ctm and children), and the
    layers of the clip path's own clip-path."""
    f.b.push_layer(Composite.CLIP)
    m = ctm @ cp.transform
    box = content_box(kids) if cp.bbox_units else None
    if not cp.bbox_units or box is not None:
        if box is not None:
            m = m @ _box_space(box)
        for child in cp.children:   # a shape alone is cheaper drawn than batched
            if isinstance(child, Shape):
                f.shape(child, m @ child.transform, 1.0, None)
            else:
                f.run([(child, m, 1.0, None, depth + 1)])
    f.b.pop_layer(1.0)
    if cp.clip_path is not None:
        _draw_clip(f, cp.clip_path, ctm, kids, depth)


def _draw_mask(f, mask, ctm: Affine, kids: list, depth: int) -> None:
    """A mask layer of `mask` (its content clipped to its region), and its own mask's."""
    f.b.push_layer(Composite.CLIP if mask.alpha else Composite.LUMINANCE)
    box = content_box(kids) if mask.bbox_units or mask.content_bbox_units else None
    if box is not None or not (mask.bbox_units or mask.content_bbox_units):
        x, y, w, h = mask.rect
        if mask.bbox_units:
            bx, by, bw, bh = box
            x, y, w, h = bx + x * bw, by + y * bh, w * bw, h * bh
        m = _box_space(box) if mask.content_bbox_units else Affine()
        inside = content_box(mask.content.children, m, strokes=True)
        region = None   # a region that holds all of the content clips nothing
        if inside is None or not (x <= inside[0] and y <= inside[1] and
                                  inside[0] + inside[2] <= x + w and
                                  inside[1] + inside[3] <= y + h):
            region = ctm.apply(np.array([[x, y], [x + w, y], [x + w, y + h], [x, y + h]],
                                        np.float64))
        f.run([(mask.content, ctm @ m, 1.0, region, depth + 1)])
    f.b.pop_layer(1.0)
    if mask.mask is not None:
        _draw_mask(f, mask.mask, ctm, kids, depth)
