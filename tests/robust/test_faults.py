"""Faults: a render worker killed mid-frame, Ctrl-C to the command, the command itself killed,
and a PNG write that fails. In every case the command ends within seconds with one line and
the right status, no process of its group is left, /dev/shm is as before, and an existing
output file is untouched (the PNG goes to a temporary file that is renamed into place)."""
from __future__ import annotations

import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest

from frontend import cli

from .helpers import REPO

OLD_BYTES = b"an existing output that a failed render must not touch"


def _big_scene(path: Path) -> None:
    """Enough translucent circles that a 2400 x 2400 frame at 8 x 8 samples takes seconds."""
    rng = np.random.default_rng(3)
    body = "".join('<circle cx="%.1f" cy="%.1f" r="%.1f" fill="#%06x" fill-opacity="0.4"/>'
                   % (x, y, r, c) for x, y, r, c in zip(rng.uniform(0, 600, 3000),
                                                        rng.uniform(0, 600, 3000),
                                                        rng.uniform(5, 60, 3000),
                                                        rng.integers(0, 1 << 24, 3000)))
    path.write_text('<svg xmlns="http://www.w3.org/2000/svg" width="600" height="600">%s</svg>'
                    % body)


def _as_a_shell_starts_a_job() -> None:
    """In the child before exec: SIGINT at its default, unblocked, as a shell starts a
    foreground job. A process of a parallel test run may hold it ignored or blocked, and an
    exec'd child inherits both; Python then installs no Ctrl-C handler at all."""
    signal.signal(signal.SIGINT, signal.SIG_DFL)
    signal.pthread_sigmask(signal.SIG_UNBLOCK, {signal.SIGINT})


def _stat(pid) -> list[str] | None:
    """Fields of /proc/PID/stat after the command name (state first), or None if it is gone."""
    try:
        return Path("/proc", str(pid), "stat").read_text().rsplit(")", 1)[1].split()
    except OSError:
        return None


def _group(pgid: int) -> list[int]:
    """Pids of live (not zombie) processes in process group pgid."""
    out = []
    for d in os.listdir("/proc"):
        fields = _stat(d) if d.isdigit() else None
        if fields is not None and int(fields[2]) == pgid and fields[0] != "Z":
            out.append(int(d))
    return out


def _states(pgid: int) -> str:
    """Each live process of group pgid: pid, state, kernel wait channel and threads."""
    out = []
    for pid in _group(pgid):
        fields = _stat(pid)
        try:
            wchan = Path("/proc", str(pid), "wchan").read_text()
        except OSError:
            continue
        if fields is not None:
            out.append(f"{pid} {fields[0]} {wchan} threads={fields[17]}")
    return "; ".join(out) or "none"


def _children(pid: int) -> list[int]:
    try:
        text = Path(f"/proc/{pid}/task/{pid}/children").read_text()
    except OSError:
        return []
    return [int(c) for c in text.split()]


@pytest.fixture
def job(tmp_path, kernel_cache):
    # the kernels compiled and cached first (kernel_cache): the fault must strike while the
    # workers render, not while a cold parent compiles
    svg = tmp_path / "big.svg"
    _big_scene(svg)
    out = tmp_path / "out.png"
    out.write_bytes(OLD_BYTES)
    shm = sorted(os.listdir("/dev/shm")) if os.path.isdir("/dev/shm") else []
    proc = subprocess.Popen([sys.executable, "-m", "frontend.cli", "render", str(svg), "-o",
                             str(out), "--width", "2400", "--sample-rate", "8", "--workers", "2"],
                            cwd=REPO, stderr=subprocess.PIPE, text=True, start_new_session=True,
                            preexec_fn=_as_a_shell_starts_a_job)
    yield proc, out, shm
    if proc.poll() is None:
        os.killpg(proc.pid, signal.SIGKILL)
        proc.wait()


# A hang guard, not a speed test (bench/ measures it): the command exits 0.07-0.08 s after a
# Ctrl-C or a dead worker; one still running 5 s later has hung.
HANG_GUARD = 5.0


def _wait_for_workers(proc, count: int = 2, timeout: float = 60.0) -> list[int]:
    end = time.monotonic() + timeout
    while time.monotonic() < end:
        kids = _children(proc.pid)
        if len(kids) >= count:
            time.sleep(0.3)   # let them take their first tiles
            return kids
        if proc.poll() is not None:
            break
        time.sleep(0.05)
    pytest.fail("the render finished or stalled before its workers started: %s"
                % (proc.stderr.read() if proc.poll() is not None else "no workers"))


def _shm_left(before: list, wait: float = 5.0) -> list[str]:
    """Names in /dev/shm that were not there before and stay. Other processes of a parallel
    run (a Dask cluster starting, a pool's lock) make named semaphores that they unlink a
    moment later, so a new name must outlast `wait` seconds to count as left behind."""
    deadline = time.monotonic() + wait
    while True:
        now = set(os.listdir("/dev/shm")) if os.path.isdir("/dev/shm") else set()
        extra = sorted(now - set(before))
        if not extra or time.monotonic() > deadline:
            return extra
        time.sleep(0.1)


def _finish(proc, out: Path, shm: list, seconds: float = 10.0) -> tuple[int, str, float]:
    t = time.monotonic()
    try:
        _, err = proc.communicate(timeout=seconds)
    except subprocess.TimeoutExpired:
        pytest.fail("the command did not exit within %.0f s; its processes: %s"
                    % (seconds, _states(proc.pid)))
    took = time.monotonic() - t
    time.sleep(0.2)   # PDEATHSIG delivery is asynchronous
    assert _group(proc.pid) == [], "processes of the command are left behind"
    assert _shm_left(shm) == [], "names left in /dev/shm"
    assert out.read_bytes() == OLD_BYTES
    assert [p.name for p in out.parent.iterdir() if p.name.endswith(".tmp")] == []
    assert "Traceback" not in err
    return proc.returncode, err, took


@pytest.mark.slow
def test_killed_worker_fails_the_render_cleanly(job):
    proc, out, shm = job
    os.kill(_wait_for_workers(proc)[0], signal.SIGKILL)
    code, err, took = _finish(proc, out, shm)
    assert code == 1 and took < HANG_GUARD
    lines = err.strip().splitlines()
    assert len(lines) == 1 and "worker" in lines[0] and "died" in lines[0], err


@pytest.mark.slow
def test_ctrl_c_exits_cleanly(job):
    proc, out, shm = job
    _wait_for_workers(proc)
    os.killpg(proc.pid, signal.SIGINT)   # what a terminal sends: the whole foreground group
    code, err, took = _finish(proc, out, shm)
    assert code == 130 and took < HANG_GUARD
    assert err.strip().splitlines() == ["tilerast: interrupted"]


@pytest.mark.slow
def test_killed_command_takes_its_workers_with_it(job):
    proc, out, shm = job
    _wait_for_workers(proc)
    os.kill(proc.pid, signal.SIGKILL)
    proc.wait(timeout=5)
    end = time.monotonic() + 5.0   # the workers get SIGKILL from the kernel (PDEATHSIG)
    while time.monotonic() < end and _group(proc.pid):
        time.sleep(0.05)
    _finish(proc, out, shm, seconds=1.0)


def _disk_full_after_three_bytes(monkeypatch):
    """Both PNG paths fail as a full disk does, after part of the file is out: the band
    writer in its first IDAT chunk, the one-band writer in its single os.write."""
    from tilerast import atomic, png
    whole_chunk = png._chunk

    def chunk(f, kind, data):
        if kind == b"IDAT":
            f.write(data[:3])
            raise OSError("No space left on device")
        whole_chunk(f, kind, data)

    class FullDiskOs:   # the os module as tilerast.atomic sees it, but for its write
        def __getattr__(self, name):
            return getattr(os, name)

        def write(self, fd, data):
            os.write(fd, bytes(data[:3]))
            raise OSError("No space left on device")
    monkeypatch.setattr(png, "_chunk", chunk)
    monkeypatch.setattr(atomic, "os", FullDiskOs())


# 8 px is one band (written in memory, one write); 1024 px is 4 MiB, four bands of the
# streaming writer.
@pytest.mark.parametrize("size", [8, 1024])
def test_failed_png_write_leaves_the_old_file(tmp_path, monkeypatch, size):
    svg = tmp_path / "a.svg"
    svg.write_text(f'<svg xmlns="http://www.w3.org/2000/svg" width="{size}" height="{size}">'
                   f'<rect width="{size}" height="{size}"/></svg>')
    out = tmp_path / "a.png"
    out.write_bytes(OLD_BYTES)
    _disk_full_after_three_bytes(monkeypatch)
    assert cli.main(["render", str(svg), "-o", str(out), "--workers", "1"]) == 1
    assert out.read_bytes() == OLD_BYTES
    assert sorted(p.name for p in tmp_path.iterdir()) == ["a.png", "a.svg"]


def test_failed_render_leaves_the_old_file(tmp_path):
    svg = tmp_path / "bad.svg"
    svg.write_text("<svg")
    out = tmp_path / "bad.png"
    out.write_bytes(OLD_BYTES)
    assert cli.main(["render", str(svg), "-o", str(out)]) == 1
    assert out.read_bytes() == OLD_BYTES and len(list(tmp_path.iterdir())) == 2
