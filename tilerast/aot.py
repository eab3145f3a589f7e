"""Kernels compiled ahead of time: the extension module that lets a render start without numba.

Input: `build(harvest_module)` (`tilerast compile`: frontend.precompile), where
`python -m harvest_module` calls `record_and_compile(harvest)` with a function that calls the
kernels every way a render does. Output: in the kernel cache folder
(tilerast.jit.CACHE_DIR), the module `tilerast_kernels_<sources hash>` and its manifest (per
kernel, the argument types it was compiled for and the entry's name), which tilerast.jit
loads. Both are written under temporary names and renamed into place, the manifest last, so
a render running meanwhile sees the old state or the new, never half of one. Exit status 0,
or 1 with one line on stderr: renders then keep using numba. What the compile needs (numba.pycc,
setuptools, a C compiler, Python's headers: `prerequisites`) is checked before the harvest.

How: the harvest runs with TILERAST_AOT=record, where every kernel is a tilerast.jit.Kernel
that notes the argument types of each call made to it from Python; numba.pycc then compiles
each noted (kernel, argument types) with tilerast.jit.OPTIONS (numpy's error model, the GIL
released) for this CPU. A call with types the harvest never made goes to numba, as before.

In the background (`start_background_build`, which `tilerast render` calls after it has
written its output when it ran on numba): `python -m tilerast.aot harvest_module` runs
`build` detached from the command (its own session), at the lowest priority (nice 19), its
output in the log `compile-<build tag>.log` of the cache folder. The log is made with an
exclusive lock that the compile's processes hold until they end, and its last line says how
it ended: a render starts the compile only where no log is, or where the one there is
unlocked and unfinished (a compile that was killed). So it runs once per build, a failed one
included (`tilerast compile` then says why). BACKGROUND_ENV=0 turns it off (the test suite
does: tests/conftest.py).
"""
from __future__ import annotations

import fcntl
import hashlib
import importlib.util
import inspect
import json
import os
import shutil
import subprocess
import sys
import sysconfig
import tempfile
import time
from typing import Callable

from . import jit, kernel_cache

BACKGROUND_ENV = "TILERAST_BACKGROUND_COMPILE"   # "0": a render never starts the compile
_ENDED = "tilerast: the background compile ended with exit status "


def prerequisites() -> str | None:
    """What the compile needs and this machine lacks, as one line, or None: numba.pycc (and
    the numba internals it is driven through), setuptools, a working C compiler and Python's
    headers. Checked before the harvest, which takes minutes."""
    try:
        from numba.pycc import CC, compiler   # noqa: F401
        from numba.pycc.platform import external_compiler_works
        compiler.Flags().error_model, compiler.Flags().release_gil, compiler.Flags().fastmath
    except (ImportError, AttributeError) as e:
        return f"this numba cannot compile ahead of time ({type(e).__name__}: {e}); " \
               "it needs numba.pycc, and setuptools"
    include = sysconfig.get_paths()["include"]
    if not os.path.exists(os.path.join(include, "Python.h")):
        return f"Python's C headers are not installed (no Python.h in {include})"
    if not external_compiler_works():
        cc = (sysconfig.get_config_var("CC") or "cc").split()[0]
        return f"no working C compiler ({os.environ.get('CC', cc)}); install gcc or clang"
    return None


def _exportable(t, boxed: bool) -> bool:
    """Types a compiled entry takes from Python (boxed=False) or hands back (True) by the
    C API alone: arrays, numbers, tuples (named ones only as arguments), None."""
    from numba.core import types
    if isinstance(t, (types.Array, types.Number, types.Boolean, types.NoneType)):
        return True
    if isinstance(t, types.BaseNamedTuple):
        return not boxed and all(_exportable(e, boxed) for e in t.types)
    if isinstance(t, types.BaseTuple):
        return all(_exportable(e, boxed) for e in t.types)
    return False


def _entries() -> tuple[list, dict, list]:
    """(kernel, signature, entry name) to compile, the manifest's kernels, and what was left
    out (as text)."""
    todo, manifest, left = [], {}, []
    by_id = sorted(jit.RECORDED.items(), key=lambda kv: jit.kernel_id(kv[0].py_func))
    for kernel, calls in by_id:
        d, kid = kernel.dispatcher, jit.kernel_id(kernel.py_func)
        for key, argtypes in sorted(calls.items()):
            cres = d.overloads.get(argtypes)
            sig = None if cres is None else cres.signature
            if sig is None or not (all(_exportable(t, False) for t in sig.args)
                                   and _exportable(sig.return_type, True)):
                left.append(f"{kid}({sig.args if sig else key})")
                continue
            name = f"k{len(todo)}"
            todo.append((kernel, sig, name))
            manifest.setdefault(kid, {})[key] = name
    return todo, manifest, left


def _compile(todo: list, out_dir: str) -> str:
    """Compile the entries into the module in out_dir; its file name."""
    import llvmlite.binding as ll
    from numba.pycc import CC, compiler

    class Flags(compiler.Flags):   # pycc compiles with default flags: give it the JIT's
        def __init__(self, *args, **kwargs):
            super().__init__(*args, **kwargs)
            self.error_model = jit.OPTIONS["error_model"]
            self.release_gil = jit.OPTIONS["nogil"]
            self.fastmath = jit.OPTIONS["fastmath"]

    compiler.Flags = Flags
    cc = CC(jit.AOT_MODULE)
    cc.output_dir = out_dir
    cc.target_cpu = ll.get_host_cpu_name()
    cc.verbose = False
    for kernel, sig, name in todo:
        cc.export(name, sig)(kernel.py_func)
    cc.compile()
    return next(f for f in os.listdir(out_dir) if f.startswith(jit.AOT_MODULE))


def _file_hash(path: str | None) -> str | None:
    """A harvest module's code: a changed corpus is a new build, whose entries it chose."""
    try:
        with open(path, "rb") as f:
            return hashlib.sha256(f.read()).hexdigest()[:16]
    except (OSError, TypeError):
        return None


def _built_harvest() -> str | None:
    try:
        with open(jit.AOT_MANIFEST) as f:
            return json.load(f).get("harvest")
    except (OSError, ValueError, AttributeError):
        return None


def build(harvest_module: str, force: bool = False) -> int:
    """Compile the kernels unless the module for these sources is built already: check the
    prerequisites, then run `python -m harvest_module` with the kernels recording, whose
    main calls record_and_compile."""
    spec = importlib.util.find_spec(harvest_module)
    harvest = _file_hash(spec.origin) if spec is not None and spec.origin else None
    if jit.aot_built() and not force and _built_harvest() == harvest:
        print(f"the kernels are compiled already, in {jit.CACHE_DIR}")
        return 0
    missing = prerequisites()
    if missing is not None:
        print(f"tilerast: error: cannot compile the kernels ahead of time: {missing}",
              file=sys.stderr)
        return 1
    env = dict(os.environ, **{jit.AOT_ENV: "record"})
    return subprocess.run([sys.executable, "-m", harvest_module], env=env).returncode


def record_and_compile(harvest: Callable[[], None]) -> int:
    """In a process whose kernels record (TILERAST_AOT=record): run `harvest`, which calls the
    kernels every way a render does, then compile what it recorded into the cache."""
    if jit.RECORDED is None:
        raise RuntimeError(f"the kernels are not recording: run with {jit.AOT_ENV}=record")
    print(f"compiling the kernels ahead of time into {jit.CACHE_DIR} (a few minutes)",
          flush=True)
    t0 = time.perf_counter()
    try:
        harvest()
    except Exception as e:   # a bug: one line, as the command line reports one
        print(f"tilerast: internal error: {type(e).__name__}: {e}", file=sys.stderr)
        return 1
    todo, manifest, left = _entries()
    t1 = time.perf_counter()
    tmp = tempfile.mkdtemp(prefix="aot-", dir=jit.CACHE_DIR)
    try:
        try:
            so = _compile(todo, tmp)
        except Exception as e:   # the prerequisites were there: a numba internal moved, ...
            first = (str(e).strip().splitlines() or [""])[0]
            print(f"tilerast: error: could not compile the kernels ahead of time: "
                  f"{type(e).__name__}: {first}", file=sys.stderr)
            return 1
        os.replace(os.path.join(tmp, so), os.path.join(jit.CACHE_DIR, so))
        with open(os.path.join(tmp, "manifest"), "w") as f:
            json.dump({"file": so, "build": jit.build_tag(), "kernels": manifest,
                       "harvest": _file_hash(inspect.getsourcefile(harvest))}, f, indent=0,
                      sort_keys=True)
        os.replace(os.path.join(tmp, "manifest"), jit.AOT_MANIFEST)
    finally:
        shutil.rmtree(tmp, ignore_errors=True)
    print(f"compiled {len(todo)} entries of {len(manifest)} kernels in "
          f"{time.perf_counter() - t0:.0f} s (the harvest took {t1 - t0:.0f} s)"
          + (f"; left to numba: {', '.join(left)}" if left else ""))
    return 0


def background_log() -> str:
    """The background compile's log for this build (sources, Python, numpy, CPU, tooling)."""
    return os.path.join(jit.CACHE_DIR, f"compile-{jit.build_tag()}.log")


def _claim(log: str) -> int | None:
    """The log, open and locked, if this process is to start the compile (none was started
    for this build, or the one started was killed before it ended), else None."""
    try:
        fd = os.open(log, os.O_RDWR | os.O_CREAT, 0o600)
    except OSError:
        return None
    try:
        fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
        size = os.fstat(fd).st_size   # the last line says how a compile ended
        ended = _ENDED.encode() in os.pread(fd, 4096, max(0, size - 4096))
    except OSError:   # locked: a compile is running
        ended = True
    if ended:
        os.close(fd)
        return None
    os.ftruncate(fd, 0)
    return fd


def start_background_build(harvest_module: str) -> bool:
    """Start the compile in the background unless it is turned off (BACKGROUND_ENV=0, or
    tilerast.jit's AOT_ENV, or numba's JIT disabled), the kernels run on a compiled module
    already, the cache is this process's own (no folder could be written), or a compile for
    this build is running or has ended; True if it was started.
    The log's lock passes to the compile as its standard output and is released when the
    last of its processes ends."""
    if os.environ.get(BACKGROUND_ENV) == "0" or os.environ.get(jit.AOT_ENV) in ("0", "record") \
            or os.environ.get("NUMBA_DISABLE_JIT") == "1" or jit.AOT_LOADED \
            or os.path.basename(jit.CACHE_DIR).startswith(kernel_cache.PROCESS_CACHE_PREFIX):
        return False   # (a cache of this process alone: what it compiled would go with it)
    fd = _claim(background_log())
    if fd is None:
        return False
    try:
        os.write(fd, f"tilerast: compiling the kernels ahead of time in the background, "
                     f"started {time.strftime('%Y-%m-%d %H:%M:%S')}\n".encode())
        # the packages this process imported, first on the compile's path (a checkout run
        # with `python -m frontend.cli` is not installed)
        path = os.path.dirname(os.path.dirname(os.path.abspath(jit.__file__)))
        env = dict(os.environ, PYTHONPATH=os.pathsep.join(
            [path] + [p for p in os.environ.get("PYTHONPATH", "").split(os.pathsep) if p]))
        subprocess.Popen([sys.executable, "-m", "tilerast.aot", harvest_module],
                         stdin=subprocess.DEVNULL, stdout=fd, stderr=subprocess.STDOUT,
                         env=env, start_new_session=True)
        return True
    except OSError:
        return False
    finally:
        os.close(fd)


def _background(harvest_module: str) -> int:
    """The background compile's process: build at the lowest priority, then say how it ended
    (the log's last line)."""
    os.nice(19)   # the user's own work first: the kernels still run on numba meanwhile
    try:
        rc = build(harvest_module)
    except Exception as e:   # a bug, said in the log (an interrupted one ends unsaid: reruns)
        print(f"tilerast: internal error: {type(e).__name__}: {e}", flush=True)
        rc = 1
    print(f"{_ENDED}{rc}", flush=True)
    return rc


if __name__ == "__main__":
    sys.exit(_background(sys.argv[1]))
