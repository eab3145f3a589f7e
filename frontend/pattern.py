"""Pattern paints: a `frontend.scene.Pattern` tile rendered once at device resolution and
repeated over the plane as an image paint.

Input: the flattener (its builder, view scale, its frame's sample rate and colour space,
its tile cache), a Pattern, the paint's opacity and the shape's world transform. Output:
`pattern_paint(...)` -> a paint index of the builder: an IMAGE paint with IMAGE_REPEAT
(tilerast.commands; nearest where the tile lands 1:1 on the pixels, else bicubic, as
tiny-skia samples patterns), or a transparent colour when the tile rounds to no pixels.

As resvg does it (crates/resvg/src/path.rs, render_pattern_pixmap): the tile's size in
device pixels is its size in pattern space times tiny-skia's `get_scale` of the pattern's
device transform, rounded; its content is drawn into that many pixels (tile space
scaled, frontend.offscreen, the frame's sample rate and colour space) and the image is put
back over the tile rectangle, so the repeats cost one texture lookup a pixel whatever
their number. A tile of more than MAX_TILE_PIXELS is drawn smaller and magnified. One
flatten renders a tile once per pattern and device size, however many shapes use it.
"""
from __future__ import annotations

import math

import numpy as np

from tilerast.affine import Affine
from tilerast.commands import ImageFilter

from .offscreen import render_nodes_offscreen
from .scene import Pattern

# 4096 x 4096: 64 MB of RGBA8, the largest single image the frame's own size limit admits
# for a tile seen whole on a 4096^2 canvas.
MAX_TILE_PIXELS = 1 << 24


def tile_scale(paint: Pattern, device: Affine) -> tuple[int, int, float, float]:
    """(width, height) of the tile image in pixels (resvg's rounding; may be 0) and the
    (sx, sy) scale its content is drawn at: tiny-skia's Transform::get_scale of the
    pattern's device transform, (hypot(a, c), hypot(b, d)): the rows of its matrix, not the
    images of its axes, which differ under a skew (resvg2 structure2 text-child: a
    skewX(10) tile is 61 x 38 pixels there, 60 x 38 by the axes' lengths, and the glyphs
    drift by a pixel a row). As in resvg the image is not stretched to the rounded size: a repeat
    spans width / sx pattern units (37.5 px rounded to 38 makes a 25-unit tile 25.33)."""
    _, _, w, h = paint.rect
    sx, sy = math.hypot(device.a, device.c), math.hypot(device.b, device.d)
    tw, th = w * sx, h * sy
    if not (math.isfinite(tw) and math.isfinite(th)):
        return 0, 0, sx, sy
    tw, th = int(math.floor(tw + 0.5)), int(math.floor(th + 0.5))   # Rust's round: 4.5 -> 5
    if tw * th > MAX_TILE_PIXELS:
        k = math.sqrt(MAX_TILE_PIXELS / (tw * th))
        sx, sy = sx * k, sy * k
        tw, th = max(1, int(w * sx)), max(1, int(h * sy))
    return tw, th, sx, sy


def pattern_paint(fl, paint: Pattern, opacity: float, ctm: Affine) -> int:
    to_shape = ctm @ paint.transform
    tw, th, sx, sy = tile_scale(paint, Affine.scale(fl.view_scale) @ to_shape)
    if tw < 1 or th < 1 or not to_shape.is_invertible():
        return fl.b.solid_paint((0.0, 0.0, 0.0, 0.0))
    x, y, _, _ = paint.rect
    key = (id(paint.root), tw, th, sx, sy)
    pixels = fl.pattern_tiles.get(key)
    if pixels is None:
        pixels = render_nodes_offscreen([paint.root], Affine.scale(sx, sy), (0, 0, tw, th),
                                        sample_rate=fl.frame.sample_rate,
                                        color_space=fl.frame.color_space,
                                        warnings=fl.warnings, flatten=fl.flatten)
        fl.pattern_tiles[key] = pixels
        fl.pattern_roots.append(paint.root)   # keeps id(paint.root) unique meanwhile
    if not np.any(pixels[..., 3]):
        return fl.b.solid_paint((0.0, 0.0, 0.0, 0.0))
    # a texel is 1 / sx by 1 / sy pattern units (sx, sy: device pixels per unit)
    to_world = to_shape @ Affine.translate(x, y) @ Affine.scale(1.0 / sx, 1.0 / sy)
    aligned = ctm.b == ctm.c == paint.transform.b == paint.transform.c == 0.0
    filt = _filter(to_world, fl.view_scale) if aligned else ImageFilter.TRILINEAR
    return fl.b.image_paint(pixels, to_world, opacity, filt, repeat=True)


def _filter(to_world: Affine, view_scale: float) -> ImageFilter:
    """tiny-skia's choice: texels mapped 1:1 onto pixels by a translation are taken as they
    are (NEAREST); anything else is filtered bicubic (TRILINEAR with IMAGE_REPEAT).
    tiny-skia tests its f32 matrix exactly: a scale and its inverse round to 1 there, a
    rotation and its inverse leave a skew of float noise; so the skew terms here must be
    exactly zero and the scales 1 to within rounding, and (the caller's test) no transform
    on the way may rotate, even where two rotations cancel in float64."""
    if (to_world.b == 0.0 and to_world.c == 0.0 and abs(to_world.a * view_scale - 1.0) < 1e-9
            and abs(to_world.d * view_scale - 1.0) < 1e-9):
        return ImageFilter.NEAREST
    return ImageFilter.TRILINEAR
