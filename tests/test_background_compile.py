"""The kernels compiled ahead of time without anyone asking (tilerast.aot.start_background_build):

- a render on numba's JIT starts the compile after it has written its output, and says so in
  one line; a render on compiled kernels, or with TILERAST_BACKGROUND_COMPILE=0 (as this
  suite runs) or TILERAST_AOT=0, starts none;
- the compile runs detached, at the lowest priority, its output in a log whose lock it holds:
  while it runs no second one starts, once it has ended (even failed) none starts again for
  the same build, and one that was killed before it ended is started again.

The compiles started here fail at once for want of a C compiler (CC=/nonexistent/cc): the
machinery is the same as a real compile's, without its minutes.
"""
from __future__ import annotations

import fcntl
import os
import tempfile
import time
from pathlib import Path

import pytest

from frontend import cli
from tilerast import aot, jit, kernel_cache

RECT = '<svg xmlns="http://www.w3.org/2000/svg" width="4" height="4"><rect width="3" ' \
       'height="3" fill="#369"/></svg>'


@pytest.fixture
def cache(tmp_path, monkeypatch) -> Path:
    """A kernel cache of its own (this process's and the compile's), background compiles on."""
    base = tmp_path / "cache"
    monkeypatch.setenv("NUMBA_CACHE_DIR", str(base))
    monkeypatch.setattr(jit, "CACHE_DIR", kernel_cache.cache_dir(jit.SOURCES_HASH, str(base)))
    monkeypatch.delenv("TILERAST_AOT", raising=False)
    monkeypatch.setenv(aot.BACKGROUND_ENV, "1")
    monkeypatch.setenv("CC", "/nonexistent/cc")
    return Path(jit.CACHE_DIR)


def _unlocked(log: Path) -> bool:
    with open(log, "rb") as f:
        try:
            fcntl.flock(f, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except OSError:
            return False
        fcntl.flock(f, fcntl.LOCK_UN)
        return True


def _ended(log: Path) -> list[str]:
    """The log's lines once the compile has said it ended and its processes are gone."""
    deadline = time.monotonic() + 600   # a hang guard: the compile's process imports numba
    while time.monotonic() < deadline:
        lines = log.read_text().splitlines()
        if lines and lines[-1].startswith("tilerast: the background compile ended") \
                and _unlocked(log):
            return lines
        time.sleep(0.2)
    raise AssertionError(f"the background compile did not end: {log.read_text()!r}")


def test_the_compile_starts_once_a_build_and_again_after_a_kill(cache):
    log = Path(aot.background_log())
    assert aot.start_background_build("frontend.precompile")
    assert not aot.start_background_build("frontend.precompile")   # running: its lock
    lines = _ended(log)
    assert lines[0].startswith("tilerast: compiling the kernels ahead of time in the background")
    assert "tilerast: error: cannot compile the kernels ahead of time: no working C compiler " \
           "(/nonexistent/cc); install gcc or clang" in lines
    assert lines[-1] == "tilerast: the background compile ended with exit status 1"
    assert not aot.start_background_build("frontend.precompile")   # ended: once a build
    log.write_text(lines[0] + "\n")   # a compile killed before it ended, its lock gone
    assert aot.start_background_build("frontend.precompile")
    assert _ended(log)[-1] == "tilerast: the background compile ended with exit status 1"


@pytest.mark.parametrize("env", [{aot.BACKGROUND_ENV: "0"}, {"TILERAST_AOT": "0"},
                                 {"NUMBA_DISABLE_JIT": "1"}])
def test_a_compile_turned_off_is_not_started(cache, monkeypatch, env):
    for k, v in env.items():
        monkeypatch.setenv(k, v)
    assert not aot.start_background_build("frontend.precompile")
    assert not os.path.exists(aot.background_log())


def test_compiled_kernels_start_no_compile(cache, monkeypatch):
    monkeypatch.setattr(jit, "AOT_LOADED", True)
    assert not aot.start_background_build("frontend.precompile")
    assert not os.path.exists(aot.background_log())


def test_a_cache_of_this_process_alone_starts_no_compile(tmp_path, monkeypatch):
    """Where no cache folder could be written, each process has its own (the last resort of
    kernel_cache.cache_dir): a compile into it would be lost, and started again by every
    render."""
    monkeypatch.delenv("TILERAST_AOT", raising=False)
    monkeypatch.setenv(aot.BACKGROUND_ENV, "1")
    blocked = tmp_path / "a-file"
    blocked.write_text("")
    monkeypatch.setattr(tempfile, "tempdir", str(tmp_path))
    monkeypatch.setattr(kernel_cache, "_private_dir", lambda path: False)   # no shared one either
    monkeypatch.setattr(jit, "CACHE_DIR",
                        kernel_cache.cache_dir(jit.SOURCES_HASH, str(blocked / "cache")))
    assert os.path.basename(jit.CACHE_DIR).startswith(kernel_cache.PROCESS_CACHE_PREFIX)
    assert not aot.start_background_build("frontend.precompile")
    assert not os.path.exists(aot.background_log())


def test_a_render_on_numba_starts_it_after_writing_its_output(cache, tmp_path, monkeypatch,
                                                              capsys):
    svg, out = tmp_path / "r.svg", tmp_path / "r.png"
    svg.write_text(RECT)
    seen = []
    real = aot.start_background_build

    def start(module):
        seen.append((module, out.exists()))
        return real(module)

    monkeypatch.setattr(aot, "start_background_build", start)
    assert cli.main(["render", str(svg), "-o", str(out), "--workers", "1"]) == 0
    assert seen == [("frontend.precompile", True)]
    err = capsys.readouterr().err.splitlines()
    assert err[-1].startswith("tilerast: compiling the kernels ahead of time in the background")
    _ended(Path(aot.background_log()))
    assert cli.main(["render", str(svg), "-o", str(out), "--quiet"]) == 0   # once
    assert "in the background" not in capsys.readouterr().err
