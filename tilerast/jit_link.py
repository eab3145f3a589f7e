"""Big kernels called from other kernels are linked by symbol, not compiled again into each.

Input: `install()` once numba is imported (tilerast.jit.load_numba), and `mark_shared(cres,
kernel)` on each compile or cache load of a kernel's version for calls from other kernels
(install does nothing on a numba version outside TESTED_NUMBA).
Output: numba's JIT code libraries, as numba makes them, except that a caller of a big kernel
calls its machine code through its symbol where numba linked the callee's whole optimised
module into the caller and ran LLVM's module passes and code generation over it again, at
every level of the call tree (the tile kernel re-optimised and re-emitted raster_path,
resolve_tile and cover_draw's trees: on an empty cache LLVM was 40 % of a first render's
compile, bench/RESULTS.md).

Only kernels too big for LLVM to inline (SHARED_MIN_INSTRUCTIONS) are shared: a small callee
is still linked, so LLVM can inline it as before, and a shared one was never inlined, so the
machine code each kernel runs is the same as with numba's linking. The pixels do not depend
on it either way: fastmath is off, and inlining keeps IEEE arithmetic.

The compiled module (tilerast.aot, numba.pycc) and any other library that links a shared
kernel's module the usual way get it whole, its shared callees linked in again
(`_get_module_for_linking`), as numba's cache stores it.

A caller loaded from numba's cache carries, among its reload steps (numba runs them before
loading the machine code), one per shared callee: compile or load that callee, and give its
address under the symbol the caller was compiled against (`SharedRef`), so a callee cached
again in another compile (a new numba id in its symbol, same sources: the cache folder is
keyed by them) still serves.
"""
from __future__ import annotations

import importlib

# A callee with more LLVM instructions than this, optimised, is called by symbol. LLVM's
# inliner at -O3 gives up at a cost of 250 (about 5 per instruction) plus bonuses for
# constant arguments: at 400 instructions no call site was inlined.
SHARED_MIN_INSTRUCTIONS = 400

# numba versions whose code-library internals this module was written and tested against
# (JITCodeLibrary's _reload_init, _shared_module, _get_module_for_linking): on any other,
# numba links every callee itself, as it does without this module
TESTED_NUMBA = ("0.68",)

_installed = False


def supported() -> bool:
    import numba
    return ".".join(numba.__version__.split(".")[:2]) in TESTED_NUMBA


class SharedRef:
    """A shared kernel's version for calls from kernels, for one signature, as a caller
    compiled against it names it: a reload step of that caller, which numba pickles."""

    def __init__(self, module: str, name: str, argtypes: tuple, symbol: str):
        self.module, self.name, self.argtypes, self.symbol = module, name, argtypes, symbol

    def _key(self):
        return (self.module, self.name, self.argtypes, self.symbol)

    def __eq__(self, other):
        return isinstance(other, SharedRef) and self._key() == other._key()

    def __hash__(self):
        return hash(self._key())

    def __call__(self):
        from llvmlite import binding as ll
        kernel = getattr(importlib.import_module(self.module), self.name)
        entry = getattr(kernel, "dispatcher", kernel)   # a tilerast.jit.Kernel's numba side
        inner = entry.in_kernels()
        inner.compile(self.argtypes)
        cres = inner.overloads[self.argtypes]
        ll.add_symbol(self.symbol, cres.library.get_pointer_to_function(
            cres.fndesc.mangled_name))


def mark_shared(cres, py_func, name: str) -> None:
    """Called by tilerast.jit with each compile result of a kernel's version for calls from
    other kernels (py_func, module attribute `name`): a big one is called by symbol."""
    library = cres.library
    symbol = cres.fndesc.mangled_name
    size = getattr(library, "instructions", None)   # a library made before install(): none
    if size is not None and library.shared_ref is None and \
            size(symbol) > SHARED_MIN_INSTRUCTIONS:
        library.shared_ref = SharedRef(py_func.__module__, name, tuple(cres.signature.args),
                                       symbol)


def install() -> None:
    """Make numba's JIT code generator build its libraries as `_library_class` below."""
    global _installed
    if _installed or not supported():
        return
    from numba.core import codegen, registry

    class SharedLinkingLibrary(codegen.JITCodeLibrary):
        def __init__(self, *args, **kwargs):
            super().__init__(*args, **kwargs)
            self.shared_deps = []
            self.shared_ref = None

        def instructions(self, symbol: str) -> int:
            """The instructions of function `symbol`, optimised (0 if it is not here); a
            library loaded from numba's cache has it in its module for linking."""
            module = self._shared_module or self._final_module
            try:
                fn = module.get_function(symbol)
            except NameError:
                return 0
            return sum(1 for block in fn.blocks for _ in block.instructions)

        def reload_steps(self) -> set:
            return self._reload_init

        def add_linking_library(self, library):
            ref = getattr(library, "shared_ref", None)
            if ref is None:
                return super().add_linking_library(library)
            # called by symbol (a shared library is finalized: its compile result exists):
            # the caller's declaration of it stays one, and a cached caller reloads it first
            # (and, through its reload steps, what it calls by symbol)
            if library not in self.shared_deps:
                self.shared_deps.append(library)
                self._reload_init.update(library.reload_steps())
                self._reload_init.add(ref)

        def _get_module_for_linking(self):
            if self._shared_module is None and self.shared_deps:
                whole = super()._get_module_for_linking().clone()
                for library in self.shared_deps:
                    whole.link_in(library._get_module_for_linking(), preserve=True)
                self._shared_module = whole
            return super()._get_module_for_linking()

    registry.cpu_target.target_context.codegen()._library_class = SharedLinkingLibrary
    _installed = True
