"""Integer division helpers of the kernels, with floor semantics as Python's //.

Input: int64 numerators and divisors (a divisor known at run time, often a power of two).
Output: quotients. A division by a number known only at run time costs 20-45 cycles on the
CPUs this runs on; a shift costs one, so a kernel that divides by the sample rate N or a tile
size looks up the shift once (`log2_or_minus1`) and divides with `floor_div`.
"""
from __future__ import annotations

from .jit import njit_inline


@njit_inline
def ceil_div(a, b):
    return -((-a) // b)


@njit_inline
def floor_div(a, b, shift):
    """a // b, by a shift when b = 2**shift (shift >= 0; -1 otherwise)."""
    return a >> shift if shift >= 0 else a // b


@njit_inline
def log2_or_minus1(b):
    """shift with b == 2**shift, or -1 when b is not a power of two."""
    if b <= 0 or (b & (b - 1)) != 0:
        return -1
    shift = 0
    while (1 << shift) < b:
        shift += 1
    return shift
