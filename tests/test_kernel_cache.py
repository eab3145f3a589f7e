"""The kernel cache (tilerast.kernel_cache, as tilerast.jit uses it): what its key covers, where
it lives, what it keeps.

- the key changes with every module that defines a kernel, in any subpackage, and with the
  modules those import (a kernel freezes their constants and inlines their functions), and
  stays with a module no kernel reads (the command line, and the tooling that compiles and
  loads kernels: tilerast.jit, whose options are keyed on their own, and tilerast.aot);
- a cache under the shared temp folder is this user's own: a folder planted there by someone
  else (another owner, or writable by others) is not used;
- making a new kernels-<hash> folder removes all but the newest few.
"""
from __future__ import annotations

import os
import shutil
import tempfile
from pathlib import Path

import pytest

from tilerast import jit, kernel_cache

REPO = Path(__file__).resolve().parents[1]


@pytest.fixture(scope="module")
def copy(tmp_path_factory) -> list[Path]:
    """A copy of the packages, to edit."""
    root = tmp_path_factory.mktemp("src")
    for name in kernel_cache.KERNEL_PACKAGES:
        shutil.copytree(REPO / name, root / name, ignore=shutil.ignore_patterns("__pycache__"))
    return [root / name for name in kernel_cache.KERNEL_PACKAGES]


def _edited(path: Path, roots: list[Path]) -> str:
    text = path.read_bytes()
    path.write_bytes(text + b"\n# an edit\n")
    try:
        return kernel_cache.sources_hash(roots)
    finally:
        path.write_bytes(text)


def test_the_key_is_the_same_in_any_checkout(copy):
    assert kernel_cache.sources_hash(copy) == jit.SOURCES_HASH


def test_every_kernel_module_and_what_it_imports_changes_the_key(copy):
    before = kernel_cache.sources_hash(copy)
    rel = {f.relative_to(copy[0].parent).as_posix() for f in kernel_cache.keyed_files(copy)}
    tooling = {copy[0] / name for name in kernel_cache.TOOLING}   # jit.py names njit
    kernels = {f.relative_to(copy[0].parent).as_posix() for root in copy
               for f in root.rglob("*.py") if b"njit" in f.read_bytes() and f not in tooling}
    # a kernel under a subpackage (the base64 decoder), and what a kernel freezes: the
    # frontend's enums (frontend.scene) and the backend's limits
    assert {"frontend/svg/b64decode.py", "frontend/scene.py", "tilerast/limits.py"} <= rel
    assert kernels <= rel
    for name in sorted(rel):
        assert _edited(copy[0].parent / name, copy) != before, name
    assert kernel_cache.sources_hash(copy) == before


def test_a_module_no_kernel_reads_leaves_the_key(copy):
    before = kernel_cache.sources_hash(copy)
    for name in ("frontend/cli.py", "frontend/viewer.py", "tilerast/aot.py", "tilerast/jit.py"):
        assert _edited(copy[0].parent / name, copy) == before, name


def _planted(tmp_path, monkeypatch, mode: int, owner: int | None) -> tuple[str, Path]:
    monkeypatch.setattr(tempfile, "tempdir", str(tmp_path))
    shared = tmp_path / f"tilerast-{os.getuid()}"
    shared.mkdir()
    os.chmod(shared, mode)
    if owner is not None:
        os.chown(shared, owner, -1)
    blocked = tmp_path / "a-file"
    blocked.write_text("")   # a cache base that cannot be made, even by root
    return kernel_cache.cache_dir(jit.SOURCES_HASH, str(blocked / "cache")), shared


def test_a_private_temp_cache_is_used(tmp_path, monkeypatch):
    path, shared = _planted(tmp_path, monkeypatch, 0o700, None)
    assert Path(path).parent == shared and Path(path).is_dir()
    assert os.stat(path).st_mode & 0o777 == 0o700


def test_a_temp_cache_others_may_write_is_not_used(tmp_path, monkeypatch):
    path, shared = _planted(tmp_path, monkeypatch, 0o777, None)
    assert shared not in Path(path).parents
    assert os.stat(path).st_mode & 0o777 == 0o700 and os.stat(path).st_uid == os.getuid()


@pytest.mark.skipif(os.getuid() != 0, reason="only root can give a folder to another user")
def test_a_temp_cache_someone_else_owns_is_not_used(tmp_path, monkeypatch):
    path, shared = _planted(tmp_path, monkeypatch, 0o700, os.getuid() + 4321)
    assert shared not in Path(path).parents


def test_a_new_cache_prunes_all_but_the_newest(tmp_path):
    base = tmp_path / "cache"
    base.mkdir()
    names = [f"kernels-{i:016x}" for i in range(7)]
    for i, name in enumerate(names):
        (base / name).mkdir()
        os.utime(base / name, (1_000_000 + i, 1_000_000 + i))
    (base / "kernels-other").mkdir()   # not a cache folder's name: left alone
    path = kernel_cache.cache_dir(jit.SOURCES_HASH, str(base))
    kept = sorted(p.name for p in base.iterdir())
    assert kept == sorted(names[-(kernel_cache.KEEP_CACHES - 1):] + ["kernels-other",
                                                           Path(path).name])
    kernel_cache.cache_dir(jit.SOURCES_HASH, str(base))   # the folder exists now: nothing more goes
    assert sorted(p.name for p in base.iterdir()) == kept


def test_the_memoized_hashes_follow_every_edit(copy, tmp_path):
    """memo_hashes keeps (sources hash, tooling hash) per fingerprint of the modules' sizes and
    times; an edited, added or removed module is a new fingerprint, so hashed anew."""
    base = str(tmp_path / "memo")
    first = kernel_cache.memo_hashes(copy, base)
    assert first == (kernel_cache.sources_hash(copy), kernel_cache.tooling_hash())
    assert kernel_cache.memo_hashes(copy, base) == first and len(os.listdir(base)) == 1
    kernel = copy[0] / "raster_tri.py"
    text = kernel.read_bytes()
    try:
        kernel.write_bytes(text.replace(b"M_TOUCHED = 0", b"M_TOUCHED = 9"))   # the same size
        os.utime(kernel, ns=(os.stat(kernel).st_atime_ns, os.stat(kernel).st_mtime_ns + 1))
        edited = kernel_cache.memo_hashes(copy, base)
        assert edited[0] == kernel_cache.sources_hash(copy) != first[0]
    finally:
        kernel.write_bytes(text)
    added = copy[1] / "svg" / "new_kernel.py"
    added.write_text("from tilerast.jit import njit\n")
    try:
        again = kernel_cache.memo_hashes(copy, base)[0]
        assert again == kernel_cache.sources_hash(copy) != first[0]
    finally:
        added.unlink()
    assert kernel_cache.memo_hashes(copy, base) == first
