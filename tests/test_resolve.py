"""resolve_tile against its naive twin (tests/naive.resolve), exactly.

A tile state is built by hand: uniform pixels (one colour in `col`), split pixels (N*N
samples in a block of `samp`), pixels with no alpha, colours beyond the encodable range,
runs of one colour; the tile sits at an offset in a larger frame and is cut short, as the
frame's last tiles are. Its N*N samples per pixel, laid out on the sample lattice, go
through the naive box filter and encoder; the kernel must write the same bytes, and only
into the tile's rectangle.
"""
from __future__ import annotations

import numpy as np
import pytest

from tilerast.blend import new_tile_state
from tilerast.color import encode_lut
from tilerast.resolve import frame_words, resolve_tile

from .naive import resolve

T = 16   # tile size (the scratch pitch)


def _tile_state(rng, n, tw, th):
    """A planar layer 0 with random colours, split pixels, and its samples on the lattice."""
    nn = n * n
    ts = new_tile_state(1, T, n)
    ts.mode[0] = 1
    samples = np.zeros((th * n, tw * n, 4), np.float32)
    nblk = 0
    for y in range(th):
        for x in range(tw):
            p = y * T + x
            kind = rng.integers(0, 5)
            a = np.float32(rng.choice([0.0, 1.0, rng.random(), 1.3]))
            rgb = (rng.random(3) * (1.2 if kind == 4 else 1.0) * a).astype(np.float32)
            value = np.array([*rgb, a], np.float32)
            if kind == 0 and x > 0 and ts.split[0, p - 1] < 0:   # a run of one colour
                value = ts.col[0, :, p - 1].copy()
            if kind == 1:   # split: samples of their own, in sample order sy * n + sx
                block = rng.random((4, nn)).astype(np.float32)
                block[:3] *= block[3]
                ts.split[0, p] = nblk
                ts.samp[0, :, nblk * nn:(nblk + 1) * nn] = block
                nblk += 1
                ts.col[0, :, p] = np.nan   # never read for a split pixel
                samples[y * n:(y + 1) * n, x * n:(x + 1) * n] = block.T.reshape(n, n, 4)
                continue
            ts.col[0, :, p] = value
            samples[y * n:(y + 1) * n, x * n:(x + 1) * n] = value
    ts.nblk[0] = nblk
    return ts, samples


@pytest.mark.parametrize("n", [1, 2, 4, 8])
@pytest.mark.parametrize("space", ["linear", "srgb"])
@pytest.mark.parametrize("tw, th", [(T, T), (11, 5)])
def test_resolve_tile_matches_the_naive_box_filter(n, space, tw, th):
    rng = np.random.default_rng(n * 100 + tw)
    ts, samples = _tile_state(rng, n, tw, th)
    lut = encode_lut(space)
    ox, oy = 2 * T, T
    frame = np.full((3 * T, 4 * T, 4), 77, np.uint8)
    rgba = np.empty((4, T), np.float64)
    codes = np.empty((4, T), np.int32)
    resolve_tile(ts, n * n, ox, oy, tw, th, T, lut, frame, frame_words(frame), rgba, codes)
    want = resolve(samples, tw, th, n, space)
    assert np.array_equal(frame[oy:oy + th, ox:ox + tw], want)
    outside = np.ones(frame.shape[:2], bool)
    outside[oy:oy + th, ox:ox + tw] = False
    assert (frame[outside] == 77).all()


def test_resolve_tile_of_one_colour_fills_the_rectangle():
    ts = new_tile_state(1, T, 4)
    ts.const[0] = (0.25, 0.5, 0.125, 0.5)
    lut = encode_lut("srgb")
    frame = np.zeros((2 * T, 2 * T, 4), np.uint8)
    resolve_tile(ts, 16, T, 0, 9, 7, T, lut, frame, frame_words(frame),
                 np.empty((4, T)), np.empty((4, T), np.int32))
    want = resolve(np.tile(ts.const[0], (7 * 4, 9 * 4, 1)), 9, 7, 4, "srgb")
    assert np.array_equal(frame[:7, T:T + 9], want)
    assert frame[7:].max() == 0 and frame[:, :T].max() == 0


def _samples(rng, kind, nn):
    """One split pixel's (4, nn) samples: in the range the integer sum takes (kind 0, with
    exact 0, 1 and 2), or each with values it must refuse (too small, too big, -0, NaN)."""
    v = rng.random((4, nn)).astype(np.float32)
    if kind == 0:
        v[rng.random((4, nn)) < 0.2] = rng.choice([0.0, 1.0, 2.0, 2.0 ** -23])
    elif kind == 1:   # below 2**-23: a sum in another order can round otherwise
        v[rng.random((4, nn)) < 0.3] = rng.choice([1e-30, 2.0 ** -24, 3e-9])
    elif kind == 2:
        v[rng.random((4, nn)) < 0.3] = rng.choice([2.5, 1e6, -0.0, -0.75])
    else:
        v[rng.integers(0, 4), rng.integers(0, nn)] = np.nan
    return v


@pytest.mark.parametrize("n", [2, 3, 4, 8])
def test_a_split_pixels_mean_is_the_in_order_float64_sum_bit_for_bit(n):
    """The bytes hide a last-bit difference of the mean; the row scratch `rgba` keeps the
    means of the tile's last row, which must be the sum in sample order, exactly, whichever
    way the kernel summed (tilerast.resolve's exact integer sum where it may)."""
    nn = n * n
    rng = np.random.default_rng(n)
    ts = new_tile_state(1, T, n)
    ts.mode[0] = 1
    want = np.empty((4, T))
    for x in range(T):
        v = _samples(rng, x % 4, nn)
        ts.split[0, x] = x
        ts.samp[0, :, x * nn:(x + 1) * nn] = v
        for c in range(4):
            acc = 0.0
            for k in range(nn):
                acc += float(v[c, k])
            want[c, x] = acc / nn
    ts.nblk[0] = T
    rgba = np.empty((4, T), np.float64)
    frame = np.zeros((1, T, 4), np.uint8)
    resolve_tile(ts, nn, 0, 0, T, 1, T, encode_lut("linear"), frame, frame_words(frame), rgba,
                 np.empty((4, T), np.int32))
    assert np.array_equal(rgba.view(np.int64), want.view(np.int64))   # NaN's bits too


def test_a_nan_colour_resolves_as_zero_not_outside_the_table():
    """A colour that is NaN (of a split pixel's mean, or of a whole tile) is encoded as 0:
    its table index would otherwise be int32(NaN), far outside the table."""
    lut = encode_lut("srgb")
    ts = new_tile_state(1, T, 2)
    ts.mode[0] = 1
    ts.col[0, :, :] = np.array([0.5, 0.25, 0.125, 0.5], np.float32)[:, None]
    ts.split[0, 3] = 0
    ts.samp[0, :, 0:4] = np.array([[np.nan] * 4, [0.25] * 4, [0.125] * 4, [0.5] * 4],
                                  np.float32)
    ts.nblk[0] = 1
    frame = np.zeros((T, T, 4), np.uint8)
    resolve_tile(ts, 4, 0, 0, T, T, T, lut, frame, frame_words(frame), np.empty((4, T)),
                 np.empty((4, T), np.int32))
    want = (lut[0], *frame[0, 2, 1:])   # pixel 2: the same G, B, A, red 0.5
    assert tuple(frame[0, 3]) == want
    ts.mode[0] = 0
    ts.const[0] = (np.nan, 0.25, 0.125, 0.5)
    frame[:] = 77
    resolve_tile(ts, 4, 0, 0, T, T, T, lut, frame, frame_words(frame), np.empty((4, T)),
                 np.empty((4, T), np.int32))
    assert (frame == np.array(want, np.uint8)).all()
