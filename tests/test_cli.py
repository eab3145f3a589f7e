"""The `tilerast` command line and the Python API: outputs, sizes, options, exit statuses."""
from __future__ import annotations

import gc
import os
import subprocess
import sys
from pathlib import Path

import numpy as np
from PIL import Image

from frontend.api import render_svg
from frontend.cli import main

DEMO = Path(__file__).resolve().parents[1] / "svg/samples/tilerast-demo.svg"  # 480 x 320


def _png(path: Path) -> np.ndarray:
    return np.asarray(Image.open(path).convert("RGBA"))


def test_render_to_png_at_own_size_and_scaled(tmp_path):
    out = tmp_path / "a.png"
    assert main(["render", str(DEMO), "-o", str(out), "--workers", "1"]) == 0
    assert _png(out).shape == (320, 480, 4)
    mask = os.umask(0)
    os.umask(mask)
    assert out.stat().st_mode & 0o777 == 0o666 & ~mask  # not the temporary file's 0600
    assert main(["render", str(DEMO), "-o", str(out), "--scale", "0.5", "--workers", "1"]) == 0
    assert _png(out).shape == (160, 240, 4)
    assert main(["render", str(DEMO), "-o", str(out), "--width", "96", "--workers", "1"]) == 0
    assert _png(out).shape == (64, 96, 4)


def test_api_returns_rgba_array_equal_to_cli_output(tmp_path):
    img = render_svg(DEMO, 120, sample_rate=2)
    assert img.shape == (80, 120, 4) and img.dtype == np.uint8
    out = tmp_path / "b.png"
    assert main(["render", str(DEMO), "-o", str(out), "--width", "120", "--sample-rate", "2"]) == 0
    assert np.array_equal(_png(out), img)


def test_background_and_colour_space_options(tmp_path):
    clear = render_svg(b'<svg xmlns="http://www.w3.org/2000/svg" width="8" height="8"/>')
    assert (clear[..., 3] == 0).all()
    white = render_svg(b'<svg xmlns="http://www.w3.org/2000/svg" width="8" height="8"/>',
                       background=(1, 1, 1, 1))
    assert (white == 255).all()
    # a 50% black over white: linear light averages to sRGB 188, sRGB blending to 128
    svg = (b'<svg xmlns="http://www.w3.org/2000/svg" width="4" height="4">'
           b'<rect width="4" height="4" fill-opacity="0.5"/></svg>')
    lin = render_svg(svg, background=(1, 1, 1, 1), color_space="linear")
    srgb = render_svg(svg, background=(1, 1, 1, 1), color_space="srgb")
    assert lin[0, 0, 0] == 188 and srgb[0, 0, 0] == 128


def test_directory_renders_every_svg(tmp_path):
    src = tmp_path / "in"
    (src / "sub").mkdir(parents=True)
    (src / "one.svg").write_bytes(DEMO.read_bytes())
    (src / "sub" / "two.svg").write_bytes(DEMO.read_bytes())
    assert main(["render", str(src), "-o", str(tmp_path / "out"), "--scale", "0.25"]) == 0
    assert (tmp_path / "out/one.png").exists() and (tmp_path / "out/sub/two.png").exists()


def test_main_called_in_process_gives_the_cycle_collector_back(tmp_path):
    src = tmp_path / "in"
    src.mkdir()
    for name in ("one.svg", "two.svg"):
        (src / name).write_bytes(DEMO.read_bytes())
    assert gc.isenabled()
    assert main(["render", str(src), "-o", str(tmp_path / "out"), "--scale", "0.25"]) == 0
    assert gc.isenabled()
    gc.disable()
    try:
        assert main(["render", str(DEMO), "-o", str(tmp_path / "a.png"), "--scale", "0.25"]) == 0
        assert main(["render", str(src), "-o", str(tmp_path / "out"), "--scale", "0.25"]) == 0
        assert not gc.isenabled()   # a caller's choice is kept
    finally:
        gc.enable()


def test_debug_tiles_overlay_changes_the_output(tmp_path):
    a, b = tmp_path / "a.png", tmp_path / "b.png"
    assert main(["render", str(DEMO), "-o", str(a), "--tile-size", "32"]) == 0
    assert main(["render", str(DEMO), "-o", str(b), "--tile-size", "32", "--debug-tiles"]) == 0
    plain, overlay = _png(a), _png(b)
    assert plain.shape == overlay.shape and not np.array_equal(plain, overlay)
    assert (overlay[:, 32, :3] == 40).all()  # the grid line between the first two tile columns


def test_errors_are_one_line_with_the_right_status(tmp_path, capsys):
    cases = [
        (["render", str(tmp_path / "missing.svg"), "-o", str(tmp_path / "x.png")], 1),
        (["render", str(DEMO)], 2),
        (["render", str(DEMO), "-o", str(tmp_path / "x.png"), "--sample-rate", "9"], 2),
        (["render", str(DEMO), "-o", str(tmp_path / "x.png"), "--background", "nocolour"], 2),
        (["render", str(DEMO), "-o", str(tmp_path / "x.png"), "--width", "0"], 2),
        ([], 2),
    ]
    for argv, status in cases:
        assert main(argv) == status, argv
        err = capsys.readouterr().err.strip().splitlines()
        assert len(err) == 1 and err[0].startswith("tilerast: error:"), (argv, err)


def test_a_failed_render_keeps_the_existing_output(tmp_path, capsys):
    bad = tmp_path / "bad.svg"
    bad.write_bytes(b"this is not svg")
    out = tmp_path / "keep.png"
    out.write_bytes(b"precious")
    assert main(["render", str(bad), "-o", str(out)]) == 1
    assert out.read_bytes() == b"precious"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["bad.svg", "keep.png"]  # no temp left


def test_console_script_runs(tmp_path, kernel_cache):
    out = tmp_path / "c.png"
    r = subprocess.run([sys.executable, "-m", "frontend.cli", "render", str(DEMO), "-o",
                        str(out), "--workers", "2", "--scale", "0.5"],
                       capture_output=True, text=True, timeout=120)
    assert r.returncode == 0, r.stderr
    assert _png(out).shape == (160, 240, 4)
