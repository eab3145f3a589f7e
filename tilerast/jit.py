"""The one JIT decorator every kernel uses, where its compiled code is cached, and the kernels
compiled ahead of time that let a render start without numba.

Input: `@njit` on a kernel. Output: a callable that runs the kernel's machine code.

Kernels are compiled with numba, cached on disk (`cache=True`) and release the GIL. A call
from one kernel to another is typed by its arguments' types, not their values (`_dispatcher`:
one compiled version, not one per constant). fastmath stays off: the renderer promises
byte-identical output for every tile size and worker count, and that needs IEEE arithmetic
without reassociation or fused multiply-adds.

A kernel called from another kernel is called in a version of its own, compiled without
the wrappers that let Python call it (`_dispatcher`), and `@njit_inline` marks the small
or one-caller helpers that numba compiles into each caller's body: numba links a callee's
machine code into every caller above it and optimises and emits it there again, so fewer,
smaller separate compiles make a shorter first render (bench/RESULTS.md).

Where the compiled code lives (a folder per hash of the kernel sources) is
tilerast.kernel_cache's to say.

Ahead of time (tilerast.aot: `tilerast compile`, or started in the background by the first
render on numba): importing numba and loading even cached kernels costs a process about
0.7 s, more than a small render. When that folder holds an extension module of the kernels
compiled for the argument types the pipeline passes them (the same numba options, so the
same bytes), `@njit` gives a `Kernel` that calls it, and numba is imported only if a call's
argument types have no compiled entry: that call, and any after it with such types, go to
the numba dispatcher as before. TILERAST_AOT=0 turns the
module off (numba from the start, as without one).
"""
from __future__ import annotations

import importlib.machinery
import importlib.util
import json
import os
import sys
import zlib

import numpy as np

from . import jit_link, kernel_cache
from .kernel_cache import OPTIONS   # noqa: F401 (tilerast.aot compiles with them)

AOT_ENV = "TILERAST_AOT"   # "0": no ahead-of-time kernels; "record": tilerast.aot's harvest
SOURCES_HASH, TOOLING_HASH = kernel_cache.memo_hashes(kernel_cache.package_roots(),
                                                      kernel_cache.base())
CACHE_DIR = kernel_cache.cache_dir(SOURCES_HASH)
AOT_MODULE = "tilerast_kernels_" + SOURCES_HASH
AOT_MANIFEST = os.path.join(CACHE_DIR, AOT_MODULE + ".json")


def build_tag() -> str:
    """What a compiled module is good for: this Python, this numpy's C API, this CPU's
    instruction set (it is compiled for the CPU it is built on), and this module's and
    tilerast.aot's code (the keys of its entries; tilerast.aot.build also rebuilds when the
    harvest that chose them changed)."""
    cpu = os.uname().machine
    try:
        with open("/proc/cpuinfo", "rb") as f:
            flags = next((line for line in f if line.startswith(b"flags")), b"")
        cpu += f"-{zlib.crc32(flags):08x}"
    except OSError:
        import platform   # not at start-up: /proc/cpuinfo is there on Linux
        cpu += "-" + platform.processor()
    numpy_version = ".".join(np.__version__.split(".")[:2])
    return f"py{sys.version_info[0]}.{sys.version_info[1]}-numpy{numpy_version}-{cpu}-" \
           f"{TOOLING_HASH}"


_ARRAY_KEYS: dict = {}


def type_key(v) -> str:
    """The numba type a Python value passes to a kernel as, as text (numba's typeof for the
    values kernels take: arrays, scalars, tuples and named tuples of them); "?" for any other
    value, which has no compiled entry."""
    t = type(v)
    if t is np.ndarray:
        # remembered by dtype, rank and flag bits: formatting it took 1.6 us, a lookup 0.6,
        # and a scene of small groups (e_xform) calls kernels some 60,000 times
        memo = (v.dtype, v.ndim, v.flags.num)
        key = _ARRAY_KEYS.get(memo)
        if key is None:
            f = v.flags
            layout = "C" if f.c_contiguous else "F" if f.f_contiguous else "A"
            key = _ARRAY_KEYS[memo] = f"{v.dtype.str}{v.ndim}{layout}" \
                                      f"{'w' if f.writeable else 'r'}{'' if f.aligned else 'u'}"
        return key
    if t is float:
        return "<f8"
    if t is bool:
        return "|b1"
    if t is int:   # numba types an int as int64 when it fits, else as uint64
        return "<i8" if -(1 << 63) <= v < (1 << 63) else "?"
    if isinstance(v, np.generic):
        return v.dtype.str
    if v is None:
        return "none"
    if isinstance(v, tuple):
        # arrays looked up inline, as args_key does: the raster kernel takes the frame's
        # SetupScene and Bins, some 35 arrays, and keying them took a small icon 30-45 us
        keys = _ARRAY_KEYS
        inner = ",".join([(keys.get((e.dtype, e.ndim, e.flags.num)) or type_key(e))
                          if type(e) is np.ndarray else type_key(e) for e in v])
        if hasattr(t, "_fields"):
            return f"{t.__module__}.{t.__qualname__}({inner})"
        return f"({inner})"
    return "?"


def args_key(args: tuple) -> str:
    keys = []
    for v in args:   # the common cases inline: every call from Python costs this loop
        t = type(v)
        if t is float:
            keys.append("<f8")
        elif t is np.ndarray:
            key = _ARRAY_KEYS.get((v.dtype, v.ndim, v.flags.num))
            keys.append(key if key is not None else type_key(v))
        else:
            keys.append(type_key(v))
    return "|".join(keys)


_numba = None
_on_numba_load: list = []
RECORDED: dict | None = {} if os.environ.get(AOT_ENV) == "record" else None
MISSED: list = []   # "kernel id(args key)" of the calls that went to numba, first of each


def when_numba_loads(fn) -> None:
    """Run fn once numba is imported (now, if it is): what a kernel module defines with numba
    itself (an intrinsic, typed lists), which a process on compiled kernels does not need."""
    if _numba is None:
        _on_numba_load.append(fn)
    else:
        fn()


def bind_typed_list(namespace: dict) -> None:
    """Bind `List` (numba.typed.List) in a kernel module's namespace once numba loads: its
    kernels build typed lists, which a process on compiled kernels never has to type."""
    def bind():
        from numba.typed import List
        namespace["List"] = List
    when_numba_loads(bind)


def load_numba():
    global _numba
    if _numba is None:
        import numba
        from numba.core import config
        from numba.extending import typeof_impl
        config.CACHE_DIR = CACHE_DIR
        jit_link.install()

        @typeof_impl.register(Kernel)
        def _typeof_kernel(val, c):   # a kernel calling a Kernel calls its dispatcher
            return val.dispatcher._numba_type_

        _numba = numba
        for fn in _on_numba_load:
            fn()
        _on_numba_load.clear()
    return _numba


class Kernel:
    """A kernel run from its compiled entries (`entries`: args_key -> function) and, for other
    argument types, from its numba dispatcher, made on first use."""

    def __init__(self, py_func, entries: dict):
        self.py_func = py_func
        self.entries = entries
        self._dispatcher = None
        self.missed: set = set()
        self.__name__, self.__qualname__ = py_func.__name__, py_func.__qualname__
        self.__module__, self.__doc__ = py_func.__module__, py_func.__doc__

    @property
    def dispatcher(self):
        if self._dispatcher is None:
            self._dispatcher = _dispatcher(self.py_func, self.py_func in _INLINE)
        return self._dispatcher

    def __call__(self, *args):
        key = args_key(args)
        f = self.entries.get(key)
        if f is not None:
            return f(*args)
        if RECORDED is not None:   # the types now: a caller may change a flag after the call
            RECORDED.setdefault(self, {})[key] = tuple(map(self.dispatcher.typeof_pyval, args))
        elif key not in self.missed:
            self.missed.add(key)
            MISSED.append(f"{kernel_id(self.py_func)}({key})")
        return self.dispatcher(*args)


def kernel_id(py_func) -> str:
    return f"{py_func.__module__}.{py_func.__qualname__}"


def _manifest() -> dict | None:
    """The compiled module's manifest, if one was built for these sources and this machine."""
    try:
        with open(AOT_MANIFEST) as f:
            manifest = json.load(f)
        return manifest if manifest["build"] == build_tag() else None
    except (OSError, ValueError, KeyError, TypeError):
        return None


def aot_built() -> bool:
    """Whether the compiled module for these sources and this machine is in the cache."""
    return _manifest() is not None


def _load_aot():
    """The compiled module's entries by kernel id, or None (none built for these sources or
    for this machine, turned off, or it will not load)."""
    manifest = None if os.environ.get(AOT_ENV) in ("0", "record") else _manifest()
    if manifest is None:
        return None
    try:
        path = os.path.join(CACHE_DIR, manifest["file"])
        loader = importlib.machinery.ExtensionFileLoader(AOT_MODULE, path)
        spec = importlib.util.spec_from_file_location(AOT_MODULE, path, loader=loader)
        module = importlib.util.module_from_spec(spec)
        loader.exec_module(module)
        return {kid: {key: getattr(module, name) for key, name in entries.items()}
                for kid, entries in manifest["kernels"].items()}
    except (OSError, ImportError, ValueError, KeyError, AttributeError):
        return None


_AOT = _load_aot()
AOT_LOADED = _AOT is not None


# The qualname suffix of a kernel's version for calls from other kernels (numba names its
# cache files after the qualname: the two versions must not share them)
IN_KERNELS = "__in_kernels"
_ENTRY_CLASS = None


def _by_types(d):
    """d, whose calls from other kernels are typed by their arguments' types alone."""
    from numba.core import errors, types
    by_value = d.get_call_template

    def get_call_template(args, kws):
        plain = tuple(map(types.unliteral, args))
        if plain != tuple(args):
            try:
                return by_value(plain, {k: types.unliteral(v) for k, v in kws.items()})
            except errors.TypingError:
                pass
        return by_value(args, kws)

    d.get_call_template = get_call_template
    return d


def _entry_class():
    """numba's CPU dispatcher, except that a kernel calling it calls its version without
    the CPython and C-function wrappers (`in_kernels`)."""
    global _ENTRY_CLASS
    if _ENTRY_CLASS is None:
        from numba.core import registry, types

        class Entry(registry.CPUDispatcher):
            @property
            def _numba_type_(self):   # how numba types this object where a kernel names it
                return types.Dispatcher(self.in_kernels())

            def in_kernels(self):
                inner = self.__dict__.get("_in_kernels")
                if inner is None:
                    f = self.py_func
                    g = type(f)(f.__code__, f.__globals__, f.__name__, f.__defaults__,
                                f.__closure__)
                    g.__kwdefaults__, g.__doc__ = f.__kwdefaults__, f.__doc__
                    g.__qualname__ = f.__qualname__ + IN_KERNELS
                    inline = self.targetoptions.get("inline", "never")
                    inner = self._in_kernels = _by_types(_numba.njit(
                        **OPTIONS, no_cpython_wrapper=True, inline=inline)(g))
                    module = sys.modules.get(f.__module__)
                    named = getattr(module, f.__name__, None)
                    if inline == "never" and getattr(named, "_dispatcher", named) is self:
                        inner.__class__ = InKernels   # reloadable by name: may be shared
                return inner

        class InKernels(registry.CPUDispatcher):
            """A kernel's version for calls from kernels: a big one is called by symbol
            (tilerast.jit_link)."""

            def add_overload(self, cres):
                super().add_overload(cres)
                jit_link.mark_shared(cres, self.py_func, self.py_func.__name__)

        _ENTRY_CLASS = Entry
    return _ENTRY_CLASS


def _dispatcher(py_func, inline: bool = False):
    """The numba dispatcher of a kernel, for calls from Python; a kernel that calls it calls
    another version of it, compiled without the wrappers that let Python call it (turning
    Python objects into numba's values and back: on an empty cache they were an eighth of the
    compile), so a kernel called from both compiles twice. A call from another kernel with a
    constant argument (`f(a, 0)`) is typed Literal[int](0), and numba would compile the
    callee (and its call tree) once per constant and once more for a variable there: typed
    by the types alone, one version serves them all (a kernel whose typing needs the values
    still gets them)."""
    numba = load_numba()
    d = numba.njit(**OPTIONS, inline="always" if inline else "never")(py_func)
    d.__class__ = _entry_class()
    return _by_types(d)


def njit(py_func):
    if _AOT is not None or RECORDED is not None:
        return Kernel(py_func, (_AOT or {}).get(kernel_id(py_func), {}))
    return _dispatcher(py_func, py_func in _INLINE)


_INLINE: set = set()


def njit_inline(py_func):
    """`@njit` for a helper that kernels call: numba compiles its body into each caller's
    (inline="always", on numba's IR before typing) instead of compiling it on its own and
    then linking, re-optimising and re-emitting its machine code in every caller above it.
    For helpers with one caller, or small ones: each call site is a copy."""
    _INLINE.add(py_func)
    return njit(py_func)


if _AOT is None and RECORDED is None:
    load_numba()
