"""A pause of Python's cyclic garbage collector around the frontend's allocation-heavy
stages (parsing, flattening), which build many objects and free none of them in cycles.

Input: none. Output: `paused_gc()`, a context manager; the collector's previous state comes
back on exit, and the next collection reclaims any cycle made meanwhile.

Why: every 700 allocations the collector walks the young objects, and the survivors of a
parse or a flatten are promoted and walked again and again. Measured with gc.callbacks:
b_tris10k.svg spent 137 of its 486 ms of flatten in 57 collections, e_xform.svg 222 of its
939 ms of parse in 96; paused, each stage pays for one collection after it (8-115 ms).
"""
from __future__ import annotations

import gc
from contextlib import contextmanager


@contextmanager
def paused_gc():
    enabled = gc.isenabled()
    gc.disable()
    try:
        yield
    finally:
        if enabled:
            gc.enable()
