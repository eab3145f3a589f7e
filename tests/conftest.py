"""The suite runs the kernels on numba's JIT, whatever the cache holds: a module compiled
ahead of time (tilerast.aot) is tested against it in tests/test_aot.py. TILERAST_AOT=1 in the
environment runs the whole suite on the compiled module instead."""
import os

os.environ.setdefault("TILERAST_AOT", "0")
