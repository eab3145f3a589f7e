"""Where compiled kernels are kept: the cache folder for these kernel sources, and its key.

Input: the packages in KERNEL_PACKAGES as installed (found by name, nothing is imported).
Output: `memo_hashes(package_roots(), base())`, the sources hash and the tooling hash, and
`cache_dir(sources_hash)`, the folder numba's cache and the compiled module go in
(tilerast.jit computes both once a process).

The cache lives in a folder named after a hash of the kernel sources (keyed_files: every
backend module, every module of the packages in KERNEL_PACKAGES, subpackages included, that
defines a kernel, and the modules those import), under NUMBA_CACHE_DIR when it is set, else
under the user's cache folder (~/.cache/tilerast), which keeps the newest KEEP_CACHES such
folders. numba checks only the timestamp of a kernel's own file, so a kernel that inlines a
changed function or constant from another module would otherwise keep running the old code;
a new hash starts a fresh cache. Reading every module for the hash would cost each start
~25 ms, so the hash is kept in the cache base per stat fingerprint of the modules
(memo_hashes): a start stats the modules and reads one small file. A cache under the shared
temp folder (when the home one is not writable) is this user's own, made 0700 and checked:
it holds native code.

The tooling (this module, tilerast.jit, tilerast.aot) is in no key of numba's cache (OPTIONS
is keyed on its own); its code keys the compiled module instead (tooling_hash, part of
tilerast.jit.build_tag).
"""
from __future__ import annotations

import importlib.util
import os
import stat
import zlib
from pathlib import Path

# hashlib (OpenSSL), re, shutil and tempfile are imported where they are used: a process
# that finds its hashes memoized (memo_hashes) needs none of them

# numba's options for every kernel (tilerast.jit's decorator, tilerast.aot's compile): in
# the key, as they change the machine code
# no C-function wrapper: no kernel is passed as a first-class function or called through a
# C pointer, and that wrapper was compiled for every kernel (3 % of a first render's compile)
OPTIONS = dict(cache=True, nogil=True, fastmath=False, error_model="numpy",
               no_cfunc_wrapper=True)
# The packages whose modules define kernels or hold what kernels freeze (constants, enums),
# found by name (nothing is imported): this one, and the SVG frontend if it is installed.
KERNEL_PACKAGES = ("tilerast", "frontend")
# the modules that make and load the compiled module, not kernels: a change to them is a new
# compiled module (build_tag), not a new numba cache
TOOLING = ("jit.py", "aot.py", "kernel_cache.py")
_BACKEND = Path(__file__).resolve().parent
# `from .x import`, `from ..x.y import`, `from frontend.x import`, `import tilerast.x`
_IMPORT = rb"^[ \t]*(?:from[ \t]+(\.*[\w.]*)[ \t]+import|import[ \t]+([\w.]+))"
# how many kernels-<hash> folders a cache keeps (the newest): a few checkouts or branches
# switched between keep their compiled kernels, and old ones do not pile up
KEEP_CACHES = 4


def package_roots() -> list[Path]:
    """The folders of the KERNEL_PACKAGES that are installed, the backend first."""
    roots = []
    for name in KERNEL_PACKAGES:
        try:
            spec = importlib.util.find_spec(name)
        except (ImportError, ValueError):
            spec = None
        if spec is not None and spec.submodule_search_locations:
            roots.append(Path(list(spec.submodule_search_locations)[0]).resolve())
    return roots


def keyed_files(roots: list[Path]) -> list[Path]:
    """The sources the kernel cache is keyed on: every module of the backend but the
    tooling (kernels freeze the constants of any of them), every module below the other
    roots (roots[0] is the backend) that defines a kernel, and, transitively, the project
    modules those import (the tooling, which kernel modules import for `njit`, but whose
    OPTIONS are keyed on their own, left out)."""
    import re
    files = {f: f.read_bytes() for root in roots for f in sorted(root.rglob("*.py"))}
    backend = roots[0]
    tooling = {backend / name for name in TOOLING}
    keyed = {f for f in files if backend in f.parents and f not in tooling} | \
            {f for f, text in files.items() if b"njit" in text and f not in tooling}
    by_module = {}
    for root in roots:
        for f in files:
            if root in f.parents:
                parts = f.relative_to(root.parent).with_suffix("").parts
                by_module[".".join(parts[:-1] if parts[-1] == "__init__" else parts)] = f
    todo = list(keyed)
    while todo:
        f = todo.pop()
        package = ".".join(f.relative_to(next(r for r in roots if r in f.parents).parent)
                           .parent.parts)
        for rel, plain in re.findall(_IMPORT, files[f], re.MULTILINE):
            name = (rel or plain).decode()
            if name.startswith("."):
                dots = len(name) - len(name.lstrip("."))
                up = package.split(".")[:len(package.split(".")) - (dots - 1)]
                name = ".".join(up + [name.lstrip(".")] if name.lstrip(".") else up)
            while name and name not in by_module:
                name = name.rpartition(".")[0]
            g = by_module.get(name)
            if g is not None and g not in keyed and g not in tooling:
                keyed.add(g)
                todo.append(g)
    return sorted(keyed)


def sources_hash(roots: list[Path]) -> str:
    import hashlib
    h = hashlib.sha256(repr(sorted(OPTIONS.items())).encode())
    for f in keyed_files(roots):   # named from its package: the same key in any checkout
        root = next(r for r in roots if r in f.parents)
        h.update(f.relative_to(root.parent).as_posix().encode())
        h.update(f.read_bytes())
    return h.hexdigest()[:16]


def tooling_hash() -> str:
    """The tooling's code: what a compiled module's entries are keyed by."""
    import hashlib
    return hashlib.sha256(b"".join((_BACKEND / f).read_bytes() for f in TOOLING)) \
        .hexdigest()[:12]


def base() -> str:
    """Where the kernel caches go: NUMBA_CACHE_DIR, else the user's cache folder."""
    return os.environ.get("NUMBA_CACHE_DIR") or os.path.join(
        os.environ.get("XDG_CACHE_HOME") or os.path.expanduser("~/.cache"), "tilerast")


def _fingerprint(roots: list[Path]) -> bytes:
    """The path, size and modification time of every module under the roots: what the
    hashes are computed from, found with one stat a file instead of reading them all."""
    lines, todo = [], [str(r) for r in roots]
    while todo:
        with os.scandir(todo.pop()) as entries:
            for e in entries:
                if e.name.endswith(".py") and e.is_file():
                    st = e.stat()
                    lines.append(f"{e.path} {st.st_size} {st.st_mtime_ns}")
                elif e.is_dir() and e.name != "__pycache__":
                    todo.append(e.path)
    return "\n".join(sorted(lines)).encode()


# how many memos of (sources hash, tooling hash) a cache base keeps: one a checkout state
KEEP_MEMOS = 16


def memo_hashes(roots: list[Path], folder: str) -> tuple[str, str]:
    """(sources_hash, tooling_hash) of the roots. Hashing reads and parses every module
    (~25 ms, a tenth of a small render's start-up), so the pair is kept in the cache base in a
    file named after the modules' fingerprint, and recomputed only when a module was added,
    removed or written since. Where folder cannot be written it is computed every time."""
    fp = _fingerprint(roots)
    memo = os.path.join(folder, f"sources-{zlib.crc32(fp):08x}{zlib.adler32(fp):08x}")
    try:
        with open(memo) as f:
            sources, tooling = f.read().split()
        if len(sources) == 16 and len(tooling) == 12:
            return sources, tooling
    except (OSError, ValueError):
        pass
    sources, tooling = sources_hash(roots), tooling_hash()
    try:
        os.makedirs(folder, exist_ok=True)
        tmp = f"{memo}.{os.getpid()}.tmp"
        with open(tmp, "w") as f:
            f.write(f"{sources} {tooling}\n")
        os.replace(tmp, memo)   # a reader sees the whole memo or none
        old = sorted((e for e in os.scandir(folder) if e.name.startswith("sources-")
                      and not e.name.endswith(".tmp")),
                     key=lambda e: e.stat().st_mtime, reverse=True)
        for e in old[KEEP_MEMOS:]:
            os.unlink(e.path)
    except OSError:
        pass
    return sources, tooling


def _private_dir(path: str) -> bool:
    """Make `path` (a folder only this user may write), or check that it is one: native code
    is loaded from the kernel cache, so a folder another user could write must not hold it."""
    try:
        os.mkdir(path, 0o700)
    except FileExistsError:
        pass
    except OSError:
        return False
    st = os.lstat(path)
    return stat.S_ISDIR(st.st_mode) and st.st_uid == os.getuid() and not st.st_mode & 0o022


def _prune(base_dir: str, keep: str) -> None:
    """Remove the kernels-<hash> folders of base_dir but the KEEP_CACHES newest (and `keep`)."""
    import re
    import shutil
    try:
        old = [e for e in os.scandir(base_dir)
               if re.fullmatch(r"kernels-[0-9a-f]{16}", e.name)
               and e.is_dir(follow_symlinks=False) and e.path != keep]
        old.sort(key=lambda e: e.stat(follow_symlinks=False).st_mtime, reverse=True)
        for e in old[KEEP_CACHES - 1:]:
            shutil.rmtree(e.path, ignore_errors=True)
    except OSError:
        pass


# the name of a cache made for one process (nothing else could be written): what is compiled
# into it goes with the process
PROCESS_CACHE_PREFIX = "tilerast-kernels-"


def cache_dir(key: str, base_dir: str | None = None) -> str:
    """The kernel cache folder for the sources hash `key`: under NUMBA_CACHE_DIR when it is
    set, else under the user's cache folder; when that cannot be written, a folder of this
    user's own under the system temp folder (made 0700, its owner and mode checked: the
    compiled module is native code), else a fresh private one for this process."""
    if base_dir is None:
        base_dir = base()
    path = os.path.join(base_dir, "kernels-" + key)
    try:
        os.makedirs(base_dir, exist_ok=True)
        made = not os.path.isdir(path)
        os.makedirs(path, exist_ok=True)
        if made:
            _prune(base_dir, path)
        return path
    except OSError:
        pass
    import tempfile
    shared = os.path.join(tempfile.gettempdir(), f"tilerast-{os.getuid()}")
    path = os.path.join(shared, "kernels-" + key)
    if _private_dir(shared) and _private_dir(path):
        return path
    return tempfile.mkdtemp(prefix=PROCESS_CACHE_PREFIX)   # 0700, new: nothing planted


