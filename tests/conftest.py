"""The suite runs the kernels on numba's JIT, whatever the cache holds: a module compiled
ahead of time (tilerast.aot) is tested against it in tests/test_aot.py. TILERAST_AOT=1 in the
environment runs the whole suite on the compiled module instead.

README's test command runs the suite in parallel (pytest-xdist: a process per CPU, a test
file per process at a time). `kernel_cache` is for the tests that time a fresh `tilerast`
process, and for test_aot's module build: on a cold cache (a fresh checkout) the first render
compiles the kernels for minutes, which is neither a hang nor the build's own work."""
import fcntl
import os

import pytest

os.environ.setdefault("TILERAST_AOT", "0")
# no render of the suite starts tilerast.aot's background compile (but where
# tests/test_background_compile.py asks for one)
os.environ.setdefault("TILERAST_BACKGROUND_COMPILE", "0")


@pytest.fixture(scope="session")
def kernel_cache():
    """Every kernel compiled into numba's disk cache: the compile's corpus rendered once, the
    processes of a parallel run taking turns (the first compiles, the others load)."""
    from frontend.api import render_svg
    from tilerast import jit
    from frontend.precompile import corpus
    from tilerast.pool import TilePool
    os.makedirs(jit.CACHE_DIR, exist_ok=True)
    with open(os.path.join(jit.CACHE_DIR, "warm.lock"), "w") as lock:
        fcntl.flock(lock, fcntl.LOCK_EX)
        for svg in corpus():   # a kernel is compiled per argument types, not per value
            render_svg(svg.encode(), 64, 64, workers=1)
        with TilePool(2) as pool:   # the tile kernel on a pool's arena views is one more
            pool.start()


def pytest_collection_modifyitems(items):
    """tests/test_aot.py first: its module build is the longest single job, and a parallel
    run ends soonest when the longest job starts first."""
    items.sort(key=lambda item: item.path.name != "test_aot.py")   # a stable sort


@pytest.fixture
def forked_pids(monkeypatch):
    """The pids of the processes frontend.flatten_parallel forks during the test."""
    import frontend.flatten_parallel as fp
    pids = []
    real_fork = fp.os.fork

    def fork():
        pid = real_fork()
        if pid:
            pids.append(pid)
        return pid

    monkeypatch.setattr(fp.os, "fork", fork)
    return pids
