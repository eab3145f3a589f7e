"""Big kernels called from other kernels by symbol (tilerast.jit_link): the caller computes
what it computed with the callee linked in, from a fresh compile, from numba's cache, and
from a cache whose callee was compiled again (a new numba id in its symbol) while the caller
was not; a small callee is still linked in."""
from __future__ import annotations

import os
import subprocess
import sys
import textwrap
from pathlib import Path

import pytest

from tilerast import jit_link

# a callee far over SHARED_MIN_INSTRUCTIONS: one line of arithmetic per term
TERMS = 80
BIG = "from tilerast.jit import njit\n\n\n@njit\ndef big(x, k):\n    acc = 0.0\n" + "".join(
    f"    acc = acc * {1 + j / 997:.6f} + x[(k + {j}) % x.shape[0]] * {j + 1}\n"
    for j in range(TERMS)) + "    return acc\n\n\n@njit\ndef small(a, b):\n    return a * b + 1.0\n"
CALLER = textwrap.dedent("""
    import numpy as np
    from tilerast.jit import njit
    from bigmod import big, small


    @njit
    def caller(x):
        s = 0.0
        for k in range(x.shape[0]):
            s += small(big(x, k), 0.5)
        return s
""")
RUN = textwrap.dedent("""
    import json, sys
    import numpy as np
    import callermod, bigmod
    from tilerast import jit
    if len(sys.argv) > 1:   # other functions compiled first: numba's next ids are others
        for j in range(3):
            jit.load_numba().njit(lambda v: v + 1.0)(1.0)
    x = np.linspace(-1.0, 2.0, 37)
    got = callermod.caller(x)
    want = sum(bigmod.small.py_func(bigmod.big.py_func(x, k), 0.5) for k in range(37))
    lib = callermod.caller.overloads[callermod.caller.signatures[0]].library
    shared = [d.shared_ref.name for d in getattr(lib, "shared_deps", [])]
    inner = bigmod.big.in_kernels()
    symbol = inner.overloads[inner.signatures[0]].fndesc.mangled_name
    print(json.dumps({"got": got, "want": want, "shared": shared, "symbol": symbol}))
""")


def _run(tmp: Path, cache: Path, *argv: str) -> dict:
    import json
    env = dict(os.environ, NUMBA_CACHE_DIR=str(cache), TILERAST_AOT="0",
               PYTHONPATH=os.pathsep.join([str(tmp), str(Path(__file__).resolve().parents[1])]))
    done = subprocess.run([sys.executable, "-c", RUN, *argv], cwd=tmp, env=env, capture_output=True,
                          text=True, timeout=600)   # a hang guard: it compiles
    assert done.returncode == 0, done.stderr[-2000:]
    return json.loads(done.stdout.strip().splitlines()[-1])


@pytest.mark.skipif(not jit_link.supported(),
                    reason="tilerast.jit_link is off on numba versions it was not tested on")
def test_a_big_callee_is_called_by_symbol_from_a_fresh_compile_and_from_the_cache(tmp_path):
    (tmp_path / "bigmod.py").write_text(BIG)
    (tmp_path / "callermod.py").write_text(CALLER)
    cache = tmp_path / "cache"
    fresh = _run(tmp_path, cache)
    assert fresh["shared"] == ["big"]   # small is linked in as before
    assert fresh["got"] == pytest.approx(fresh["want"], rel=1e-12)
    cached = _run(tmp_path, cache)
    assert cached["got"] == fresh["got"]
    # the callee's cache entry gone (another process may rewrite it, compiled with other
    # ids): numba compiles it again, here with a new id in its symbol, and the caller, loaded
    # from its cache entry, is given that machine code under the symbol it was compiled
    # against
    entries = [f for f in cache.rglob("*big__in_kernels*")]
    assert entries
    for f in entries:
        f.unlink()
    again = _run(tmp_path, cache, "shift")
    assert again["symbol"] != fresh["symbol"]
    assert again["got"] == fresh["got"]
