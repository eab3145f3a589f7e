"""Kernels compiled ahead of time (tilerast.aot) against numba's JIT (tilerast.jit).

- type_key, which picks a compiled entry for a call, tells values apart exactly as numba's
  typeof does, so that no call runs an entry compiled for other types;
- built for this checkout, the module renders every sample, seed and bench scene to the same
  bytes as the JIT, without importing numba;
- a call with argument types the module has no entry for goes to numba, also from inside a
  kernel that numba has to compile then (a kernel calling other kernels);
- on a machine with a C compiler the build must succeed (a failed build fails, it is not
  skipped), and a missing prerequisite is reported in one line before the harvest starts.
"""
from __future__ import annotations

import hashlib
import json
import os
import shlex
import shutil
import subprocess
import sys
import sysconfig
from collections import namedtuple
from pathlib import Path

import numpy as np
import pytest
from hypothesis import given, settings, strategies as st
from numba import typeof

from tilerast import aot, jit

from .shared_data import BENCH_SCENES, seed_files

REPO = Path(__file__).resolve().parents[1]
Pair = namedtuple("Pair", "a b")


def _readonly(a):
    a = a.copy()
    a.flags.writeable = False
    return a


SCALARS = [1.0, 2, True, np.float32(1), np.float64(1), np.int32(3), np.int64(3), np.uint8(1),
           np.uint64(1), np.bool_(True), None, (1.0, 2.0), (1, 2.0), (np.zeros(2), 1),
           Pair(np.zeros(2), 1), Pair(1.0, 2.0), ((1, 2), 3.0), np.zeros(3), np.zeros(3, np.int32),
           np.zeros((2, 3)), np.zeros((3, 2)).T, np.zeros((4, 4))[:, ::2], _readonly(np.zeros(3)),
           np.zeros((2, 2, 4), np.uint8), np.zeros(0)]


def _agree(a, b) -> None:
    ka, kb = jit.type_key(a), jit.type_key(b)
    assert "?" not in ka and "?" not in kb
    assert (ka == kb) == (typeof(a) == typeof(b)), (a, b, ka, kb)


def test_type_key_tells_values_apart_as_numba_types_them():
    for a in SCALARS:
        for b in SCALARS:
            _agree(a, b)
    # no entry for what numba would type as uint64, or anything else unforeseen
    assert jit.type_key(1 << 63) == "?" and jit.type_key("text") == "?"


arrays = st.builds(
    lambda dtype, shape, view, writeable: _view(np.zeros(shape, dtype), view, writeable),
    st.sampled_from([np.float64, np.float32, np.int64, np.int32, np.uint16, np.uint8, np.bool_]),
    st.lists(st.integers(1, 4), min_size=1, max_size=3).map(tuple),
    st.sampled_from(["whole", "transpose", "step", "row"]), st.booleans())


def _view(a, view, writeable):
    a = {"whole": a, "transpose": a.T, "step": a[..., ::2], "row": a[:1]}[view]
    a.flags.writeable = writeable
    return a


@settings(max_examples=200, deadline=None)
@given(arrays, arrays)
def test_type_key_of_arrays_agrees_with_numba(a, b):
    _agree(a, b)


def _run(script: str, aot: bool) -> dict:
    env = dict(os.environ, PYTHONPATH=str(REPO))
    env["TILERAST_AOT"] = "1" if aot else "0"
    r = subprocess.run([sys.executable, "-c", script], env=env, capture_output=True,
                       text=True, timeout=1800)
    assert r.returncode == 0, r.stderr[-3000:]
    return json.loads(r.stdout.strip().splitlines()[-1])


def _c_compiler() -> str | None:
    """The C compiler Python's build tools would use, if this machine has one."""
    cc = os.environ.get("CC") or sysconfig.get_config_var("CC") or "cc"
    return shutil.which(shlex.split(cc)[0])


def _compile(*args: str, **env_extra) -> subprocess.CompletedProcess:
    env = dict(os.environ, PYTHONPATH=str(REPO), **env_extra)
    env.pop("TILERAST_AOT")
    return subprocess.run([sys.executable, "-m", "frontend.cli", "compile", *args], env=env,
                          capture_output=True, text=True, timeout=1800)   # a hang guard


@pytest.fixture(scope="module")
def compiled(kernel_cache):   # the build's own renders then load the kernels, not compile them
    if _c_compiler() is None:   # the one reason a compile may not happen here
        pytest.skip("no C compiler on this machine: `tilerast compile` cannot build")
    r = _compile()
    assert r.returncode == 0, r.stderr[-3000:]   # a C compiler is here: the build must work


def test_the_prerequisites_are_there_where_a_c_compiler_is():
    if _c_compiler() is None:
        pytest.skip("no C compiler on this machine")
    assert aot.prerequisites() is None


def test_a_missing_compiler_is_reported_before_the_harvest():
    r = _compile("--force", CC="/nonexistent/cc")
    assert r.returncode == 1
    assert r.stderr.strip().splitlines() == [
        "tilerast: error: cannot compile the kernels ahead of time: no working C compiler "
        "(/nonexistent/cc); install gcc or clang"]
    assert "compiling the kernels" not in r.stdout   # no harvest was started


def _jobs() -> list[tuple[str, int, int, int]]:
    """(file, size, sample rate, workers)."""
    jobs = [(str(p), 240, 4, 1) for p in sorted((REPO / "svg").rglob("*.svg"))]
    jobs += [(str(p), 160, n, 1) for p in seed_files() for n in (1, 4)]
    if BENCH_SCENES.exists():
        jobs += [(str(p), 256, 4, w) for p in sorted(BENCH_SCENES.glob("*.svg")) for w in (1, 2)]
    return jobs


# A file's jobs come one after another; its scene is parsed once per process for all of
# them (the bench scenes' parse was most of this test's time).
FRAME = """
from frontend.api import render_scene
from frontend.svg import load_scene
from tilerast.render import RenderSettings
_last = [None, None]
def frame(path, size, n, workers):
    if _last[0] != path:
        _last[:] = [path, load_scene(path)]
    settings = RenderSettings(sample_rate=n, workers=workers)
    return render_scene(_last[1], size, size, settings).image
"""

RENDER = FRAME + """
import hashlib, json, sys
from tilerast import aot, jit
out = {}
for path, size, n, workers in JOBS:
    image = frame(path, size, n, workers)
    out[f"{path} {size} {n} {workers}"] = hashlib.sha256(image.tobytes()).hexdigest()
print(json.dumps({"aot": jit.AOT_LOADED, "numba": "numba" in sys.modules, "missed": jit.MISSED,
                  "frames": out}))
"""


def test_compiled_kernels_render_the_same_bytes_without_numba(compiled):
    jobs = _jobs()
    script = f"JOBS = {jobs!r}\n" + RENDER
    got = _run(script, aot=True)
    assert got["aot"], "the compiled module did not load"
    here: dict = {}
    exec(FRAME, here)   # the same frames from numba's JIT, in this process
    for path, size, n, workers in jobs:
        image = here["frame"](path, size, n, workers)
        assert got["frames"][f"{path} {size} {n} {workers}"] == \
            hashlib.sha256(image.tobytes()).hexdigest(), (path, size, n, workers)
    # every one of these scenes ran on compiled entries alone
    assert not got["numba"], f"tilerast.aot's corpus lacks the calls {got['missed']}"


FALLBACK = """
import json, sys
import numpy as np
from tilerast import aot, jit
from tilerast.affine import apply_points
from frontend.fill_batch import _fills
from frontend.curves import NO_BOX
before = "numba" in sys.modules
pts = np.arange(12.0).reshape(6, 2)
compiled = apply_points(pts, 2.0, 0.5, 0.0, 3.0, 1.0, -1.0)
after_entry = "numba" in sys.modules
strided = apply_points(np.repeat(pts, 2, axis=0)[::2], 2.0, 0.5, 0.0, 3.0, 1.0, -1.0)
# two squares as one batch: the kernel calls others, which numba types from the Kernels
verbs = np.array([0, 1, 1, 1, 4] * 2, np.uint8)
square = np.array([[0, 0], [4, 0], [4, 4], [0, 4]], np.float64)
points = np.vstack([square, square + 5])
starts = (np.array([0, 5, 10]), np.array([0, 4, 8]))
args = (verbs, starts[0], points, starts[1], np.full(2, 0.1), np.tile(NO_BOX, (2, 1)),
        np.tile([1.0, 0.0, 0.0, 1.0, 0.0, 0.0], (2, 1)))
a = _fills(*args)
b = _fills(verbs, starts[0], np.repeat(points, 2, axis=0)[::2], *args[3:])
print(json.dumps({"aot": jit.AOT_LOADED, "before": before, "after_entry": after_entry,
                  "after": "numba" in sys.modules,
                  "apply": bool(np.array_equal(compiled, strided)),
                  "fills": all(np.array_equal(x, y) for x, y in zip(a, b)),
                  "drew": int((a[0] != 255).sum())}))
"""


def test_a_call_with_types_it_was_not_compiled_for_goes_to_numba(compiled):
    got = _run(FALLBACK, aot=True)
    assert got["aot"] and not got["before"] and not got["after_entry"]
    assert got["after"], "the strided call should have needed numba"
    assert got["apply"] and got["fills"] and got["drew"] == 2
