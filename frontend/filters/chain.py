"""One filter over one buffer: a table of primitives over named results, as resvg runs it.

Input: a `Filter` (frontend.filters.model), the user -> device affine `ts` of the filtered
group, the device rectangle `layer` (x0, y0, w, h) the source covers and the source
planes (4, h, w) float32 premultiplied sRGB over it. Output: `run_filter(...)` -> the
filtered planes over `layer` (sRGB), or None when the filter draws nothing (an invalid
region: resvg then clears the element).

The steps are resvg's (crates/resvg/src/filter/mod.rs, apply_inner):
- the filter region is the device bounding box of `Filter.rect`, rounded as tiny-skia's
  Rect::to_int_rect (x, y floored, width and height ceiled) and cut to the layer; every
  intermediate result covers exactly that region;
- each primitive's subregion is rounded the same way; its result is cleared outside it
  (feOffset's is not, and takes its input's subregion);
- inputs change colour space on the way in, to the primitive's color-interpolation-filters
  (feFlood, feImage and feTile results are labelled sRGB, feOffset keeps its input's);
- the last result, in sRGB, replaces the layer.
`PRIMITIVES` maps each kind to the function that makes its result; params are listed there.
"""
from __future__ import annotations

import math

import numpy as np

from tilerast.affine import Affine

from . import color, compose
from .bands import blur
from .blur import device_sigmas
from .lighting import lighting
from .morphology import convolve, morphology
from .turbulence import displacement, turbulence
from .model import SOURCE_ALPHA, SOURCE_GRAPHIC, Filter, Primitive
from .pixels import Img, to_space


def device_rect(rect, ts) -> tuple[float, float, float, float]:
    """The device bounding box (x, y, w, h) of a user-space rect under the affine `ts`."""
    x, y, w, h = rect
    pts = [ts.apply_point(px, py) for px, py in ((x, y), (x + w, y), (x, y + h),
                                                 (x + w, y + h))]
    xs, ys = [p[0] for p in pts], [p[1] for p in pts]
    return min(xs), min(ys), max(xs) - min(xs), max(ys) - min(ys)


def int_rect(r) -> tuple[int, int, int, int] | None:
    """tiny-skia's Rect::to_int_rect as (x0, y0, x1, y1); None for a non-finite rect."""
    x, y, w, h = r
    if not all(math.isfinite(v) for v in r):
        return None
    x0, y0 = math.floor(x), math.floor(y)
    return x0, y0, x0 + max(1, math.ceil(w)), y0 + max(1, math.ceil(h))


def intersect(a, b):
    r = (max(a[0], b[0]), max(a[1], b[1]), min(a[2], b[2]), min(a[3], b[3]))
    return r if r[0] < r[2] and r[1] < r[3] else None


class Context:
    """The state of one filter run: the region, the source and the named results."""

    def __init__(self, ts, region, source: np.ndarray, render=None, pool=None):
        self.ts, self.region = ts, region   # region: absolute (x0, y0, x1, y1)
        self.pool = pool   # the render's TilePool, for blurs large enough (filters.bands)
        self.render = render   # (nodes, user -> device, device rect) -> planes, for feImage
        self.h, self.w = region[3] - region[1], region[2] - region[0]
        self.source = source
        self.results: list[tuple[str, Img]] = []

    def input(self, name: str) -> Img:
        full = (0, 0, self.w, self.h)
        if name == SOURCE_ALPHA:
            data = np.zeros(self.source.shape, np.float32)
            data[3] = self.source[3]
            return Img(data, False, full)
        if name != SOURCE_GRAPHIC:
            for rname, img in reversed(self.results):
                if rname == name:
                    return img
        return Img(self.source, False, full)

    def inputs(self, prim: Primitive, linear: bool | None = None) -> list[Img]:
        imgs = [self.input(n) for n in prim.inputs]
        return imgs if linear is None else [to_space(i, linear) for i in imgs]

    def scale(self) -> tuple[float, float]:
        return math.hypot(self.ts.a, self.ts.c), math.hypot(self.ts.b, self.ts.d)


def _full(ctx, data, linear) -> Img:
    return Img(np.ascontiguousarray(data, np.float32), linear, (0, 0, ctx.w, ctx.h))


def _blur(ctx, p):
    (src,) = ctx.inputs(p)
    sig = device_sigmas(p.params["sx"], p.params["sy"], ctx.ts)
    if sig is None:
        return src
    src = to_space(src, p.linear)
    return _full(ctx, blur(src.data, *sig, ctx.pool), p.linear)


def _offset(ctx, p):
    (src,) = ctx.inputs(p)
    sx, sy = ctx.scale()
    dx, dy = p.params["dx"] * sx, p.params["dy"] * sy
    if abs(dx) < 1e-6 and abs(dy) < 1e-6:
        return src
    return Img(compose.offset(src.data, dx, dy), src.linear, (0, 0, ctx.w, ctx.h))


def _flood(ctx, p):
    return _full(ctx, compose.flood(ctx.h, ctx.w, p.params["color"]), False)


def _drop_shadow(ctx, p):
    (src,) = ctx.inputs(p, p.linear)
    sx, sy = ctx.scale()
    shadow = src.data
    sig = device_sigmas(p.params["sx"], p.params["sy"], ctx.ts)
    if sig is not None:
        shadow = blur(shadow, *sig, ctx.pool)
    r, g, b, a = p.params["color"]
    flood = np.empty_like(shadow)
    alpha = np.clip(shadow[3], 0.0, 1.0) * np.float32(round(a * 255.0) / 255.0)
    for i, v in enumerate((r, g, b)):
        flood[i] = v * alpha
    flood[3] = alpha
    # resvg converts the sRGB-valued flood as if it were in the other space (into_srgb /
    # into_linear_rgb on the shadow pixmap); the references show it, so it is kept
    flood = to_space(Img(flood, not p.linear, (0, 0, ctx.w, ctx.h)), p.linear).data
    moved = compose.offset(flood, p.params["dx"] * sx, p.params["dy"] * sy)
    return _full(ctx, compose.over(src.data, moved), p.linear)


def _blend(ctx, p):
    a, b = ctx.inputs(p, p.linear)
    return _full(ctx, compose.blend(p.params["mode"], a.data, b.data), p.linear)


def _composite(ctx, p):
    a, b = ctx.inputs(p, p.linear)
    return _full(ctx, compose.composite(p.params["op"], p.params["k"], a.data, b.data),
                 p.linear)


def _merge(ctx, p):
    layers = [img.data for img in ctx.inputs(p, p.linear)]
    return _full(ctx, compose.merge(layers, ctx.h, ctx.w), p.linear)


def _tile(ctx, p):
    (src,) = ctx.inputs(p)
    return _full(ctx, compose.tile(src.data, src.sub), False)


def _color_matrix(ctx, p):
    (src,) = ctx.inputs(p, p.linear)
    return _full(ctx, color.color_matrix(src.data, p.params), p.linear)


def _component_transfer(ctx, p):
    (src,) = ctx.inputs(p, p.linear)
    return _full(ctx, color.component_transfer(src.data, p.params["funcs"]), p.linear)


def _morphology(ctx, p):
    (src,) = ctx.inputs(p, p.linear)
    sx, sy = ctx.scale()
    rx, ry = p.params["rx"] * sx, p.params["ry"] * sy
    if not (rx > 0 and ry > 0):
        return _full(ctx, np.zeros(src.data.shape, np.float32), p.linear)
    return _full(ctx, morphology(src.data, p.params["op"], rx, ry), p.linear)


def _convolve(ctx, p):
    (src,) = ctx.inputs(p, p.linear)
    return _full(ctx, convolve(src.data, p.params), p.linear)


def _displacement(ctx, p):
    src, dmap = ctx.inputs(p, p.linear)
    sx, sy = ctx.scale()
    s = p.params["scale"]
    return _full(ctx, displacement(src.data, dmap.data, s * sx, s * sy, p.params), p.linear)


def _turbulence(ctx, p):
    offset = (ctx.region[0] - ctx.ts.e, ctx.region[1] - ctx.ts.f)
    return _full(ctx, turbulence(ctx.h, ctx.w, offset, ctx.scale(), p.params), p.linear)


def _image(ctx, p):
    """feImage: the nodes drawn from the subregion's device corner at the transform's
    scale (resvg's apply_image: no rotation or skew), as sRGB."""
    sub = int_rect(device_rect(p.rect, ctx.ts))
    sx, sy = ctx.scale()
    to_device = Affine(sx, 0.0, 0.0, sy, float(sub[0]), float(sub[1]))
    rect = (ctx.region[0], ctx.region[1], ctx.w, ctx.h)
    return _full(ctx, ctx.render([p.params["nodes"]], to_device, rect), False)


def _lighting(ctx, p):
    (src,) = ctx.inputs(p)
    spec = p.kind == "specular"
    return _full(ctx, lighting(src.data[3], p.params["light"], ctx.ts, ctx.region[:2],
                               p.params["color"], p.params["surface"], p.params["constant"],
                               p.params.get("exponent", 1.0), spec), p.linear)


# kind -> the function making its result. Params: blur {sx, sy}; offset {dx, dy}; flood
# {color}; drop_shadow {dx, dy, sx, sy, color}; blend {mode}; composite {op, k: (k1..k4)};
# merge {}; tile {}; color_matrix {type, values | value}; component_transfer {funcs: 4 x
# (kind, args)}; morphology {op, rx, ry}; convolve {order_x, order_y, matrix, divisor,
# bias, target_x, target_y, edge_mode, preserve_alpha}; displacement {scale, x, y: channel
# indices}; turbulence {fx, fy, octaves, seed, stitch, fractal}; diffuse / specular
# {surface, constant, [exponent], color: (r, g, b), light: ("distant", azimuth,
# elevation) | ("point", x, y, z) | ("spot", x, y, z, px, py, pz, exponent, cone | None)};
# image {nodes: a scene Group in user units from the subregion's corner}.
PRIMITIVES = {
    "blur": _blur, "offset": _offset, "flood": _flood, "drop_shadow": _drop_shadow,
    "blend": _blend, "composite": _composite, "merge": _merge, "tile": _tile,
    "color_matrix": _color_matrix, "component_transfer": _component_transfer,
    "morphology": _morphology, "convolve": _convolve, "displacement": _displacement,
    "turbulence": _turbulence, "diffuse": _lighting, "specular": _lighting,
    "image": _image,
}


def run_filter(flt: Filter, ts, layer, source: np.ndarray, warn,
               render=None, pool=None) -> np.ndarray | None:
    lx, ly, lw, lh = layer
    bounds = (lx, ly, lx + lw, ly + lh)
    region = int_rect(device_rect(flt.rect, ts))
    region = intersect(region, bounds) if region is not None else None
    if region is None:
        return None
    ox, oy = region[0] - lx, region[1] - ly
    ctx = Context(ts, region, source[:, oy:oy + region[3] - region[1],
                                     ox:ox + region[2] - region[0]], render, pool)
    for prim in flt.primitives:
        fn = PRIMITIVES.get(prim.kind)
        if fn is None:
            warn("filter primitive %s is not supported; it passes its input on" % prim.kind)
            img = ctx.input(prim.inputs[0]) if prim.inputs else ctx.input(SOURCE_GRAPHIC)
        else:
            img = fn(ctx, prim)
        sub = int_rect(device_rect(prim.rect, ts))
        if prim.kind == "offset" and prim.inputs and prim.inputs[0] not in \
                (SOURCE_GRAPHIC, SOURCE_ALPHA):
            named = [i for n, i in ctx.results if n == prim.inputs[0]]
            if named:
                sub = None
                img = Img(img.data, img.linear, named[-1].sub)
        if sub is not None:
            rel = (sub[0] - region[0], sub[1] - region[1], sub[2] - region[0],
                   sub[3] - region[1])
            if rel != (0, 0, ctx.w, ctx.h):
                img = _clear_outside(img, rel, prim.kind != "offset")
        ctx.results.append((prim.result, img))
    final = to_space(ctx.results[-1][1], False).data
    if final.shape == source.shape:   # the region is the whole layer (the usual case)
        return final
    out = np.zeros(source.shape, np.float32)
    out[:, oy:oy + ctx.h, ox:ox + ctx.w] = final
    return out


def _clear_outside(img: Img, rel, clear: bool) -> Img:
    _, h, w = img.data.shape
    x0, y0 = min(max(rel[0], 0), w), min(max(rel[1], 0), h)
    x1, y1 = min(max(rel[2], 0), w), min(max(rel[3], 0), h)
    if not clear:
        return Img(img.data, img.linear, rel)
    data = np.zeros(img.data.shape, np.float32)
    data[:, y0:y1, x0:x1] = img.data[:, y0:y1, x0:x1]
    return Img(data, img.linear, (x0, y0, x1, y1))
