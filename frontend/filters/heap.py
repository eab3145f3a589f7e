"""Keep freed buffers in the heap while filters run (glibc only; elsewhere nothing).

Input: nothing. Output: `keep_freed_memory()` sets, once per process, glibc's mmap
threshold to MMAP_BYTES and its trim threshold to TRIM_BYTES.

Why: every primitive's result is a fresh array of a few megabytes. glibc serves blocks
that large with mmap and unmaps them when freed, so each new one page-faults in again,
zero-filled by the kernel. 500 Figma drop shadows at 4096² spent 5.0 s of system time on
that, 0.9 s with freed blocks kept for reuse (and 25 -> 13 s of flattening, measured on a
loaded 2-core machine, 2026-12-19). The cost: up to TRIM_BYTES of freed memory stay
mapped to the process.
"""
from __future__ import annotations

MMAP_BYTES = 64 << 20    # blocks up to a 2048² region's planes come from the heap
TRIM_BYTES = 256 << 20   # freed memory kept before the heap is given back
_M_TRIM_THRESHOLD, _M_MMAP_THRESHOLD = -1, -3   # glibc's mallopt parameters
_done = False


def keep_freed_memory() -> None:
    global _done
    if _done:
        return
    _done = True
    import ctypes.util   # here: it imports subprocess, and a render without filters never asks
    try:
        libc = ctypes.CDLL(ctypes.util.find_library("c") or "libc.so.6")
        mallopt = libc.mallopt
    except (OSError, AttributeError):   # not glibc: its allocator keeps its own rules
        return
    mallopt(_M_MMAP_THRESHOLD, MMAP_BYTES)
    mallopt(_M_TRIM_THRESHOLD, TRIM_BYTES)
