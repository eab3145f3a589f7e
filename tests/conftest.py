"""The suite runs the kernels on numba's JIT, whatever the cache holds: a module compiled
ahead of time (tilerast.aot) is tested against it in tests/test_aot.py. TILERAST_AOT=1 in the
environment runs the whole suite on the compiled module instead.

The suite runs in parallel (pytest-xdist, one process per CPU, a test file per process at a
time, see pyproject.toml). `kernel_cache` is for the tests that time a fresh `tilerast`
process: with a cold cache (a fresh checkout) its first render compiles the kernels for
minutes, which is not the hang those tests guard against."""
import fcntl
import os

import pytest

os.environ.setdefault("TILERAST_AOT", "0")


@pytest.fixture(scope="session")
def kernel_cache():
    """Every kernel compiled into numba's disk cache: aot's corpus rendered once, the
    processes of a parallel run taking turns (the first compiles, the others load)."""
    from frontend.api import render_svg
    from tilerast import jit
    from tilerast.aot import corpus
    os.makedirs(jit.CACHE_DIR, exist_ok=True)
    with open(os.path.join(jit.CACHE_DIR, "warm.lock"), "w") as lock:
        fcntl.flock(lock, fcntl.LOCK_EX)
        for svg in corpus():   # a kernel is compiled per argument types, not per value
            render_svg(svg.encode(), 64, 64, workers=1)
