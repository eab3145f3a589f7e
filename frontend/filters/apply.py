"""A filtered group on the tile pipeline: pre-pass, primitives, one image draw.

Input: the flattener (frontend.flatten.Flattener: its builder `b`, `warnings`, `frame`,
`pool` (the render's TilePool or None) and `fill`), the filtered `Group`, its world
transform (the group's own included), the opacity folded into it and the clip polygon in
force. Output: `draw_filtered(...)` adds
one IMAGE draw (or nothing) to the builder, in draw order, so that binning, clipping and
layers treat it as any other image.

The steps:
1. The layer: the union of the filters' regions in device pixels, rounded as resvg
   rounds a filtered group's layer (x, y floored, width and height ceiled), cut to
   resvg's limit of the canvas grown by twice its size on each side, and, where every
   primitive only looks a bounded distance away (all but feTile), to the canvas grown by
   that distance (the halo: 4σ + 2 for a blur, the offset, the radius, ...). So memory
   and time follow the visible part of the region, never the whole region.
2. The pre-pass: the group's children are drawn over the layer at device resolution by
   the same pipeline (frontend.offscreen), then turned into premultiplied planes.
3. Each filter runs over them in turn (frontend.filters.chain); large blurs run on the
   render's pool (frontend.filters.bands).
4. The planes, as straight RGBA8 cut to the box of their non-zero alpha, become an image
   placed on whole device pixels and drawn with nearest sampling: each device pixel takes
   exactly its texel. The group's opacity
   becomes the image's opacity (resvg applies it after the filter, as here).
"""
from __future__ import annotations

import math

import numpy as np

from tilerast.affine import Affine
from tilerast.commands import ImageFilter, Rule

from ..offscreen import Frame, render_nodes_offscreen
from ..scene import Group
from .heap import keep_freed_memory
from .pixels import Img, planes_from_rgba8, to_rgba8

# Layers above this many pixels are refused with a warning (the element is not drawn): 2^26 px is 1 GiB of float32 planes per buffer, and a chain holds several.
MAX_LAYER_PIXELS = 1 << 26


def layer_rect(node: Group, ts: Affine, frame: Frame) -> tuple[int, int, int, int] | None:
    """The device rectangle (x0, y0, w, h) the filtered group is drawn over, or None."""
    # the chain's modules (blur, lighting, turbulence...) load only when a filter is drawn
    from .chain import device_rect
    from .halo import filter_halo
    xs0, ys0, xs1, ys1 = [], [], [], []
    for f in node.filters:
        x, y, w, h = f.rect
        xs0.append(x)
        ys0.append(y)
        xs1.append(x + w)
        ys1.append(y + h)
    box = (min(xs0), min(ys0), max(xs1) - min(xs0), max(ys1) - min(ys0))
    dx, dy, dw, dh = device_rect(box, ts)
    if not all(math.isfinite(v) for v in (dx, dy, dw, dh)):
        return None
    x0, y0 = math.floor(dx), math.floor(dy)
    x1, y1 = x0 + max(1, math.ceil(dw)), y0 + max(1, math.ceil(dh))
    W, H = frame.width, frame.height
    lim = (-2 * W, -2 * H, 3 * W, 3 * H)   # resvg's max_filter_bbox: x, y, 5 W, 5 H
    halo = filter_halo(node.filters, ts)
    if halo is not None:
        lim = (max(lim[0], -halo), max(lim[1], -halo), min(lim[2], W + halo),
               min(lim[3], H + halo))
    x0, y0, x1, y1 = max(x0, lim[0]), max(y0, lim[1]), min(x1, lim[2]), min(y1, lim[3])
    if x0 >= x1 or y0 >= y1:
        return None
    return x0, y0, x1 - x0, y1 - y0


def draw_filtered(f, node: Group, ctm: Affine, opacity: float, clip) -> None:
    from .chain import run_filter   # loaded only when a filter is drawn (see layer_rect)
    keep_freed_memory()
    frame: Frame = f.frame
    ts = frame.to_device @ ctm
    if not ts.is_invertible():
        return
    layer = layer_rect(node, ts, frame)
    if layer is None:
        return
    lx, ly, lw, lh = layer
    if lw * lh > MAX_LAYER_PIXELS:
        f.warnings.append("a filter region of %d x %d px is too large; the element is "
                          "not drawn" % (lw, lh))
        return
    def render(nodes, to_device, rect):
        rgba = render_nodes_offscreen(nodes, to_device, rect, sample_rate=frame.sample_rate,
                                      color_space=frame.color_space, warnings=f.warnings,
                                      flatten=f.flatten)
        return planes_from_rgba8(rgba)

    data = render([Group(node.children, clip=node.clip)], ts, layer)
    for flt in node.filters:
        data = run_filter(flt, ts, layer, data, f.warnings.append, render, f.pool)
        if data is None:
            return
    pixels = to_rgba8(Img(data, False, (0, 0, lw, lh)))
    rows, cols = np.flatnonzero(pixels[..., 3].any(axis=1)), np.flatnonzero(
        pixels[..., 3].any(axis=0))
    if not len(rows):
        return
    # only the part with alpha is drawn: a blur's tail rounds to 0 well inside its region
    pixels = pixels[rows[0]:rows[-1] + 1, cols[0]:cols[-1] + 1]
    lx, ly, lh, lw = lx + int(cols[0]), ly + int(rows[0]), pixels.shape[0], pixels.shape[1]
    to_world = frame.to_device.inverse()
    corners = np.array([[lx, ly], [lx + lw, ly], [lx + lw, ly + lh], [lx, ly + lh]],
                       np.float64)
    quad = to_world.apply(corners)
    paint = f.b.image_paint(pixels, to_world @ Affine.translate(lx, ly),
                            opacity * node.opacity, ImageFilter.NEAREST)
    f.fill(quad, np.array([[0, 1, 2], [0, 2, 3]]), Rule.NONZERO, paint, 0, clip)
