"""The one JIT decorator every kernel uses.

Kernels are compiled with numba, cached on disk (`cache=True`; set NUMBA_CACHE_DIR where the
package folder is read-only) and release the GIL. fastmath stays off: the renderer promises
byte-identical output for every tile size and worker count, and that needs IEEE arithmetic
without reassociation or fused multiply-adds.
"""
from __future__ import annotations

import numba

njit = numba.njit(cache=True, nogil=True, fastmath=False, error_model="numpy")
