"""feDiffuseLighting and feSpecularLighting with distant, point and spot lights (numba).

Input: the alpha plane (h, w) of the input in 0..1, the light in buffer pixels (see
`light_in_buffer`), the lighting colour as 0..255 integers and the primitive's constants.
Output: `lighting(...)` -> (4, h, w) float32 premultiplied planes. The kernel has a naive
twin in tests/test_filters_kernels.py.

As resvg (crates/resvg/src/filter/lighting.rs): the surface normal is the spec's Sobel
kernels on alpha · 255, with its own kernels and factors on the edges and corners; a
point or spot light's vector is taken to the surface point (x, y, surfaceScale · alpha);
a spot light scales the colour by (-L·S)^specularExponent, black outside the limiting
cone; colours are 8-bit steps (rounded) as in resvg. Diffuse writes alpha 1, specular
alpha = max(r, g, b). Buffers under 3 x 3 stay transparent.
"""
from __future__ import annotations

import math

import numpy as np

from tilerast.jit import njit, njit_inline

_DISTANT, _POINT, _SPOT = 0, 1, 2


@njit_inline
def _normal(al, x, y):
    """(factor_x, factor_y, nx, ny) of the surface at (x, y): the spec's edge-aware Sobel."""
    h, w = al.shape
    left, right = x == 0, x == w - 1
    top, bottom = y == 0, y == h - 1
    x0 = x - 1 if not left else x
    x1 = x + 1 if not right else x
    y0 = y - 1 if not top else y
    y1 = y + 1 if not bottom else y
    # the rows (for nx) and columns (for ny) present, weighted 2 at the pixel's own, 1 beside
    nx = 0.0
    ny = 0.0
    for yy in range(y0, y1 + 1):
        nx += (2.0 if yy == y else 1.0) * (al[yy, x1] - al[yy, x0])
    for xx in range(x0, x1 + 1):
        ny += (2.0 if xx == x else 1.0) * (al[y1, xx] - al[y0, xx])
    edge_x, edge_y = left or right, top or bottom
    if edge_x and edge_y:     # a corner
        fx = fy = 2.0 / 3.0
    elif edge_y:              # top or bottom row
        fx, fy = 1.0 / 3.0, 1.0 / 2.0
    elif edge_x:              # left or right column
        fx, fy = 1.0 / 2.0, 1.0 / 3.0
    else:
        fx = fy = 1.0 / 4.0
    return fx, fy, -nx, -ny


@njit_inline
def _clamp_round(v):
    return math.floor(min(max(v, 0.0), 255.0) + 0.5)


@njit
def _lighting(al, out, kind, light, color, surface, constant, exponent, specular):
    h, w = al.shape
    lx, ly, lz = 1.0, 1.0, 1.0
    if kind == _DISTANT:
        az, el = math.radians(light[0]), math.radians(light[1])
        lx, ly, lz = math.cos(az) * math.cos(el), math.sin(az) * math.cos(el), math.sin(el)
    sdx = sdy = sdz = 0.0
    if kind == _SPOT:
        sdx, sdy, sdz = light[3] - light[0], light[4] - light[1], light[5] - light[2]
        n = math.sqrt(sdx * sdx + sdy * sdy + sdz * sdz)
        if n > 1e-12:
            sdx, sdy, sdz = sdx / n, sdy / n, sdz / n
    for y in range(h):
        for x in range(w):
            if kind != _DISTANT:
                vz = light[2] - al[y, x] / 255.0 * surface
                vx, vy = light[0] - x, light[1] - y
                n = math.sqrt(vx * vx + vy * vy + vz * vz)
                if n > 1e-12:
                    vx, vy, vz = vx / n, vy / n, vz / n
                lx, ly, lz = vx, vy, vz
            cr, cg, cb = color[0], color[1], color[2]
            if kind == _SPOT:
                m = -(lx * sdx + ly * sdy + lz * sdz)
                if m <= 0.0 or (light[7] == light[7] and m < math.cos(math.radians(light[7]))):
                    cr = cg = cb = 0.0
                else:
                    f = m ** light[6]
                    cr, cg, cb = _clamp_round(cr * f), _clamp_round(cg * f), _clamp_round(cb * f)
            fx, fy, nx, ny = _normal(al, x, y)
            flat = nx == 0.0 and ny == 0.0
            nx, ny = nx * surface / 255.0 * fx, ny * surface / 255.0 * fy
            nlen = math.sqrt(nx * nx + ny * ny + 1.0)
            if specular:
                hx, hy, hz = lx, ly, lz + 1.0
                hl = math.sqrt(hx * hx + hy * hy + hz * hz)
                if hl < 1e-12:
                    k = 0.0
                else:
                    ndh = hz / hl if flat else (nx * hx + ny * hy + hz) / nlen / hl
                    k = ndh if exponent == 1.0 else ndh ** exponent
            else:
                k = lz if flat else (nx * lx + ny * ly + lz) / nlen
            factor = constant * k
            r, g, b = _clamp_round(cr * factor), _clamp_round(cg * factor), \
                _clamp_round(cb * factor)
            a = max(r, max(g, b)) if specular else 255.0
            out[0, y, x], out[1, y, x], out[2, y, x], out[3, y, x] = r, g, b, a


def light_in_buffer(light: tuple, ts, origin: tuple[int, int]) -> tuple[int, np.ndarray]:
    """A light of the scene description in buffer pixels, as resvg's
    transform_light_source: positions through `ts` less the buffer origin, heights scaled by
    sqrt(a² + d²) / sqrt(2). Returns (kind, 8 floats)."""
    vals = np.full(8, np.nan)
    if light[0] == "distant":
        vals[:2] = light[1:3]
        return _DISTANT, vals
    sz = math.sqrt(ts.a * ts.a + ts.d * ts.d) / math.sqrt(2.0)
    x, y = ts.apply_point(light[1], light[2])
    vals[:3] = (x - origin[0], y - origin[1], light[3] * sz)
    if light[0] == "point":
        return _POINT, vals
    px, py = ts.apply_point(light[4], light[5])
    vals[3:7] = (px - origin[0], py - origin[1], light[6] * sz, light[7])
    vals[7] = np.nan if light[8] is None else light[8]
    return _SPOT, vals


def lighting(alpha: np.ndarray, light: tuple, ts, origin, color, surface: float,
             constant: float, exponent: float, specular: bool) -> np.ndarray:
    h, w = alpha.shape
    out = np.zeros((4, h, w), np.float64)
    if w < 3 or h < 3:
        return out.astype(np.float32)
    kind, vals = light_in_buffer(light, ts, origin)
    rgb = np.array([math.floor(c * 255.0 + 0.5) for c in color], np.float64)
    al = np.rint(np.clip(alpha, 0.0, 1.0) * 255.0).astype(np.float64)
    _lighting(al, out, kind, vals, rgb, float(surface), float(constant), float(exponent),
              bool(specular))
    return (out / 255.0).astype(np.float32)
