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
"""
from __future__ import annotations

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

from . import jit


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
