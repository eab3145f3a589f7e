"""tilerast.bin_path.copy_rows and grow against numpy's slice assignment (their naive twin):
the first rows copied exactly, nothing past them touched, for the ranks and dtypes the
kernels pass."""
from __future__ import annotations

import numpy as np
import pytest

from tilerast.bin_path import copy_rows, grow


@pytest.mark.parametrize("shape,dtype", [((7,), np.int32), ((7,), np.int64),
                                         ((7, 4), np.int32), ((7, 2), np.float64),
                                         ((7, 4, 2), np.float64)])
@pytest.mark.parametrize("rows", [0, 1, 5, 7])
def test_copy_rows_is_slice_assignment(shape, dtype, rows):
    rng = np.random.default_rng(rows)
    src = (rng.normal(size=shape) * 1000).astype(dtype)
    dst = np.full((9,) + shape[1:], -3, dtype)
    want = dst.copy()
    want[:rows] = src[:rows]
    copy_rows(dst, src, rows)
    assert np.array_equal(dst, want)


def test_copy_rows_of_an_empty_source():
    dst = np.full((3, 2), 5.0)
    copy_rows(dst, np.empty((0, 2)), 0)
    assert np.array_equal(dst, np.full((3, 2), 5.0))


@pytest.mark.parametrize("shape", [(4,), (4, 3)])
def test_grow_keeps_the_rows(shape):
    a = np.arange(np.prod(shape), dtype=np.int32).reshape(shape)
    assert grow(a, 3) is a
    b = grow(a, 6)
    assert b.shape == (8,) + shape[1:] and b.dtype == a.dtype
    assert np.array_equal(b[:4], a)
