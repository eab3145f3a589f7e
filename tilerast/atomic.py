"""Output files that appear whole or not at all.

Input: the destination path. Output: `atomic_file(path)`, a context manager that yields a
temporary path beside `path` (same folder, so the rename cannot cross file systems); when
the block ends normally the file gets the mode a new file would have and is renamed over
`path`, and when it raises (an error, Ctrl-C) the temporary is removed and `path` is left
as it was.
"""
from __future__ import annotations

import os
import tempfile
from contextlib import contextmanager
from pathlib import Path


def _umask() -> int:
    mask = os.umask(0)
    os.umask(mask)
    return mask


@contextmanager
def atomic_file(path: Path):
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", suffix=".tmp", dir=path.parent)
    os.close(fd)
    try:
        yield tmp
        os.chmod(tmp, 0o666 & ~_umask())   # mkstemp makes it 0600
        os.replace(tmp, path)
    except BaseException:
        try:
            os.unlink(tmp)
        except FileNotFoundError:
            pass
        raise
