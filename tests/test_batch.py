"""Directory mode (frontend.batch): inputs, mirrored outputs, file workers, failures, progress."""
from __future__ import annotations

import os
import shutil
from pathlib import Path

import pytest

from frontend import batch, batch_pool, progress
from frontend.cli import main

ROOT = Path(__file__).resolve().parents[1]
SAMPLES = sorted((ROOT / "svg/painting").rglob("*.svg"))[:8]


@pytest.fixture
def tree(tmp_path):
    """Eight sample files in in/a, in/b/c and in/ itself."""
    src = tmp_path / "in"
    for i, f in enumerate(SAMPLES):
        where = src / ("a" if i < 3 else "b/c" if i < 6 else "")
        where.mkdir(parents=True, exist_ok=True)
        shutil.copy(f, where / f"s{i}.svg")
    return src


def _outputs(folder: Path) -> list[str]:
    return sorted(str(p.relative_to(folder)) for p in folder.rglob("*") if p.is_file())


def _single(src: Path, out: Path) -> bytes:
    assert main(["render", str(src), "-o", str(out), "--workers", "1"]) == 0
    return out.read_bytes()


BLUR = """<svg xmlns="http://www.w3.org/2000/svg" width="90" height="40" viewBox="0 0 60 40">
  <filter id="b"><feGaussianBlur stdDeviation="2"/></filter>
  <rect x="10" y="8" width="30" height="20" fill="#08c" filter="url(#b)"/></svg>"""


def test_folder_mirrors_the_tree_and_equals_single_renders(tree, tmp_path, capsys):
    (tree / "f").mkdir()
    (tree / "f/blur.svg").write_text(BLUR)   # a filter's pre-pass, off-centre in its frame
    out = tmp_path / "out"
    assert main(["render", str(tree), "-o", str(out), "--workers", "2"]) == 0
    rel = sorted(str(p.relative_to(tree).with_suffix(".png")) for p in tree.rglob("*.svg"))
    assert _outputs(out) == rel   # and no temporary file left
    for r in rel:
        assert (out / r).read_bytes() == _single(tree / Path(r).with_suffix(".svg"),
                                                 tmp_path / "one.png"), r
    assert "tilerast: 9 done, 0 failed, 0 skipped" in capsys.readouterr().err


def test_a_filter_off_the_pixel_grid_renders_as_alone(tmp_path):
    # fitted into 121 x 40 the drawing sits 15.5 px right: the blur's pre-pass must be drawn
    # for that frame, as a single render draws it (a frame of the canvas alone moved 400 px)
    (tmp_path / "in").mkdir()
    (tmp_path / "in/blur.svg").write_text(BLUR)
    (tmp_path / "in/copy.svg").write_text(BLUR)
    size = ["--width", "121", "--height", "40"]
    assert main(["render", str(tmp_path / "in"), "-o", str(tmp_path / "out"), "--workers",
                 "2"] + size) == 0
    assert main(["render", str(tmp_path / "in/blur.svg"), "-o", str(tmp_path / "one.png"),
                 "--workers", "1"] + size) == 0
    for name in ("blur.png", "copy.png"):
        assert (tmp_path / "out" / name).read_bytes() == (tmp_path / "one.png").read_bytes()


def test_patterns_lists_and_skip_existing(tree, tmp_path, capsys):
    out = tmp_path / "out"
    assert main(["render", str(tree / "**/s[12].svg"), "-o", str(out), "--workers", "1"]) == 0
    assert _outputs(out) == ["a/s1.png", "a/s2.png"]   # relative to the pattern's folder
    listing = tmp_path / "list.txt"
    listing.write_text(f"{tree / 'b/c/s4.svg'}\n\n# a comment\n{tree / 'b/c/s5.svg'}\n")
    capsys.readouterr()
    assert main(["render", "-o", str(out), "--jobs-from", str(listing), "--workers", "1"]) == 0
    assert _outputs(out) == ["a/s1.png", "a/s2.png", "s4.png", "s5.png"]
    stamp = (out / "a/s1.png").stat().st_mtime_ns
    (out / "a/s1.png").write_bytes(b"kept")
    assert main(["render", str(tree), "-o", str(out), "--skip-existing", "--workers", "2"]) == 0
    assert (out / "a/s1.png").read_bytes() == b"kept"
    assert (out / "a/s0.png").stat().st_mtime_ns >= stamp
    assert "6 done, 0 failed, 2 skipped" in capsys.readouterr().err


def test_failures_are_listed_with_a_summary_and_exit_1(tree, tmp_path, capsys):
    (tree / "a/bad.svg").write_text("<svg xmlns='http://www.w3.org/2000/svg'><rect")
    (tree / "a/huge.svg").write_text("<svg xmlns='http://www.w3.org/2000/svg' width='90000' "
                                     "height='90000'/>")
    out = tmp_path / "out"
    assert main(["render", str(tree), "-o", str(out), "--workers", "2"]) == 1
    err = capsys.readouterr().err.splitlines()
    assert len([e for e in err if e.startswith("tilerast: error: ")]) == 2
    assert any("bad.svg" in e for e in err) and any("huge.svg" in e and "exceeds" in e
                                                    for e in err)
    assert err[-1].startswith("tilerast: 8 done, 2 failed, 0 skipped")
    assert len(_outputs(out)) == 8


def test_usage_errors(tree, tmp_path, capsys):
    (tmp_path / "file.png").write_bytes(b"")
    assert main(["render", str(tree), "-o", str(tmp_path / "file.png")]) == 2
    assert main(["render", str(tmp_path / "nothing*.svg"), "-o", str(tmp_path / "o")]) == 2
    assert main(["render", "-o", str(tmp_path / "o")]) == 2
    err = capsys.readouterr().err.splitlines()
    assert len(err) == 3 and all(e.startswith("tilerast: error: ") for e in err)


def test_large_files_go_to_the_tile_pool_and_a_dead_worker_fails_one_file(tree, tmp_path,
                                                                          monkeypatch):
    out = tmp_path / "out"
    jobs, _ = batch.find_jobs([str(tree)], out)
    real = batch.render_job
    seen = []

    def render_job(src, dst, opts, allow_defer=False):
        if src.name == "s4.svg":
            os._exit(3)   # the worker dies drawing it (forked workers see this function)
        if src.name == "s0.svg":   # worth the tile pool, as the cost model would say
            return {"status": "defer", "src": str(src), "warnings": [], "seconds": 0.0}
        return real(src, dst, opts, allow_defer)

    monkeypatch.setattr(batch, "render_job", render_job)
    from tilerast.render import RenderSettings
    summary = batch.run_batch(jobs, batch.Options(RenderSettings(workers=2)), seen.append)
    assert summary.done == 7 and [Path(s).name for s, _ in summary.failed] == ["s4.svg"]
    assert "worker died" in summary.failed[0][1]
    assert sorted(Path(r["src"]).name for r in seen) == sorted(f"s{i}.svg" for i in range(8))
    assert len(_outputs(out)) == 7 and not (out / "b/c/s4.png").exists()
    assert (out / "a/s0.png").read_bytes() == _single(tree / "a/s0.svg", tmp_path / "0.png")


def test_a_worker_dying_inside_a_chunk_fails_its_file_and_every_other_is_drawn_once(
        tree, tmp_path, monkeypatch):
    out = tmp_path / "out"
    jobs, _ = batch.find_jobs([str(tree)], out)
    real = batch.render_job

    def render_job(src, dst, opts, allow_defer=False):
        if src.name == "s4.svg":
            os._exit(3)   # the middle of a chunk of three: s3, s4, s5
        return real(src, dst, opts, allow_defer)

    monkeypatch.setattr(batch, "render_job", render_job)
    monkeypatch.setattr(batch_pool, "chunk_size", lambda jobs, workers: 3)
    seen = []
    from tilerast.render import RenderSettings
    summary = batch.run_batch(jobs, batch.Options(RenderSettings(workers=2)), seen.append)
    assert summary.done == 7 and [Path(s).name for s, _ in summary.failed] == ["s4.svg"]
    assert sorted(Path(r["src"]).name for r in seen) == sorted(f"s{i}.svg" for i in range(8))
    assert len(_outputs(out)) == 7 and not (out / "b/c/s4.png").exists()
    assert (out / "b/c/s5.png").read_bytes() == _single(tree / "b/c/s5.svg", tmp_path / "5.png")


def test_chunks_leave_every_worker_a_share():
    assert batch_pool.chunk_size(8, 2) == 1
    assert batch_pool.chunk_size(2000, 2) == batch_pool.CHUNK_FILES
    assert 1 < batch_pool.chunk_size(100, 2) < batch_pool.CHUNK_FILES


def test_a_large_file_is_parsed_once_its_workers_frame_goes_to_the_pool(tree, tmp_path,
                                                                         monkeypatch):
    out = tmp_path / "out"
    jobs, _ = batch.find_jobs([str(tree)], out)
    parent = os.getpid()
    pooled = []
    import frontend.api
    import frontend.svg
    import tilerast.render
    real_load, real_render = frontend.svg.load_scene, tilerast.render.render_commands

    def load_scene(source, **k):   # the workers are forked with it too: this pid counts
        assert os.getpid() != parent or isinstance(source, bytes), \
            "a deferred file was parsed again in the parent"   # (bytes: the warm-up drawing)
        return real_load(source, **k)

    def render_commands(cl, vp, settings, pool=None, *a, **k):
        pooled.append(pool is not None)
        return real_render(cl, vp, settings, pool, *a, **k)

    monkeypatch.setattr(frontend.svg, "load_scene", load_scene)
    monkeypatch.setattr(frontend.api, "load_scene", load_scene)
    monkeypatch.setattr(tilerast.render, "render_commands", render_commands)
    monkeypatch.setattr(batch, "POOL_COST", 0.0)   # every file is worth the tile pool
    from tilerast.render import RenderSettings
    summary = batch.run_batch(jobs, batch.Options(RenderSettings(workers=2)))
    assert summary.done == 8 and not summary.failed
    assert pooled == [True] * 8
    monkeypatch.undo()
    for src, dst in jobs:
        assert dst.read_bytes() == _single(src, tmp_path / "one.png"), src
    # past the memory bound no frame is held: each is parsed again when its turn comes
    monkeypatch.setattr(batch, "POOL_COST", 0.0)
    monkeypatch.setattr(batch, "DEFER_BYTES", 0)
    shutil.rmtree(out)
    summary = batch.run_batch(jobs, batch.Options(RenderSettings(workers=2)))
    assert summary.done == 8
    for src, dst in jobs:
        assert dst.read_bytes() == _single(src, tmp_path / "one.png"), src


@pytest.mark.parametrize("workers", [1, 2])
def test_a_canvas_wider_than_a_frame_renders_in_blocks_as_alone(tree, tmp_path, monkeypatch,
                                                                 workers):
    # a frame's side made 128 px (blocks of 128): a 300 px render is three blocks wide, as a
    # canvas past 65,536 px is; forked workers see the same limits
    import frontend.blocks
    import tilerast.setup
    monkeypatch.setattr(tilerast.setup, "MAX_CANVAS_SIDE", 128)
    monkeypatch.setattr(frontend.blocks, "BLOCK", 128)
    out = tmp_path / "out"
    assert main(["render", str(tree / "a"), "-o", str(out), "--width", "300", "--workers",
                 str(workers), "--quiet"]) == 0
    for src in sorted((tree / "a").glob("*.svg")):
        assert main(["render", str(src), "-o", str(tmp_path / "one.png"), "--width", "300",
                     "--workers", "1"]) == 0
        assert (out / (src.stem + ".png")).read_bytes() == (tmp_path / "one.png").read_bytes()


def test_progress_is_silent_off_a_terminal_and_the_notice_says_so_once(tree, tmp_path,
                                                                        capsys, monkeypatch):
    assert main(["render", str(tree), "-o", str(tmp_path / "o"), "--workers", "1",
                 "--quiet"]) == 0
    assert capsys.readouterr().err == ""
    monkeypatch.setattr(progress, "on_terminal", lambda: True)
    with progress.Progress(3, "file") as bar:
        bar.update(2)
        bar.write("tilerast: warning: x")
    err = capsys.readouterr().err
    assert "2/3" in err and "tilerast: warning: x" in err
    monkeypatch.setattr(progress, "cache_is_cold", lambda: True)
    progress.compile_notice()
    progress.compile_notice(quiet=True)
    assert capsys.readouterr().err.count("compiling the kernels") == 1


def test_the_cache_counts_as_warm_after_a_render():
    from frontend.api import render_svg
    render_svg(batch._WARM_SVG, workers=1)
    assert not progress.cache_is_cold()


def test_ctrl_c_ends_the_batch_and_its_workers(tree, tmp_path):
    import signal
    import subprocess
    import sys
    import time
    for i in range(120):
        shutil.copy(ROOT / "svg/samples/tilerast-demo.svg", tree / f"d{i:03d}.svg")
    out = tmp_path / "out"
    p = subprocess.Popen([sys.executable, "-m", "frontend.cli", "render", str(tree), "-o",
                          str(out), "--workers", "2"], stderr=subprocess.PIPE, text=True,
                         preexec_fn=lambda: signal.signal(signal.SIGINT, signal.SIG_DFL))
    deadline = time.monotonic() + 300   # a hang guard: the start loads the kernels
    while not list(out.rglob("d*.png")) and time.monotonic() < deadline:
        time.sleep(0.02)
    p.send_signal(signal.SIGINT)
    err = p.communicate(timeout=60)[1]
    assert p.returncode == 130 and err.strip().splitlines()[-1] == "tilerast: interrupted"
    assert len(list(out.rglob("d*.png"))) < 120
    assert not [f for f in out.rglob("*") if f.name.endswith(".tmp")]
    time.sleep(0.5)   # workers killed by the parent are reaped by then
    left = []
    for proc in Path("/proc").iterdir():
        try:
            if str(out).encode() in (proc / "cmdline").read_bytes():
                left.append(proc.name)
        except OSError:
            continue
    assert left == []


def test_a_frame_on_a_pool_reports_its_tiles(monkeypatch):
    from frontend.api import render_svg
    from tilerast.pool import TilePool
    from tilerast.render import RenderSettings, render_commands
    from tests.test_band import _frame
    demo = ROOT / "svg/samples/tilerast-demo.svg"
    cl, vp = _frame(demo, 1920, 1280, RenderSettings(workers=2))
    calls = []
    with TilePool(2) as pool:
        pool.start()   # warm: the frame goes to the pool, not in-process
        image = render_commands(cl, vp, RenderSettings(workers=2), pool,
                                progress=lambda done, total: calls.append((done, total))).image
    total = 30 * 20   # 64 px tiles
    assert calls and calls[-1] == (total, total) and {t for _, t in calls} == {total}
    assert [d for d, _ in calls] == sorted(d for d, _ in calls)
    assert (image == render_svg(demo, 1920, 1280)).all()
    # the command's bar: made at the first report with its total, shown after a second
    made = []

    class Bar:
        def __init__(self, total, unit, quiet, delay):
            made.append((total, unit, quiet, delay))
            self.n = 0

        def update(self, n):
            self.n += n

        def close(self):
            made.append(self.n)
    monkeypatch.setattr(progress, "Progress", Bar)
    with progress.TileProgress() as bar:
        for done in (0, 150, 600):
            bar.tiles(done, 600)
    assert made == [(600, "tile", False, 1.0), 600]
