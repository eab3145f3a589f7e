"""The one JIT decorator every kernel uses, and where its compiled code is cached.

Kernels are compiled with numba, cached on disk (`cache=True`) and release the GIL. fastmath
stays off: the renderer promises byte-identical output for every tile size and worker count,
and that needs IEEE arithmetic without reassociation or fused multiply-adds.

The cache lives in a folder named after a hash of the kernel sources, under NUMBA_CACHE_DIR
when it is set, else under the user's cache folder (~/.cache/tilerast). numba checks only
the timestamp of a kernel's own file, so a kernel that inlines a changed function from
another module would otherwise keep running the old code; a new hash starts a fresh cache.
"""
from __future__ import annotations

import hashlib
import os
import tempfile
from pathlib import Path

import numba
from numba.core import config

_PACKAGES = (Path(__file__).resolve().parent, Path(__file__).resolve().parent.parent / "frontend")


def _sources_hash() -> str:
    h = hashlib.sha256()
    for pkg in _PACKAGES:
        for f in sorted(pkg.glob("*.py")):
            text = f.read_bytes()
            # every backend module (kernels freeze their constants, e.g. limits.py) and the
            # frontend modules that hold kernels
            if pkg.name == "tilerast" or b"njit" in text:
                h.update(f.name.encode())
                h.update(text)
    return h.hexdigest()[:16]


def _cache_dir() -> str:
    base = os.environ.get("NUMBA_CACHE_DIR") or os.path.join(
        os.environ.get("XDG_CACHE_HOME") or os.path.expanduser("~/.cache"), "tilerast")
    path = os.path.join(base, "kernels-" + _sources_hash())
    try:
        os.makedirs(path, exist_ok=True)
    except OSError:
        path = os.path.join(tempfile.gettempdir(), "tilerast-kernels-" + _sources_hash())
        os.makedirs(path, exist_ok=True)
    return path


config.CACHE_DIR = _cache_dir()

njit = numba.njit(cache=True, nogil=True, fastmath=False, error_model="numpy")
