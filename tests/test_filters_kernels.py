"""The filter kernels (frontend/filters) against naive twins on small buffers.

Each numba kernel is checked against an obviously correct per-pixel loop or a direct
numpy formula; the blur against the direct Gaussian convolution, with the error of
resvg's approximations stated and bounded:
- five box passes (σ >= 2): at most 3.5 % of full scale on a unit step (measured 3.2 %
  at σ = 4, where the odd box widths overshoot the variance most; under 0.6 % from σ =
  10 up), and the impulse response keeps its sum;
- the recursive filter (σ < 2): at most 6 % of full scale on a unit step (measured
  5.3 % at σ = 1, beside the edge; 1/255 of it is resvg's truncation to 8 bits); its
  kernels give the bytes of resvg's loop, written out per pixel.
"""
from __future__ import annotations

import math

import numpy as np
import pytest

from frontend.filters import color, compose, pixels
from frontend.filters.blur import IIR_STEPS, _box_cols, box_sizes, gaussian_blur, plan
from frontend.filters.lighting import _lighting, light_in_buffer
from frontend.filters.morphology import _convolve, _window_rows, morphology
from frontend.filters.turbulence import _turbulence, lattice
from tilerast.affine import Affine

RNG = np.random.default_rng(23)


def direct_gaussian(row: np.ndarray, sigma: float) -> np.ndarray:
    r = int(math.ceil(6 * sigma))
    x = np.arange(-r, r + 1)
    k = np.exp(-x * x / (2 * sigma * sigma))
    return np.convolve(row, k / k.sum(), mode="same")


def naive_box(src: np.ndarray, r: int) -> np.ndarray:
    """A centred box of width 2r + 1 along the last axis, zero outside, by np.convolve."""
    k = np.ones(2 * r + 1) / (2 * r + 1)
    flat = src.reshape(-1, src.shape[-1]).astype(np.float64)
    return np.array([np.convolve(row, k, mode="full")[r:r + len(row)]
                     for row in flat]).reshape(src.shape)


def test_box_kernel_matches_a_direct_box_convolution():
    src = RNG.random((4, 9, 17)).astype(np.float32)
    for r in (0, 1, 2, 5, 16, 40):
        dst = np.empty_like(src)
        _box_cols(src, dst, r)
        np.testing.assert_allclose(dst, naive_box(src.transpose(0, 2, 1), r)
                                   .transpose(0, 2, 1), atol=1e-6)


def naive_iir(planes: np.ndarray, sx: float, sy: float) -> np.ndarray:
    """resvg's gaussianiir2d as written there: per plane, the causal and anti-causal
    passes along each row, then along each column, then the scale and the 8-bit cut."""
    p = plan(sx, sy)
    out = planes.astype(np.float64)
    for buf in out:
        h, w = buf.shape
        for nu, lines in ((p.nu_x if sx > 0 else 0.0, buf), (p.nu_y if sy > 0 else 0.0, buf.T)):
            if nu == 0.0:
                continue
            for line in lines:
                for _ in range(IIR_STEPS):
                    for x in range(1, len(line)):
                        line[x] += nu * line[x - 1]
                    for x in range(len(line) - 1, 0, -1):
                        line[x - 1] += nu * line[x]
        buf[...] = np.clip(np.floor(buf * p.post * 255.0), 0.0, 255.0) / 255.0
    return out.astype(np.float32)


@pytest.mark.parametrize("sx,sy", [(1.0, 1.0), (0.3, 1.9), (1.5, 0.0), (0.0, 0.7)])
def test_recursive_blur_matches_resvgs_loop(sx, sy):
    src = RNG.random((4, 7, 12)).astype(np.float32)
    assert not plan(sx, sy).box
    np.testing.assert_array_equal(gaussian_blur(src, sx, sy), naive_iir(src, sx, sy))


def test_box_sizes_sum_to_the_variance():
    for sigma in (2.0, 3.3, 10.0, 24.0, 100.0):
        sizes = box_sizes(sigma)
        assert len(sizes) == 5 and all(s % 2 == 1 for s in sizes)
        var = sum((s * s - 1) / 12 for s in sizes)
        assert abs(var - sigma * sigma) / (sigma * sigma) < 0.26   # σ = 4: 20 for 16


@pytest.mark.parametrize("sigma,bound", [(2.0, 0.035), (3.0, 0.035), (4.0, 0.035),
                                         (6.0, 0.035), (10.0, 0.006), (24.0, 0.006),
                                         (0.3, 0.06), (1.0, 0.06), (1.9, 0.06)])
def test_blur_against_the_direct_gaussian(sigma, bound):
    n = int(20 * sigma) + 40
    step = np.zeros((4, 1, n), np.float32)
    step[:, :, n // 2:] = 1.0
    before = step.copy()
    got = gaussian_blur(step, sigma, 0.0)
    np.testing.assert_array_equal(step, before)    # the input is not written
    want = direct_gaussian(before[0, 0].astype(np.float64), sigma)
    near = slice(n // 2 - int(4 * sigma) - 2, n // 2 + int(4 * sigma) + 2)
    assert np.abs(got[0, 0] - want)[near].max() < bound
    if sigma >= 2:
        impulse = np.zeros((4, 1, n), np.float32)
        impulse[:, :, n // 2] = 1.0
        assert abs(gaussian_blur(impulse, sigma, 0.0)[0, 0].sum() - 1.0) < 1e-4


def test_blur_is_separable_and_zero_sigma_is_identity():
    data = RNG.random((4, 9, 11)).astype(np.float32)
    np.testing.assert_array_equal(gaussian_blur(data, 0.0, 0.0), data)
    both = gaussian_blur(data, 3.0, 2.5)
    rows = gaussian_blur(gaussian_blur(data, 3.0, 0.0), 0.0, 2.5)
    np.testing.assert_allclose(both, rows, atol=1e-6)


def test_huge_sigma_spreads_to_nearly_nothing():
    data = np.zeros((4, 20, 20), np.float32)
    data[:, 8:12, 8:12] = 1.0
    out = gaussian_blur(data, 1e6, 1e6)
    assert np.isfinite(out).all() and out.max() < 1e-3


def naive_window(src, before, size, take_max):
    out = np.empty_like(src)
    n = src.shape[1]
    for i in range(src.shape[0]):
        for j in range(n):
            vals = [src[i, k] for k in range(j - before, j - before + size) if 0 <= k < n]
            out[i, j] = (max(vals) if take_max else min(vals)) if vals else \
                (0.0 if take_max else 1.0)
    return out


def test_morphology_window_matches_naive():
    src = RNG.random((4, 13)).astype(np.float32)
    for size in (1, 2, 4, 6, 13):
        for take_max in (False, True):
            dst = np.empty_like(src)
            _window_rows(src, dst, size // 2, size, take_max)
            np.testing.assert_array_equal(dst, naive_window(src, size // 2, size, take_max))


def test_morphology_is_a_rectangle_min_and_caps_its_radius():
    data = RNG.random((4, 7, 8)).astype(np.float32)
    out = morphology(data, "erode", 1.0, 1.0)   # window 2 x 2: offsets -1 .. 0
    want = np.empty_like(data)
    for y in range(7):
        for x in range(8):
            want[:, y, x] = data[:, max(y - 1, 0):y + 1, max(x - 1, 0):x + 1].min(axis=(1, 2))
    np.testing.assert_array_equal(out, want)
    # the radius is capped at the buffer: 1e9 is the same window as the buffer's size
    np.testing.assert_array_equal(morphology(data, "dilate", 1e9, 1e9),
                                  morphology(data, "dilate", 4.0, 3.5))


def naive_convolve(src, kernel, tx, ty, divisor, bias, edge, preserve):
    _, h, w = src.shape
    rows, cols = kernel.shape
    out = np.zeros_like(src)
    for y in range(h):
        for x in range(w):
            acc = np.zeros(4)
            for oy in range(rows):
                for ox in range(cols):
                    sx, sy = x - tx + ox, y - ty + oy
                    if edge == 2 and not (0 <= sx < w and 0 <= sy < h):
                        continue
                    if edge == 0:
                        sx, sy = min(max(sx, 0), w - 1), min(max(sy, 0), h - 1)
                    if edge == 1:
                        sx, sy = sx % w, sy % h
                    acc += src[:, sy, sx] * kernel[rows - 1 - oy, cols - 1 - ox]
            a = src[3, y, x] if preserve else acc[3] / divisor + bias
            ab = min(max(a, 0.0), 1.0)
            for ch in range(3):
                v = acc[ch] / divisor + bias * a
                out[ch, y, x] = min(max(v, 0.0), 1.0) * ab if preserve else min(max(v, 0.0), ab)
            out[3, y, x] = ab
    return out


@pytest.mark.parametrize("edge", [0, 1, 2])
@pytest.mark.parametrize("preserve", [False, True])
def test_convolve_matches_naive(edge, preserve):
    src = RNG.random((4, 5, 6))
    src[:3] *= src[3]
    kernel = RNG.normal(size=(3, 4))
    out = np.empty_like(src)
    _convolve(src, out, kernel, 1, 2, 1.7, 0.1, edge, preserve)
    np.testing.assert_allclose(out, naive_convolve(src, kernel, 1, 2, 1.7, 0.1, edge,
                                                   preserve), atol=1e-12)


def naive_normal(al, x, y):
    """The spec's table of edge kernels, written out case by case."""
    h, w = al.shape
    a = lambda dx, dy: al[y + dy, x + dx]   # noqa: E731
    if 0 < x < w - 1 and 0 < y < h - 1:
        return (1 / 4, 1 / 4, -(-a(-1, -1) + a(1, -1) - 2 * a(-1, 0) + 2 * a(1, 0) - a(-1, 1)
                                + a(1, 1)),
                -(-a(-1, -1) - 2 * a(0, -1) - a(1, -1) + a(-1, 1) + 2 * a(0, 1) + a(1, 1)))
    if y == 0 and 0 < x < w - 1:
        return (1 / 3, 1 / 2, -(-2 * a(-1, 0) + 2 * a(1, 0) - a(-1, 1) + a(1, 1)),
                -(-a(-1, 0) - 2 * a(0, 0) - a(1, 0) + a(-1, 1) + 2 * a(0, 1) + a(1, 1)))
    if x == 0 and y == 0:
        return (2 / 3, 2 / 3, -(-2 * a(0, 0) + 2 * a(1, 0) - a(0, 1) + a(1, 1)),
                -(-2 * a(0, 0) - a(1, 0) + 2 * a(0, 1) + a(1, 1)))
    if x == 0 and 0 < y < h - 1:
        return (1 / 2, 1 / 3, -(-a(0, -1) + a(1, -1) - 2 * a(0, 0) + 2 * a(1, 0) - a(0, 1)
                                + a(1, 1)),
                -(-2 * a(0, -1) - a(1, -1) + 2 * a(0, 1) + a(1, 1)))
    return None


def naive_diffuse_distant(al, azimuth, elevation, color, surface, constant):
    az, el = math.radians(azimuth), math.radians(elevation)
    light = np.array([math.cos(az) * math.cos(el), math.sin(az) * math.cos(el), math.sin(el)])
    h, w = al.shape
    out = {}
    for y in range(h):
        for x in range(w):
            got = naive_normal(al, x, y)
            if got is None:
                continue
            fx, fy, nx, ny = got
            if nx == 0 and ny == 0:
                k = light[2]
            else:
                n = np.array([nx * surface / 255 * fx, ny * surface / 255 * fy, 1.0])
                k = n @ light / np.linalg.norm(n)
            out[y, x] = [math.floor(min(max(c * constant * k, 0), 255) + 0.5) for c in color]
    return out


def test_diffuse_lighting_matches_the_spec_kernels():
    al = np.rint(RNG.random((5, 6)) * 255.0)
    out = np.zeros((4, 5, 6))
    kind, vals = light_in_buffer(("distant", 30.0, 40.0), Affine(), (0, 0))
    color = np.array([200.0, 100.0, 50.0])
    _lighting(al, out, kind, vals, color, 3.0, 1.5, 1.0, False)
    want = naive_diffuse_distant(al, 30.0, 40.0, color, 3.0, 1.5)
    assert len(want) > 10   # interior, top row, left column and the top-left corner
    for (y, x), rgb in want.items():
        np.testing.assert_array_equal(out[:3, y, x], rgb)
        assert out[3, y, x] == 255.0


def test_specular_alpha_is_the_largest_channel_and_spot_cone_cuts():
    al = np.rint(RNG.random((6, 6)) * 255.0)
    out = np.zeros((4, 6, 6))
    light = ("spot", 3.0, 3.0, 20.0, 3.0, 3.0, 0.0, 1.0, 5.0)
    kind, vals = light_in_buffer(light, Affine(), (0, 0))
    _lighting(al, out, kind, vals, np.array([255.0, 255.0, 255.0]), 1.0, 1.0, 2.0, True)
    np.testing.assert_array_equal(out[3], out[:3].max(axis=0))
    # 5 degrees around the axis at height 20: only pixels within ~1.75 px stay lit
    assert out[:3, 0, 0].max() == 0.0 and out[:3, 3, 3].max() > 0.0


def naive_turbulence_pixel(x, y, ch, sel, grad, fx, fy, octaves, fractal):
    def noise(px, py):
        t = px + 4096
        bx0, rx0 = int(t) & 255, t - int(t)
        bx1 = (int(t) + 1) & 255
        t = py + 4096
        by0, ry0 = int(t) & 255, t - int(t)
        by1 = (int(t) + 1) & 255
        i, j = sel[bx0], sel[bx1]
        g = lambda b, rx, ry: rx * grad[ch, b, 0] + ry * grad[ch, b, 1]   # noqa: E731
        s_x, s_y = rx0 * rx0 * (3 - 2 * rx0), ry0 * ry0 * (3 - 2 * ry0)
        a = g(sel[i + by0], rx0, ry0) + s_x * (g(sel[j + by0], rx0 - 1, ry0)
                                               - g(sel[i + by0], rx0, ry0))
        b = g(sel[i + by1], rx0, ry0 - 1) + s_x * (g(sel[j + by1], rx0 - 1, ry0 - 1)
                                                   - g(sel[i + by1], rx0, ry0 - 1))
        return a + s_y * (b - a)
    total, ratio, px, py = 0.0, 1.0, x * fx, y * fy
    for _ in range(octaves):
        n = noise(px, py)
        total += (n if fractal else abs(n)) / ratio
        px, py, ratio = px * 2, py * 2, ratio * 2
    v = (total * 255 + 255) / 2 if fractal else total * 255
    return math.floor(min(max(v, 0), 255) + 0.5) / 255


@pytest.mark.parametrize("fractal", [False, True])
def test_turbulence_matches_the_reference_noise(fractal):
    sel, grad = lattice(7)
    out = np.zeros((4, 3, 4))
    _turbulence(out, sel, grad, 0.0, 0.0, 1.0, 1.0, 0.07, 0.11, 3, fractal, False)
    for y in range(3):
        for x in range(4):
            for ch in range(4):
                assert out[ch, y, x] == pytest.approx(
                    naive_turbulence_pixel(x, y, ch, sel, grad, 0.07, 0.11, 3, fractal),
                    abs=1e-12)


def test_porter_duff_on_literal_pixels():
    src = np.array([0.4, 0.2, 0.0, 0.5], np.float32).reshape(4, 1, 1)   # premultiplied
    dst = np.array([0.0, 0.3, 0.6, 0.6], np.float32).reshape(4, 1, 1)
    got = {op: compose.composite(op, (0, 0, 0, 0), src, dst)[:, 0, 0]
           for op in ("over", "in", "out", "atop", "xor")}
    np.testing.assert_allclose(got["over"], src[:, 0, 0] + dst[:, 0, 0] * 0.5)
    np.testing.assert_allclose(got["in"], src[:, 0, 0] * 0.6)
    np.testing.assert_allclose(got["out"], src[:, 0, 0] * 0.4)
    np.testing.assert_allclose(got["atop"], src[:, 0, 0] * 0.6 + dst[:, 0, 0] * 0.5)
    np.testing.assert_allclose(got["xor"], src[:, 0, 0] * 0.4 + dst[:, 0, 0] * 0.5)
    arith = compose.composite("arithmetic", (0.5, 1.0, 1.0, 0.0), src, dst)[:, 0, 0]
    assert arith[3] == pytest.approx(1.0) and (arith[:3] <= arith[3] + 1e-7).all()


def test_over_matches_the_formula():
    src, dst = random_premultiplied(), random_premultiplied()
    np.testing.assert_allclose(compose.over(src, dst), src + dst * (1.0 - src[3]), atol=1e-7)


def test_blend_normal_is_over_and_multiply_of_opaque_is_the_product():
    a = RNG.random((4, 3, 3)).astype(np.float32)
    a[3] = 1.0
    b = RNG.random((4, 3, 3)).astype(np.float32)
    b[3] = 1.0
    np.testing.assert_allclose(compose.blend("normal", a, b), a)
    np.testing.assert_allclose(compose.blend("multiply", a, b)[:3], a[:3] * b[:3], atol=1e-6)
    np.testing.assert_allclose(compose.blend("screen", a, b)[:3],
                               a[:3] + b[:3] - a[:3] * b[:3], atol=1e-6)


def random_premultiplied(h=5, w=7) -> np.ndarray:
    data = RNG.random((4, h, w)).astype(np.float32)
    data[3, 0, :3] = 0.0
    data[:3] *= data[3]
    return data


def naive_straight(data):
    a = data[3].astype(np.float64)
    return np.clip(np.where(a > 0, data[:3] / np.where(a > 0, a, 1), 0.0), 0, 1), a


@pytest.mark.parametrize("params", [
    {"type": "matrix", "values": tuple(RNG.normal(size=20))},
    {"type": "saturate", "value": 0.3}, {"type": "hueRotate", "value": 75.0},
    {"type": "luminanceToAlpha"}])
def test_color_matrix_matches_numpy(params):
    data = random_premultiplied()
    rgb, a = naive_straight(data)
    m = color.matrix_of(params)
    res = np.tensordot(m[:, :4], np.concatenate([rgb, a[None]]), axes=1) + m[:, 4, None, None]
    na = np.clip(res[3], 0, 1)
    want = np.concatenate([np.clip(res[:3], 0, 1) * na, na[None]])
    np.testing.assert_allclose(color.color_matrix(data, params), want, atol=1e-6)


def test_plane_conversions_match_numpy():
    rgba = RNG.integers(0, 256, size=(4, 6, 4), dtype=np.uint8)
    planes = pixels.planes_from_rgba8(rgba)
    a = rgba[..., 3:4] / 255.0
    np.testing.assert_allclose(np.moveaxis(planes, 0, 2),
                               np.concatenate([rgba[..., :3] / 255.0 * a, a], axis=2), atol=1e-6)
    back = pixels.to_rgba8(pixels.Img(planes, False, (0, 0, 4, 6)))
    keep = rgba[..., 3] > 0
    np.testing.assert_array_equal(back[keep, 3], rgba[keep, 3])
    assert np.abs(back[keep, :3].astype(int) - rgba[keep, :3]).max() <= 1
    assert (back[~keep] == 0).all()
    data = random_premultiplied()
    lin = pixels.to_space(pixels.Img(data, False, (0, 0, 7, 5)), True).data
    rgb, al = naive_straight(data)
    want = np.where(rgb <= 0.04045, rgb / 12.92, ((rgb + 0.055) / 1.055) ** 2.4) * al
    np.testing.assert_allclose(lin[:3], want, atol=1e-6)
    again = pixels.to_space(pixels.Img(lin, True, (0, 0, 7, 5)), False).data
    np.testing.assert_allclose(again, data, atol=1e-5)
