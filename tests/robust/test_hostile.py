"""Hostile input: every file of tests/robust/corpus through the `tilerast` command in a fresh
process. Each ends with the right exit status, one line per problem on stderr and never a
traceback, without hanging and in bounded memory; nothing is fetched or read outside the SVG's
folder; a refused canvas is refused before anything frame-sized is allocated."""
from __future__ import annotations

import os
import resource
import subprocess
import sys
import threading
import time

import numpy as np
import pytest

from .helpers import CORPUS, REPO, render

# (file, exit status, a phrase every run must print). Status 1: nothing could be rendered;
# 0: rendered what could be, with warnings.
CASES = [
    ("empty.svg", 1, "the document is empty"),
    ("whitespace.svg", 1, "the document is empty"),
    ("binary.svg", 1, "binary"),
    ("gzip.svg", 1, "gzip-compressed document is broken"),
    ("truncated.svg", 1, "not well-formed XML"),
    ("plain-text.svg", 1, "not well-formed XML"),
    ("not-svg.svg", 1, "not <svg>"),
    ("billion-laughs.svg", 1, "refused"),
    ("external-entity.svg", 1, "refused"),
    ("external-parameter-entity.svg", 1, "refused"),
    ("huge-canvas.svg", 1, "exceeds the limit"),
    ("huge-canvas-1e30.svg", 1, "exceeds the limit"),
    ("image-bomb.svg", 0, "pixel"),
    ("corrupt-images.svg", 0, "cannot decode"),
    ("remote-and-outside-refs.svg", 0, "outside the SVG's folder"),
    ("invalid-attributes.svg", 0, "path data"),
    ("use-bomb.svg", 0, "<use> copies exceed"),
    ("recursive-use.svg", 0, "recursive <use>"),
    ("overflow-to-inf.svg", 0, "non-finite"),
    ("zero-size.svg", 0, None),
    ("huge-bezier-segments.svg", 0, None),
]
pytestmark = pytest.mark.usefixtures("kernel_cache")   # a cold compile is not a hang
# A hang guard, not a speed test (speed is measured in bench/): a clean run takes 1..5 s, and
# a run still going after ten times that has hung.
SECONDS = 60.0
MAX_RSS_MB = 1024     # the interpreter, numpy and numba are ~150 MB of it


def run_cli(args, timeout=SECONDS):
    """(exit status, stderr, seconds, peak RSS in MB) of `tilerast ARGS`."""
    err_path = os.path.join(os.environ.get("TMPDIR", "/tmp"), "tilerast-stderr-%d" % os.getpid())
    with open(err_path, "w+") as err:
        t = time.perf_counter()
        p = subprocess.Popen([sys.executable, "-m", "frontend.cli", *args], cwd=REPO,
                             stdout=subprocess.DEVNULL, stderr=err)
        killer = threading.Timer(timeout, p.kill)
        killer.start()
        _, status, usage = os.wait4(p.pid, 0)
        killer.cancel()
        took = time.perf_counter() - t
        p.returncode = os.waitstatus_to_exitcode(status)
        err.seek(0)
        text = err.read()
    os.unlink(err_path)
    return p.returncode, text, took, usage.ru_maxrss / 1024


@pytest.mark.parametrize("name,status,phrase", CASES, ids=[c[0] for c in CASES])
def test_corpus_file(name, status, phrase, tmp_path):
    out = tmp_path / "out.png"
    code, err, took, rss = run_cli(["render", str(CORPUS / name), "-o", str(out)])
    assert code == status, err
    assert took < SECONDS and rss < MAX_RSS_MB
    assert "Traceback" not in err and "internal error" not in err
    lines = err.strip().splitlines()
    assert all(line.startswith("tilerast: ") for line in lines), err
    if phrase:
        assert phrase in err
    if status:
        assert len(lines) == 1 and not out.exists()
    else:
        assert out.exists()


def test_the_canvas_limit_is_a_flag(tmp_path):
    small = ["render", str(CORPUS / "invalid-attributes.svg"), "-o", str(tmp_path / "a.png")]
    code, err, _, _ = run_cli(small + ["--max-pixels", "1000"])
    assert code == 1 and "exceeds the limit of 1000 pixels" in err
    code, err, _, _ = run_cli(small + ["--max-pixels", "1600"])
    assert code == 0


def test_huge_canvas_is_refused_before_allocation(monkeypatch):
    """Nothing is flattened or allocated for a canvas over the limit."""
    import frontend.api as api
    monkeypatch.setattr(api, "flatten_scene", lambda *a, **k: pytest.fail("flattened"))
    monkeypatch.setattr(np, "zeros", lambda *a, **k: pytest.fail("allocated"))
    with pytest.raises(ValueError, match="exceeds the limit"):
        render(CORPUS / "huge-canvas-1e30.svg")


def test_nothing_is_fetched_or_read_outside_the_folder(tmp_path, monkeypatch):
    import socket
    import urllib.request

    def refuse(*a, **k):
        raise AssertionError("network access")
    render(CORPUS / "remote-and-outside-refs.svg")   # kernels loaded before the spy starts
    monkeypatch.setattr(socket, "socket", refuse)
    monkeypatch.setattr(urllib.request, "urlopen", refuse)
    opened = []
    real_open = open

    def spy(path, *a, **k):
        opened.append(os.path.realpath(path))
        return real_open(path, *a, **k)
    monkeypatch.setattr("builtins.open", spy)
    img, warnings = render(CORPUS / "remote-and-outside-refs.svg")
    assert img[5, 5, 3] == 255
    assert not [p for p in opened if not p.startswith(str(CORPUS))]
    assert sum("outside the SVG's folder" in w for w in warnings) == 4
    assert sum("only data: URIs" in w for w in warnings) == 3
    assert any("<use> reference 'http:" in w for w in warnings)


def test_symlink_out_of_the_folder_is_not_followed(tmp_path):
    from PIL import Image
    secret = tmp_path / "secret.png"
    Image.new("RGBA", (2, 2), (255, 0, 0, 255)).save(secret)
    folder = tmp_path / "drawing"
    folder.mkdir()
    (folder / "link.png").symlink_to(secret)
    (folder / "a.svg").write_text('<svg xmlns="http://www.w3.org/2000/svg" width="4" height="4">'
                                  '<image href="link.png" width="4" height="4"/></svg>')
    img, warnings = render(folder / "a.svg")
    assert img[..., 3].max() == 0 and "outside the SVG's folder" in warnings[0]


def test_a_directory_run_reports_each_bad_file_and_goes_on(tmp_path):
    out = tmp_path / "out"
    code, err, took, _ = run_cli(["render", str(CORPUS), "-o", str(out)], timeout=120)
    assert code == 1 and "Traceback" not in err
    failed = {name for name, status, _ in CASES if status}
    for name in failed:
        assert f"{name}:" in err and not (out / name.replace(".svg", ".png")).exists()
    rendered = {name for name, status, _ in CASES if not status}
    assert all((out / n.replace(".svg", ".png")).exists() for n in rendered)
    assert resource.getrusage(resource.RUSAGE_CHILDREN).ru_maxrss / 1024 < MAX_RSS_MB


def test_more_points_than_int32_indices_reach_is_refused(monkeypatch):
    from tilerast import commands
    monkeypatch.setattr(commands, "MAX_POINTS", 10)
    b = commands.CommandListBuilder()
    paint = b.solid_paint((0.0, 0.0, 0.0, 1.0))
    b.fill(np.zeros((6, 2)), [[0, 1, 2]], commands.Rule.NONZERO, paint)
    with pytest.raises(ValueError, match="at most 10 points"):
        b.fill(np.zeros((6, 2)), [[0, 1, 2]], commands.Rule.NONZERO, paint)
