"""A clock that numba kernels can read, for per-tile timings.

Input: none. Output: `cycles()`, the CPU's time-stamp counter (llvm.readcyclecounter),
callable from nopython code, and `seconds_per_cycle()`, its rate measured once against
time.perf_counter. An intrinsic, unlike a ctypes call, lets the kernels stay cacheable.
"""
from __future__ import annotations

import functools
import time

from .jit import njit, when_numba_loads

_readcyclecounter = None   # the intrinsic, defined once numba is loaded


def _define_intrinsic() -> None:
    global _readcyclecounter
    from llvmlite import ir
    from numba import types
    from numba.core.extending import intrinsic

    @intrinsic
    def readcyclecounter(typingctx):
        def codegen(context, builder, signature, args):
            fnty = ir.FunctionType(ir.IntType(64), [])
            fn = builder.module.declare_intrinsic("llvm.readcyclecounter", fnty=fnty)
            return builder.call(fn, [])
        return types.int64(), codegen

    _readcyclecounter = readcyclecounter


when_numba_loads(_define_intrinsic)


@njit
def cycles():
    return _readcyclecounter()


@functools.lru_cache(maxsize=1)
def seconds_per_cycle() -> float:
    c0, t0 = cycles(), time.perf_counter()
    time.sleep(0.02)  # long enough for a rate good to ~0.1 %
    c1, t1 = cycles(), time.perf_counter()
    return (t1 - t0) / max(c1 - c0, 1)
