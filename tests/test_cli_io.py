"""The command line's conventions: output size rounded to nearest, --scale refused beside
--width/--height, help text on every option, the default worker count from the CPUs this
process may use, .svgz input with a bounded inflated size, and `-` for standard input and
standard output."""
from __future__ import annotations

import gzip
import io
import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from PIL import Image

from frontend.api import render_svg
from frontend.cli import build_parser, main
from frontend.svg import SvgError, gzip_input, load_scene
from tilerast.cpus import usable_cpus
from tilerast.render import RenderSettings

REPO = Path(__file__).resolve().parents[1]
DEMO = REPO / "svg/samples/tilerast-demo.svg"  # 480 x 320


def _svg(w: str, h: str) -> bytes:
    return (f'<svg xmlns="http://www.w3.org/2000/svg" width="{w}" height="{h}">'
            '<rect x="1" y="1" width="5" height="5" fill="red"/></svg>').encode()


@pytest.mark.parametrize("w,h,size", [("487.211px", "10.6", (11, 487)), ("10.4", "10.5", (11, 10)),
                                      ("7.49", "3", (3, 7))])
def test_a_fractional_size_rounds_to_nearest_as_resvg_does(w, h, size):
    assert render_svg(_svg(w, h)).shape[:2] == size


def test_a_size_from_the_aspect_ratio_rounds_to_nearest():
    # 100 x 30.4 scaled to width 50: height 15.2 -> 15 (ceiling would give 16)
    assert render_svg(_svg("100", "30.4"), 50).shape[:2] == (15, 50)


def test_scale_beside_width_or_height_is_refused_in_one_line(tmp_path, capsys):
    for extra in (["--width", "10"], ["--height", "10"]):
        assert main(["render", str(DEMO), "-o", str(tmp_path / "a.png"), "--scale", "2",
                     *extra]) == 2
        err = capsys.readouterr().err
        assert err.count("\n") == 1 and "--scale" in err
    assert not (tmp_path / "a.png").exists()
    with pytest.raises(ValueError):
        render_svg(DEMO, 10, scale=2.0)


def test_every_option_of_every_command_has_help_text():
    parser = build_parser()
    sub = next(a for a in parser._actions if a.choices and "render" in a.choices)
    for name, p in sub.choices.items():
        for action in p._actions:
            assert action.help, f"{name} {action.option_strings or action.dest} has no help"


def _cgroup(root: Path, v2: str | None = None, v1: tuple[str, str] | None = None) -> str:
    (root / "proc/self").mkdir(parents=True)
    (root / "proc/self/cgroup").write_text("0::/job\n" if v2 else "4:cpu,cpuacct:/job\n")
    if v2 is not None:
        (root / "sys/fs/cgroup/job").mkdir(parents=True)
        (root / "sys/fs/cgroup/job/cpu.max").write_text(v2 + "\n")
    if v1 is not None:
        d = root / "sys/fs/cgroup/cpu,cpuacct/job"
        d.mkdir(parents=True)
        (d / "cpu.cfs_quota_us").write_text(v1[0])
        (d / "cpu.cfs_period_us").write_text(v1[1])
    return str(root)


def test_worker_count_follows_affinity_and_the_cgroup_quota(tmp_path, monkeypatch):
    monkeypatch.setattr(os, "sched_getaffinity", lambda pid: {0, 1, 2, 5, 7, 8})
    assert usable_cpus(str(tmp_path / "none")) == 6   # no cgroup files: the affinity mask
    assert usable_cpus(_cgroup(tmp_path / "a", v2="150000 100000")) == 2   # 1.5 CPUs
    assert usable_cpus(_cgroup(tmp_path / "b", v2="max 100000")) == 6
    assert usable_cpus(_cgroup(tmp_path / "c", v2="5000 100000")) == 1
    assert usable_cpus(_cgroup(tmp_path / "d", v1=("300000", "100000"))) == 3
    assert usable_cpus(_cgroup(tmp_path / "e", v1=("-1", "100000"))) == 6
    assert usable_cpus(_cgroup(tmp_path / "f", v2="2000000 100000")) == 6   # above the mask
    monkeypatch.setattr(os, "sched_getaffinity", lambda pid: {3})
    assert RenderSettings().worker_count == 1 == usable_cpus()


def test_svgz_renders_as_its_svg(tmp_path):
    plain = tmp_path / "a.png"
    packed = tmp_path / "b.png"
    svgz = tmp_path / "demo.svgz"
    svgz.write_bytes(gzip.compress(DEMO.read_bytes()))
    assert main(["render", str(DEMO), "-o", str(plain), "--width", "96", "--workers", "1"]) == 0
    assert main(["render", str(svgz), "-o", str(packed), "--width", "96",
                 "--workers", "1"]) == 0
    assert np.array_equal(np.asarray(Image.open(plain)), np.asarray(Image.open(packed)))
    # and in a directory, beside plain .svg files
    (tmp_path / "dir").mkdir()
    os.replace(svgz, tmp_path / "dir/demo.svgz")
    assert main(["render", str(tmp_path / "dir"), "-o", str(tmp_path / "out"),
                 "--width", "96", "--workers", "1"]) == 0
    assert (tmp_path / "out/demo.png").exists()


def test_a_gzip_bomb_is_refused_in_one_line(tmp_path, monkeypatch, capsys):
    bomb = gzip.compress(b"<svg xmlns='http://www.w3.org/2000/svg'>" + b" " * (3 << 20))
    assert len(bomb) < 8 << 10
    with pytest.raises(SvgError, match="more than 1 MiB"):
        gzip_input.gunzipped(bomb, limit=1 << 20)
    assert gzip_input.gunzipped(bomb, limit=4 << 20).startswith(b"<svg")
    # several members, as `cat a.gz b.gz` makes
    assert gzip_input.gunzipped(gzip.compress(b"ab") + gzip.compress(b"cd")) == b"abcd"
    for broken in (bomb[:len(bomb) // 2], bomb[:20] + b"\0" * 40):
        with pytest.raises(SvgError):
            load_scene(broken)
    monkeypatch.setattr(gzip_input, "MAX_SVG_BYTES", 1 << 20)
    (tmp_path / "bomb.svgz").write_bytes(bomb)
    assert main(["render", str(tmp_path / "bomb.svgz"), "-o", str(tmp_path / "b.png")]) == 1
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "refused" in err and not (tmp_path / "b.png").exists()


def test_dash_reads_standard_input_and_writes_standard_output(tmp_path):
    env = dict(os.environ, PYTHONPATH=str(REPO))
    svg = DEMO.read_bytes()
    r = subprocess.run([sys.executable, "-m", "frontend.cli", "render", "-", "-o", "-",
                        "--width", "96", "--workers", "1"], input=gzip.compress(svg),
                       capture_output=True, env=env, timeout=600)   # a hang guard
    assert r.returncode == 0, r.stderr.decode()[-2000:]
    got = np.asarray(Image.open(io.BytesIO(r.stdout)).convert("RGBA"))
    assert np.array_equal(got, render_svg(svg, 96, workers=1))
    r = subprocess.run([sys.executable, "-m", "frontend.cli", "render", "-", "-o",
                        str(tmp_path / "x.png"), "--width", "96", "--workers", "1"],
                       input=svg, capture_output=True, env=env, timeout=600)
    assert r.returncode == 0 and np.array_equal(
        np.asarray(Image.open(tmp_path / "x.png").convert("RGBA")), got)


def _circles(path: Path, count: int) -> Path:
    """`count` translucent circles over each other on a 512 x 512 canvas."""
    body = "".join(f'<circle cx="{i * 37 % 512}" cy="{i * 53 % 512}" r="{60 + i % 90}" '
                   f'fill="#{i * 2654435761 % 0xFFFFFF:06x}" fill-opacity="0.5"/>\n'
                   for i in range(count))
    path.write_text(f'<svg xmlns="http://www.w3.org/2000/svg" width="512" height="512">'
                    f'{body}</svg>')
    return path


def test_a_big_file_at_a_given_size_is_drawn_on_a_pool_forked_before_its_parse(
        tmp_path, monkeypatch):
    """With the compiled kernels, a file of EARLY_POOL_BYTES or more rendered at a size
    given whole forks its pool before the parse (frontend.cli._early_pool): the same
    pixels; a small file, or a size from the aspect ratio, forks none there."""
    import frontend.cli as cli_mod
    from tilerast import jit
    monkeypatch.setattr(jit, "AOT_LOADED", True)   # the suite runs on numba's JIT
    made = []
    early = cli_mod._early_pool
    monkeypatch.setattr(cli_mod, "_early_pool", lambda *a: made.append(early(*a)) or made[-1])
    src = _circles(tmp_path / "many.svg", 1000)
    assert src.stat().st_size >= cli_mod.EARLY_POOL_BYTES
    out = tmp_path / "many.png"
    assert main(["render", str(src), "-o", str(out), "--width", "1024", "--height", "1024",
                 "--workers", "2"]) == 0
    assert made[-1] is not None and not made[-1].started   # closed once its PNG was written
    assert np.array_equal(np.asarray(Image.open(out).convert("RGBA")),
                          render_svg(src, 1024, 1024, workers=1))
    small = _circles(tmp_path / "few.svg", 20)
    assert main(["render", str(small), "-o", str(tmp_path / "few.png"), "--width", "1024",
                 "--height", "1024", "--workers", "2"]) == 0
    assert main(["render", str(src), "-o", str(tmp_path / "w.png"), "--width", "1024",
                 "--workers", "2"]) == 0
    assert made[-2:] == [None, None]


def test_a_command_that_ends_at_once_loses_no_output(tmp_path):
    """One file's render ends the process as soon as its PNG is in place (frontend.cli's
    _exit_now), here after a frame drawn on a pool whose workers it does not wait for: the
    exit status, the --timings line on stderr and the whole PNG are all there."""
    # at 2048^2, enough work for a pool of two
    src = _circles(tmp_path / "circles.svg", 450)
    env = dict(os.environ, PYTHONPATH=str(REPO))
    out = tmp_path / "x.png"
    r = subprocess.run([sys.executable, "-m", "frontend.cli", "render", str(src), "-o",
                        str(out), "--width", "2048", "--workers", "2", "--timings"],
                       capture_output=True, env=env, timeout=600)   # a hang guard
    assert r.returncode == 0, r.stderr.decode()[-2000:]
    lines = r.stderr.decode().splitlines()
    assert len(lines) == 1 and "encode=" in lines[0] and lines[0].endswith("workers=2")
    assert np.array_equal(np.asarray(Image.open(out).convert("RGBA")),
                          render_svg(src, 2048, workers=1))
