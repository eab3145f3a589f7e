"""Output files that appear whole or not at all.

Input: the destination path. Output: `atomic_file(path)`, a context manager that yields a
temporary path beside `path` (same folder, so the rename cannot cross file systems); when
the block ends normally the file gets the mode a new file would have and is renamed over
`path`, and when it raises (an error, Ctrl-C) the temporary is removed and `path` is left
as it was. `write_atomic(path, data)`: the same for bytes already in memory, written through
the descriptor that created the temporary (a small file: one open, one write).
"""
from __future__ import annotations

import os
from contextlib import contextmanager
from pathlib import Path

_NEW_FILE = os.O_WRONLY | os.O_CREAT | os.O_EXCL


def _create_beside(path: Path, keep_open: bool = False):
    """A new empty file `.NAME.XXXXXXXX.tmp` in path's folder (made if missing), with the
    mode a new file gets (0666 less the umask, as open() gives it: no chmod needed). A
    random name, not the process id, as tempfile.mkstemp names it: processes on several
    machines may write one shared folder; os.open with O_EXCL is most of mkstemp's cost
    without its name generator (a batch writes thousands of small files). keep_open: returns
    (name, descriptor open for writing) instead."""
    for attempt in range(100):
        tmp = os.path.join(path.parent, f".{path.name}.{os.urandom(4).hex()}.tmp")
        try:
            fd = os.open(tmp, _NEW_FILE, 0o666)
            if keep_open:
                return tmp, fd
            os.close(fd)
            return tmp
        except FileExistsError:
            continue
        except FileNotFoundError:
            if attempt:
                raise
            path.parent.mkdir(parents=True, exist_ok=True)
    raise FileExistsError(f"no free temporary name beside {path}")


@contextmanager
def _into_place(tmp: str, path: Path):
    """Renames `tmp` over `path` when the block ends normally; removes it when it raises."""
    try:
        yield
        os.replace(tmp, path)
    except BaseException:
        try:
            os.unlink(tmp)
        except FileNotFoundError:
            pass
        raise


@contextmanager
def atomic_file(path: Path):
    path = Path(path)
    tmp = _create_beside(path)
    with _into_place(tmp, path):
        yield tmp


def write_atomic(path: Path, data: bytes) -> None:
    """`data` as the file `path`, appearing whole or not at all (as atomic_file writes it)."""
    path = Path(path)
    tmp, fd = _create_beside(path, keep_open=True)
    with _into_place(tmp, path):
        try:
            view = memoryview(data)
            while view:   # os.write may write less than asked (a signal, a full disk)
                view = view[os.write(fd, view):]
        finally:
            os.close(fd)
